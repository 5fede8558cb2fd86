//! # Variance shadow maps (slides V1–V9)
//!
//! **What it fixes.** Like ESM, VSM makes the shadow map filterable (F7, F8): each texel
//! holds the first two moments of the occluder depth, E[z] and E[z²] (V1), which average
//! linearly (V2, equation 1) and so may be blurred and mipmapped. One unfiltered texel is a
//! single depth, E[z] = z and E[z²] = z² (V3). From the filtered moments the main pass gets
//! μ and σ² = E[z²] − μ² (V4, equation 2), and the one-sided Chebyshev (Cantelli) inequality
//! bounds the lit fraction at receiver depth z > μ by σ² / (σ² + (z − μ)²) (V5, equation 3).
//!
//! **Bias, elegantly (V7).** A texel covers a patch whose depth varies; taking it as a
//! parallelogram with the gradient from dFdx/dFdy adds ¼((∂z/∂x)² + (∂z/∂y)²) to the second
//! moment (equation 4), so sloped receivers get the variance they need: almost no acne, no
//! polygon offset (`--moment-bias off` shows the difference).
//!
//! **What it costs (V8).** Two 32-bit floats per texel (twice a depth map, plus the blur's
//! scratch), and light bleeding (V9): where occluders at very different depths share a texel
//! σ² is large and the bound stays well above 0 inside shadows. `--bleed-reduction A` maps
//! bounds below A to shadow and stretches the rest (linstep(A, 1, p)); A depends on the scene.

use glam::Vec3;
use serde::Serialize;

use crate::gl::{read_texture_channels, Gpu, Program};
use crate::params::Ranged;
use crate::scene::{Aabb, Light, Scene};

use super::moments::{side_by_side, MomentFilter, MomentParams, MomentShadow, Moments, Storage};
use super::{Frame, LightKind, TechniqueBuild, TechniqueInfo};

/// What the technique is, in the lecture's words: its registry entry's name, slides and light.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "vsm",
    slides: &["V1", "V2", "V3", "V4", "V5", "V6", "V7", "V8", "V9"],
    light: LightKind::Directional,
    summary: "variance shadow maps: depth moments, Chebyshev's bound, the dFdx/dFdy moment bias and light bleeding",
};

/// V5, equation 3, on the CPU (the shader's chebyshevUpperBound): the upper bound of the lit
/// fraction at receiver depth `z` from the moments E[z] and E[z²].
pub fn chebyshev_upper_bound(mean: f32, mean_sq: f32, z: f32, min_variance: f32) -> f32 {
    if z <= mean {
        return 1.0;
    }
    let variance = (mean_sq - mean * mean).max(min_variance);
    let d = z - mean;
    variance / (variance + d * d)
}

// ---------------------------------------------------------------------------------------------
// Parameters
// ---------------------------------------------------------------------------------------------

/// σ²'s floor: depth is in [0, 1], so a variance is at most ¼.
pub const MIN_VARIANCE: Ranged<f32> = Ranged::above(0.0, 1.0, 0.0, "depth²").logarithmic();
/// V9's A: below 1, or linstep(A, 1, p) divides by zero.
pub const BLEED_REDUCTION: Ranged<f32> = Ranged::real(0.0, 1.0, 0.01, "").below_max();
/// The reduction the debug picture shows when none is asked for.
pub const DEFAULT_REDUCTION: f32 = 0.3;

/// How Chebyshev's bound is read (V5, V9): VSM's, and EVSM's on each warp.
#[derive(clap::Args, Serialize, Clone, Debug)]
pub struct ChebyshevParams {
    /// Smallest variance σ² the bound uses, in light-space depth units² (depth in [0, 1]; EVSM scales it into each warp by its slope): guards against E[z²] < μ² from rounding
    #[arg(long, default_value_t = 1e-7, value_parser = MIN_VARIANCE, add = MIN_VARIANCE, allow_negative_numbers = true)]
    pub min_variance: f32,
    /// Light-bleeding reduction A (V9): bounds below A count as shadow, the rest is stretched to [0, 1]; 0 = off
    #[arg(long, default_value_t = 0.0, value_parser = BLEED_REDUCTION, add = BLEED_REDUCTION, allow_negative_numbers = true)]
    pub bleed_reduction: f32,
}

impl ChebyshevParams {
    pub fn bind(&self, program: &Program) {
        program.set_f32("uMinVariance", self.min_variance);
        program.set_f32("uBleedReduction", self.bleed_reduction);
    }
}

#[derive(clap::Args, Serialize, Clone, Debug)]
pub struct VsmParams {
    #[command(flatten)]
    #[serde(flatten)]
    pub bound: ChebyshevParams,
    #[command(flatten)]
    #[serde(flatten)]
    pub map: MomentParams,
    /// Add ¼((∂z/∂x)² + (∂z/∂y)²) to the second moment (V7, equation 4); off stores z² (V3)
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set, value_name = "BOOL")]
    pub moment_bias: bool,
}

/// The technique: its parameters on the family's plumbing ([`Moments`]).
pub type Vsm = Moments<VsmParams>;

impl TechniqueBuild for Vsm {
    type Params = VsmParams;
    const INFO: TechniqueInfo = INFO;
    const VARIANTS_AT_MAP_SIZE: bool = true;

    fn new(gpu: &Gpu, scene: &Scene, light: Light, params: VsmParams) -> anyhow::Result<Self> {
        // V1: a two-component float target for (E[z], E[z²]).
        let bias = [("MOMENT_BIAS", if params.moment_bias { "1" } else { "0" }.to_string())];
        let shadow = MomentShadow::new(gpu, scene, light, "vsm", &params.map, Storage::one(glow::RG32F), &bias)?;
        Ok(Moments { params, stores: (), shadow })
    }
}

impl Vsm {
    /// The moments texture as (E[z], E[z²]) per texel, GL row order (for tests).
    pub fn moments(&self) -> Vec<[f32; 2]> {
        read_texture_channels(&self.shadow.gl, &self.shadow.map.targets[0], glow::RG, 2)
            .chunks_exact(2)
            .map(|c| [c[0], c[1]])
            .collect()
    }

    pub fn map_size(&self) -> u32 {
        self.params.map.shadow_size
    }

    pub fn variant(&self, gpu: &Gpu, scene: &Scene, moment_bias: bool, bleed_reduction: f32) -> anyhow::Result<Vsm> {
        let bound = ChebyshevParams { bleed_reduction, ..self.params.bound.clone() };
        Vsm::new(gpu, scene, self.shadow.light(), VsmParams { moment_bias, bound, ..self.params.clone() })
    }

    /// The same, unblurred and without mipmaps: where the moment bias alone must stop acne
    /// (a blur adds the variance of the depths it averages, which hides acne by itself).
    pub fn unblurred(&self, gpu: &Gpu, scene: &Scene, moment_bias: bool) -> anyhow::Result<Vsm> {
        let map = MomentParams { blur: 0, mipmaps: false, ..self.params.map.clone() };
        Vsm::new(gpu, scene, self.shadow.light(), VsmParams { moment_bias, map, ..self.params.clone() })
    }
}

impl MomentFilter for Vsm {
    // -----------------------------------------------------------------------------------------
    // Shadow pass: the moments (V1, V3, V7); the family's prefilter follows (V6, F7)
    // -----------------------------------------------------------------------------------------
    fn store(&self, frame: &Frame) {
        // An empty texel: one occluder at the far side of the box, z = 1.
        self.shadow.store(frame, [1.0, 1.0, 0.0, 0.0], |_| {});
    }

    // -----------------------------------------------------------------------------------------
    // Main pass: μ, σ², Chebyshev's bound, the bleeding remap (V4–V6, V9)
    // -----------------------------------------------------------------------------------------
    fn bind_reconstruction(&self, p: &Program) {
        p.set_texture("uMoments", &self.shadow.map.targets[0]);
        self.params.bound.bind(p);
    }

    // -----------------------------------------------------------------------------------------
    // Debug views: moment bias off/on on a curved and a sloped receiver; bleeding off/on
    // -----------------------------------------------------------------------------------------
    fn pictures(&self, frame: &Frame) -> anyhow::Result<Vec<(String, image::RgbaImage)>> {
        // Each picture needs its region in view (a curved receiver, the stacked plates).
        let pictures =
            [("moment_bias.png", self.moment_bias_image(frame)?), ("bleeding.png", self.bleeding_image(frame)?)];
        Ok(pictures.into_iter().filter_map(|(file, img)| Some((file.to_string(), img?))).collect())
    }
}

impl Vsm {
    fn moment_bias_image(&self, frame: &Frame) -> anyhow::Result<Option<image::RgbaImage>> {
        let target = |name: &str| {
            frame.scene.meshes.iter().find(|m| m.name == name).map(|m| Aabb::from_points(m.positions.iter().copied()))
        };
        let mut views = Vec::new();
        if let Some(b) = target("sphere") {
            views.push(("curved (sphere)".to_string(), frame.view.looking_at(b.center(), 5.0)));
        }
        if let Some(b) = target("torus") {
            views.push(("curved (torus)".to_string(), frame.view.looking_at(b.center(), 5.0)));
        }
        // The ground meets the light at a slant: a sloped receiver, away from every caster.
        views.push((
            "sloped (ground)".to_string(),
            frame.view.looking_at(frame.view.camera.target + Vec3::new(1.5, -frame.view.camera.target.y, 2.5), 8.0),
        ));
        let (g, s) = (frame.gpu, frame.scene);
        // Unblurred, and the default variance floor (1e-7), which alone hides most of the acne,
        // lowered to 1e-12 in both tiles, so that the moment bias is what differs between them.
        let floored = |moment_bias| {
            let mut v = self.unblurred(g, s, moment_bias)?;
            v.params.bound.min_variance = 1e-12;
            Ok(v)
        };
        Ok(Some(side_by_side(
            frame,
            &views,
            &[
                (&|| floored(false), &|_| "moment bias off (V3)".into()),
                (&|| floored(true), &|_| "moment bias on (V7)".into()),
            ],
            true,
        )?))
    }

    fn bleeding_image(&self, frame: &Frame) -> anyhow::Result<Option<image::RgbaImage>> {
        let Some(mesh) = frame.scene.meshes.iter().find(|m| m.name == "stacked_occluders") else { return Ok(None) };
        let c = Aabb::from_points(mesh.positions.iter().copied()).center();
        // Where the occluders' shadow falls on the ground.
        let d = self.shadow.direction;
        let ground = c + d * (c.y / -d.y);
        let views = [("the stacked occluders' shadow".to_string(), frame.view.looking_at(ground, 4.0))];
        let reduction = self.params.bound.bleed_reduction;
        let a = if reduction > 0.0 { reduction } else { DEFAULT_REDUCTION };
        let (g, s, bias) = (frame.gpu, frame.scene, self.params.moment_bias);
        let on_label = format!("reduction linstep({a}, 1, p)");
        Ok(Some(side_by_side(
            frame,
            &views,
            &[
                (&|| self.variant(g, s, bias, 0.0), &|_| "no reduction: light bleeds (V9)".into()),
                (&|| self.variant(g, s, bias, a), &|_| on_label.clone()),
            ],
            true,
        )?))
    }
}

#[cfg(test)]
mod tests {
    use super::chebyshev_upper_bound;

    /// Equations 2–3 against sampled distributions: for every receiver depth z beyond the
    /// mean, the bound is at least the true lit fraction P(occluder depth ≥ z) (Cantelli's
    /// inequality), and it is exactly σ² / (σ² + (z − μ)²).
    #[test]
    fn chebyshev_bounds_the_lit_fraction_of_sampled_distributions() {
        let mut lcg = crate::scene::Lcg32(11);
        let mut rand = || lcg.uniform();
        for _ in 0..300 {
            let n = 2 + (rand() * 30.0) as usize;
            // Occluders in one or two clusters (a texel straddling an edge).
            let split = rand();
            let samples: Vec<f32> =
                (0..n).map(|_| if rand() < split { 0.2 + 0.1 * rand() } else { 0.6 + 0.3 * rand() }).collect();
            let mean = samples.iter().sum::<f32>() / n as f32;
            let mean_sq = samples.iter().map(|z| z * z).sum::<f32>() / n as f32;
            let variance = (mean_sq - mean * mean).max(1e-9);
            for k in 0..50 {
                let z = k as f32 / 49.0;
                let p = chebyshev_upper_bound(mean, mean_sq, z, 1e-9);
                let lit = samples.iter().filter(|s| **s >= z).count() as f32 / n as f32;
                if z <= mean {
                    assert_eq!(p, 1.0);
                } else {
                    assert!((p - variance / (variance + (z - mean).powi(2))).abs() < 1e-6);
                    assert!(p + 1e-5 >= lit, "bound {p} below the lit fraction {lit} at z = {z}");
                }
            }
        }
    }

    /// V3: a single depth has zero variance, so everything behind it is dark (up to the
    /// minimum variance).
    #[test]
    fn a_single_depth_is_a_hard_step() {
        let z0 = 0.4f32;
        assert_eq!(chebyshev_upper_bound(z0, z0 * z0, 0.39, 1e-7), 1.0);
        assert!(chebyshev_upper_bound(z0, z0 * z0, 0.45, 1e-7) < 1e-3);
    }
}
