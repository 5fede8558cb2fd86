//! # Moment shadow maps (BEYOND.md B2)
//!
//! **What it fixes.** Two moments (VSM) know only a mean and a variance, and Chebyshev's bound
//! for them leaks light wherever occluders at different depths share a texel (V9). Peters &
//! Klein (2015) store four, (z, z², z³, z⁴), in RGBA32F and filter them like VSM's; from the
//! filtered moments the Hamburger 4MSM reconstruction finds, among all depth distributions
//! with these moments, the one that puts the most weight behind the receiver, and reads the
//! shadow intensity off it: a far tighter bound than Chebyshev's.
//!
//! **What it costs.** Four floats per texel (twice VSM), and per pixel a 3×3 Cholesky solve and
//! a quadratic. The moments must be pulled towards (½, ½, ½, ½) by a small bias α
//! (`--alpha`), or float32 rounding leaves the Hankel matrix singular: 3·10⁻⁵, the value used
//! with 32-bit moments, is the default.

use glam::Vec3;
use serde::Serialize;

use crate::gl::{read_texture_channels, Gl, Gpu, Program, Texture};
use crate::params::Ranged;
use crate::projection::ortho::{fit_ortho_to_bounds, LightAxes, OrthoFit};
use crate::report::Timings;
use crate::scene::{Light, Scene};
use crate::shader;

use super::directional_shadows::{bind_directional, directional_light_report, require_directional, FitParams};
use super::prefilter::{FilterableMap, BLUR, FILTERABLE_MAP_SIZE};
use super::{Frame, LightKind, MainProgram, MapInfo, Outputs, Technique, TechniqueBuild, TechniqueInfo};

/// The moment bias α: a fraction of the way towards (½, ½, ½, ½); at 1 the Hankel matrix is singular.
pub const ALPHA: Ranged<f32> = Ranged::above(0.0, 1.0, 0.0, "").below_max().logarithmic();

/// B2's reconstruction on the CPU, line for line glsl/msm/hamburger.glsl: the shadow intensity
/// (0 = lit) at receiver depth `z` of the filtered moments `b` = (E[z], E[z²], E[z³], E[z⁴]).
pub fn hamburger(moments: [f32; 4], z: f32, alpha: f32) -> f32 {
    let b = moments.map(|m| m + (0.5 - m) * alpha);
    let d2 = b[1] - b[0] * b[0];
    let l32 = (b[2] - b[0] * b[1]) / d2;
    let d3 = b[3] - b[1] * b[1] - l32 * l32 * d2;
    let y2 = (z - b[0]) / d2;
    let y3 = (z * z - b[1] - l32 * (z - b[0])) / d3;
    let c3 = y3;
    let c2 = y2 - l32 * c3;
    let c1 = 1.0 - b[0] * c2 - b[1] * c3;
    let (p, q) = (c2 / c3, c1 / c3);
    let r = (p * p * 0.25 - q).max(0.0).sqrt();
    let (z2, z3) = (-0.5 * p - r, -0.5 * p + r);
    let g = if z <= z2 {
        0.0
    } else if z <= z3 {
        (z * z3 - b[0] * (z + z3) + b[1]) / ((z3 - z2) * (z - z2))
    } else {
        1.0 - (z2 * z3 - b[0] * (z2 + z3) + b[1]) / ((z - z2) * (z - z3))
    };
    g.clamp(0.0, 1.0)
}

#[derive(clap::Args, Serialize, Clone, Debug)]
pub struct MsmParams {
    /// Side of the square moments map, in texels
    #[arg(long, default_value_t = 1024, value_parser = FILTERABLE_MAP_SIZE, add = FILTERABLE_MAP_SIZE)]
    pub shadow_size: u32,
    /// Moment bias α: the moments are pulled this fraction of the way towards (½, ½, ½, ½) before the reconstruction (3e-5 for 32-bit moments)
    #[arg(long, default_value_t = 3e-5, value_parser = ALPHA, add = ALPHA, allow_negative_numbers = true)]
    pub alpha: f32,
    /// Separable Gaussian blur of the moments before use, radius in texels (F7); 0 = off
    #[arg(long, default_value_t = 2, value_parser = BLUR, add = BLUR)]
    pub blur: u32,
    /// Build the moments' mip chain after the blur and read it trilinearly (F7)
    #[arg(long)]
    pub mipmaps: bool,
    #[command(flatten)]
    #[serde(flatten)]
    pub fit: FitParams,
}

pub struct Msm {
    gl: Gl,
    params: MsmParams,
    direction: Vec3,
    fit: OrthoFit,
    map: FilterableMap,
    shadow_program: Program,
    main_program: MainProgram,
}

impl TechniqueBuild for Msm {
    type Params = MsmParams;
    const INFO: TechniqueInfo = TechniqueInfo {
        name: "msm",
        slides: &["B2", "V5", "V9"],
        light: LightKind::Directional,
        summary: "moment shadow maps: four depth moments and the Hamburger 4MSM reconstruction, little light bleeding",
    };

    fn new(gpu: &Gpu, scene: &Scene, light: Light, params: MsmParams) -> anyhow::Result<Self> {
        let direction = require_directional(light, "msm")?;
        params.fit.check()?;
        let gl = &gpu.gl;
        let map = FilterableMap::new(gpu, glow::RGBA32F, params.shadow_size, 1, params.blur, params.mipmaps, false)?;
        Ok(Msm {
            gl: gl.clone(),
            shadow_program: shader::program(gl, "common/depth.vert", "msm/shadow.frag", &[])?,
            main_program: MainProgram::new(gl, "common/scene.vert", "msm/main.frag", &[])?,
            fit: fit_ortho_to_bounds(&scene.bounds, LightAxes::any(direction)),
            direction: direction.normalize(),
            params,
            map,
        })
    }
}

impl Msm {
    /// The filtered moments, four floats per texel, GL row order (for tests).
    pub fn moments(&self) -> Vec<[f32; 4]> {
        read_texture_channels(&self.gl, &self.map.targets[0], glow::RGBA, 4)
            .chunks_exact(4)
            .map(|c| [c[0], c[1], c[2], c[3]])
            .collect()
    }

    pub fn moments_texture(&self) -> &Texture {
        &self.map.targets[0]
    }

    pub fn alpha(&self) -> f32 {
        self.params.alpha
    }
}

impl Technique for Msm {
    fn info(&self) -> &'static TechniqueInfo {
        &Self::INFO
    }

    fn light(&self) -> Light {
        Light::Directional { direction: self.direction }
    }

    // -----------------------------------------------------------------------------------------
    // Shadow pass: four moments, then the prefilter (VSM's)
    // -----------------------------------------------------------------------------------------
    fn render_shadows(&mut self, frame: &Frame, timings: &mut Timings) {
        timings.time_cpu("fit", || self.fit = self.params.fit.fit(frame, self.direction, self.params.shadow_size));
        timings.time(frame.gpu, "shadow", || {
            self.shadow_program.bind();
            self.shadow_program.set_mat4("uViewProjection", &self.fit.view_projection());
            // An empty texel: one occluder at the far side of the box, z = 1.
            self.map.render(frame, &self.shadow_program, [1.0; 4]);
        });
        self.map.prefilter(frame.gpu, timings);
    }

    // -----------------------------------------------------------------------------------------
    // Main pass: the Hamburger 4MSM reconstruction
    // -----------------------------------------------------------------------------------------
    fn bind_main(&self, _frame: &Frame, outputs: Outputs) -> &Program {
        let p = self.main_program.bind(outputs);
        bind_directional(p, &self.fit, self.direction, self.params.shadow_size);
        p.set_texture("uMoments", &self.map.targets[0]);
        p.set_f32("uAlpha", self.params.alpha);
        p
    }

    fn debug_images(&self, _frame: &Frame) -> anyhow::Result<Vec<(String, image::RgbaImage)>> {
        Ok(Vec::new())
    }

    fn shadow_maps(&self) -> Vec<MapInfo> {
        self.map.shadow_maps()
    }

    fn report(&self) -> serde_json::Value {
        serde_json::json!({
            "params": self.params,
            "light": directional_light_report(self.direction, &self.fit),
        })
    }

    fn shadow_floor(&self) -> Option<(i32, Vec<glam::Mat4>)> {
        Some((self.map.targets[0].width, vec![self.fit.view_projection()]))
    }
}

#[cfg(test)]
mod tests {
    use super::hamburger;

    /// The reconstruction against brute force: for sampled depth distributions (one to three
    /// clusters, as a blurred texel straddling edges holds), the shadow intensity it gives
    /// never exceeds the true fraction of occluders in front of the receiver by more than the
    /// bias allows: MSM may leak light, it does not invent shadow.
    #[test]
    fn the_reconstruction_bounds_the_shadow_of_sampled_distributions() {
        let mut lcg = crate::scene::Lcg32(7);
        let mut rand = || lcg.uniform();
        let mut worst = 0.0f32;
        for _ in 0..400 {
            let clusters = 1 + (rand() * 3.0) as usize;
            let centres: Vec<f32> = (0..clusters).map(|_| 0.1 + 0.8 * rand()).collect();
            let n = 4 + (rand() * 40.0) as usize;
            let samples: Vec<f32> = (0..n)
                .map(|_| (centres[(rand() * clusters as f32) as usize % clusters] + 0.02 * rand()).min(1.0))
                .collect();
            let m = |k: i32| (samples.iter().map(|z| (*z as f64).powi(k)).sum::<f64>() / n as f64) as f32;
            let moments = [m(1), m(2), m(3), m(4)];
            for k in 0..64 {
                let z = k as f32 / 63.0;
                let g = hamburger(moments, z, 3e-5);
                let shadow = samples.iter().filter(|s| **s < z).count() as f32 / n as f32;
                worst = worst.max(g - shadow);
            }
        }
        eprintln!("largest excess of the reconstructed over the true shadow: {worst}");
        // Measured: 1.4e-5 (the moment bias and float32 rounding).
        assert!(worst < 1e-3, "the reconstruction shows {worst} more shadow than the distribution has");
    }

    /// A single depth z0: lit in front of it, shadowed behind it.
    #[test]
    fn a_single_depth_is_a_step() {
        let z0 = 0.4f32;
        let b = [z0, z0 * z0, z0 * z0 * z0, z0 * z0 * z0 * z0];
        assert!(hamburger(b, 0.35, 3e-5) < 0.01);
        assert!(hamburger(b, 0.5, 3e-5) > 0.95);
    }
}
