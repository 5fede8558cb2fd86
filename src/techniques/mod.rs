//! One module per technique, each reading like its slide, and the one registry of them that
//! tests, the comparison program, the benchmark and the viewer iterate. Adding a technique
//! touches [`REGISTRY`] and nothing else here.
//!
//! Every technique runs the same frame: its shadow pass(es) → the shared [`MainPass`]
//! (Blinn-Phong × the technique's shadow factor) with the technique's fragment shader.

pub mod directional_shadows;
mod main_pass;
pub mod point_shadows;

pub use main_pass::{DepthFloor, MainPass, View};

use crate::gl::{Gpu, MeshBuffers, Program};
use crate::report::Timings;
use crate::scene::{Light, Scene};

/// What a technique is, in the lecture's words.
#[derive(Debug)]
pub struct TechniqueInfo {
    /// The one name used for the module, glsl/ folder, example, golden image and report.
    pub name: &'static str,
    /// Slide ids from LECTURE.md.
    pub slides: &'static [&'static str],
    pub summary: &'static str,
}

/// Everything a pass needs to draw this frame.
pub struct Frame<'a> {
    pub gpu: &'a Gpu,
    pub scene: &'a Scene,
    pub mesh: &'a MeshBuffers,
    pub view: &'a View,
}

/// A technique with its GL objects, built from one typed parameter struct.
pub trait Technique {
    fn info(&self) -> &'static TechniqueInfo;
    /// The light this technique shadows (the ground truth traces towards the same one).
    fn light(&self) -> Light;
    /// Renders the shadow (or AO) passes, recording each pass's time in `timings`.
    fn render_shadows(&mut self, frame: &Frame, timings: &mut Timings);
    /// Binds the main-pass program with this technique's textures and uniforms; the shared
    /// main pass then sets the camera's uniforms and draws.
    fn bind_main(&self, frame: &Frame) -> &Program;
    /// The slide's debug pictures (file name, image).
    fn debug_images(&self, frame: &Frame) -> Vec<(String, image::RgbaImage)>;
    /// `params`, `light` and `shadow_maps` for report.json.
    fn report(&self) -> serde_json::Value;
    /// A bare depth-only draw of the same geometry at the same size as the shadow pass: the
    /// floor that pass cannot beat, timed beside it.
    fn shadow_floor(&self) -> Option<(i32, Vec<glam::Mat4>)>;
}

/// The constructor side of a technique: its parameter struct feeds the CLI, the panel and
/// the report.
pub trait TechniqueBuild: Technique + Sized + 'static {
    type Params: clap::Args + clap::FromArgMatches + serde::Serialize + Clone;
    const INFO: TechniqueInfo;
    /// The light this technique shadows by default in `scene`.
    fn default_light(scene: &Scene) -> Light;
    fn new(gpu: &Gpu, scene: &Scene, light: Light, params: Self::Params) -> anyhow::Result<Self>;
}

/// A registry entry: the technique's description and a constructor with default parameters.
pub struct Entry {
    pub info: &'static TechniqueInfo,
    pub build_default: fn(&Gpu, &Scene) -> anyhow::Result<Box<dyn Technique>>,
}

fn build_default<T: TechniqueBuild>(gpu: &Gpu, scene: &Scene) -> anyhow::Result<Box<dyn Technique>> {
    Ok(Box::new(T::new(gpu, scene, T::default_light(scene), default_params::<T::Params>())?))
}

macro_rules! entry {
    ($t:ty) => {
        Entry { info: &<$t as TechniqueBuild>::INFO, build_default: build_default::<$t> }
    };
}

/// Every technique, in lecture order.
pub static REGISTRY: &[Entry] = &[
    entry!(point_shadows::PointShadows),
    entry!(directional_shadows::DirectionalShadows),
];

/// A parameter struct with every field at its default (as if no flag were given).
pub fn default_params<P: clap::Args + clap::FromArgMatches>() -> P {
    let cmd = P::augment_args(clap::Command::new("defaults"));
    P::from_arg_matches(&cmd.get_matches_from(["defaults"])).expect("every parameter has a default")
}
