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

use crate::gl::{read_texture_channels, Gl, Gpu, Program};
use crate::params::Ranged;
use crate::projection::ortho::{fit_ortho_to_bounds, LightAxes, OrthoFit};
use crate::reference::{self, compare_visibility, LightModel, Receivers, Tracer};
use crate::report::{grid, Tile, Timings};
use crate::scene::{Aabb, Light, Scene};
use crate::shader;

use super::directional_shadows::{bind_directional, directional_light_report, require_directional, FitParams};
use super::prefilter::{FilterableMap, BLUR, FILTERABLE_MAP_SIZE};
use super::{Frame, LightKind, MainPass, MainProgram, MapInfo, Outputs, Technique, TechniqueBuild, TechniqueInfo};
use crate::scene::View;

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

/// σ²'s floor: depth is in [0, 1], so a variance is at most ¼.
pub const MIN_VARIANCE: Ranged<f32> = Ranged::above(0.0, 1.0, 0.0, "depth²").logarithmic();
/// V9's A: below 1, or linstep(A, 1, p) divides by zero.
pub const BLEED_REDUCTION: Ranged<f32> = Ranged::real(0.0, 1.0, 0.01, "").below_max();

#[derive(clap::Args, Serialize, Clone, Debug)]
pub struct VsmParams {
    /// Side of the square moments map, in texels
    #[arg(long, default_value_t = 1024, value_parser = FILTERABLE_MAP_SIZE, add = FILTERABLE_MAP_SIZE)]
    pub shadow_size: u32,
    /// Add ¼((∂z/∂x)² + (∂z/∂y)²) to the second moment (V7, equation 4); off stores z² (V3)
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set, value_name = "BOOL")]
    pub moment_bias: bool,
    /// Separable Gaussian blur of the moments before use, radius in texels (V6, F7); 0 = off
    #[arg(long, default_value_t = 2, value_parser = BLUR, add = BLUR)]
    pub blur: u32,
    /// Build the moments' mip chain after the blur and read it trilinearly (F7)
    #[arg(long)]
    pub mipmaps: bool,
    /// Smallest variance σ² the bound uses (in light-space depth units², depth in [0, 1]): guards against E[z²] < μ² from rounding
    #[arg(long, default_value_t = 1e-7, value_parser = MIN_VARIANCE, add = MIN_VARIANCE, allow_negative_numbers = true)]
    pub min_variance: f32,
    /// Light-bleeding reduction A (V9): bounds below A count as shadow, the rest is stretched to [0, 1]; 0 = off
    #[arg(long, default_value_t = 0.0, value_parser = BLEED_REDUCTION, add = BLEED_REDUCTION, allow_negative_numbers = true)]
    pub bleed_reduction: f32,
    #[command(flatten)]
    #[serde(flatten)]
    pub fit: FitParams,
}

pub struct Vsm {
    gl: Gl,
    params: VsmParams,
    direction: Vec3,
    fit: OrthoFit,
    map: FilterableMap,
    shadow_program: Program,
    main_program: MainProgram,
}

impl TechniqueBuild for Vsm {
    type Params = VsmParams;
    const INFO: TechniqueInfo = TechniqueInfo {
        name: "vsm",
        slides: &["V1", "V2", "V3", "V4", "V5", "V6", "V7", "V8", "V9"],
        light: LightKind::Directional,
        summary: "variance shadow maps: depth moments, Chebyshev's bound, the dFdx/dFdy moment bias and light bleeding",
    };

    fn new(gpu: &Gpu, scene: &Scene, light: Light, params: VsmParams) -> anyhow::Result<Self> {
        let direction = require_directional(light, "vsm")?;
        params.fit.check()?;
        let gl = &gpu.gl;
        // V1: a two-component float target for (E[z], E[z²]).
        let map = FilterableMap::new(gpu, glow::RG32F, params.shadow_size, 1, params.blur, params.mipmaps, false)?;
        let bias = [("MOMENT_BIAS", if params.moment_bias { "1" } else { "0" }.to_string())];
        Ok(Vsm {
            gl: gl.clone(),
            shadow_program: shader::program(gl, "common/depth.vert", "vsm/shadow.frag", &bias)?,
            main_program: MainProgram::new(gl, "common/scene.vert", "vsm/main.frag", &[])?,
            fit: fit_ortho_to_bounds(&scene.bounds, LightAxes::any(direction)),
            direction: direction.normalize(),
            params,
            map,
        })
    }
}

impl Vsm {
    /// The moments texture as (E[z], E[z²]) per texel, GL row order (for tests).
    pub fn moments(&self) -> Vec<[f32; 2]> {
        read_texture_channels(&self.gl, &self.map.targets[0], glow::RG, 2)
            .chunks_exact(2)
            .map(|c| [c[0], c[1]])
            .collect()
    }

    pub fn map_size(&self) -> u32 {
        self.params.shadow_size
    }

    fn variant(&self, gpu: &Gpu, scene: &Scene, moment_bias: bool, bleed_reduction: f32) -> anyhow::Result<Vsm> {
        Vsm::new(gpu, scene, self.light(), VsmParams { moment_bias, bleed_reduction, ..self.params.clone() })
    }

    /// The same, unblurred and without mipmaps: where the moment bias alone must stop acne
    /// (a blur adds the variance of the depths it averages, which hides acne by itself).
    fn unblurred(&self, gpu: &Gpu, scene: &Scene, moment_bias: bool) -> anyhow::Result<Vsm> {
        Vsm::new(gpu, scene, self.light(), VsmParams { moment_bias, blur: 0, mipmaps: false, ..self.params.clone() })
    }
}

impl Technique for Vsm {
    fn info(&self) -> &'static TechniqueInfo {
        &Self::INFO
    }

    fn light(&self) -> Light {
        Light::Directional { direction: self.direction }
    }

    // -----------------------------------------------------------------------------------------
    // Shadow pass: the moments (V1, V3, V7), then the prefilter (V6, F7)
    // -----------------------------------------------------------------------------------------
    fn render_shadows(&mut self, frame: &Frame, timings: &mut Timings) {
        timings.time_cpu("fit", || self.fit = self.params.fit.fit(frame, self.direction, self.params.shadow_size));
        timings.time(frame.gpu, "shadow", || {
            self.shadow_program.bind();
            self.shadow_program.set_mat4("uViewProjection", &self.fit.view_projection());
            // An empty texel: one occluder at the far side of the box, z = 1.
            self.map.render(frame, &self.shadow_program, [1.0, 1.0, 0.0, 0.0]);
        });
        self.map.prefilter(frame.gpu, timings);
    }

    // -----------------------------------------------------------------------------------------
    // Main pass: μ, σ², Chebyshev's bound, the bleeding remap (V4–V6, V9)
    // -----------------------------------------------------------------------------------------
    fn bind_main(&self, _frame: &Frame, outputs: Outputs) -> &Program {
        let p = self.main_program.bind(outputs);
        bind_directional(p, &self.fit, self.direction, self.params.shadow_size);
        p.set_texture("uMoments", &self.map.targets[0]);
        p.set_f32("uMinVariance", self.params.min_variance);
        p.set_f32("uBleedReduction", self.params.bleed_reduction);
        p
    }

    // -----------------------------------------------------------------------------------------
    // Debug views: moment bias off/on on a curved and a sloped receiver; bleeding off/on
    // -----------------------------------------------------------------------------------------
    fn debug_images(&self, frame: &Frame) -> anyhow::Result<Vec<(String, image::RgbaImage)>> {
        // Each picture needs its region in view (a curved receiver, the stacked plates).
        let pictures =
            [("moment_bias.png", self.moment_bias_image(frame)?), ("bleeding.png", self.bleeding_image(frame)?)];
        Ok(pictures.into_iter().filter_map(|(file, img)| Some((file.to_string(), img?))).collect())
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

    /// V7 and V9 measured: false shadow with the moment bias off and on; the bleeding inside
    /// the stacked occluders' shadow with the reduction off and on; V8's memory.
    fn measurements(&self, frame: &Frame) -> anyhow::Result<serde_json::Value> {
        let result = (|| -> anyhow::Result<serde_json::Value> {
            let gpu = frame.gpu;
            let pass = MainPass::new(&self.gl, frame.view.width, frame.view.height)?;
            let mut probe = self.variant(gpu, frame.scene, self.params.moment_bias, self.params.bleed_reduction)?;
            pass.render(frame, &mut probe);
            let receivers = pass.receivers(frame.view);
            let mask = receivers.mask();
            let truth = reference::visibility(&Tracer::new(frame.scene), &receivers, self.light(), LightModel::Hard);
            let render = |mut v: Vsm| -> Vec<f32> {
                pass.render(frame, &mut v);
                pass.visibility()
            };
            let score = |bias: bool, reduction: f32| -> anyhow::Result<Vec<f32>> {
                Ok(render(self.variant(gpu, frame.scene, bias, reduction)?))
            };
            let mut bias = serde_json::Map::new();
            for (key, unblurred) in [("as_configured", false), ("unblurred", true)] {
                let mut rows = serde_json::Map::new();
                for on in [false, true] {
                    let v = if unblurred {
                        render(self.unblurred(gpu, frame.scene, on)?)
                    } else {
                        score(on, self.params.bleed_reduction)?
                    };
                    let m = compare_visibility(&v, &truth, &mask);
                    rows.insert(if on { "on" } else { "off" }.into(), serde_json::json!({ "false_shadow_pct": m.false_shadow_pct, "mismatch_pct": m.mismatch_pct, "mae": m.mae }));
                }
                bias.insert(key.into(), serde_json::Value::Object(rows));
            }
            let region = stacked_region(frame.scene, &receivers, self.direction);
            let reduction =
                if self.params.bleed_reduction > 0.0 { self.params.bleed_reduction } else { DEFAULT_REDUCTION };
            let bleeding = match &region {
                Some(region) if region.iter().any(|&r| r) => {
                    let mut rows = serde_json::Map::new();
                    for a in [0.0, reduction] {
                        let v = score(self.params.moment_bias, a)?;
                        rows.insert(format!("reduction_{a}"), serde_json::to_value(region_error(&v, &truth, region))?);
                    }
                    serde_json::Value::Object(rows)
                }
                _ => serde_json::json!("this scene has no stacked_occluders"),
            };
            let depth_bytes = 4 * (self.params.shadow_size as u64).pow(2);
            Ok(serde_json::json!({
                "moment_bias": bias,
                "bleeding_in_stacked_occluder_region": bleeding,
                "bleeding_note": "receivers whose ray to the light crosses the stacked occluders' box; excess_light = mean of max(0, v - v_ref) there",
                "memory": { "moments_bytes": self.map.targets[0].bytes(), "with_blur_scratch_and_mips": self.map.bytes(), "depth_map_bytes_same_size": depth_bytes },
            }))
        })();
        result
    }

    fn shadow_floor(&self) -> Option<(i32, Vec<glam::Mat4>)> {
        Some((self.map.targets[0].width, vec![self.fit.view_projection()]))
    }
}

/// The reduction the report compares against when none is asked for.
pub const DEFAULT_REDUCTION: f32 = 0.3;

/// The receivers whose ray towards the light crosses the box of the scene's
/// `stacked_occluders`: the region where V9's light bleeding shows.
pub fn stacked_region(scene: &Scene, receivers: &Receivers, direction: Vec3) -> Option<Vec<bool>> {
    let mesh = scene.meshes.iter().find(|m| m.name == "stacked_occluders")?;
    let b = Aabb::from_points(mesh.positions.iter().copied());
    let to_light = -direction.normalize();
    Some(
        receivers
            .points
            .iter()
            .map(|p| p.is_some_and(|(p, _)| p.y < b.min.y && ray_hits_box(p, to_light, &b)))
            .collect(),
    )
}

/// Contact shadows: the receivers facing the light whose ray towards it (the light travels
/// along `direction`) meets an occluder within `reach` scene units, as the ray tracer finds
/// it: where the gap between occluder and receiver is small, the exponential techniques leak
/// (E4). Faces turned away from the light are left out: they shadow themselves.
pub fn contact_region(scene: &Scene, receivers: &Receivers, direction: Vec3, reach: f32) -> Vec<bool> {
    let tracer = Tracer::new(scene);
    let to_light = -direction.normalize();
    (0..receivers.points.len())
        .map(|i| {
            receivers.points[i].is_some_and(|(p, n)| {
                if n.dot(to_light) <= 0.01 {
                    return false;
                }
                let origin = p + n * reference::ray_offset(&tracer, receivers, i);
                tracer.occluded(origin, to_light, reach)
            })
        })
        .collect()
}

fn ray_hits_box(origin: Vec3, dir: Vec3, b: &Aabb) -> bool {
    let inv = dir.recip();
    let (t0, t1) = ((b.min - origin) * inv, (b.max - origin) * inv);
    let (near, far) = (t0.min(t1).max_element(), t0.max(t1).min_element());
    far >= near.max(0.0)
}

/// Error inside a region: MAE, and the light that bleeds in (mean of max(0, v − v_ref)).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct RegionError {
    pub pixels: usize,
    pub mae: f64,
    pub excess_light: f64,
}

pub fn region_error(v: &[f32], truth: &[f32], region: &[bool]) -> RegionError {
    let idx: Vec<usize> = (0..v.len()).filter(|&i| region[i]).collect();
    let n = idx.len().max(1) as f64;
    RegionError {
        pixels: idx.len(),
        mae: idx.iter().map(|&i| (v[i] - truth[i]).abs() as f64).sum::<f64>() / n,
        excess_light: idx.iter().map(|&i| (v[i] - truth[i]).max(0.0) as f64).sum::<f64>() / n,
    }
}

impl Vsm {
    /// Renders `variants` seen through `views`, one row per view.
    fn zoomed(
        &self,
        frame: &Frame,
        views: &[(String, View)],
        variants: &[(String, &dyn Fn() -> anyhow::Result<Vsm>)],
    ) -> anyhow::Result<image::RgbaImage> {
        let pass = MainPass::new(&self.gl, frame.view.width, frame.view.height)?;
        let mut tiles = Vec::new();
        for (where_, view) in views {
            let seen = Frame { view, ..*frame };
            for (label, build) in variants {
                let mut v = build()?;
                pass.render_seen_from(frame, &seen, &mut v);
                let img = pass.half_size_lit();
                tiles.push(Some(Tile { image: img, label: format!("{where_}\n{label}") }));
            }
        }
        Ok(grid(tiles, variants.len(), image::Rgba([0, 0, 0, 255])))
    }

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
        let off = || self.unblurred(g, s, false);
        let on = || self.unblurred(g, s, true);
        Ok(Some(self.zoomed(
            frame,
            &views,
            &[("unblurred, moment bias off (V3)".into(), &off), ("unblurred, moment bias on (V7)".into(), &on)],
        )?))
    }

    fn bleeding_image(&self, frame: &Frame) -> anyhow::Result<Option<image::RgbaImage>> {
        let Some(mesh) = frame.scene.meshes.iter().find(|m| m.name == "stacked_occluders") else { return Ok(None) };
        let c = Aabb::from_points(mesh.positions.iter().copied()).center();
        // Where the occluders' shadow falls on the ground.
        let d = self.direction;
        let ground = c + d * (c.y / -d.y);
        let views = [("the stacked occluders' shadow".to_string(), frame.view.looking_at(ground, 4.0))];
        let a = if self.params.bleed_reduction > 0.0 { self.params.bleed_reduction } else { DEFAULT_REDUCTION };
        let (g, s, bias) = (frame.gpu, frame.scene, self.params.moment_bias);
        let off = || self.variant(g, s, bias, 0.0);
        let on = || self.variant(g, s, bias, a);
        Ok(Some(self.zoomed(
            frame,
            &views,
            &[("no reduction: light bleeds (V9)".into(), &off), (format!("reduction linstep({a}, 1, p)"), &on)],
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
