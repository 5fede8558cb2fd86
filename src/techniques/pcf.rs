//! # Filtering the shadow test: linear depth, hardware PCF, N×N PCF (slides F3–F6)
//!
//! **What it fixes.** Hard shadow maps show their texels as a staircase along every shadow
//! edge (F1). Smoothing the result hides them (F3). But *what* is filtered matters:
//! - filtering, or mipmapping, the depth map itself and comparing once (`--filter linear-depth`)
//!   is pointless (F4): the comparison still returns 0 or 1, interpolated depths only bend
//!   the staircase and add new artefacts where depths differ a lot (silhouettes);
//! - percentage-closer filtering compares first and averages the 0/1 results: the hardware
//!   does it for the 4 nearest texels through a shadow sampler with GL_LINEAR (F5,
//!   `--filter hardware`), and anything wider needs N×N taps in the final shader, O(N²) per
//!   pixel and not separable (F6, `--filter grid --kernel N`).
//!
//! **What it costs.** `hardware` is one fetch like `nearest`; `grid` is N² fetches (each a
//! 2×2 hardware PCF with `--taps hardware`), the report gives the main-pass time for
//! N = 1, 3, 5, 7, 9, 11. The light is directional with the `visible` fit of
//! directional_shadows (its flags apply here too).

use serde::Serialize;

use crate::gl::{Gpu, Program};
use crate::params::Ranged;
use crate::projection::ortho::OrthoFit;
use crate::report::{grid, Tile, Timings};
use crate::scene::{Light, Scene};

use super::depth_map::SHADOW_SIZE;
use super::directional_shadows::{Ortho, OrthoDepth, OrthoMapParams};
use super::{
    idle_when, Frame, IdleFlag, LightKind, MainPass, MainProgram, MapInfo, Outputs, Technique, TechniqueBuild,
    TechniqueInfo,
};

/// What the technique is, in the lecture's words: its registry entry's name, slides and light.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "pcf",
    slides: &["F3", "F4", "F5", "F6"],
    light: LightKind::Directional,
    summary: "filtering the shadow test: linear depth (pointless), hardware 2x2 PCF, N×N PCF",
};

// ---------------------------------------------------------------------------------------------
// Parameters
// ---------------------------------------------------------------------------------------------

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Filter {
    /// One nearest texel, compared in hardware: the staircase (F1).
    Nearest,
    /// The depth map itself filtered (and mipmapped with --mipmaps), compared once (F4).
    LinearDepth,
    /// sampler2DShadow with GL_LINEAR: the 2×2 hardware PCF (F5).
    Hardware,
    /// N×N taps in the final shader (F6).
    Grid,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Taps {
    /// Each tap a 2×2 hardware PCF (GL_LINEAR compare).
    Hardware,
    /// Each tap one nearest compare.
    Nearest,
}

/// Grid PCF's N: odd, so the grid has a centre tap.
const KERNEL: Ranged<u32> = Ranged::whole(1, 15, 2, "taps per side");

#[derive(clap::Args, Serialize, Clone, Debug)]
pub struct PcfParams {
    /// Side of the square shadow map, in texels
    #[arg(long, default_value_t = 1024, value_parser = SHADOW_SIZE, add = SHADOW_SIZE)]
    pub shadow_size: u32,
    /// What is filtered: nearest (F1), linear-depth (F4), hardware (F5), grid (F6)
    #[arg(long, value_enum, default_value_t = Filter::Hardware)]
    pub filter: Filter,
    /// Grid PCF: N×N taps, N odd from 1 to 15 (F6)
    #[arg(long, default_value_t = 5, value_parser = KERNEL, add = KERNEL)]
    pub kernel: u32,
    /// Grid PCF: each tap a hardware 2x2 compare or a nearest compare
    #[arg(long, value_enum, default_value_t = Taps::Hardware)]
    pub taps: Taps,
    /// Grid PCF: compare each tap against the receiver's plane at the tap (receiver-plane depth bias); off shows the acne a wide kernel brings
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set, value_name = "BOOL")]
    pub plane_bias: bool,
    /// linear-depth: also mipmap the depth map and read it trilinearly (F4: still pointless)
    #[arg(long)]
    pub mipmaps: bool,
    #[command(flatten)]
    #[serde(flatten)]
    pub map: OrthoMapParams,
}

/// The technique: its parameters on the family's plumbing ([`Ortho`]).
pub type Pcf = Ortho<PcfParams>;

impl TechniqueBuild for Pcf {
    type Params = PcfParams;
    const INFO: TechniqueInfo = INFO;

    fn new(gpu: &Gpu, scene: &Scene, light: Light, params: PcfParams) -> anyhow::Result<Self> {
        if params.mipmaps && params.filter != Filter::LinearDepth {
            anyhow::bail!("--mipmaps belongs to --filter linear-depth: a shadow sampler compares, so its mipmaps would average depths, not results");
        }
        let shadow = OrthoDepth::new(gpu, scene, light, "pcf", params.shadow_size, &params.map.fit)?;
        let t = &shadow.map.texture;
        match params.filter {
            Filter::Nearest => t.set_compare(true),
            Filter::Hardware => {
                t.set_compare(true);
                t.set_filter(glow::LINEAR, glow::LINEAR);
            }
            Filter::Grid => {
                // A nearest tap is one texel compared: the shader fetches and compares it
                // itself (TAPS_NEAREST), which llvmpipe does faster than its shadow sampler.
                t.set_compare(params.taps == Taps::Hardware);
                let f = if params.taps == Taps::Hardware { glow::LINEAR } else { glow::NEAREST };
                t.set_filter(f, f);
            }
            Filter::LinearDepth => {
                t.set_compare(false);
                if params.mipmaps {
                    t.allocate_mipmaps();
                    t.set_filter(glow::LINEAR_MIPMAP_LINEAR, glow::LINEAR);
                } else {
                    t.set_filter(glow::LINEAR, glow::LINEAR);
                }
            }
        }
        let define = match params.filter {
            Filter::Nearest | Filter::Hardware => ("FILTER_HARDWARE", "1".to_string()),
            Filter::LinearDepth => ("FILTER_LINEAR_DEPTH", "1".to_string()),
            Filter::Grid => ("FILTER_GRID", "1".to_string()),
        };
        let defines = [
            define,
            ("KERNEL_RADIUS", ((params.kernel - 1) / 2).to_string()),
            ("PLANE_BIAS", if params.plane_bias { "1.0" } else { "0.0" }.to_string()),
            ("TAPS_NEAREST", u8::from(params.taps == Taps::Nearest).to_string()),
        ];
        Ok(Pcf {
            gl: gpu.gl.clone(),
            main_program: MainProgram::new(&gpu.gl, "common/scene.vert", "pcf/main.frag", &defines)?,
            params,
            shadow,
        })
    }

    fn idle_flags(p: &PcfParams, _light: &Light) -> Vec<IdleFlag> {
        let mut idle = idle_when(p.filter != Filter::Grid, &["kernel", "taps", "plane_bias"], || {
            format!(
                "it shapes grid PCF's N×N taps (F6) and --filter is {}; add --filter grid",
                crate::params::flag_value(&p.filter)
            )
        });
        idle.extend(idle_when(p.filter == Filter::Grid && p.kernel == 1, &["plane_bias"], || {
            "with --kernel 1 the grid is its centre tap, where the receiver's plane is the receiver itself; add --kernel 3 or more".to_string()
        }));
        idle
    }
}

impl Technique for Pcf {
    fn light(&self) -> Light {
        self.shadow.light()
    }

    // -----------------------------------------------------------------------------------------
    // Shadow pass (as directional_shadows), then, for linear-depth with mipmaps, the mip chain
    // -----------------------------------------------------------------------------------------
    fn render_shadows(&mut self, frame: &Frame, timings: &mut Timings) {
        self.shadow.render(frame, timings, &self.params.map.bias);
        if self.params.mipmaps {
            timings.time(frame.gpu, "prefilter", || self.shadow.map.texture.generate_mipmaps());
        }
    }

    // -----------------------------------------------------------------------------------------
    // Main pass: the filter of glsl/pcf/main.frag
    // -----------------------------------------------------------------------------------------
    fn bind_main(&self, _frame: &Frame, outputs: Outputs) -> &Program {
        let p = self.main_program.bind(outputs);
        self.shadow.bind(p);
        // One of the two is compiled in: the shadow sampler or the plain depth sampler (F4).
        p.set_texture("uShadowMap", &self.shadow.map.texture);
        p.set_texture("uDepthMap", &self.shadow.map.texture);
        p
    }

    // -----------------------------------------------------------------------------------------
    // Debug view: the same zoomed shadow edge for every filter (the slide's "texels" picture)
    // -----------------------------------------------------------------------------------------
    fn debug_images(&self, frame: &Frame) -> anyhow::Result<Vec<(String, image::RgbaImage)>> {
        // No shadow edge in view, no close-up of one.
        Ok(self.filters_image(frame)?.map(|img| ("filters.png".into(), img)).into_iter().collect())
    }

    fn shadow_maps(&self) -> Vec<MapInfo> {
        let mut map = self.shadow.map_info();
        map.mipmaps = Some(self.params.mipmaps);
        map.bytes = self.shadow.map.texture.bytes() * if self.params.mipmaps { 4 } else { 3 } / 3;
        vec![map]
    }

    fn report(&self) -> serde_json::Value {
        serde_json::json!({
            "params": self.params,
            "light": self.shadow.light_report(),
        })
    }

    fn shadow_floor(&self) -> Option<(i32, Vec<glam::Mat4>)> {
        self.shadow.shadow_floor()
    }
}

impl Pcf {
    /// The depth map and the box it was rendered through (for tests that check F5 on it).
    pub fn shadow_map(&self) -> (&crate::gl::Texture, &OrthoFit) {
        (&self.shadow.map.texture, &self.shadow.fit)
    }

    pub fn variant(&self, gpu: &Gpu, scene: &Scene, filter: Filter, kernel: u32, taps: Taps) -> anyhow::Result<Pcf> {
        let mipmaps = self.params.mipmaps && filter == Filter::LinearDepth;
        let params = PcfParams { filter, kernel, taps, mipmaps, ..self.params.clone() };
        Pcf::new(gpu, scene, self.light(), params)
    }

    /// A close-up of the shadow edge nearest the image centre, for each filter, side by side.
    fn filters_image(&self, frame: &Frame) -> anyhow::Result<Option<image::RgbaImage>> {
        let pass = MainPass::new(&self.gl, frame.view.width, frame.view.height)?;
        let mut hard = self.variant(frame.gpu, frame.scene, Filter::Nearest, 1, Taps::Nearest)?;
        pass.render(frame, &mut hard);
        let Some(zoom) = pass.zoomed_on_shadow_edge(frame.view, 10.0) else { return Ok(None) };
        let seen = Frame { view: &zoom, ..*frame };
        let n = self.params.kernel;
        let modes = [
            ("nearest (F1)", Filter::Nearest, 1, Taps::Nearest, false),
            ("linear-depth (F4)", Filter::LinearDepth, 1, Taps::Nearest, false),
            ("linear-depth + mipmaps (F4)", Filter::LinearDepth, 1, Taps::Nearest, true),
            ("hardware 2x2 PCF (F5)", Filter::Hardware, 1, Taps::Hardware, false),
            (&*format!("grid {n}x{n} PCF (F6)"), Filter::Grid, n, self.params.taps, false),
        ];
        let mut tiles = Vec::new();
        for (label, filter, kernel, taps, mipmaps) in modes {
            let params = PcfParams { filter, kernel, taps, mipmaps, ..self.params.clone() };
            let mut v = Pcf::new(frame.gpu, frame.scene, self.light(), params)?;
            pass.render_seen_from(frame, &seen, &mut v);
            let img = pass.half_size_lit();
            tiles.push(Some(Tile { image: img, label: label.to_string() }));
        }
        Ok(Some(grid(tiles, 5, image::Rgba([0, 0, 0, 255]))))
    }
}
