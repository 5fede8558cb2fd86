//! The headless runner every example shares. `main::<T>()` is an example's whole `main`.

use anyhow::Context as _;
use std::ffi::OsString;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, FromArgMatches};

use crate::gl::Gpu;
use crate::techniques::{Technique, TechniqueBuild};

use super::claims::example_measurements;
use super::cli::{choose_light, exit_with, load_scene, parse};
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
    let params = T::Params::from_arg_matches(&matches)?;
    let name = T::INFO.name;
    let out = common.out.clone().unwrap_or_else(|| PathBuf::from("out").join(name));

    // A flag that would do nothing in this run is refused (issue 28, item 7).
    let given = |id: &str| matches.value_source(id) == Some(clap::parser::ValueSource::CommandLine);
    let ambient = T::INFO.light == crate::techniques::LightKind::Ambient;
    if given("reference_samples") && common.reference_soft.is_none() && !(ambient && common.reference) {
        anyhow::bail!("--reference-samples sets the rays per pixel of a soft reference (--reference-soft) or of an AO technique's --reference; this run traces neither, so it would change nothing");
    }

    // The scene first: a bad model is reported before any GL is touched.
    let scene = load_scene(&common)?;
    let light = choose_light::<T>(&common, &scene);
    if common.window {
        return super::viewer::run::<T>(common, matches, scene, light, out);
    }
    let gpu = Gpu::headless(common.backend, common.device)?;
    let params_for_build = params.clone();
    let mut renderer = Renderer::new(gpu, scene, common.size, move |gpu, scene| {
        Ok(Box::new(T::new(gpu, scene, light, params_for_build)?) as Box<dyn Technique>)
    })?;
    if let Some(model) = common.reference_model() {
        renderer.check_reference_model(model)?;
    }
    renderer.ao_samples = common.reference_samples;
    renderer.set_path(common.path, common.frames)?;
    for _ in 0..common.frames {
        renderer.render_frame();
    }
    let measurements = example_measurements::<T>(&renderer, &params).context("the measurements")?;
    let count = write_outputs::<T>(&renderer, &common, &matches, &out, measurements)?;
    println!("{name}: wrote {count} files to {}", out.display());
    Ok(ExitCode::SUCCESS)
}
