//! # Ground-truth ambient occlusion (BEYOND.md B5; Jimenez, Wu, Pesce & Jarabo 2016)
//!
//! **What it fixes.** SSAO (A4–A6) counts points of a ball that land behind the depth
//! buffer: a Monte Carlo estimate of a *volume*, which is not the cosine-weighted visibility
//! ambient light needs, and needs a tuned bias. GTAO (after HBAO, Bavoil et al. 2008) asks
//! the depth buffer the question the integral asks: in a few slices through the view
//! direction (`--slices`, turned per pixel), march both ways (`--steps` each) for the highest
//! horizon within `--radius`, clamp the horizons to the hemisphere around the normal, and
//! integrate the cosine-weighted visible arc between them in closed form
//! (glsl/gtao/gtao.frag). A flat open plane reads exactly 1: its horizons are its tangent.
//!
//! **What it costs.** SSAO's G-buffer, blur and composite (shared, `ssao::ScreenPasses`);
//! the AO pass reads 2 · slices · steps positions per pixel, the same count as SSAO's
//! `--samples` for slices × steps × 2 = N (the defaults, 2 × 4 × 2 = 16, match SSAO's 16).

use serde::Serialize;

use crate::gl::{Gpu, Program};
use crate::params::{Ranged, LENGTH};
use crate::report::Timings;
use crate::scene::{Light, Scene};
use crate::shader;

use super::depth_map::require_directional;
use super::ssao::{Blur, ScreenAo, ScreenPasses};
use super::{Frame, LightKind, MapInfo, Outputs, Technique, TechniqueBuild, TechniqueInfo};

/// What the technique is, in the lecture's words: its registry entry's name, slides and light.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "gtao",
    slides: &["B5", "A1", "A3"],
    light: LightKind::Ambient,
    summary: "ground-truth ambient occlusion: horizons per slice, the cosine-weighted visible arc in closed form",
};

const SLICES: Ranged<u32> = Ranged::whole(1, 16, 1, "slices per pixel");
const STEPS: Ranged<u32> = Ranged::whole(1, 32, 1, "steps per side");

#[derive(clap::Args, Serialize, Clone, Debug)]
pub struct GtaoParams {
    /// Slices per pixel: screen directions through the view direction, turned by a per-pixel angle
    #[arg(long, default_value_t = 2, value_parser = SLICES, add = SLICES)]
    pub slices: u32,
    /// Steps along each slice, to each side (samples per pixel = 2 · slices · steps)
    #[arg(long, default_value_t = 4, value_parser = STEPS, add = STEPS)]
    pub steps: u32,
    /// Radius within which surfaces occlude, scene units (the ray-traced reference's ray length)
    #[arg(long, default_value_t = 0.5, value_parser = LENGTH, add = LENGTH, allow_negative_numbers = true)]
    pub radius: f32,
    /// Blur of the AO buffer, SSAO's: off, box (the 4x4 tile of per-pixel rotations) or bilateral
    #[arg(long, value_enum, default_value_t = Blur::Box)]
    pub blur: Blur,
}

impl GtaoParams {
    /// Depth-buffer reads per pixel, SSAO's `--samples` for the same cost.
    pub fn samples_per_pixel(&self) -> u32 {
        2 * self.slices * self.steps
    }
}

/// The technique: its parameters on the AO family's plumbing ([`ScreenAo`]), SSAO's.
pub type Gtao = ScreenAo<GtaoParams>;

impl TechniqueBuild for Gtao {
    type Params = GtaoParams;
    const INFO: TechniqueInfo = INFO;

    fn new(gpu: &Gpu, _scene: &Scene, light: Light, params: GtaoParams) -> anyhow::Result<Self> {
        let direction = require_directional(light, "gtao")?;
        let gl = &gpu.gl;
        let defines = [("SLICES", params.slices.to_string()), ("STEPS", params.steps.to_string())];
        Ok(Gtao {
            program: shader::program(gl, "common/fullscreen.vert", "gtao/gtao.frag", &defines)?,
            screen: ScreenPasses::new(gl, params.blur)?,
            params,
            direction,
            keeps: (),
        })
    }
}

impl Gtao {
    /// The AO term the composite uses (after the blur, if any), GL row order.
    pub fn ao_buffer(&self) -> Vec<f32> {
        self.screen.ao_buffer()
    }
}

impl Technique for Gtao {
    fn light(&self) -> Light {
        self.ambient_light()
    }

    fn ao_radius(&self) -> Option<f32> {
        Some(self.params.radius)
    }

    // -----------------------------------------------------------------------------------------
    // SSAO's G-buffer, the horizon pass, SSAO's blur
    // -----------------------------------------------------------------------------------------
    fn render_shadows(&mut self, frame: &Frame, timings: &mut Timings) {
        let radius = self.params.radius;
        self.screen.render(frame, timings, "gtao", &self.program, |p| {
            p.set_mat4("uProjection", &frame.view.projection);
            p.set_f32("uRadius", radius);
        });
    }

    // -----------------------------------------------------------------------------------------
    // Composite: ambient × AO (A2), SSAO's
    // -----------------------------------------------------------------------------------------
    fn bind_main(&self, _frame: &Frame, outputs: Outputs) -> &Program {
        self.screen.bind_main(outputs, self.direction)
    }

    /// The AO term before and after the blur.
    fn debug_images(&self, frame: &Frame) -> anyhow::Result<Vec<(String, image::RgbaImage)>> {
        let mut raw =
            Gtao::new(frame.gpu, frame.scene, self.light(), GtaoParams { blur: Blur::Off, ..self.params.clone() })?;
        raw.render_shadows(frame, &mut Timings::default());
        Ok(vec![("noise.png".to_string(), raw.screen.ao_image()), ("blurred.png".to_string(), self.screen.ao_image())])
    }

    fn shadow_maps(&self) -> Vec<MapInfo> {
        self.screen.shadow_maps()
    }

    fn report(&self) -> serde_json::Value {
        let mut report = self.ambient_report();
        report["samples_per_pixel"] = serde_json::json!(self.params.samples_per_pixel());
        report
    }

    fn shadow_floor(&self) -> Option<(i32, Vec<glam::Mat4>)> {
        None
    }
}
