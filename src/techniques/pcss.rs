//! # Percentage-closer soft shadows (BEYOND.md B3; Fernando 2005)
//!
//! **What it does.** A real light has a size, so a shadow is hard where the occluder touches
//! the receiver and softens as the gap grows (contact hardening). A fixed PCF kernel (F6)
//! blurs every edge alike. PCSS sizes the kernel per pixel from the one shadow map:
//! 1. *blocker search*: average the depths of the texels nearer than the receiver inside the
//!    region through which the receiver sees the light;
//! 2. *penumbra estimate*, by similar triangles: the light's footprint on the blockers' plane,
//!    w = (d_receiver − d_blocker) · R / d_blocker for a point light's disk of radius R
//!    (`--light-size`), (d_receiver − d_blocker) · tan θ for a directional light's cone of
//!    angular radius θ (`--light-angle`): the same lights `--reference-soft` traces;
//! 3. *PCF* over that footprint with a Poisson disk rotated per pixel (`--filter-samples`).
//!
//! **What it costs.** One ordinary depth map (a directional light's, as pcf has it, or a point
//! light's distance cube, as point_shadows' `--hardware-pcf`), read raw; per pixel
//! `--blocker-samples` + `--filter-samples` fetches. The report times the main pass whole and
//! each step apart (the blocker search alone, the PCF alone, the shading alone), and measures the penumbra's width on the `gaps` stage at its
//! two occluder–receiver gaps, beside the ray-traced soft reference's.
//!
//! **The hierarchical blocker search** (`--blocker-search hierarchical`, directional light):
//! most pixels find no blocker, and the taps that show it are the search's cost. A chain over
//! the depth map ([`BlockerChain`]), level k's texels 2^k map texels a side, holds for each
//! the plane through the depths under it and how far below that plane the map may lie. Where
//! the 2 × 2 texels covering a pixel's search square all lie above the receiver's own plane
//! (the blocker test's, with its ε), no tap could find a blocker: the pixel takes none and is
//! lit, exactly as the search would have found. The same image as `linear`; `cleared.png` and
//! the report's `cleared_fraction` show where it clears. A plain min/max chain of depths
//! would clear nothing that slopes away from the light: the receiver lies in the map itself,
//! and its own texels under the square are nearer the light than its depth at the pixel.

mod chain;
mod contact;

use glam::Vec2;
use serde::Serialize;

use crate::gl::{Gl, Gpu, Program};
use crate::params::Ranged;
use crate::projection::cube::distance_to_triangles;
use crate::reference;
use crate::report::{grid, Tile, Timings};
use crate::scene::{Light, Scene};

use chain::BlockerChain;
pub use contact::{contact_hardening, contact_view, edge_width, ContactView, Penumbra, Width};

use super::depth_map::SHADOW_SIZE;
use super::directional_shadows::{OrthoDepth, OrthoMapParams};
use super::point_shadows::{PointShadowParams, PointShadows};
use super::{
    default_params, Frame, LightKind, MainPass, MainProgram, MapInfo, Outputs, Technique, TechniqueBuild, TechniqueInfo,
};

/// What the technique is, in the lecture's words: its registry entry's name, slides and light.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "pcss",
    slides: &["B3", "F6"],
    light: LightKind::Directional,
    summary: "percentage-closer soft shadows: blocker search, penumbra from similar triangles, variable-width PCF",
};

// ---------------------------------------------------------------------------------------------
// Parameters
// ---------------------------------------------------------------------------------------------

/// Poisson-disk taps of either search; the shader's arrays hold this many.
pub const MAX_SAMPLES: u32 = 64;
const SAMPLES: Ranged<u32> = Ranged::whole(1, MAX_SAMPLES, 1, "taps");

/// How the blocker search finds the blockers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BlockerSearch {
    /// Every pixel takes all `--blocker-samples` taps (Fernando 2005).
    Linear,
    /// A chain of planes over the depth map first (glsl/pcss/chain.frag): a pixel whose
    /// search square it shows clear of blockers takes no taps; the same image as linear.
    Hierarchical,
}
/// The point light's disk radius.
pub const LIGHT_SIZE: Ranged<f32> = Ranged::above(0.0, 1e4, 0.01, "scene units").logarithmic();
/// The directional light's angular radius: below 45° (a cone of tan θ ≤ 1).
pub const LIGHT_ANGLE: Ranged<f32> = Ranged::above(0.0, 45.0, 0.1, "degrees");

#[derive(clap::Args, Serialize, Clone, Debug)]
pub struct PcssParams {
    /// Side of the shadow map (each cube face for a point light), in texels
    #[arg(long, default_value_t = 1024, value_parser = SHADOW_SIZE, add = SHADOW_SIZE)]
    pub shadow_size: u32,
    /// Point light: the radius of its disk, in scene units (as --reference-soft traces it)
    #[arg(long, default_value_t = 0.1, value_parser = LIGHT_SIZE, add = LIGHT_SIZE, allow_negative_numbers = true)]
    pub light_size: f32,
    /// Directional light: the angular radius of its cone, in degrees (as --reference-soft traces it)
    #[arg(long, default_value_t = 2.0, value_parser = LIGHT_ANGLE, add = LIGHT_ANGLE, allow_negative_numbers = true)]
    pub light_angle: f32,
    /// Taps of the blocker search (a rotated Poisson disk)
    #[arg(long, default_value_t = 16, value_parser = SAMPLES, add = SAMPLES)]
    pub blocker_samples: u32,
    /// linear (every pixel takes every tap) or hierarchical (a chain over the depth map
    /// skips the taps where it shows no blocker; directional light only)
    #[arg(long, value_enum, default_value_t = BlockerSearch::Linear)]
    pub blocker_search: BlockerSearch,
    /// Taps of the variable-width PCF (a rotated Poisson disk)
    #[arg(long, default_value_t = 32, value_parser = SAMPLES, add = SAMPLES)]
    pub filter_samples: u32,
    #[command(flatten)]
    #[serde(flatten)]
    pub map: OrthoMapParams,
}

/// The light's shadow map: a directional light's orthographic depth map, or a point light's
/// distance cube.
#[allow(clippy::large_enum_variant)] // one per technique, never moved in a loop
enum LightMap {
    Directional { shadow: OrthoDepth, chain: Option<BlockerChain> },
    Point { cube: PointShadows, nearest: f32 },
}

pub struct Pcss {
    gl: Gl,
    params: PcssParams,
    map: LightMap,
    blocker_disk: Vec<Vec2>,
    filter_disk: Vec<Vec2>,
    main_program: MainProgram,
    /// The steps apart, for the cost measurement: the blocker search alone, the PCF over a
    /// fixed footprint alone, and neither (the shading alone); with the hierarchical search
    /// a fourth, lit exactly where the chain clears the pixel.
    step_programs: Vec<MainProgram>,
}

impl TechniqueBuild for Pcss {
    type Params = PcssParams;
    const INFO: TechniqueInfo = INFO;

    fn new(gpu: &Gpu, scene: &Scene, light: Light, params: PcssParams) -> anyhow::Result<Self> {
        params.map.fit.check()?;
        let gl = &gpu.gl;
        let (map, point) = match light {
            Light::Directional { .. } => {
                let shadow = OrthoDepth::new(gpu, scene, light, "pcss", params.shadow_size, &params.map.fit)?;
                // Raw depths, one texel each: the blocker search averages depths, not results.
                shadow.map.texture.set_compare(false);
                shadow.map.texture.set_filter(glow::NEAREST, glow::NEAREST);
                let chain = match params.blocker_search {
                    BlockerSearch::Linear => None,
                    BlockerSearch::Hierarchical => Some(BlockerChain::new(gpu, shadow.map.texture.width)?),
                };
                (LightMap::Directional { shadow, chain }, false)
            }
            Light::Point { position } => {
                anyhow::ensure!(
                    params.blocker_search == BlockerSearch::Linear,
                    "--blocker-search hierarchical is for a directional light (its chain is built over a 2D depth map) and this light is a point light (--light-pos): leave it linear"
                );
                let cube_params = PointShadowParams {
                    shadow_size: params.shadow_size,
                    hardware_pcf: true,
                    bias_slope: params.map.bias.bias_slope,
                    bias_constant: params.map.bias.bias_constant,
                    ..default_params()
                };
                let cube = PointShadows::new(gpu, scene, light, cube_params)?;
                cube.cube().0.set_compare(false);
                cube.cube().0.set_filter(glow::NEAREST, glow::NEAREST);
                let nearest = distance_to_triangles(position, scene.triangles()).max(1e-3);
                // A sphere light that reaches a surface is no light outside the scene: its
                // penumbrae have no width to measure (issue 28, item 10: --light-size 10000).
                anyhow::ensure!(
                    params.light_size < nearest,
                    "--light-size {} is a sphere light that reaches the scene (its nearest surface is {nearest:.3} from the light's centre): give less than {nearest:.3}",
                    params.light_size
                );
                (LightMap::Point { cube, nearest }, true)
            }
        };
        let hierarchical = params.blocker_search == BlockerSearch::Hierarchical;
        let program = |search: bool, filter: bool, cleared_only: bool| {
            let mut defines = vec![
                ("MAX_SAMPLES", MAX_SAMPLES.to_string()),
                ("BLOCKER_SEARCH", u32::from(search).to_string()),
                ("FILTER", u32::from(filter).to_string()),
                ("HIERARCHICAL", u32::from(hierarchical).to_string()),
            ];
            if cleared_only {
                defines.push(("CLEARED_ONLY", "1".to_string()));
            }
            if point {
                defines.push(("POINT_LIGHT", "1".to_string()));
            }
            MainProgram::new(gl, "common/scene.vert", "pcss/main.frag", &defines)
        };
        Ok(Pcss {
            gl: gl.clone(),
            main_program: program(true, true, false)?,
            step_programs: [(true, false, false), (false, true, false), (false, false, false), (true, true, true)]
                .into_iter()
                .take(if hierarchical { 4 } else { 3 })
                .map(|(search, filter, cleared)| program(search, filter, cleared))
                .collect::<Result<_, _>>()?,
            blocker_disk: poisson_disk(params.blocker_samples as usize, 1),
            filter_disk: poisson_disk(params.filter_samples as usize, 2),
            params,
            map,
        })
    }

    fn idle_flags(_params: &PcssParams, light: &Light) -> Vec<super::IdleFlag> {
        match light {
            Light::Point { .. } => vec![(
                "light_angle",
                "it is a directional light's angular radius and this light is a point light (--light-pos); its size is --light-size".to_string(),
            )],
            Light::Directional { .. } => vec![(
                "light_size",
                "it is a point light's radius and this light is directional; its size is --light-angle (degrees)".to_string(),
            )],
        }
    }
}

impl Technique for Pcss {
    fn light(&self) -> Light {
        match &self.map {
            LightMap::Directional { shadow, .. } => shadow.light(),
            LightMap::Point { cube, .. } => Light::Point { position: cube.cube().1 },
        }
    }

    // -----------------------------------------------------------------------------------------
    // Shadow pass: one ordinary depth map (pcf's) or distance cube (point_shadows')
    // -----------------------------------------------------------------------------------------
    fn render_shadows(&mut self, frame: &Frame, timings: &mut Timings) {
        match &mut self.map {
            LightMap::Directional { shadow, chain } => {
                shadow.render(frame, timings, &self.params.map.bias);
                if let Some(chain) = chain {
                    timings.time(frame.gpu, "chain", || chain.build(&shadow.map.texture));
                }
            }
            LightMap::Point { cube, .. } => cube.render_shadows(frame, timings),
        }
    }

    // -----------------------------------------------------------------------------------------
    // Main pass: blocker search, penumbra, PCF (glsl/pcss/main.frag)
    // -----------------------------------------------------------------------------------------
    fn main_state(&self) -> crate::gl::RenderState {
        match &self.map {
            LightMap::Point { cube, .. } => cube.main_state(),
            LightMap::Directional { .. } => crate::gl::RenderState::SCENE,
        }
    }

    fn bind_main(&self, _frame: &Frame, outputs: Outputs) -> &Program {
        self.bind_program(&self.main_program, outputs, 0.0)
    }

    // -----------------------------------------------------------------------------------------
    // Debug view: contact hardening on the `gaps` stage, PCSS beside the soft reference
    // -----------------------------------------------------------------------------------------
    fn debug_images(&self, frame: &Frame) -> anyhow::Result<Vec<(String, image::RgbaImage)>> {
        let c = contact_view(frame.gpu, &self.params, self.light_kind(), (512, 256), 64)?;
        // "19 mm at 0.25 m, 69 mm at 1 m": each penumbra width at its plate's gap.
        let widths = |of: fn(&Penumbra) -> Width| {
            let w: Vec<String> = c.widths.iter().map(|p| format!("{} at {} m", of(p), p.gap)).collect();
            w.join(", ")
        };
        let tiles = vec![
            Some(Tile { image: c.lit, label: format!("pcss ({})", widths(|p| p.pcss)) }),
            Some(Tile { image: c.reference, label: format!("soft reference ({})", widths(|p| p.reference)) }),
        ];
        let mut images = vec![("contact.png".into(), grid(tiles, 1, image::Rgba([0, 0, 0, 255])))];
        if let Some((pixels, share)) = self.cleared_pixels(frame)? {
            // White: cleared by the chain, no taps; black: the full search; blue: no scene.
            let (w, h) = (frame.view.width as u32, frame.view.height as u32);
            let mask = image::RgbaImage::from_fn(w, h, |x, y| match pixels[(y * w + x) as usize] {
                Some(true) => image::Rgba([255, 255, 255, 255]),
                Some(false) => image::Rgba([0, 0, 0, 255]),
                None => image::Rgba([40, 60, 110, 255]),
            });
            let label =
                format!("cleared by the chain, no blocker taps (white): {:.0} % of the scene's pixels", 100.0 * share);
            images.push((
                "cleared.png".into(),
                grid(vec![Some(Tile { image: mask, label })], 1, image::Rgba([0, 0, 0, 255])),
            ));
        }
        Ok(images)
    }

    fn shadow_maps(&self) -> Vec<MapInfo> {
        match &self.map {
            LightMap::Directional { shadow, .. } => vec![shadow.map_info()],
            LightMap::Point { cube, .. } => cube.shadow_maps(),
        }
    }

    fn report(&self) -> serde_json::Value {
        let light = match &self.map {
            LightMap::Directional { shadow, .. } => shadow.light_report(),
            LightMap::Point { cube, nearest } => {
                let mut r = cube.report()["light"].clone();
                r["nearest_geometry"] = serde_json::json!(nearest);
                r
            }
        };
        serde_json::json!({ "params": self.params, "light": light, "light_extent": self.light_extent() })
    }

    fn light_extent(&self) -> Option<f32> {
        Some(match self.map {
            LightMap::Directional { .. } => self.params.light_angle,
            LightMap::Point { .. } => self.params.light_size,
        })
    }

    /// The cost of each step of the frame drawn (its shadow map as the frame left it): the
    /// whole main pass, the blocker search alone, the PCF alone and the shading alone.
    fn measurements(&self, frame: &Frame, _drawn: &MainPass) -> anyhow::Result<serde_json::Value> {
        let pass = MainPass::new(&self.gl, frame.view.width, frame.view.height)?;
        let mut t = Timings::default();
        let steps = ["blocker_search_only", "filter_only", "shading_only"];
        for _ in 0..7 {
            t.time(frame.gpu, "full", || pass.draw(frame, self, Outputs::Lean));
            for (i, step) in steps.iter().enumerate() {
                t.time(frame.gpu, step, || pass.draw(frame, &Step(self, i), Outputs::Lean));
            }
        }
        let median = |k: &str| t.stats(k).map(|s| s.median).unwrap_or(0.0);
        let cleared = self.cleared_pixels(frame)?.map(|(_, share)| share);
        Ok(serde_json::json!({
            "blocker_search": self.params.blocker_search,
            "cleared_fraction": cleared,
            "main_pass_ms": median("full"),
            "blocker_search_only_ms": median("blocker_search_only"),
            "filter_only_ms": median("filter_only"),
            "shading_only_ms": median("shading_only"),
            "blocker_search_ms": median("blocker_search_only") - median("shading_only"),
            "cost_note": "median of 7 lean main passes at the example's --size, CPU time with glFinish around each: the whole pass, the blocker search alone (no PCF), the PCF alone over a fixed footprint on every pixel, and the shading alone; blocker_search_ms = search alone - shading alone. In the whole pass a pixel that finds no blocker skips the PCF. cleared_fraction (hierarchical search): of the pixels showing the scene, those the chain clears (no blocker taps); the chain's build is timing_ms.chain",
        }))
    }

    fn shadow_floor(&self) -> Option<(i32, Vec<glam::Mat4>)> {
        match &self.map {
            LightMap::Directional { shadow, .. } => shadow.shadow_floor(),
            LightMap::Point { cube, .. } => cube.shadow_floor(),
        }
    }
}

impl Pcss {
    /// With the hierarchical search, whether the chain clears each pixel (no blocker taps),
    /// None where the pixel shows no scene, and the share cleared of the pixels that show it;
    /// the frame's shadow map as it left it.
    fn cleared_pixels(&self, frame: &Frame) -> anyhow::Result<Option<(Vec<Option<bool>>, f64)>> {
        if self.step_programs.len() < 4 {
            return Ok(None);
        }
        let pass = MainPass::new(&self.gl, frame.view.width, frame.view.height)?;
        pass.draw(frame, &Step(self, 3), Outputs::Analysis);
        let receivers = pass.receivers(frame.view);
        let pixels: Vec<Option<bool>> =
            receivers.points.iter().zip(pass.visibility()).map(|(p, v)| p.map(|_| v == 1.0)).collect();
        let seen = pixels.iter().flatten().count();
        let share = pixels.iter().flatten().filter(|&&c| c).count() as f64 / seen.max(1) as f64;
        Ok(Some((pixels, share)))
    }

    pub fn light_kind(&self) -> LightKind {
        match self.map {
            LightMap::Directional { .. } => LightKind::Directional,
            LightMap::Point { .. } => LightKind::Point,
        }
    }

    fn bind_program<'a>(&self, program: &'a MainProgram, outputs: Outputs, fixed_footprint: f32) -> &'a Program {
        let p = program.bind(outputs);
        let size = self.params.shadow_size;
        match &self.map {
            LightMap::Directional { shadow, chain } => {
                shadow.bind(p);
                p.set_texture("uDepthMap", &shadow.map.texture);
                if let Some(chain) = chain {
                    p.set_texture("uChain", &chain.texture);
                    p.set_i32("uChainLevels", chain.framebuffers.len() as i32);
                }
                p.set_f32("uLightTan", self.params.light_angle.to_radians().tan());
                p.set_vec3("uBoxSize", 2.0 * shadow.fit.half);
            }
            LightMap::Point { cube, nearest } => {
                let (texture, position) = cube.cube();
                p.set_texture("uDistanceCube", texture);
                p.set_vec3("uLightPos", position);
                p.set_f32("uFar", cube.shared_far());
                p.set_f32("uLightSize", self.params.light_size);
                p.set_f32("uNearest", *nearest);
                // A face spans tangents −1..1 over its texels.
                p.set_f32("uTexelTan", 2.0 / size as f32);
            }
        }
        p.set_vec2_array("uBlockerDisk[0]", &self.blocker_disk);
        p.set_vec2_array("uFilterDisk[0]", &self.filter_disk);
        p.set_i32("uBlockerSamples", self.blocker_disk.len() as i32);
        p.set_i32("uFilterSamples", self.filter_disk.len() as i32);
        p.set_f32("uFixedFootprint", fixed_footprint);
        p
    }
}

/// One of PCSS's steps apart ([`Pcss::step_programs`]), drawn by the shared main pass for the
/// cost measurement.
struct Step<'a>(&'a Pcss, usize);

impl super::Registered for Step<'_> {
    fn info(&self) -> &'static TechniqueInfo {
        self.0.info()
    }
}

impl Technique for Step<'_> {
    fn light(&self) -> Light {
        self.0.light()
    }
    fn render_shadows(&mut self, _frame: &Frame, _timings: &mut Timings) {}
    fn main_state(&self) -> crate::gl::RenderState {
        self.0.main_state()
    }
    fn bind_main(&self, _frame: &Frame, outputs: Outputs) -> &Program {
        // A typical footprint: a directional light's at a 1-unit gap, a point light's texel × 4.
        let fixed = match self.0.map {
            LightMap::Directional { .. } => self.0.params.light_angle.to_radians().tan(),
            LightMap::Point { .. } => 8.0 / self.0.params.shadow_size as f32,
        };
        self.0.bind_program(&self.0.step_programs[self.1], outputs, fixed)
    }
    fn debug_images(&self, _frame: &Frame) -> anyhow::Result<Vec<(String, image::RgbaImage)>> {
        Ok(Vec::new())
    }
    fn report(&self) -> serde_json::Value {
        serde_json::Value::Null
    }
    fn shadow_maps(&self) -> Vec<MapInfo> {
        Vec::new()
    }
    fn shadow_floor(&self) -> Option<(i32, Vec<glam::Mat4>)> {
        None
    }
}

// ---------------------------------------------------------------------------------------------
// The Poisson disk: Mitchell's best candidate
// ---------------------------------------------------------------------------------------------

/// `n` points in the unit disk, each the farthest from those before it among 16·k uniform
/// candidates (Mitchell 1991): a Poisson-disk pattern for any n, the same for the same `seed`.
pub fn poisson_disk(n: usize, seed: u32) -> Vec<Vec2> {
    let mut points: Vec<Vec2> = Vec::with_capacity(n);
    let mut counter = seed.wrapping_mul(0x9e37_79b9);
    let mut uniform = || {
        counter = counter.wrapping_add(1);
        (reference::hash(counter) as f32) / (u32::MAX as f32 + 1.0)
    };
    for k in 0..n {
        let mut best = (Vec2::ZERO, -1.0f32);
        for _ in 0..16 * (k + 1) {
            let c = reference::concentric_disk(Vec2::new(uniform(), uniform()));
            let d = points.iter().map(|p| p.distance_squared(c)).fold(f32::INFINITY, f32::min);
            if d > best.1 {
                best = (c, d);
            }
        }
        points.push(best.0);
    }
    points
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The best-candidate disk stays in the unit disk and spreads out: no two of 32 points
    /// closer than a third of the spacing of a hexagonal packing of the disk's area.
    #[test]
    fn the_poisson_disk_is_inside_the_unit_disk_and_spread() {
        let d = poisson_disk(32, 1);
        assert_eq!(d.len(), 32);
        assert!(d.iter().all(|p| p.length() <= 1.0 + 1e-6));
        let hex = (2.0 * std::f32::consts::PI / (32.0 * 3f32.sqrt())).sqrt();
        let closest = (0..32)
            .flat_map(|i| (0..i).map(move |j| (i, j)))
            .map(|(i, j)| d[i].distance(d[j]))
            .fold(f32::INFINITY, f32::min);
        assert!(closest > hex / 3.0, "closest pair {closest}, hexagonal spacing {hex}");
        assert_eq!(d, poisson_disk(32, 1), "the same seed gives the same disk");
    }
}
