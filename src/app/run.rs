//! The headless runner every example shares. `main::<T>()` is an example's whole `main`.

use anyhow::Context as _;
use std::ffi::OsString;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, FromArgMatches};

use crate::gl::Gpu;
use crate::techniques::{idle_when, Technique, TechniqueBuild};

use super::claims::example_measurements;
use super::cli::{check_reference_soft, choose_light, common_idle, exit_with, load_scene, parse, refuse_idle};
use super::output::write_outputs;
use super::renderer::Renderer;
use super::CommonArgs;

/// An example's `main`: runs technique `T` with the process's arguments; on any error prints
/// one sentence and exits non-zero.
pub fn main<T: TechniqueBuild>() -> ExitCode {
    exit_with(run::<T>)
}

/// The example's command line: the shared flags and the technique's own parameter struct.
pub fn command<T: TechniqueBuild>() -> clap::Command {
    let info = &T::INFO;
    let cmd =
        crate::params::with_ranges(T::Params::augment_args(CommonArgs::augment_args(clap::Command::new(info.name))));
    // After the flattened structs: each sets its own doc comment as the command's about.
    cmd.about(format!("{}: {} (slides {})", info.name, info.summary, info.slides.join(", ")))
        .after_help("Writes NAME.png, visibility.png (white = lit), debug images and report.json into --out.")
}

/// Parses `args`, renders, writes the outputs. Help and flag errors exit through clap
/// (code 0 and 2); everything else comes back as an error sentence.
pub fn run<T: TechniqueBuild>(args: Vec<OsString>) -> anyhow::Result<ExitCode> {
    let matches = match parse(command::<T>(), args) {
        Ok(m) => m,
        Err(code) => return Ok(code),
    };
    let common = CommonArgs::from_arg_matches(&matches)?;
    let params = T::params_from(&matches)?;
    let name = T::INFO.name;
    let out = common.out.clone().unwrap_or_else(|| PathBuf::from("out").join(name));

    // The scene first: a bad model is reported before any GL is touched.
    let scene = load_scene(&common)?;
    let light = choose_light::<T>(&common, &scene);

    // A flag that would do nothing in this run is refused (issue 28, item 7).
    let ambient = T::INFO.light == crate::techniques::LightKind::Ambient;
    let mut idle = common_idle(&common, &scene);
    idle.extend(idle_when(common.reference_soft.is_none() && !(ambient && common.reference), &["reference_samples"], || {
        "it sets the rays per pixel of a soft reference (--reference-soft) or of an AO technique's --reference, and this run traces neither".to_string()
    }));
    idle.extend(idle_when(ambient, &["reference_soft"], || {
        "an AO technique's reference is ray-traced ambient occlusion at its --radius, not an area light's shadow; use --reference".to_string()
    }));
    idle.extend(idle_when(common.light_pos.is_some(), &["light_dir"], || {
        "--light-pos already places this run's one light (a point light); give one of them".to_string()
    }));
    idle.extend(idle_when(common.window, &["timing"], || {
        "the viewer's panel times each pass; --timing is for a headless run's report".to_string()
    }));
    idle.extend(T::idle_flags(&params, &light));
    idle.extend(fit_idle_flags(&command::<T>(), &matches));
    refuse_idle(&command::<T>(), &matches, &idle)?;
    check_reference_soft(&common, &light, &scene)?;
    if common.window {
        return super::viewer::run::<T>(common, matches, scene, light, out);
    }
    let gpu = Gpu::headless(common.backend, common.device.map(|d| d as usize))?;
    let params_for_build = params.clone();
    let mut renderer = Renderer::new(gpu, scene, common.size, move |gpu, scene| {
        Ok(Box::new(T::new(gpu, scene, light, params_for_build)?) as Box<dyn Technique>)
    })?;
    if let Some(model) = common.reference_model() {
        renderer.check_reference_model(model)?;
    }
    if T::VARIANTS_AT_MAP_SIZE {
        reserve_for_a_variant(name)?;
    }
    say_how_long_the_maps_take(&renderer);
    // Held from the first frame to the last file: what the run writes is all its own.
    let _lock = crate::report::OutLock::take(&out)?;
    // Before anything is written (bias --sweep writes its plot before the frame's outputs).
    super::output::remove_stale_report(&out)?;
    renderer.ao_samples = common.reference_samples;
    renderer.whole_frame = common.timing == super::cli::Timing::Frame;
    renderer.set_path(common.path, common.frames)?;
    for _ in 0..common.frames {
        renderer.render_frame();
    }
    let measurements = example_measurements::<T>(&renderer, &params, &out).context("the measurements")?;
    let count = write_outputs::<T>(&renderer, &common, &matches, &out, measurements)?;
    println!("{name}: wrote {count} files to {}", out.display());
    Ok(ExitCode::SUCCESS)
}

/// The directional fit's idle flags (`--snap`, `--shadow-distance` with `--fit scene`) for
/// every technique whose parameters flatten [`FitParams`] (directional_shadows, pcf, bias,
/// pcss, the moment family): one rule for all of them, read from the command line itself.
fn fit_idle_flags(command: &clap::Command, matches: &clap::ArgMatches) -> Vec<crate::techniques::IdleFlag> {
    use clap::FromArgMatches as _;
    let has = |id: &str| command.get_arguments().any(|a| a.get_id() == id);
    if !(has("snap") && has("axes")) {
        return Vec::new();
    }
    crate::techniques::directional_shadows::FitParams::from_arg_matches(matches)
        .map(|f| f.idle_flags())
        .unwrap_or_default()
}

/// Issue 42, B1: the moment family's experiments and debug pictures build variants of its
/// technique at the run's map size, one at a time beside its own maps (esm's blur comparison
/// and E4's precision pair, the storage formats of V8 and B2). Counting one more of
/// what the technique reserved now refuses a run past the budget before its first frame: esm
/// at 16384² was refused by its first variant after 266 s of drawing.
fn reserve_for_a_variant(name: &str) -> anyhow::Result<()> {
    let what = format!("a second {name} of this map size, which the example's experiments build beside the first,");
    crate::gl::reserve(crate::gl::reserved(), &what)
}

/// Seconds a run took per texel of the maps it holds, on one core: esm's whole run with a 4096²
/// map (its debug pictures' variants included) took 16.6 s on 2 cores, 2026-12-22
/// (`esm --shadow-size 4096 --size 64x64`; 2048²: 4.0 s, the same per texel).
const SECONDS_PER_MAP_TEXEL_CORE: f64 = 16.6 * 2.0 / (4096.0 * 4096.0);

/// Issue 42, H1: a run whose maps are large says about how long it will take before it starts
/// (`esm --shadow-size 16384` ran for minutes without a word): the maps' texels at the pace
/// measured here, when that is more than half a minute.
fn say_how_long_the_maps_take(renderer: &super::renderer::Renderer) {
    let maps = renderer.technique.shadow_maps();
    let texels: u64 = maps.iter().map(|m| m.size[0] as u64 * m.size[1] as u64 * m.layers.max(1) as u64).sum();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get()) as f64;
    let seconds = texels as f64 * SECONDS_PER_MAP_TEXEL_CORE / cores;
    if seconds > 30.0 {
        eprintln!(
            "note: this run's maps hold {:.0} M texels; on {cores} cores at the pace measured here that is about {seconds:.0} s (esm with a 4096² map: 16.6 s on 2 cores)",
            texels as f64 / 1e6
        );
    }
}
