//! One module per technique, each reading like its slide, and the one registry of them that
//! tests, the comparison program, the benchmark and the viewer iterate. Adding a technique
//! touches [`REGISTRY`] and nothing else here.
//!
//! Every technique runs the same frame: its shadow pass(es) → the shared [`MainPass`]
//! (Blinn-Phong × the technique's shadow factor) with the technique's fragment shader.

pub mod ao_bake;
pub mod bias;
pub mod cascaded_shadows;
pub mod convolution_shadows;
pub mod depth_map;
pub mod directional_shadows;
pub mod esm;
pub mod evsm;
pub mod gtao;
mod main_pass;
pub mod moments;
pub mod msm;
pub mod pcf;
pub mod pcss;
pub mod point_shadows;
pub mod prefilter;
pub mod psm;
pub mod ssao;
pub mod vsm;

pub use main_pass::{DepthFloor, MainPass, MainProgram, Outputs};

use clap::{Args, FromArgMatches};

use crate::gl::{Gpu, MeshBuffers, Program, RenderState};
use crate::report::Timings;
use crate::scene::{Light, Scene, View};

/// What a technique is, in the lecture's words.
#[derive(Debug)]
pub struct TechniqueInfo {
    /// The one name used for the module, glsl/ folder, example, golden image and report.
    pub name: &'static str,
    /// Slide ids from LECTURE.md.
    pub slides: &'static [&'static str],
    pub summary: &'static str,
    /// The kind of light it shadows (the comparison groups its tables by it).
    pub light: LightKind,
}

/// One texture a technique keeps between frames, as report.json lists it (V8, L6).
#[derive(Clone, Debug, serde::Serialize)]
pub struct MapInfo {
    pub kind: &'static str,
    pub format: &'static str,
    pub size: [i32; 2],
    pub layers: i32,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mipmaps: Option<bool>,
    pub bytes: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<&'static str>,
}

impl MapInfo {
    /// `texture` as it is, `layers` counted as given (a 2D texture is one).
    pub fn of(kind: &'static str, texture: &crate::gl::Texture, layers: i32) -> MapInfo {
        MapInfo {
            kind,
            format: texture.format_name(),
            size: [texture.width, texture.height],
            layers,
            mipmaps: None,
            bytes: texture.bytes(),
            note: None,
        }
    }

    /// The bytes of every map.
    pub fn total_bytes(maps: &[MapInfo]) -> u64 {
        maps.iter().map(|m| m.bytes).sum()
    }

    /// "FORMAT WxHxLAYERS + ...", for tables.
    pub fn formats(maps: &[MapInfo]) -> String {
        maps.iter()
            .map(|m| format!("{} {}x{}x{}", m.format, m.size[0], m.size[1], m.layers))
            .collect::<Vec<_>>()
            .join(" + ")
    }
}

/// The kind of light a technique shadows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LightKind {
    Point,
    Directional,
    /// Ambient occlusion: judged against ray-traced AO, not a light's visibility.
    Ambient,
}

/// `--shadow-size` as a texture side, or the sentence saying the driver cannot make it.
/// `bytes_per_texel` is the whole map's: every layer, target, scratch copy and readback of
/// one texel, so the estimate is checked against the memory budget before anything is made.
pub fn shadow_map_side(gpu: &Gpu, size: u32, bytes_per_texel: u64, what: &str) -> anyhow::Result<i32> {
    let side = size as i32;
    if side > gpu.info.max_texture_size {
        anyhow::bail!("--shadow-size {side} exceeds this driver's GL_MAX_TEXTURE_SIZE ({})", gpu.info.max_texture_size);
    }
    crate::gl::reserve((size as u64).pow(2) * bytes_per_texel, &format!("--shadow-size {size}: {what}"))?;
    Ok(side)
}

/// Bytes of the f32 RGBA readback a debug picture takes of one texel.
pub const READBACK_BYTES: u64 = 16;

/// Bytes a readback of one texel of a `format` map holds at its peak: the f32 copy this
/// program keeps (RGBA at most) and one more texel in the map's own format, which the driver
/// holds while it copies out (measured, issue 42 B1: with the copy counted once, evsm's
/// 4096² run peaked one map above its estimate).
pub fn readback_bytes(format: u32) -> u64 {
    READBACK_BYTES + crate::gl::bytes_per_texel(format)
}

/// Everything a pass needs to draw this frame.
pub struct Frame<'a> {
    pub gpu: &'a Gpu,
    pub scene: &'a Scene,
    pub mesh: &'a MeshBuffers,
    pub view: &'a View,
}

/// What a technique is in the registry: its [`TechniqueInfo`]. Every [`TechniqueBuild`] has
/// it from its `INFO`, so a technique file does not say it twice.
pub trait Registered {
    fn info(&self) -> &'static TechniqueInfo;
}

impl<T: TechniqueBuild> Registered for T {
    fn info(&self) -> &'static TechniqueInfo {
        &T::INFO
    }
}

/// A technique with its GL objects, built from one typed parameter struct.
pub trait Technique: Registered {
    /// The light this technique shadows (the ground truth traces towards the same one).
    fn light(&self) -> Light;
    /// Renders the shadow (or AO) passes, recording each pass's time in `timings`.
    fn render_shadows(&mut self, frame: &Frame, timings: &mut Timings);
    /// Binds the main-pass program built for `outputs` with this technique's textures and
    /// uniforms; the shared main pass then sets the camera's uniforms and draws.
    fn bind_main(&self, frame: &Frame, outputs: Outputs) -> &Program;
    /// The fixed-function state of the main pass (a cube-map sampler wants seamless filtering).
    fn main_state(&self) -> RenderState {
        RenderState::SCENE
    }
    /// The slide's debug pictures (file name, image).
    fn debug_images(&self, frame: &Frame) -> anyhow::Result<Vec<(String, image::RgbaImage)>>;
    /// `params` and `light` (and what else the technique reports) for report.json.
    fn report(&self) -> serde_json::Value;
    /// The textures it keeps between frames: report.json's `shadow_maps`, the panel's memory.
    fn shadow_maps(&self) -> Vec<MapInfo>;
    /// A vertex stream of the technique's own for the main pass (baked AO's atlas
    /// coordinates), instead of the scene's.
    fn main_mesh(&self) -> Option<&MeshBuffers> {
        None
    }
    /// The AO radius, for techniques that compute ambient occlusion (their ground truth is
    /// ray-traced AO at this radius).
    fn ao_radius(&self) -> Option<f32> {
        None
    }
    /// The radius of the area light the technique assumes, in `--reference-soft`'s units
    /// (scene units for a point light, degrees for a directional one): its soft reference
    /// must trace the same light.
    fn light_extent(&self) -> Option<f32> {
        None
    }
    /// What the example measures of the frame it drew (`drawn`: the main pass's analysis
    /// outputs) beyond the runner's figures, for report.json's `measurements`; run once by
    /// the example after its frames. A measurement that cannot be made fails the example (it
    /// is part of what the example promises). Experiments across variants of a technique
    /// live with the claims of its lecture section (`app::claims`).
    fn measurements(&self, _frame: &Frame, _drawn: &MainPass) -> anyhow::Result<serde_json::Value> {
        Ok(serde_json::Value::Null)
    }
    /// A bare depth-only draw of the same geometry at the same size as the shadow pass: the
    /// floor that pass cannot beat, timed beside it.
    fn shadow_floor(&self) -> Option<(i32, Vec<glam::Mat4>)>;
    /// The depth format of that floor: the shadow map's own.
    fn shadow_floor_format(&self) -> u32 {
        glow::DEPTH_COMPONENT24
    }
}

/// The constructor side of a technique: its parameter struct feeds the CLI, the panel and
/// the report.
pub trait TechniqueBuild: Technique + Sized + 'static {
    type Params: clap::Args + clap::FromArgMatches + serde::Serialize + Clone + 'static;
    const INFO: TechniqueInfo;
    /// Whether the example's experiments and debug pictures build variants of this technique
    /// at the run's map size beside its own maps (the moment family's storage formats and
    /// encodings): a run then checks, before its first frame, that one more fits the memory
    /// budget (issue 42, B1).
    const VARIANTS_AT_MAP_SIZE: bool = false;
    /// The light this technique shadows by default in `scene`: the scene's own light of the
    /// technique's kind (AO techniques light their composite with the directional one).
    fn default_light(scene: &Scene) -> Light {
        default_light(Self::INFO.light, scene)
    }
    fn new(gpu: &Gpu, scene: &Scene, light: Light, params: Self::Params) -> anyhow::Result<Self>;
    /// The parameters a command line gives: clap's, then any default that depends on another
    /// flag (the bias technique's constant method takes B6's constant, not the slope
    /// method's units). Every command line is read through this.
    fn params_from(matches: &clap::ArgMatches) -> Result<Self::Params, clap::Error> {
        Self::Params::from_arg_matches(matches)
    }
    /// The flags that change nothing with these parameters and this light, each with why
    /// (issue 28, item 7): a run that gives one of them on the command line is refused.
    fn idle_flags(_params: &Self::Params, _light: &Light) -> Vec<IdleFlag> {
        Vec::new()
    }
}

/// A flag that would change nothing in a run: its clap id (the field's name) and why, in
/// words that end with the fix ("--filter is hardware; it sets grid PCF's N: add --filter grid").
pub type IdleFlag = (&'static str, String);

/// `ids`, each idle for the same reason `why`, when `idle` holds.
pub fn idle_when(idle: bool, ids: &[&'static str], why: impl Fn() -> String) -> Vec<IdleFlag> {
    if idle {
        ids.iter().map(|id| (*id, why())).collect()
    } else {
        Vec::new()
    }
}

/// The scene's own light of `kind` (AO techniques light their composite with the
/// directional one).
pub fn default_light(kind: LightKind, scene: &Scene) -> Light {
    match kind {
        LightKind::Point => Light::Point { position: scene.point_light },
        LightKind::Directional | LightKind::Ambient => Light::Directional { direction: scene.light_dir },
    }
}

/// How a registry entry builds its technique: the GPU, the scene, the light (or the scene's
/// default of the technique's kind) and the flags.
pub type BuildFn = fn(&Gpu, &Scene, Option<Light>, &[String]) -> anyhow::Result<Box<dyn Technique>>;

/// A registry entry: one technique with one set of flags (so each fit mode of a technique is
/// its own entry), and how to build it.
pub struct Entry {
    /// Unique in the registry: the technique's name, then `:` and the variant, if any.
    pub name: &'static str,
    pub info: &'static TechniqueInfo,
    /// The kind of light this entry shadows: its technique's, unless the technique takes
    /// either kind (PCSS) and the entry picks one.
    pub light: LightKind,
    /// The technique's own flags for this entry, as on its command line.
    pub args: &'static [&'static str],
    /// Builds the technique with `args` and then `extra` flags (later flags win), for the
    /// given light or the scene's default light of its kind.
    pub build: BuildFn,
    /// The technique's parameter flags as a clap command.
    pub flags: fn() -> clap::Command,
}

impl Entry {
    /// The long names of the technique's own flags.
    pub fn flag_names(&self) -> Vec<String> {
        (self.flags)().get_arguments().filter_map(|a| a.get_long().map(str::to_string)).collect()
    }

    /// Every flag's value this entry runs with, its own flags and then `extra` (defaults
    /// included), as `--flag value` text: what a label naming a variant's settings is held to.
    pub fn settings(&self, extra: &[&str]) -> anyhow::Result<Vec<String>> {
        let args = self.args.iter().chain(extra);
        let matches = (self.flags)().try_get_matches_from(args).map_err(|e| anyhow::anyhow!("{e}"))?;
        let mut out = Vec::new();
        for id in matches.ids() {
            let values = matches.get_raw(id.as_str()).into_iter().flatten();
            out.push(format!("--{id} {}", values.map(|v| v.to_string_lossy()).collect::<Vec<_>>().join(" ")));
        }
        Ok(out)
    }

    /// The `--flag value` pairs of `pairs` this technique takes: a run's `--shadow-size` goes
    /// to the entries with a map, not to the AO ones, which have no such flag.
    pub fn flags_it_takes(&self, pairs: &[String]) -> Vec<String> {
        let names = self.flag_names();
        pairs
            .chunks(2)
            .filter(|p| p[0].strip_prefix("--").is_some_and(|n| names.iter().any(|f| f == n)))
            .flatten()
            .cloned()
            .collect()
    }

    /// Builds this entry with its own flags followed by `extra`.
    pub fn build(
        &self,
        gpu: &Gpu,
        scene: &Scene,
        light: Option<Light>,
        extra: &[String],
    ) -> anyhow::Result<Box<dyn Technique>> {
        let mut args: Vec<String> = self.args.iter().map(|a| a.to_string()).collect();
        args.extend_from_slice(extra);
        let light = light.or_else(|| (self.light != self.info.light).then(|| default_light(self.light, scene)));
        (self.build)(gpu, scene, light, &args)
    }
}

fn build_with<T: TechniqueBuild>(
    gpu: &Gpu,
    scene: &Scene,
    light: Option<Light>,
    args: &[String],
) -> anyhow::Result<Box<dyn Technique>> {
    let matches = params_command::<T>()
        .try_get_matches_from(args)
        .map_err(|e| anyhow::anyhow!("{}", e.to_string().lines().next().unwrap_or("bad flags")))?;
    let params = T::params_from(&matches)?;
    Ok(Box::new(T::new(gpu, scene, light.unwrap_or_else(|| T::default_light(scene)), params)?))
}

/// The command of `T`'s own flags (no binary name, no shared flags), each ranged one with its
/// range in its help: what builds a variant from flags, and what the panel is made from.
pub fn params_command<T: TechniqueBuild>() -> clap::Command {
    // Later flags win (an entry's own, then the extra ones: `bias:constant --bias-constant 16`).
    crate::params::with_ranges(T::Params::augment_args(
        clap::Command::new(T::INFO.name).no_binary_name(true).args_override_self(true),
    ))
}

macro_rules! entry {
    ($name:literal, $t:ty, [$($arg:literal),*]) => {
        entry!($name, $t, [$($arg),*], <$t as TechniqueBuild>::INFO.light)
    };
    ($name:literal, $t:ty, [$($arg:literal),*], $light:expr) => {
        Entry { name: $name, info: &<$t as TechniqueBuild>::INFO, light: $light, args: &[$($arg),*], build: build_with::<$t>, flags: params_command::<$t> }
    };
}

/// Every technique and variant, in lecture order.
pub static REGISTRY: &[Entry] = &[
    entry!("point_shadows", point_shadows::PointShadows, []),
    entry!("directional_shadows:scene", directional_shadows::DirectionalShadows, ["--fit", "scene", "--axes", "any"]),
    entry!(
        "directional_shadows:visible",
        directional_shadows::DirectionalShadows,
        ["--fit", "visible", "--axes", "any"]
    ),
    entry!(
        "directional_shadows:visible+tight",
        directional_shadows::DirectionalShadows,
        ["--fit", "visible", "--axes", "tight"]
    ),
    entry!(
        "directional_shadows:snap",
        directional_shadows::DirectionalShadows,
        ["--fit", "visible", "--axes", "any", "--snap"]
    ),
    // At bias::CONSTANT_UNITS, the constant method's own default.
    entry!("bias:constant", bias::Bias, ["--method", "constant"]),
    entry!("bias:slope", bias::Bias, ["--method", "slope"]),
    entry!("bias:normal-offset", bias::Bias, ["--method", "normal-offset"]),
    entry!("bias:receiver-plane", bias::Bias, ["--method", "receiver-plane"]),
    entry!("bias:adaptive", bias::Bias, ["--method", "adaptive"]),
    entry!("pcf:nearest", pcf::Pcf, ["--filter", "nearest"]),
    entry!("pcf:linear-depth", pcf::Pcf, ["--filter", "linear-depth"]),
    entry!("pcf:hardware", pcf::Pcf, ["--filter", "hardware"]),
    entry!("pcf:grid", pcf::Pcf, ["--filter", "grid"]),
    entry!("esm", esm::Esm, []),
    entry!("esm:log-space", esm::Esm, ["--log-space"]),
    entry!("esm:mipmaps", esm::Esm, ["--mipmaps"]),
    entry!("vsm", vsm::Vsm, []),
    entry!("vsm:bleed-reduction", vsm::Vsm, ["--bleed-reduction", "0.3"]),
    entry!("vsm:mipmaps", vsm::Vsm, ["--mipmaps"]),
    entry!("evsm", evsm::Evsm, []),
    entry!("evsm:2", evsm::Evsm, ["--components", "2"]),
    entry!("msm", msm::Msm, []),
    entry!("msm:quantize", msm::Msm, ["--quantize"]),
    entry!("pcss", pcss::Pcss, []),
    entry!("pcss:point", pcss::Pcss, [], LightKind::Point),
    entry!("convolution_shadows", convolution_shadows::ConvolutionShadows, []),
    entry!("convolution_shadows:m8", convolution_shadows::ConvolutionShadows, ["--terms", "8"]),
    entry!("convolution_shadows:mipmaps", convolution_shadows::ConvolutionShadows, ["--mipmaps"]),
    entry!("psm:uniform", psm::Psm, ["--variant", "uniform"]),
    entry!("psm:psm", psm::Psm, ["--variant", "psm"]),
    entry!("psm:lispsm", psm::Psm, ["--variant", "lispsm"]),
    entry!("cascaded_shadows", cascaded_shadows::CascadedShadows, []),
    entry!("cascaded_shadows:tight", cascaded_shadows::CascadedShadows, ["--fit", "tight"]),
    entry!("cascaded_shadows:vsm", cascaded_shadows::CascadedShadows, ["--filter", "vsm"]),
    entry!(
        "cascaded_shadows:sdsm",
        cascaded_shadows::CascadedShadows,
        ["--split-range", "depth", "--partition", "tight"]
    ),
    entry!("ao_bake", ao_bake::AoBake, []),
    entry!("ssao:hemisphere", ssao::Ssao, ["--variant", "hemisphere"]),
    entry!("ssao:crytek", ssao::Ssao, ["--variant", "crytek"]),
    entry!("gtao", gtao::Gtao, []),
];

/// The entries of a comma-separated list of names (`--techniques`), or every entry.
pub fn entries_named(list: Option<&str>) -> anyhow::Result<Vec<&'static Entry>> {
    let Some(list) = list else { return Ok(REGISTRY.iter().collect()) };
    list.split(',')
        .map(|n| {
            entry(n.trim()).ok_or_else(|| {
                let names: Vec<_> = REGISTRY.iter().map(|e| e.name).collect();
                // Escaped, so that a name with a line break stays one sentence on one line.
                anyhow::anyhow!(
                    "unknown technique '{}': the registry has {}",
                    n.trim().escape_debug(),
                    names.join(", ")
                )
            })
        })
        .collect()
}

/// The registry entry called `name`.
pub fn entry(name: &str) -> Option<&'static Entry> {
    REGISTRY.iter().find(|e| e.name == name)
}

/// A parameter struct with every field at its default (as if no flag were given).
pub fn default_params<P: Args + FromArgMatches>() -> P {
    let cmd = P::augment_args(clap::Command::new("defaults"));
    P::from_arg_matches(&cmd.get_matches_from(["defaults"])).expect("every parameter has a default")
}
