//! A frame that has lost its shadows (issue 42, S2/S10). Values inside a flag's range can
//! remove every shadow — a point light's far plane short of its casters, a light 1e5 away, a
//! 16² map, a slope bias of 100, ESM blurred 32 texels — and the run used to end as if all
//! were well. After the frames a sparse ray trace (about 4,000 receivers) says whether the
//! truth has shadows the frame does not; if so the run warns on stderr and in report.json.

use serde::Serialize;

use crate::reference::{self, LightModel, Tracer};
use crate::techniques::LightKind;

use super::renderer::{ReferenceResult, Renderer, FACING};

/// About this many receivers are traced.
const SAMPLES: usize = 4096;
/// The truth must shadow at least this many of them, and this share, for a loss to count: a
/// view with a sliver of shadow is no evidence.
const MIN_SHADOWED: usize = 20;
const MIN_SHADOWED_SHARE: f64 = 0.02;
/// The frame has lost its shadows when it shadows less than this share of the receivers the
/// truth shadows.
const KEPT_AT_LEAST: f64 = 0.1;

/// What the check found: the receivers sampled (lit side, facing the light), how many of them
/// the truth shadows, and how many of those the frame shadows too.
#[derive(Clone, Debug, Serialize)]
pub struct LostShadows {
    pub sampled: usize,
    pub truth_shadowed: usize,
    pub frame_shadowed: usize,
}

impl LostShadows {
    pub fn sentence(&self) -> String {
        format!(
            "this frame has lost its shadows: of {} receivers sampled, the ray-traced truth shadows {} ({:.1}%) and the frame only {} of them; a flag inside its range has taken them (the light's map too short, too coarse or too far, the bias or the filter too strong)",
            self.sampled,
            self.truth_shadowed,
            100.0 * self.truth_shadowed as f64 / self.sampled.max(1) as f64,
            self.frame_shadowed
        )
    }
}

/// The check on the frame `r` last drew; None when its shadows are there (or it has none to
/// lose: an AO technique, a view the truth barely shadows). A hard reference the run already
/// traced (`--reference`) is read instead of tracing again, over every receiver it scored.
pub fn check(r: &Renderer, traced: Option<&ReferenceResult>) -> Option<LostShadows> {
    if r.technique.info().light == LightKind::Ambient {
        return None;
    }
    let frame = r.main_pass.visibility();
    if let Some(t) = traced.filter(|t| t.model == LightModel::Hard) {
        let sampled: Vec<usize> = (0..t.scored.len()).filter(|&i| t.scored[i]).collect();
        return judge(&sampled, &t.reference, &frame);
    }
    let all = r.main_pass.receivers(&r.view);
    // An odd step, so that the sample does not fall in the same columns row after row.
    let step = (all.points.len() / SAMPLES).max(1) | 1;
    let sparse = all.every(step);
    let light = r.technique.light();
    let truth = reference::visibility(&Tracer::new(&r.scene), &sparse, light, LightModel::Hard);
    let facing = |i: usize| sparse.points[i].is_some_and(|(p, n)| n.dot(light.to_light(p)) > FACING);
    let sampled: Vec<usize> = (0..truth.len()).filter(|&i| facing(i)).collect();
    judge(&sampled, &truth, &frame)
}

/// Whether the frame lost the shadows the truth casts on the `sampled` receivers.
fn judge(sampled: &[usize], truth: &[f32], frame: &[f32]) -> Option<LostShadows> {
    let shadowed: Vec<usize> = sampled.iter().copied().filter(|&i| truth[i] < 0.5).collect();
    let kept = shadowed.iter().filter(|&&i| frame[i] < 0.5).count();
    let enough = shadowed.len() >= MIN_SHADOWED && shadowed.len() as f64 >= MIN_SHADOWED_SHARE * sampled.len() as f64;
    (enough && (kept as f64) < KEPT_AT_LEAST * shadowed.len() as f64).then_some(LostShadows {
        sampled: sampled.len(),
        truth_shadowed: shadowed.len(),
        frame_shadowed: kept,
    })
}
