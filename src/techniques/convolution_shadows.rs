//! # Convolution shadow maps, the Fourier kind (slides C1–C2)
//!
//! **What it does.** Annen et al. (2007) expand the shadow test H(z0 − z) in a Fourier
//! series (C1): on d = z0 − z ∈ (−1, 1) the step is the square wave
//! `1/2 + 2 Σ_k sin(c_k·d)/c_k`, c_k = π(2k − 1), and each term splits into
//! sin(c_k z0)·cos(c_k z) − cos(c_k z0)·sin(c_k z): the texel stores sin(c_k z0) and
//! cos(c_k z0), the main pass supplies z. Linear in what is stored, so it filters (C2).
//!
//! **What it costs (C2).** 2M floats per texel (`--terms M`, up to 8: 16 components in 4
//! RGBA32F targets written at once with glDrawBuffers), harder shaders, and ringing: the
//! truncated series overshoots near the step (Gibbs) and leaks light for receivers just
//! behind an occluder. The paper's remedies are flags: `--attenuation A` damps term k by
//! exp(−A·(k/M)²), `--scale` and `--offset` reshape the reconstruction, clamp(scale·(f − ½) +
//! ½) evaluated at z − offset. `ringing.png` plots the series for one texel.

use std::f32::consts::PI;

use serde::Serialize;

use crate::gl::{Gpu, Program};
use crate::params::Ranged;
use crate::report::plot::{lines_png, Series};
use crate::scene::{Light, Scene};

use super::moments::{MomentFilter, MomentParams, MomentShadow, Moments, Storage};
use super::{Frame, LightKind, TechniqueBuild, TechniqueInfo};

/// What the technique is, in the lecture's words: its registry entry's name, slides and light.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "convolution_shadows",
    slides: &["C1", "C2"],
    light: LightKind::Directional,
    summary: "convolution shadow maps: the shadow test's Fourier coefficients, filtered like any texture",
};

// ---------------------------------------------------------------------------------------------
// The series on the CPU (glsl/convolution_shadows/series.glsl is the same on the GPU)
// ---------------------------------------------------------------------------------------------

/// c_k = π(2k − 1), k = 1..M.
pub fn frequency(k: usize) -> f32 {
    PI * (2 * k - 1) as f32
}

/// What a texel stores for an occluder at depth z0: sin(c_k z0), cos(c_k z0) for k = 1..M.
pub fn coefficients(z0: f32, terms: usize) -> Vec<f32> {
    (1..=terms).flat_map(|k| [(frequency(k) * z0).sin(), (frequency(k) * z0).cos()]).collect()
}

/// The reconstruction's shape: damping of the higher terms and the scale/offset remedy.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Shape {
    pub attenuation: f32,
    pub offset: f32,
    pub scale: f32,
}

impl Shape {
    /// The bare truncated series: no damping, no offset, no rescaling.
    pub const RAW: Shape = Shape { attenuation: 0.0, offset: 0.0, scale: 1.0 };
}

/// The truncated series at receiver depth `z` from (filtered) coefficients `v`, before the
/// clamp: the ringing is visible here.
pub fn series(v: &[f32], z: f32, shape: Shape) -> f32 {
    let terms = v.len() / 2;
    let zr = z - shape.offset;
    let sum: f32 = (1..=terms)
        .map(|k| {
            let c = frequency(k);
            let w = (-shape.attenuation * (k as f32 / terms as f32).powi(2)).exp();
            2.0 * w / c * (v[2 * k - 2] * (c * zr).cos() - v[2 * k - 1] * (c * zr).sin())
        })
        .sum();
    shape.scale * (0.5 + sum - 0.5) + 0.5
}

/// What the main pass shades with: the series clamped to [0, 1].
pub fn shadow_factor(v: &[f32], z: f32, shape: Shape) -> f32 {
    series(v, z, shape).clamp(0.0, 1.0)
}

/// The smallest offset d at which an unfiltered texel, seen by a receiver at its own depth,
/// reconstructs to 0.99 (the series is translation-invariant, so one occluder depth serves).
pub fn auto_offset(terms: usize, shape: Shape) -> f32 {
    let z0 = 0.5;
    let v = coefficients(z0, terms);
    (0..5000)
        .map(|i| i as f32 * 1e-4)
        .find(|&d| shadow_factor(&v, z0 + d, Shape { offset: 2.0 * d, ..shape }) >= 0.99)
        .unwrap_or(0.5)
}

// ---------------------------------------------------------------------------------------------
// Parameters
// ---------------------------------------------------------------------------------------------

/// Two RGBA32F targets at 8192² are 1 GiB already.
const SHADOW_SIZE_MAX: u32 = 8192;
/// C2's M: 2M components in ceil(2M/4) targets, at most the four the shader samples.
const TERMS: Ranged<u32> = Ranged::whole(1, 8, 1, "");
const ATTENUATION: Ranged<f32> = Ranged::real(0.0, 100.0, 0.1, "");
/// Light-space depth is in [0, 1].
const OFFSET: Ranged<f32> = Ranged::real(0.0, 1.0, 0.0, "light-space depth").logarithmic();
const SCALE: Ranged<f32> = Ranged::above(0.0, 100.0, 0.1, "");

#[derive(clap::Args, Serialize, Clone, Debug)]
pub struct ConvolutionParams {
    #[command(flatten)]
    #[serde(flatten)]
    pub map: MomentParams,
    /// Fourier terms M (1-8): 2M components per texel in ceil(2M/4) RGBA32F targets (C2)
    #[arg(long, default_value_t = 4, value_parser = TERMS, add = TERMS)]
    pub terms: u32,
    /// Damp term k by exp(-A·(k/M)²) against ringing; 0 = the bare series
    #[arg(long, default_value_t = 1.0, value_parser = ATTENUATION, add = ATTENUATION, allow_negative_numbers = true)]
    pub attenuation: f32,
    /// Evaluate the series at z − offset (light-space depth units, [0, 1]) so lit surfaces stop shadowing themselves; default: the smallest offset at which a lone texel reconstructs to 0.99
    #[arg(long, value_parser = OFFSET, add = OFFSET, allow_negative_numbers = true)]
    pub offset: Option<f32>,
    /// Sharpen the reconstruction: clamp(scale·(f − ½) + ½)
    #[arg(long, default_value_t = 3.0, value_parser = SCALE, add = SCALE, allow_negative_numbers = true)]
    pub scale: f32,
}

impl ConvolutionParams {
    pub fn shape(&self) -> Shape {
        let shape = Shape { attenuation: self.attenuation, offset: 0.0, scale: self.scale };
        Shape { offset: self.offset.unwrap_or_else(|| auto_offset(self.terms as usize, shape)), ..shape }
    }
    /// ⌈2M/4⌉ RGBA32F targets.
    pub fn targets(&self) -> usize {
        (2 * self.terms as usize).div_ceil(4)
    }
}

/// The technique: its parameters on the family's plumbing ([`Moments`]).
pub type ConvolutionShadows = Moments<ConvolutionParams>;

impl TechniqueBuild for ConvolutionShadows {
    type Params = ConvolutionParams;
    const INFO: TechniqueInfo = INFO;

    fn new(gpu: &Gpu, scene: &Scene, light: Light, params: ConvolutionParams) -> anyhow::Result<Self> {
        let size = params.map.shadow_size;
        if size > SHADOW_SIZE_MAX {
            anyhow::bail!("--shadow-size {size} is too large for convolution shadow maps: their {} RGBA32F targets would take {} MiB; use --shadow-size {SHADOW_SIZE_MAX} or less", params.targets(), (params.targets() as u64 * 16 * (size as u64).pow(2)) >> 20);
        }
        let storage = Storage { format: glow::RGBA32F, targets: params.targets(), log_space: false };
        let defines = [("TERMS", params.terms.to_string()), ("TARGETS", params.targets().to_string())];
        let shadow = MomentShadow::new(gpu, scene, light, "convolution_shadows", &params.map, storage, &defines)?;
        Ok(Moments { params, stores: (), shadow })
    }
}

impl ConvolutionShadows {
    /// The coefficient targets (for tests that read them back).
    pub fn targets(&self) -> &[crate::gl::Texture] {
        &self.shadow.map.targets
    }

    /// Binds the coefficient targets to `program`'s uCoefficients0..3 and the shape uniforms.
    pub fn bind_coefficients(&self, program: &Program) {
        // Fewer targets than samplers (M = 4, one target): the rest read the last one.
        let targets = &self.shadow.map.targets;
        for i in 0..4 {
            program.set_texture(&format!("uCoefficients{i}"), &targets[i.min(targets.len() - 1)]);
        }
        let s = self.params.shape();
        program.set_f32("uAttenuation", s.attenuation);
        program.set_f32("uOffset", s.offset);
        program.set_f32("uScale", s.scale);
    }

    /// C2's ringing, plotted: the bare series for one texel (an occluder at z0 = 0.5) against
    /// the receiver's depth, M = 2, 4, 8, without and with this run's attenuation, and the
    /// exact step.
    fn ringing_plot(&self, path: &std::path::Path) -> anyhow::Result<()> {
        let z0 = 0.5;
        let xs: Vec<f32> = (0..=400).map(|i| i as f32 / 400.0).collect();
        let a = if self.params.attenuation > 0.0 { self.params.attenuation } else { 1.0 };
        let mut series_list = vec![Series {
            label: "exact step".into(),
            points: xs.iter().map(|&z| (z as f64, if z <= z0 { 1.0 } else { 0.0 })).collect(),
            color: (0, 0, 0),
            dashed: false,
        }];
        for (m, color) in [(2usize, (220, 60, 40)), (4, (40, 140, 60)), (8, (40, 80, 220))] {
            let v = coefficients(z0, m);
            for (attenuation, dashed) in [(0.0, false), (a, true)] {
                let shape = Shape { attenuation, ..Shape::RAW };
                let label =
                    if attenuation > 0.0 { format!("M = {m}, attenuation {attenuation}") } else { format!("M = {m}") };
                series_list.push(Series {
                    label,
                    points: xs.iter().map(|&z| (z as f64, series(&v, z, shape) as f64)).collect(),
                    color,
                    dashed,
                });
            }
        }
        lines_png(
            path,
            "Fourier reconstruction of the shadow test, occluder at z0 = 0.5",
            "receiver depth z",
            "reconstructed visibility (before the clamp)",
            &series_list,
        )
    }
}

impl MomentFilter for ConvolutionShadows {
    // -----------------------------------------------------------------------------------------
    // Shadow pass: the coefficients into every target at once (C1, C2); the family's
    // prefilter follows
    // -----------------------------------------------------------------------------------------
    fn store(&self, frame: &Frame) {
        // An empty texel is an occluder at z0 = 1: sin(c_k) = 0, cos(c_k) = −1.
        self.shadow.store(frame, [0.0, -1.0, 0.0, -1.0], |_| {});
    }

    // -----------------------------------------------------------------------------------------
    // Main pass: the truncated series at the receiver's depth
    // -----------------------------------------------------------------------------------------
    fn bind_reconstruction(&self, p: &Program) {
        self.bind_coefficients(p);
    }

    fn pictures(&self, _frame: &Frame) -> anyhow::Result<Vec<(String, image::RgbaImage)>> {
        // ringing.png is a plot, drawn straight to a file by plotters.
        let path = std::env::temp_dir().join(format!("shadowlab-ringing-{}.png", std::process::id()));
        let image = self.ringing_plot(&path).and_then(|_| Ok(image::open(&path)?.to_rgba8()));
        let _ = std::fs::remove_file(path);
        Ok(vec![("ringing.png".to_string(), image?)])
    }

    fn report_extra(&self) -> serde_json::Value {
        serde_json::json!({ "shape_used": self.params.shape(), "components_per_texel": 2 * self.params.terms })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// C1: away from the step the truncated series converges to it as M grows.
    #[test]
    fn the_series_converges_to_the_step_away_from_it() {
        let z0 = 0.5;
        let error = |m: usize| {
            let v = coefficients(z0, m);
            (0..=100)
                .map(|i| i as f32 / 100.0)
                .filter(|z| (z - z0).abs() > 0.15)
                .map(|z| (series(&v, z, Shape::RAW) - if z <= z0 { 1.0 } else { 0.0 }).abs())
                .fold(0.0f32, f32::max)
        };
        let errors: Vec<f32> = [1, 2, 4, 8, 16].iter().map(|&m| error(m)).collect();
        assert!(errors.windows(2).all(|w| w[1] < w[0]), "errors do not fall with M: {errors:?}");
        assert!(errors[4] < 0.05, "{errors:?}");
    }

    /// C2: near the step the bare series overshoots (Gibbs, about 9% of the jump however
    /// large M is); damping the higher terms removes most of the overshoot.
    #[test]
    fn the_bare_series_rings_near_the_step() {
        let z0 = 0.5;
        for m in [4, 8] {
            let v = coefficients(z0, m);
            let peak = |shape: Shape| {
                (0..=1000).map(|i| series(&v, i as f32 / 1000.0, shape)).fold(f32::NEG_INFINITY, f32::max)
            };
            let raw = peak(Shape::RAW);
            let damped = peak(Shape { attenuation: 1.0, ..Shape::RAW });
            assert!(raw > 1.06, "M = {m}: no overshoot ({raw})");
            assert!(damped < raw - 0.02, "M = {m}: attenuation does not reduce the overshoot ({damped} vs {raw})");
        }
    }

    #[test]
    fn one_texel_is_the_step_at_its_depth() {
        // With many terms, a receiver well in front of the occluder is lit, well behind is dark.
        let v = coefficients(0.3, 8);
        assert!(shadow_factor(&v, 0.1, Shape::RAW) > 0.95);
        assert!(shadow_factor(&v, 0.6, Shape::RAW) < 0.05);
    }
}
