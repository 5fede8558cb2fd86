//! # Exponential variance shadow maps (BEYOND.md B1)
//!
//! **What it fixes.** VSM's light bleeding (V9): where occluders at very different depths
//! share a texel, σ² is large and Chebyshev's bound stays well above 0 in the shadow. EVSM
//! (Lauritzen & McCool 2008) stores the moments of the depth warped through an exponential,
//! p = exp(c⁺·z) with z ∈ [−1, 1]: the warp is steep, so the nearer occluder's spread is tiny
//! beside the receiver's distance in warped space and the bound falls towards 0. EVSM4 also
//! warps with n = −exp(−c⁻·z), which is steep at the other end, and takes the smaller bound.
//!
//! **What it costs.** EVSM2 stores (p, p²) in RG32F, exactly VSM's memory; EVSM4 (p, p², n, n²)
//! in RGBA32F, twice it. Both filter like VSM (the shared prefilter: blur, mipmaps). p² must
//! stay finite in float32: c⁺ (and c⁻) at most about 44 ([`C_FLOAT32_LIMIT`]); above it the
//! far texels overflow to infinity (`overflow.png` shows it, as E4 does for ESM).

use glam::Vec3;
use serde::Serialize;

use crate::gl::{read_texture_channels, Gl, Gpu, Program};
use crate::params::Ranged;
use crate::projection::ortho::{fit_ortho_to_bounds, LightAxes, OrthoFit};
use crate::report::{grid, Tile, Timings};
use crate::scene::{Light, Scene};
use crate::shader;

use super::directional_shadows::{bind_directional, directional_light_report, require_directional, FitParams};
use super::prefilter::{FilterableMap, BLUR, FILTERABLE_MAP_SIZE};
use super::vsm::{BLEED_REDUCTION, MIN_VARIANCE};
use super::{Frame, LightKind, MainPass, MainProgram, MapInfo, Outputs, Technique, TechniqueBuild, TechniqueInfo};

/// Above this exponent the map overflows float32: the second moment of the farthest depth is
/// exp(2c), finite up to c = ln(f32::MAX) / 2 = 44.36, and the blur adds two taps before
/// weighting them, which halves the headroom: ln(f32::MAX / 2) / 2 = 44.01. Measured here:
/// the largest finite c⁺ is 44.006 with the blur, 44.360 without.
pub const C_FLOAT32_LIMIT: f32 = 44.0;
/// An exponent c⁺ or c⁻; values past the float32 limit are refused with their sentence.
pub const EXPONENT: Ranged<f32> = Ranged::above(0.0, 100.0, 0.5, "");
/// EVSM2 or EVSM4.
const COMPONENTS: Ranged<u32> = Ranged::whole(2, 4, 2, "moments");

#[derive(clap::Args, Serialize, Clone, Debug)]
pub struct EvsmParams {
    /// Side of the square moments map, in texels
    #[arg(long, default_value_t = 1024, value_parser = FILTERABLE_MAP_SIZE, add = FILTERABLE_MAP_SIZE)]
    pub shadow_size: u32,
    /// Moments stored: 2 (the positive warp, RG32F: VSM's memory) or 4 (both warps, RGBA32F)
    #[arg(long, default_value_t = 4, value_parser = COMPONENTS, add = COMPONENTS)]
    pub components: u32,
    /// Exponent c⁺ of the positive warp exp(c⁺·z), z in [-1, 1]; float32 holds its square (and the blur's sums) up to 44
    #[arg(long, default_value_t = 40.0, value_parser = EXPONENT, add = EXPONENT, allow_negative_numbers = true)]
    pub c_pos: f32,
    /// Exponent c⁻ of the negative warp -exp(-c⁻·z) (EVSM4)
    #[arg(long, default_value_t = 5.0, value_parser = EXPONENT, add = EXPONENT, allow_negative_numbers = true)]
    pub c_neg: f32,
    /// Separable Gaussian blur of the moments before use, radius in texels (F7); 0 = off
    #[arg(long, default_value_t = 2, value_parser = BLUR, add = BLUR)]
    pub blur: u32,
    /// Build the moments' mip chain after the blur and read it trilinearly (F7)
    #[arg(long)]
    pub mipmaps: bool,
    /// Smallest variance in depth units² (VSM's), scaled into each warp by its slope at the receiver
    #[arg(long, default_value_t = 1e-7, value_parser = MIN_VARIANCE, add = MIN_VARIANCE, allow_negative_numbers = true)]
    pub min_variance: f32,
    /// Light-bleeding reduction A, as VSM's (V9): bounds below A count as shadow; 0 = off
    #[arg(long, default_value_t = 0.0, value_parser = BLEED_REDUCTION, add = BLEED_REDUCTION, allow_negative_numbers = true)]
    pub bleed_reduction: f32,
    #[command(flatten)]
    #[serde(flatten)]
    pub fit: FitParams,
}

pub struct Evsm {
    gl: Gl,
    params: EvsmParams,
    direction: Vec3,
    fit: OrthoFit,
    map: FilterableMap,
    shadow_program: Program,
    main_program: MainProgram,
}

impl TechniqueBuild for Evsm {
    type Params = EvsmParams;
    const INFO: TechniqueInfo = TechniqueInfo {
        name: "evsm",
        slides: &["B1", "V5", "V9", "E4"],
        light: LightKind::Directional,
        summary: "exponential variance shadow maps: VSM's moments of exponentially warped depth, less light bleeding",
    };

    fn new(gpu: &Gpu, scene: &Scene, light: Light, params: EvsmParams) -> anyhow::Result<Self> {
        for (flag, c) in [("--c-pos", params.c_pos), ("--c-neg", params.c_neg)] {
            if c > C_FLOAT32_LIMIT {
                anyhow::bail!("{flag} {c} overflows float32: the blurred second moment exp(2c) is infinite above c = {C_FLOAT32_LIMIT}; use {flag} {C_FLOAT32_LIMIT} or less");
            }
        }
        Evsm::overflowing(gpu, scene, light, params)
    }
}

impl Evsm {
    /// EVSM with any exponent, even where float32 overflows (the map then holds infinities,
    /// which [`Evsm::non_finite_texels`] counts): the experiment of `overflow.png`.
    pub fn overflowing(gpu: &Gpu, scene: &Scene, light: Light, params: EvsmParams) -> anyhow::Result<Evsm> {
        let direction = require_directional(light, "evsm")?;
        params.fit.check()?;
        let gl = &gpu.gl;
        let format = if params.components == 4 { glow::RGBA32F } else { glow::RG32F };
        let map = FilterableMap::new(gpu, format, params.shadow_size, 1, params.blur, params.mipmaps, false)?;
        let defines = [("COMPONENTS", params.components.to_string())];
        Ok(Evsm {
            gl: gl.clone(),
            shadow_program: shader::program(gl, "common/depth.vert", "evsm/shadow.frag", &defines)?,
            main_program: MainProgram::new(gl, "common/scene.vert", "evsm/main.frag", &defines)?,
            fit: fit_ortho_to_bounds(&scene.bounds, LightAxes::any(direction)),
            direction: direction.normalize(),
            params,
            map,
        })
    }

    /// Texels of the moments map with a non-finite component (overflowed warps).
    pub fn non_finite_texels(&self) -> usize {
        let channels = self.params.components as usize;
        let format = if channels == 4 { glow::RGBA } else { glow::RG };
        read_texture_channels(&self.gl, &self.map.targets[0], format, channels)
            .chunks_exact(channels)
            .filter(|t| t.iter().any(|v| !v.is_finite()))
            .count()
    }

    /// The moments map's bytes (without the blur's scratch or mips): EVSM2 = VSM's.
    pub fn moments_bytes(&self) -> u64 {
        self.map.targets[0].bytes()
    }

    fn with_exponent(&self, gpu: &Gpu, scene: &Scene, c_pos: f32) -> anyhow::Result<Evsm> {
        Evsm::overflowing(gpu, scene, self.light(), EvsmParams { c_pos, ..self.params.clone() })
    }
}

impl Technique for Evsm {
    fn info(&self) -> &'static TechniqueInfo {
        &Self::INFO
    }

    fn light(&self) -> Light {
        Light::Directional { direction: self.direction }
    }

    // -----------------------------------------------------------------------------------------
    // Shadow pass: the warped moments, then the prefilter (VSM's)
    // -----------------------------------------------------------------------------------------
    fn render_shadows(&mut self, frame: &Frame, timings: &mut Timings) {
        timings.time_cpu("fit", || self.fit = self.params.fit.fit(frame, self.direction, self.params.shadow_size));
        let (c_pos, c_neg) = (self.params.c_pos, self.params.c_neg);
        timings.time(frame.gpu, "shadow", || {
            self.shadow_program.bind();
            self.shadow_program.set_mat4("uViewProjection", &self.fit.view_projection());
            self.shadow_program.set_f32("uCPos", c_pos);
            self.shadow_program.set_f32("uCNeg", c_neg);
            // An empty texel: one occluder at the far side of the box, z = 1.
            let (p, n) = (c_pos.exp(), -(-c_neg).exp());
            self.map.render(frame, &self.shadow_program, [p, p * p, n, n * n]);
        });
        self.map.prefilter(frame.gpu, timings);
    }

    // -----------------------------------------------------------------------------------------
    // Main pass: Chebyshev's bound on each warp, the smaller of the two
    // -----------------------------------------------------------------------------------------
    fn bind_main(&self, _frame: &Frame, outputs: Outputs) -> &Program {
        let p = self.main_program.bind(outputs);
        bind_directional(p, &self.fit, self.direction, self.params.shadow_size);
        p.set_texture("uMoments", &self.map.targets[0]);
        p.set_f32("uCPos", self.params.c_pos);
        p.set_f32("uCNeg", self.params.c_neg);
        p.set_f32("uMinVariance", self.params.min_variance);
        p.set_f32("uBleedReduction", self.params.bleed_reduction);
        p
    }

    // -----------------------------------------------------------------------------------------
    // Debug view: the exponent at and past the float32 limit
    // -----------------------------------------------------------------------------------------
    fn debug_images(&self, frame: &Frame) -> anyhow::Result<Vec<(String, image::RgbaImage)>> {
        let pass = MainPass::new(&self.gl, frame.view.width, frame.view.height)?;
        let mut tiles = Vec::new();
        for c in [C_FLOAT32_LIMIT, OVERFLOWING_C] {
            let mut v = self.with_exponent(frame.gpu, frame.scene, c)?;
            pass.render(frame, &mut v);
            let img = pass.half_size_lit();
            let label = format!("c+ = {c}: {} non-finite texels", v.non_finite_texels());
            tiles.push(Some(Tile { image: img, label }));
        }
        Ok(vec![("overflow.png".into(), grid(tiles, 2, image::Rgba([0, 0, 0, 255])))])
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

    /// The float32 limit measured on this map: non-finite texels at the configured exponent,
    /// at the limit and past it.
    fn measurements(&self, frame: &Frame) -> anyhow::Result<serde_json::Value> {
        let mut overflow = serde_json::Map::new();
        for c in [self.params.c_pos, C_FLOAT32_LIMIT, OVERFLOWING_C] {
            let mut v = self.with_exponent(frame.gpu, frame.scene, c)?;
            v.render_shadows(frame, &mut Timings::default());
            overflow.insert(format!("c_pos_{c}"), serde_json::json!(v.non_finite_texels()));
        }
        // The largest exponent whose map stays finite here, by bisection (a GPU's exp and the
        // blur's sums round, so the bound is not exactly the theoretical one).
        let (mut lo, mut hi) = (0.0f32, OVERFLOWING_C);
        for _ in 0..12 {
            let mid = 0.5 * (lo + hi);
            let mut v = self.with_exponent(frame.gpu, frame.scene, mid)?;
            v.render_shadows(frame, &mut Timings::default());
            if v.non_finite_texels() == 0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok(serde_json::json!({
            "float32_limit_c": C_FLOAT32_LIMIT,
            "largest_finite_c_pos_measured": lo,
            "non_finite_texels": overflow,
            "memory": { "moments_bytes": self.moments_bytes(), "with_blur_scratch_and_mips": self.map.bytes() },
        }))
    }

    fn shadow_floor(&self) -> Option<(i32, Vec<glam::Mat4>)> {
        Some((self.map.targets[0].width, vec![self.fit.view_projection()]))
    }
}

/// The exponent `overflow.png` and the report show past the limit.
pub const OVERFLOWING_C: f32 = 50.0;
