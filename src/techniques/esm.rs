//! # Exponential shadow maps (slides F7, F8, E1–E4)
//!
//! **What it fixes.** A depth map cannot be filtered (F4). Read a texel instead as a
//! distribution of occluder depths (F8): lighting as a function of the receiver's depth z is
//! a step at the occluder's depth z0, and ESM approximates that step by an exponential,
//! `F(z) = min(1, exp(C·(z0 − z))) = min(1, exp(−C·z) · exp(C·z0))` (E1). Averaging such
//! functions only averages `exp(C·z0)` (E2), so the map stores that and may be blurred and
//! mipmapped before use like any texture (F7); the main pass multiplies by `exp(−C·z)` (E3).
//!
//! **What it costs.** A float colour target (E4) with its own depth buffer, the prefilter
//! passes, and C: large C sharpens the step but `exp(C·z0)` overflows float32 above
//! C ≈ 88 (ln of f32::MAX is 88.7) — `--log-space` stores C·z0 and blurs in log space, which
//! holds at any C; small C leaks light near contacts, where z − z0 is small and
//! exp(−C·(z − z0)) stays near 1. The report measures both sides.

use glam::Vec3;
use serde::Serialize;

use crate::gl::{read_texture_depth, read_texture_red, Gl, Gpu, Program};
use crate::params::Ranged;
use crate::projection::ortho::{fit_ortho_to_bounds, LightAxes, OrthoFit};
use crate::reference::{self, LightModel, Tracer};
use crate::report::{grid, Tile, Timings};
use crate::scene::{Light, Scene};
use crate::shader;

use super::directional_shadows::{bind_directional, directional_light_report, require_directional, FitParams};
use super::prefilter::{FilterableMap, BLUR, FILTERABLE_MAP_SIZE};
use super::{Frame, LightKind, MainPass, MainProgram, MapInfo, Outputs, Technique, TechniqueBuild, TechniqueInfo};

// ---------------------------------------------------------------------------------------------
// Parameters
// ---------------------------------------------------------------------------------------------

/// E1's C: float32 overflows above ~88 (E4), log space allows any.
pub const C: Ranged<f32> = Ranged::above(0.0, 1000.0, 0.5, "");

#[derive(clap::Args, Serialize, Clone, Debug)]
pub struct EsmParams {
    /// Side of the square shadow map, in texels
    #[arg(long, default_value_t = 1024, value_parser = FILTERABLE_MAP_SIZE, add = FILTERABLE_MAP_SIZE)]
    pub shadow_size: u32,
    /// The exponent's sharpness C (E1): large is a sharper step and a float32 overflow above ~88 (E4); small leaks light at contacts
    #[arg(long, default_value_t = 80.0, value_parser = C, add = C, allow_negative_numbers = true)]
    pub c: f32,
    /// Separable Gaussian blur of the map before use, radius in texels (F7); 0 = off
    #[arg(long, default_value_t = 2, value_parser = BLUR, add = BLUR)]
    pub blur: u32,
    /// Build the map's mip chain after the blur and read it trilinearly (F7)
    #[arg(long)]
    pub mipmaps: bool,
    /// Store C·z0 and filter in log space: no overflow at any C (mipmaps then average logarithms, an approximation)
    #[arg(long)]
    pub log_space: bool,
    #[command(flatten)]
    #[serde(flatten)]
    pub fit: FitParams,
}

/// What the map holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Encoding {
    /// exp(C·z0) (E2).
    Exp,
    /// C·z0, filtered in log space.
    Log,
    /// z0 itself, compared after filtering: F4's counter-example, for blur_compare.png.
    Depth,
}

pub struct Esm {
    gl: Gl,
    params: EsmParams,
    encoding: Encoding,
    direction: Vec3,
    fit: OrthoFit,
    map: FilterableMap,
    shadow_program: Program,
    main_program: MainProgram,
}

impl TechniqueBuild for Esm {
    type Params = EsmParams;
    const INFO: TechniqueInfo = TechniqueInfo {
        name: "esm",
        slides: &["F7", "F8", "E1", "E2", "E3", "E4"],
        light: LightKind::Directional,
        summary: "exponential shadow maps: store exp(C·z0), blur and mipmap it, multiply by exp(-C·z)",
    };

    fn new(gpu: &Gpu, scene: &Scene, light: Light, params: EsmParams) -> anyhow::Result<Self> {
        if !params.log_space {
            check_c_fits_float32(params.c, "--log-space, or ")?;
        }
        Esm::overflowing(gpu, scene, light, params)
    }
}

/// ln(f32::MAX): above this C, exp(C·z0) is infinite for the far texels (E4).
pub const C_FLOAT32_LIMIT: f32 = 88.72;

/// Refuses a C whose exp(C·z0) overflows float32: the map would shadow everything, silently.
pub fn check_c_fits_float32(c: f32, fix: &str) -> anyhow::Result<()> {
    if c > C_FLOAT32_LIMIT {
        anyhow::bail!("--c {c} overflows float32: exp(C·z0) is infinite above C = {C_FLOAT32_LIMIT} (E4); use {fix}--c {C_FLOAT32_LIMIT} or less");
    }
    Ok(())
}

impl Esm {
    /// E4's experiment: ESM with any C, even where float32 exp(C·z0) overflows (the map then
    /// holds infinities, which [`Esm::non_finite_texels`] counts).
    pub fn overflowing(gpu: &Gpu, scene: &Scene, light: Light, params: EsmParams) -> anyhow::Result<Esm> {
        let encoding = if params.log_space { Encoding::Log } else { Encoding::Exp };
        Esm::with_encoding(gpu, scene, light, params, encoding)
    }

    fn with_encoding(
        gpu: &Gpu,
        scene: &Scene,
        light: Light,
        params: EsmParams,
        encoding: Encoding,
    ) -> anyhow::Result<Esm> {
        let direction = require_directional(light, "esm")?;
        params.fit.check()?;
        let gl = &gpu.gl;
        // E4: a floating-point colour target for exp(C·z0), with a depth buffer of its own.
        let map = FilterableMap::new(
            gpu,
            glow::R32F,
            params.shadow_size,
            1,
            params.blur,
            params.mipmaps,
            encoding == Encoding::Log,
        )?;
        let defines = match encoding {
            Encoding::Exp => vec![],
            Encoding::Log => vec![("LOG_SPACE", "1".to_string())],
            Encoding::Depth => vec![("DEPTH", "1".to_string())],
        };
        Ok(Esm {
            gl: gl.clone(),
            shadow_program: shader::program(gl, "common/depth.vert", "esm/shadow.frag", &defines)?,
            main_program: MainProgram::new(gl, "common/scene.vert", "esm/main.frag", &defines)?,
            fit: fit_ortho_to_bounds(&scene.bounds, LightAxes::any(direction)),
            direction: direction.normalize(),
            params,
            encoding,
            map,
        })
    }

    /// What an empty texel holds: the encoding of the far side of the box, z0 = 1.
    fn clear_value(&self) -> f32 {
        match self.encoding {
            Encoding::Exp => self.params.c.exp(),
            Encoding::Log => self.params.c,
            Encoding::Depth => 1.0,
        }
    }

    // -----------------------------------------------------------------------------------------
    // Shadow pass: exp(C·z0) into the float target (E2)
    // -----------------------------------------------------------------------------------------
    fn encode(&self, frame: &Frame) {
        self.shadow_program.bind();
        self.shadow_program.set_mat4("uViewProjection", &self.fit.view_projection());
        self.shadow_program.set_f32("uC", self.params.c);
        self.map.render(frame, &self.shadow_program, [self.clear_value(); 4]);
    }

    /// The map as stored (its red channel) and the depth buffer it was drawn with, texel for
    /// texel (GL's row order): E2's exp(C·z0) can be checked against z0.
    pub fn map_and_depth(&self) -> (Vec<f32>, Vec<f32>) {
        (
            read_texture_red(&self.gl, &self.map.targets[0]),
            read_texture_depth(&self.gl, &self.map.depth, glow::TEXTURE_2D),
        )
    }

    /// Texels of the map that are not finite numbers (E4's overflow).
    pub fn non_finite_texels(&self) -> usize {
        read_texture_red(&self.gl, &self.map.targets[0]).iter().filter(|v| !v.is_finite()).count()
    }

    fn variant(
        &self,
        gpu: &Gpu,
        scene: &Scene,
        c: f32,
        log_space: bool,
        encoding: Option<Encoding>,
    ) -> anyhow::Result<Esm> {
        let params = EsmParams { c, log_space, ..self.params.clone() };
        let encoding = encoding.unwrap_or(if log_space { Encoding::Log } else { Encoding::Exp });
        Esm::with_encoding(gpu, scene, self.light(), params, encoding)
    }
}

impl Technique for Esm {
    fn info(&self) -> &'static TechniqueInfo {
        &Self::INFO
    }

    fn light(&self) -> Light {
        Light::Directional { direction: self.direction }
    }

    fn render_shadows(&mut self, frame: &Frame, timings: &mut Timings) {
        timings.time_cpu("fit", || self.fit = self.params.fit.fit(frame, self.direction, self.params.shadow_size));
        timings.time(frame.gpu, "shadow", || self.encode(frame));
        // -------------------------------------------------------------------------------------
        // Prefilter (F7): blur across and down, then the mip chain
        // -------------------------------------------------------------------------------------
        self.map.prefilter(frame.gpu, timings);
    }

    // -----------------------------------------------------------------------------------------
    // Main pass: min(1, exp(−C·z) · stored) (E1, E3)
    // -----------------------------------------------------------------------------------------
    fn bind_main(&self, _frame: &Frame, outputs: Outputs) -> &Program {
        let p = self.main_program.bind(outputs);
        bind_directional(p, &self.fit, self.direction, self.params.shadow_size);
        p.set_texture("uMap", &self.map.targets[0]);
        p.set_f32("uC", self.params.c);
        p
    }

    // -----------------------------------------------------------------------------------------
    // Debug views: blurred ESM beside a blurred depth map (F4 vs F7); the overflow (E4)
    // -----------------------------------------------------------------------------------------
    fn debug_images(&self, frame: &Frame) -> anyhow::Result<Vec<(String, image::RgbaImage)>> {
        Ok(vec![
            ("blur_compare.png".into(), self.blur_compare(frame)?),
            ("precision.png".into(), self.precision_image(frame)?),
        ])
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

    /// E4 both ways: non-finite texels of the blurred map per C, plain and in log space; and
    /// the light leaking into shadow per C, against the ray-traced reference.
    fn measurements(&self, frame: &Frame) -> anyhow::Result<serde_json::Value> {
        let gpu = frame.gpu;
        // This map, before and after the prefilter.
        self.encode(frame);
        let raw = self.non_finite_texels();
        self.map.prefilter(gpu, &mut Timings::default());
        let filtered = self.non_finite_texels();

        let mut precision = Vec::new();
        for c in [40.0, 80.0, 88.0, 89.0, 100.0, 200.0] {
            for log_space in [false, true] {
                let mut v = self.variant(gpu, frame.scene, c, log_space, None)?;
                v.render_shadows(frame, &mut Timings::default());
                precision.push(
                    serde_json::json!({ "c": c, "log_space": log_space, "non_finite_texels": v.non_finite_texels() }),
                );
            }
        }

        // Leak (E4's other side): of the receivers the reference shadows, how lit ESM makes them.
        let leak = {
            let pass = MainPass::new(&self.gl, frame.view.width, frame.view.height)?;
            let mut probe = self.variant(gpu, frame.scene, self.params.c, self.params.log_space, None)?;
            pass.render(frame, &mut probe);
            let receivers = pass.receivers(frame.view);
            let truth = reference::visibility(&Tracer::new(frame.scene), &receivers, self.light(), LightModel::Hard);
            let shadowed: Vec<usize> =
                (0..truth.len()).filter(|&i| receivers.points[i].is_some() && truth[i] < 0.5).collect();
            let mut rows = Vec::new();
            for c in [5.0, 10.0, 20.0, 40.0, 80.0, self.params.c] {
                let mut v = self.variant(gpu, frame.scene, c, true, None)?;
                pass.render(frame, &mut v);
                let vis = pass.visibility();
                let mean = shadowed.iter().map(|&i| vis[i] as f64).sum::<f64>() / shadowed.len().max(1) as f64;
                let lit =
                    shadowed.iter().filter(|&&i| vis[i] > 0.5).count() as f64 / shadowed.len().max(1) as f64 * 100.0;
                rows.push(serde_json::json!({ "c": c, "mean_visibility_in_shadow": mean, "lit_in_shadow_pct": lit }));
            }
            rows
        };

        Ok(serde_json::json!({
            "c": self.params.c,
            "non_finite_texels": { "before_prefilter": raw, "after_prefilter": filtered },
            "overflow_by_c": precision,
            "leak_by_c": leak,
            "leak_note": "receivers the ray-traced reference shadows: mean ESM visibility there and the share ESM lights (> 0.5); log-space maps, so large C does not overflow",
        }))
    }

    fn shadow_floor(&self) -> Option<(i32, Vec<glam::Mat4>)> {
        Some((self.map.targets[0].width, vec![self.fit.view_projection()]))
    }
}

impl Esm {
    /// F4 vs F7 on one zoomed shadow edge: the blurred depth map compared (still a hard,
    /// displaced edge), then blurred ESM (a smooth edge).
    fn blur_compare(&self, frame: &Frame) -> anyhow::Result<image::RgbaImage> {
        let pass = MainPass::new(&self.gl, frame.view.width, frame.view.height)?;
        let mut probe = self.variant(frame.gpu, frame.scene, self.params.c, self.params.log_space, None)?;
        pass.render(frame, &mut probe);
        let zoom = pass.zoomed_on_shadow_edge(frame.view, 10.0).unwrap_or(*frame.view);
        let seen = Frame { view: &zoom, ..*frame };
        let blur = self.params.blur.max(2);
        let mut tiles = Vec::new();
        for (label, encoding) in [
            (format!("blurred depth map, compared (F4), radius {blur}"), Encoding::Depth),
            (format!("blurred ESM (F7), radius {blur}, C = {}", self.params.c), Encoding::Log),
        ] {
            let params = EsmParams { blur, ..self.params.clone() };
            let mut v = Esm::with_encoding(frame.gpu, frame.scene, self.light(), params, encoding)?;
            pass.render_seen_from(frame, &seen, &mut v);
            tiles.push(Some(Tile { image: pass.lit(), label }));
        }
        Ok(grid(tiles, 2, image::Rgba([0, 0, 0, 255])))
    }

    /// E4's precision limit: C = 200 stored as exp(C·z0) overflows float32; in log space it holds.
    fn precision_image(&self, frame: &Frame) -> anyhow::Result<image::RgbaImage> {
        let pass = MainPass::new(&self.gl, frame.view.width, frame.view.height)?;
        let mut tiles = Vec::new();
        for (label, log_space) in
            [("C = 200, exp(C z0) in float32 (E4)", false), ("C = 200, filtered in log space", true)]
        {
            let mut v = self.variant(frame.gpu, frame.scene, 200.0, log_space, None)?;
            pass.render(frame, &mut v);
            let img = pass.half_size_lit();
            tiles.push(Some(Tile {
                image: img,
                label: format!("{label}\n{} non-finite texels", v.non_finite_texels()),
            }));
        }
        Ok(grid(tiles, 2, image::Rgba([0, 0, 0, 255])))
    }
}
