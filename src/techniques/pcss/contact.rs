//! Contact hardening (B3), measured on the `gaps` stage: each plate's shadow edge on the ground,
//! its 10 %–90 % width under PCSS beside the soft ray-traced reference's.

use serde::Serialize;

use crate::gl::Gpu;
use crate::reference::{self, LightModel, Tracer};
use crate::report::gray_image;
use crate::scene::{stages, Light, View};
use crate::techniques::{Frame, LightKind, MainPass, TechniqueBuild};

use super::{Pcss, PcssParams};

/// The 10 %–90 % width of one plate's shadow edge on the ground, PCSS's and the reference's.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Penumbra {
    /// The plate's height over the ground.
    pub gap: f32,
    pub pcss: Width,
    pub reference: Width,
}

/// A shadow edge's 10 %–90 % width as measured, or why there is no number (issue 28, item
/// 10: the report said `null` for both).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Width {
    /// The width, in scene units.
    Metres(f32),
    /// The rise fits between two neighbouring samples, this far apart: narrower than the
    /// view resolves.
    Below(f32),
    /// The rise runs past the measured span, this long: wider than the view.
    Beyond(f32),
    /// Nothing in the span is half lit, or everything is.
    NoEdge,
}

impl Width {
    /// The width where one was measured.
    pub fn metres(self) -> Option<f32> {
        match self {
            Width::Metres(w) => Some(w),
            _ => None,
        }
    }
}

impl std::fmt::Display for Width {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Width::Metres(w) => write!(f, "{:.0} mm", w * 1000.0),
            Width::Below(s) => write!(f, "< {:.0} mm", s * 1000.0),
            Width::Beyond(s) => write!(f, "> {:.2} m", s),
            Width::NoEdge => write!(f, "no edge"),
        }
    }
}

/// The `gaps` stage seen from straight above its plates' shadow edges, lit by `kind`'s light
/// of the stage with `params`' size: the penumbra's width at each gap, PCSS's beside the
/// soft reference's (256 rays per pixel, 1024x512).
pub fn contact_hardening(gpu: &Gpu, params: &PcssParams, kind: LightKind) -> anyhow::Result<Vec<Penumbra>> {
    Ok(contact_view(gpu, params, kind, (1024, 512), 256)?.widths)
}

/// What [`contact_hardening`] measures, at `size` with `samples` rays per reference pixel,
/// with the pictures: PCSS's lit image and the reference's visibility.
pub struct ContactView {
    pub widths: Vec<Penumbra>,
    pub lit: image::RgbaImage,
    pub reference: image::RgbaImage,
}

pub fn contact_view(
    gpu: &Gpu,
    params: &PcssParams,
    kind: LightKind,
    (width, height): (i32, i32),
    samples: u32,
) -> anyhow::Result<ContactView> {
    let scene = stages::gaps();
    let mesh = scene.upload(&gpu.gl);
    let view = View::new(stages::gaps_top_camera(), width, height);
    let frame = Frame { gpu, scene: &scene, mesh: &mesh, view: &view };
    let (light, radius) = match kind {
        LightKind::Point => (Light::Point { position: scene.point_light }, params.light_size),
        _ => (Light::Directional { direction: scene.light_dir }, params.light_angle),
    };
    let mut pcss = Pcss::new(gpu, &scene, light, params.clone())?;
    let pass = MainPass::new(&gpu.gl, view.width, view.height)?;
    pass.render(&frame, &mut pcss);
    let receivers = pass.receivers(&view);
    let visibility = pass.visibility();
    let truth = reference::visibility(&Tracer::new(&scene), &receivers, light, LightModel::Soft { radius, samples });
    let widths = stages::GAPS
        .iter()
        .map(|plate| {
            let profile = |values: &[f32]| {
                let samples: Vec<(f32, f32)> = receivers
                    .points
                    .iter()
                    .zip(values)
                    .filter_map(|(p, &v)| p.map(|(p, _)| (p, v)))
                    // The ground beside the plate's edge, in a band across its middle.
                    .filter(|(p, _)| p.y < 1e-3 && p.x > stages::GAPS_EDGE_X && (p.z - plate.z).abs() < 0.15)
                    .map(|(p, v)| (p.x, v))
                    .collect();
                edge_width(&samples, 0.002)
            };
            Penumbra { gap: plate.gap, pcss: profile(&visibility), reference: profile(&truth) }
        })
        .collect();
    Ok(ContactView { widths, lit: pass.lit(), reference: gray_image(&truth, width as u32, height as u32) })
}

/// The distance over which a shadow edge rises from 10 % to 90 % lit, from (position,
/// visibility) samples across it: averaged in bins of `bin` scene units, then interpolated
/// between bins around the first bin at least half lit (the edge, shadow before it).
pub fn edge_width(samples: &[(f32, f32)], bin: f32) -> Width {
    let lo = samples.iter().map(|s| s.0).fold(f32::INFINITY, f32::min);
    let hi = samples.iter().map(|s| s.0).fold(f32::NEG_INFINITY, f32::max);
    if samples.is_empty() || hi <= lo {
        return Width::NoEdge;
    }
    let n = ((hi - lo) / bin).ceil() as usize + 1;
    let mut sums = vec![(0.0f64, 0usize); n];
    for &(x, v) in samples {
        let b = &mut sums[((x - lo) / bin) as usize];
        b.0 += v as f64;
        b.1 += 1;
    }
    let bins: Vec<(f32, f32)> = sums
        .iter()
        .enumerate()
        .filter(|(_, s)| s.1 > 0)
        .map(|(i, s)| (lo + (i as f32 + 0.5) * bin, (s.0 / s.1 as f64) as f32))
        .collect();
    let Some(half) = bins.iter().position(|b| b.1 >= 0.5).filter(|&h| h > 0) else {
        // All lit from the first sample (the edge is before the span) or never half lit.
        return if bins[0].1 >= 0.5 && bins[0].1 < 0.9 { Width::Beyond(hi - lo) } else { Width::NoEdge };
    };
    // The bin pair the profile crosses `level` in, walking from the pair around the half-lit
    // bin into the light (`towards_light`) or into the shadow; None where it runs out.
    let crossing = |level: f32, towards_light: bool| -> Option<(usize, f32)> {
        let mut i = half - 1;
        loop {
            let (a, b) = (bins[i], *bins.get(i + 1)?);
            if (a.1 - level) * (b.1 - level) <= 0.0 && a.1 != b.1 {
                return Some((i, a.0 + (level - a.1) / (b.1 - a.1) * (b.0 - a.0)));
            }
            i = if towards_light { i + 1 } else { i.checked_sub(1)? };
        }
    };
    match (crossing(0.1, false), crossing(0.9, true)) {
        // Both levels crossed between the same two samples: a step the view cannot resolve.
        (Some((i, _)), Some((j, _))) if i == j => Width::Below(bins[i + 1].0 - bins[i].0),
        (Some((_, low)), Some((_, high))) => Width::Metres(high - low),
        _ => Width::Beyond(hi - lo),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A linear ramp from 0 at x = 1 to 1 at x = 2 rises from 10 % to 90 % over 0.8.
    #[test]
    fn edge_width_of_a_ramp() {
        let samples: Vec<(f32, f32)> =
            (0..3000).map(|i| i as f32 * 0.001).map(|x| (x, (x - 1.0).clamp(0.0, 1.0))).collect();
        let w = edge_width(&samples, 0.01).metres().unwrap();
        assert!((w - 0.8).abs() < 0.011, "width {w}");
        assert_eq!(edge_width(&[(0.0, 0.0), (1.0, 0.2)], 0.1), Width::NoEdge, "never half lit");
    }

    /// The two widths the report gave as `null` (issue 28, item 10): a step between two
    /// samples is narrower than their spacing; a ramp longer than the span is wider than it.
    #[test]
    fn edges_too_sharp_or_too_wide_say_so() {
        let step: Vec<(f32, f32)> = (0..100).map(|i| i as f32 * 0.01).map(|x| (x, (x > 0.5) as u8 as f32)).collect();
        assert!(
            matches!(edge_width(&step, 0.002), Width::Below(s) if (s - 0.01).abs() < 1e-4),
            "{:?}",
            edge_width(&step, 0.002)
        );
        let long: Vec<(f32, f32)> = (0..100).map(|i| i as f32 * 0.01).map(|x| (x, 0.3 + 0.4 * x)).collect();
        assert!(
            matches!(edge_width(&long, 0.01), Width::Beyond(s) if (s - 0.99).abs() < 1e-4),
            "{:?}",
            edge_width(&long, 0.01)
        );
    }
}
