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

use glam::Vec2;
use serde::Serialize;

use crate::gl::{FullscreenTriangle, Gl, Gpu, Program, RenderState, Texture};
use crate::params::Ranged;
use crate::projection::cube::distance_to_triangles;
use crate::reference::{self, LightModel, Tracer};
use crate::report::{gray_image, grid, Tile, Timings};
use crate::scene::{stages, Light, Scene, View};

use super::depth_map::{BiasParams, OrthoDepth, SHADOW_SIZE};
use super::directional_shadows::FitParams;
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
    pub fit: FitParams,
    #[command(flatten)]
    #[serde(flatten)]
    pub bias: BiasParams,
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
        params.fit.check()?;
        let gl = &gpu.gl;
        let (map, point) = match light {
            Light::Directional { .. } => {
                let shadow = OrthoDepth::new(gpu, scene, light, "pcss", params.shadow_size)?;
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
                    bias_slope: params.bias.bias_slope,
                    bias_constant: params.bias.bias_constant,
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
                let (fit, size) = (&self.params.fit, self.params.shadow_size);
                shadow.render(frame, timings, |direction| fit.fit(frame, direction, size), &self.params.bias);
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
                shadow.bind(p, size);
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
// The hierarchical blocker search's chain (glsl/pcss/chain.frag)
// ---------------------------------------------------------------------------------------------

/// Planes over the depth map, level k's texels 2^k map texels a side, in the mips of one
/// RGBA32F texture (mip k − 2 holds level k, from 2): each texel's plane through the depths under it
/// and how far below it the map may lie. Rebuilt after every shadow pass, one draw a level.
struct BlockerChain {
    texture: Texture,
    /// One per mip, each drawing that mip.
    framebuffers: Vec<crate::gl::Framebuffer>,
    from_depth: Program,
    from_chain: Program,
    triangle: FullscreenTriangle,
}

impl BlockerChain {
    fn new(gpu: &Gpu, map_size: i32) -> anyhow::Result<BlockerChain> {
        let gl = &gpu.gl;
        // Level 2 is the map rounded up to a power of two over 4, so every level halves exactly.
        let top = ((map_size as u32).next_power_of_two() / 4).max(1) as i32;
        let bytes = (top as u64).pow(2) * crate::gl::bytes_per_texel(glow::RGBA32F) * 4 / 3;
        crate::gl::reserve(bytes, &format!("the hierarchical blocker search's chain over a {map_size}² map"))?;
        let texture = Texture::new_2d(gl, glow::RGBA32F, top, top);
        texture.allocate_mipmaps();
        let levels = (top as u32).ilog2() as i32 + 1;
        let framebuffers = (0..levels)
            .map(|mip| {
                let side = (top >> mip).max(1);
                crate::gl::Framebuffer::builder(gl, side, side).color_level(&texture, mip).build()
            })
            .collect::<Result<Vec<_>, _>>()?;
        let program = |defines: &[(&str, String)]| {
            crate::shader::program(gl, "common/fullscreen.vert", "pcss/chain.frag", defines)
        };
        Ok(BlockerChain {
            from_depth: program(&[("FROM_DEPTH", "1".into())])?,
            from_chain: program(&[])?,
            texture,
            framebuffers,
            triangle: FullscreenTriangle::new(gl),
        })
    }

    /// Every level from `depth` (the map, read raw), each from the one before.
    fn build(&self, depth: &Texture) {
        for (mip, framebuffer) in self.framebuffers.iter().enumerate() {
            framebuffer.begin(RenderState::FULLSCREEN);
            if mip == 0 {
                self.from_depth.bind();
                self.from_depth.set_texture("uDepth", depth);
                self.from_depth.set_i32("uMapSize", depth.width);
            } else {
                // Only the level before is readable while this one is drawn: no feedback loop.
                self.texture.set_level_range(mip as i32 - 1, mip as i32 - 1);
                self.from_chain.bind();
                self.from_chain.set_texture("uChain", &self.texture);
                // The children are level mip + 1's texels: 2^(mip + 1) map texels a side.
                self.from_chain.set_f32("uChildSide", (2u32 << mip) as f32 / depth.width as f32);
            }
            self.triangle.draw();
        }
        self.texture.set_level_range(0, self.framebuffers.len() as i32 - 1);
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

// ---------------------------------------------------------------------------------------------
// Contact hardening, measured on the `gaps` stage
// ---------------------------------------------------------------------------------------------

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
