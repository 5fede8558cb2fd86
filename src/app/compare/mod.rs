//! The comparison program: every registered technique on the same scene, view and light,
//! each with its entry's defaults, scored against the ray-traced ground truth. Writes
//! `grid.png` (see `pictures`: each tile's error painted, beside the region where the
//! techniques disagree most, magnified), `report.md` (the best entry per question at equal
//! memory, see `summary`, then one table per light kind, sorted by error), `report.json` and
//! `pareto.png` (error against frame time). A technique that fails is reported with its
//! error; the others go on.
//!
//! The soft-shadow section scores PCSS and the filtered techniques again, from the same
//! frame, against the ray-traced shadow of an area light (a cone of `--soft-angle` degrees
//! around the directional light): soft edges a hard reference counts as error are what this
//! reference asks for. `soft_grid.png` shows them beside that reference.
//!
//! `--tune` then asks whether a technique is worse or just badly tuned: each entry's principal
//! parameters searched against the same truths (see `tune`), each table a tuned row beside the
//! default one, the Pareto plot each technique's two points joined.

mod knob;
mod pictures;
mod summary;
pub mod tune;

use tune::{tune_rows, tuning_table, Tuned};

use std::ffi::OsString;
use std::path::PathBuf;
use std::process::ExitCode;
use std::rc::Rc;

use anyhow::Context as _;
use clap::{parser::ValueSource, Args, FromArgMatches};
use image::RgbaImage;
use serde_json::json;

use crate::gl::Gpu;
use crate::reference::{AoMetrics, LightModel, VisibilityMetrics};
use crate::report::plot::{scatter_panels_png, Point};
use crate::report::{save_png, write_atomic};
use crate::scene::{Light, Scene};
use crate::techniques::{entries_named, idle_when, LightKind, MapInfo};

use super::cli::{check_reference_soft, common_idle, exit_with, light_for, load_scene, parse, refuse_idle, sentence};
use super::output::{remove_stale_report, write_json};
use super::renderer::{Renderer, FACING};
use super::CommonArgs;
use crate::techniques::depth_map::SHADOW_SIZE;

#[derive(clap::Args, Clone, Debug)]
pub struct CompareArgs {
    /// Shadow-map size for every technique that has one (default: each technique's own)
    #[arg(long, value_parser = SHADOW_SIZE, add = SHADOW_SIZE)]
    pub shadow_size: Option<u32>,
    /// Only these registry entries, comma-separated (e.g. point_shadows,directional_shadows:visible)
    #[arg(long)]
    pub techniques: Option<String>,
    /// Only the techniques for this kind of light
    #[arg(long, value_enum)]
    pub light: Option<LightKind>,
    /// The soft-shadow section's light: a cone of this angular radius, in degrees, around the directional light (PCSS gets the same light); with --reference-soft, that radius
    #[arg(long, default_value_t = 2.0, value_parser = crate::techniques::pcss::LIGHT_ANGLE, add = crate::techniques::pcss::LIGHT_ANGLE, allow_negative_numbers = true)]
    pub soft_angle: f32,
    /// Leave out the soft-shadow section
    #[arg(long)]
    pub no_soft: bool,
    /// A staged comparison where the techniques differ, each tile beside a magnified crop with the error marked: acne, contact, bleeding, aliasing, large, soft, ao, or all; default is the whole registry on the scene and view given
    #[arg(long, default_value = "default")]
    pub scenario: String,
    /// Also search each technique's principal parameters against the ray-traced truth at half the view's size, and render its best setting at full size: a tuned row beside each default row
    #[arg(long)]
    pub tune: bool,
    /// --tune's time for the searches, shared among the techniques (a search that ends early leaves its time to the next)
    #[arg(long, default_value_t = 90.0, value_parser = TUNE_BUDGET, add = TUNE_BUDGET)]
    pub tune_budget: f32,
}

const TUNE_BUDGET: crate::params::Ranged<f32> = crate::params::Ranged::above(0.0, 86400.0, 1.0, "seconds");

/// The entries the soft-shadow section scores: PCSS and the techniques that filter a
/// directional light's shadow into a penumbra of fixed width.
pub const SOFT_ENTRIES: &[&str] =
    &["pcss", "pcf:hardware", "pcf:grid", "esm", "vsm", "evsm", "msm", "convolution_shadows"];

/// Frames timed per technique when `--frames` is not given.
const DEFAULT_FRAMES_TEXT: &str = "5";

/// What one technique measured.
struct Measured {
    lit: RgbaImage,
    /// The frame's shadow factor (AO for AO techniques) per pixel, and the scored receivers.
    visibility: Vec<f32>,
    mask: Vec<bool>,
    reference: Vec<f32>,
    metrics: VisibilityMetrics,
    ao: Option<AoMetrics>,
    formats: String,
    bytes: u64,
    timing: serde_json::Value,
    timed_passes: serde_json::Value,
    shadow_ms: f64,
    prefilter_ms: Option<f64>,
    main_ms: f64,
    frame_ms: f64,
    gl_errors: Vec<String>,
    /// Against the soft reference, for the soft section's entries.
    soft: Option<Soft>,
}

/// One technique's frame against the soft reference.
struct Soft {
    reference: Vec<f32>,
    metrics: VisibilityMetrics,
}

struct Row {
    name: &'static str,
    slides: String,
    light: LightKind,
    /// The flags every frame of this entry carries (`--shadow-size`, PCSS's light).
    flags: Vec<String>,
    result: Result<Measured, String>,
    /// `--tune`: the entry searched for its own goal (hard or AO), and for the soft section's.
    tuned: Option<Tuned>,
    soft_tuned: Option<Tuned>,
}

pub fn main() -> ExitCode {
    exit_with(run)
}

pub fn command() -> clap::Command {
    crate::params::negative_values_reach_the_checks(CompareArgs::augment_args(CommonArgs::augment_args(
        clap::Command::new("compare"),
    )))
    // Its own default, said where the user reads it (`--help` said 1, report.frames 5).
    .mut_arg("frames", |a| {
        a.default_value(DEFAULT_FRAMES_TEXT).help(
            "Frames timed per technique, each pass's time the median over them (a --scenario renders 1 unless given)",
        )
    })
    .about(
        "compare: every registered technique on one scene, view and light, scored against the ray-traced ground truth",
    )
    .after_help("Writes grid.png, report.md, report.json and pareto.png into --out (default out/compare).")
}

pub fn run(args: Vec<OsString>) -> anyhow::Result<ExitCode> {
    let matches = match parse(command(), args) {
        Ok(m) => m,
        Err(code) => return Ok(code),
    };
    let common = CommonArgs::from_arg_matches(&matches)?;
    let args = CompareArgs::from_arg_matches(&matches)?;
    let frames = common.frames;
    let out = common.out.clone().unwrap_or_else(|| PathBuf::from("out").join("compare"));

    // A flag that would do nothing in this run is refused (issue 28, item 7).
    let staged = args.scenario != "default";
    let mut idle = idle_when(staged, &super::scenarios::STAGED_FLAGS.split_whitespace().collect::<Vec<_>>(), || {
        format!(
            "--scenario {} stages its own scene, view, light and techniques; leave it out to compare on yours",
            args.scenario
        )
    });
    idle.extend(idle_when(!staged && args.no_soft, &["soft_angle", "reference_samples"], || {
        "it shapes the soft-shadow section's light and --no-soft leaves that section out".to_string()
    }));
    idle.extend(idle_when(!staged && common.reference_soft.is_some(), &["soft_angle"], || {
        "--reference-soft already sets the soft light's radius; give one of them".to_string()
    }));
    idle.extend(idle_when(!staged && !args.tune, &["tune_budget"], || {
        "it is --tune's time for the searches; add --tune".to_string()
    }));
    // Issue 42, S8: compare always traces the truth, from one view, and paints no panel.
    idle.extend(idle_when(!staged, &["reference", "path", "ui"], || {
        "compare scores every entry against the ray-traced truth it always traces, from the one view, in its own grid"
            .to_string()
    }));
    idle.extend(idle_when(!staged && args.light == Some(LightKind::Point), &["light_dir"], || {
        "--light point compares the point-light entries alone; --light-dir is for directional ones".to_string()
    }));
    idle.extend(idle_when(!staged && args.light == Some(LightKind::Directional), &["light_pos"], || {
        "--light directional compares the directional entries alone; --light-pos is for point ones".to_string()
    }));
    idle.extend(idle_when(!staged && common.window, &["tune", "tune_budget"], || {
        "the viewer compares the techniques at their defaults; leave out --window to tune them".to_string()
    }));
    staged.then(|| super::scenarios::check_size(common.size)).transpose()?;
    refuse_idle(&command(), &matches, &idle)?;

    if staged {
        if args.scenario != "all" {
            super::scenarios::scenario(&args.scenario)?;
        }
        let _lock = crate::report::OutLock::take(&out)?;
        let gpu = Rc::new(Gpu::headless(common.backend, common.device.map(|d| d as usize))?);
        let frames = if matches.value_source("frames") == Some(ValueSource::DefaultValue) { 1 } else { common.frames };
        super::scenarios::run_named(&gpu, &args.scenario, common.size, frames, &out)?;
        return Ok(ExitCode::SUCCESS);
    }
    let entries = entries_named(args.techniques.as_deref())?;
    let entries: Vec<_> = entries.into_iter().filter(|e| args.light.is_none_or(|l| e.light == l)).collect();
    if entries.is_empty() {
        anyhow::bail!("no registered technique matches --techniques and --light");
    }
    let scene = load_scene(&common)?;
    refuse_idle(&command(), &matches, &common_idle(&common, &scene))?;
    // The soft section's light is the directional one.
    check_reference_soft(&common, &Light::Directional { direction: scene.light_dir }, &scene)?;
    let extra: Vec<String> =
        args.shadow_size.map(|n| vec!["--shadow-size".to_string(), n.to_string()]).unwrap_or_default();
    if common.window {
        let frames = (matches.value_source("frames") != Some(ValueSource::DefaultValue)).then_some(common.frames);
        return super::viewer::run_compare(common, frames, scene, entries, extra, out);
    }
    let _lock = crate::report::OutLock::take(&out)?;
    let gpu = Rc::new(Gpu::headless(common.backend, common.device.map(|d| d as usize))?);
    let model = common.reference_model().unwrap_or(LightModel::Hard);
    let soft_model = LightModel::Soft {
        radius: common.reference_soft.unwrap_or(args.soft_angle),
        samples: common.reference_samples,
    };

    warm_up(&gpu, &scene, &common, entries[0], &entries[0].flags_it_takes(&extra), WARM_UP);
    let bar = crate::report::progress(entries.len() as u64, "compare", "compare [{bar:30}] {pos}/{len} {msg}");
    let mut rows = Vec::new();
    for entry in entries {
        bar.set_message(entry.name);
        let light = light_for(entry.light, &common);
        let soft = (!args.no_soft && SOFT_ENTRIES.contains(&entry.name)).then_some(soft_model);
        let mut flags = entry.flags_it_takes(&extra);
        flags.extend(light_size_flags(&entry.flag_names(), entry.light, model, soft_model));
        let result =
            measure(&gpu, &scene, &common, frames, model, soft, |gpu, scene| entry.build(gpu, scene, light, &flags))
                .map_err(|e| sentence(&e));
        rows.push(Row {
            name: entry.name,
            slides: entry.info.slides.join(" "),
            light: entry.light,
            flags,
            result,
            tuned: None,
            soft_tuned: None,
        });
        bar.inc(1);
    }
    bar.finish_and_clear();
    let failed: Vec<String> =
        rows.iter().filter_map(|r| r.result.as_ref().err().map(|e| format!("{} ({e})", r.name))).collect();
    if failed.len() == rows.len() {
        anyhow::bail!("every entry failed, nothing to compare: {}", failed.join("; "));
    }
    let tuning =
        args.tune.then(|| tune_rows(&gpu, &scene, &common, frames, model, soft_model, args.tune_budget, &mut rows));
    let tuning = tuning.transpose()?;

    std::fs::create_dir_all(&out).with_context(|| format!("cannot create the output directory {}", out.display()))?;
    remove_stale_report(&out)?;
    let (w, h) = common.size;
    save_png(&out.join("grid.png"), &pictures::grid_image(&rows, w, h))?;
    let soft_grid = pictures::soft_grid_image(&rows, soft_model, w, h);
    if let Some(img) = &soft_grid {
        save_png(&out.join("soft_grid.png"), img)?;
    }
    let soft_model = soft_grid.is_some().then_some(soft_model);
    let outcome = Outcome { rows: &rows, scene: &scene, common: &common, model, soft: soft_model, gpu: &gpu };
    write_atomic(&out.join("report.md"), markdown(&outcome, args.tune).as_bytes())?;
    let points = |kind: LightKind| -> Vec<Point> {
        rows.iter()
            .filter(|r| r.light == kind)
            .filter_map(|r| {
                let m = r.result.as_ref().ok()?;
                let family = r.name.split(':').next().unwrap_or(r.name).to_string();
                let label = r.name.to_string();
                // Tuned: the point is the tuned frame's, moved from the defaults' point.
                Some(match r.tuned.as_ref().and_then(Tuned::measured) {
                    Some(t) => Point {
                        label,
                        x: t.frame_ms,
                        y: t.metrics.mismatch_pct,
                        from: Some((m.frame_ms, m.metrics.mismatch_pct)),
                        family,
                    },
                    None => Point { label, x: m.frame_ms, y: m.metrics.mismatch_pct, from: None, family },
                })
            })
            .collect()
    };
    // One panel a light: a point light's cube and a directional light's map are not one race.
    let panels: Vec<(String, Vec<Point>)> = [LightKind::Point, LightKind::Directional]
        .into_iter()
        .map(|k| (format!("{k:?} light: error against frame time"), points(k)))
        .filter(|(_, p)| !p.is_empty())
        .collect();
    let panels: Vec<(String, &[Point])> = panels.iter().map(|(t, p)| (t.clone(), p.as_slice())).collect();
    scatter_panels_png(
        &out.join("pareto.png"),
        "frame time (ms, CPU with glFinish)",
        "mismatch against ground truth (%)",
        &panels,
    )
    .context("cannot draw pareto.png")?;
    // Last, so that its presence means the run finished.
    let mut report = json_report(&outcome, frames);
    report["tune"] = tuning.unwrap_or(serde_json::Value::Null);
    write_json(&out.join("report.json"), &report)?;

    for r in &rows {
        match &r.result {
            Ok(m) if m.ao.is_some() => println!("{:<36} {:>8.2} ms  AO MAE {:>6.4}", r.name, m.frame_ms, m.error()),
            Ok(m) => println!("{:<36} {:>8.2} ms  mismatch {:>6.3}%", r.name, m.frame_ms, m.metrics.mismatch_pct),
            Err(e) => println!("{:<36} failed: {e}", r.name),
        }
    }
    let soft_file = if soft_model.is_some() { ", soft_grid.png" } else { "" };
    println!("compare: wrote grid.png{soft_file}, report.md, report.json, pareto.png to {}", out.display());
    if !failed.is_empty() {
        anyhow::bail!("{} of {} entries failed (their rows say why): {}", failed.len(), rows.len(), failed.join("; "));
    }
    Ok(ExitCode::SUCCESS)
}

/// PCSS's light flag, so that it shadows the light its reference traces: a directional
/// entry the soft section's cone (or `model`'s, if that is soft), a point entry `model`'s disk
/// if soft.
fn light_size_flags(flags: &[String], kind: LightKind, model: LightModel, soft: LightModel) -> Vec<String> {
    let radius = |m: LightModel| match m {
        LightModel::Soft { radius, .. } => Some(radius),
        LightModel::Hard => None,
    };
    let (flag, radius) = match kind {
        LightKind::Directional => ("light-angle", radius(model).or(radius(soft))),
        _ => ("light-size", radius(model)),
    };
    match radius {
        Some(r) if flags.iter().any(|f| f == flag) => vec![format!("--{flag}"), r.to_string()],
        _ => Vec::new(),
    }
}

/// How long the first entry renders, untimed, before anything is timed. The first frames of a
/// process run slower on llvmpipe (its threads and their memory warming up): measured here, the
/// first entry's median over 15 frames was 34.4 ms and the same entry's again later 18.2 ms;
/// the second entry was already at its later time (20.3, 19.5). compare --tune's tuned rows,
/// timed late in the run, came out 10–40 % faster than their default rows for settings that
/// change no work (a bias) until this warm-up.
const WARM_UP: std::time::Duration = std::time::Duration::from_millis(1500);

/// Renders `entry` with the run's `flags` untimed for `time` (at least one frame); a failure is
/// left to its own row.
fn warm_up(
    gpu: &Rc<Gpu>,
    scene: &Scene,
    common: &CommonArgs,
    entry: &crate::techniques::Entry,
    flags: &[String],
    time: std::time::Duration,
) {
    let light = light_for(entry.light, common);
    let Ok(mut r) = Renderer::new(gpu.clone(), scene.clone(), common.size, |g, s| entry.build(g, s, light, flags))
    else {
        return;
    };
    let start = std::time::Instant::now();
    while start.elapsed() < time {
        r.render_frame_with(false);
    }
}

fn measure(
    gpu: &Rc<Gpu>,
    scene: &Scene,
    common: &CommonArgs,
    frames: u32,
    model: LightModel,
    soft: Option<LightModel>,
    build: impl FnOnce(&Gpu, &Scene) -> anyhow::Result<Box<dyn crate::techniques::Technique>>,
) -> anyhow::Result<Measured> {
    let errors_before = gpu.errors().len();
    let mut r = Renderer::new(gpu.clone(), scene.clone(), common.size, build)?;
    r.whole_frame = common.timing == super::cli::Timing::Frame;
    for i in 0..frames {
        r.render_frame_with(i + 1 == frames);
    }
    let reference = r.reference(model)?;
    let soft = soft.map(|m| r.reference(m).map(|s| Soft { reference: s.reference, metrics: s.metrics })).transpose()?;
    let maps = r.technique.shadow_maps();
    let (formats, bytes) = (MapInfo::formats(&maps), MapInfo::total_bytes(&maps));
    let median = |pass: &str| r.timings.stats(pass).map(|s| s.median);
    let gl_errors = r.gpu.errors().iter().skip(errors_before).map(|e| e.message.clone()).collect();
    Ok(Measured {
        lit: r.main_pass.lit(),
        visibility: r.main_pass.visibility(),
        mask: reference.scored,
        metrics: reference.metrics,
        ao: reference.ao,
        reference: reference.reference,
        formats,
        bytes,
        timing: r.timings.to_json(),
        timed_passes: r.timed_passes(),
        shadow_ms: median("shadow").unwrap_or(0.0),
        prefilter_ms: median("prefilter"),
        main_ms: median("main").unwrap_or(0.0),
        frame_ms: median("frame").unwrap_or(0.0),
        gl_errors,
        soft,
    })
}

fn megabytes(bytes: u64) -> String {
    format!("{:.1} MB", bytes as f64 / (1024.0 * 1024.0))
}

fn light_kinds(rows: &[Row]) -> Vec<LightKind> {
    let mut kinds: Vec<LightKind> = Vec::new();
    for r in rows {
        if !kinds.contains(&r.light) {
            kinds.push(r.light);
        }
    }
    kinds
}

/// The rows scored against the soft reference, with what they measured.
fn soft_rows(rows: &[Row]) -> Vec<(&Row, &Measured, &Soft)> {
    rows.iter().filter_map(|r| r.result.as_ref().ok().and_then(|m| m.soft.as_ref().map(|s| (r, m, s)))).collect()
}

impl Measured {
    /// The error the tables sort by: mismatch % for shadows, AO MAE for ambient occlusion.
    fn error(&self) -> f64 {
        self.ao.map(|a| a.mae).unwrap_or(self.metrics.mismatch_pct)
    }
}

fn sorted(rows: &[Row], kind: LightKind) -> Vec<&Row> {
    let mut v: Vec<&Row> = rows.iter().filter(|r| r.light == kind).collect();
    let key = |r: &Row| r.result.as_ref().map(Measured::error).unwrap_or(f64::INFINITY);
    v.sort_by(|a, b| key(a).total_cmp(&key(b)));
    v
}

/// What both reports are written from: the rows, and the run they were measured in.
struct Outcome<'a> {
    rows: &'a [Row],
    scene: &'a Scene,
    common: &'a CommonArgs,
    model: LightModel,
    soft: Option<LightModel>,
    gpu: &'a Gpu,
}

fn markdown(run: &Outcome, tuning: bool) -> String {
    let Outcome { rows, scene, common, model, soft, gpu } = *run;
    let mut md = format!(
        "# shadowlab comparison\n\nScene `{}` ({} triangles), {}x{}, {} on {} ({}). Ground truth: {:?}, one ray per pixel from the very pixels each technique shaded; mismatch, false and missing shadow count the receivers whose shading depends on visibility (N·L > {}: not faces edge-on to the light or turned away from it). Times are medians of CPU time with glFinish around each pass.\n",
        scene.name, scene.triangle_count(), common.size.0, common.size.1, gpu.info.version, gpu.info.renderer, common.backend, model, FACING
    ) + &summary::markdown(rows);
    for kind in light_kinds(rows) {
        if kind == LightKind::Ambient {
            md += "\n## Ambient occlusion\n\nAgainst ray-traced AO (cosine-weighted hemisphere rays, 64 per pixel) at each technique's radius.\n\n| technique | slides | buffers | memory | frame ms | AO MAE | correlation |\n|---|---|---|---|---|---|---|\n";
            let cells = |m: &Measured| {
                format!(
                    "{} | {} | {:.2} | {:.4} | {:.3} |",
                    m.formats,
                    megabytes(m.bytes),
                    m.frame_ms,
                    m.ao.map(|a| a.mae).unwrap_or(f64::NAN),
                    m.ao.map(|a| a.correlation).unwrap_or(f64::NAN)
                )
            };
            md += &table_rows(&sorted(rows, kind), 7, &cells, |r| r.tuned.as_ref());
            md += &tuning_table(tuning, &sorted(rows, kind), |r| r.tuned.as_ref(), tune::Goal::Ao);
            continue;
        }
        md += &format!("\n## {kind:?} light\n\n{}\n\n| technique | slides | shadow map | memory | shadow ms | prefilter ms | main ms | frame ms | mismatch % | false shadow % | missing shadow % | MAE |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n", percentages_defined(&sorted(rows, kind)));
        let cells = |m: &Measured| {
            format!(
                "{} | {} | {:.2} | {} | {:.2} | {:.2} | {:.3} | {:.3} | {:.3} | {:.4} |",
                m.formats,
                megabytes(m.bytes),
                m.shadow_ms,
                m.prefilter_ms.map(|v| format!("{v:.2}")).unwrap_or_else(|| "–".into()),
                m.main_ms,
                m.frame_ms,
                m.metrics.mismatch_pct,
                m.metrics.false_shadow_pct,
                m.metrics.missing_shadow_pct,
                m.metrics.mae
            )
        };
        md += &table_rows(&sorted(rows, kind), 12, &cells, |r| r.tuned.as_ref());
        md += &tuning_table(tuning, &sorted(rows, kind), |r| r.tuned.as_ref(), tune::Goal::Hard);
    }
    for note in backwards_results(rows) {
        md += &format!("\n{note}\n");
    }
    if let Some(LightModel::Soft { radius, samples }) = soft {
        md += &format!("\n## Soft shadows (directional light, a cone of {radius}°)\n\nThe same frames as the directional table, scored against the ray-traced shadow of an area light: a cone of angular radius {radius}° around the light's direction, {samples} stratified rays per pixel. PCSS shadows that very light; the others filter a penumbra of fixed width. Sorted by MAE.\n\n{}\n\n| technique | slides | frame ms | MAE | mismatch % | false shadow % | missing shadow % |\n|---|---|---|---|---|---|---|\n", percentages_defined(&sorted(rows, LightKind::Directional)).replace("ray-traced truth", "ray-traced soft truth"));
        let mut soft = soft_rows(rows);
        soft.sort_by(|a, b| a.2.metrics.mae.total_cmp(&b.2.metrics.mae));
        let cells = |m: &Measured| {
            let s = m.soft.as_ref().map(|s| s.metrics).unwrap_or(m.metrics);
            format!(
                "{:.2} | {:.4} | {:.3} | {:.3} | {:.3} |",
                m.frame_ms, s.mae, s.mismatch_pct, s.false_shadow_pct, s.missing_shadow_pct
            )
        };
        let soft: Vec<&Row> = soft.iter().map(|(r, _, _)| *r).collect();
        md += &table_rows(&soft, 7, &cells, |r| r.soft_tuned.as_ref());
        md += &tuning_table(tuning, &soft, |r| r.soft_tuned.as_ref(), tune::Goal::Soft);
    }
    md
}

/// What the three percentages of a shadow table are percentages of, and how they differ.
/// A table's rows, `columns` wide: each entry's `cells` (a failed entry says why across its
/// row), and under an entry that was tuned its tuned setting's.
fn table_rows(
    rows: &[&Row],
    columns: usize,
    cells: &dyn Fn(&Measured) -> String,
    tuned: impl Fn(&Row) -> Option<&Tuned>,
) -> String {
    let mut md = String::new();
    for r in rows {
        md += &match &r.result {
            Ok(m) => format!("| {} | {} | {}\n", r.name, r.slides, cells(m)),
            Err(e) => {
                format!("| {} | {} | failed: {} |{}\n", r.name, r.slides, e.replace('|', "/"), " |".repeat(columns - 3))
            }
        };
        let tuned = tuned(r).and_then(|t| t.measured().map(|m| (t, m)));
        md += &tuned
            .map(|(t, m)| format!("| ↳ {} tuned: {} | | {}\n", r.name, t.changes(), cells(m)))
            .unwrap_or_default();
    }
    md
}

fn percentages_defined(rows: &[&Row]) -> String {
    let n: Vec<usize> = rows.iter().filter_map(|r| r.result.as_ref().ok()).map(|m| m.metrics.receivers).collect();
    let (lo, hi) = (n.iter().min().copied().unwrap_or(0), n.iter().max().copied().unwrap_or(0));
    let receivers = if lo == hi { format!("{lo}") } else { format!("{lo}–{hi}") };
    format!("Each percentage is of the receivers scored ({receivers} pixels a row): *mismatch* counts those whose shadow factor is off by more than 0.5 from the ray-traced truth; *false shadow* those below 0.5 where the truth is at or above it; *missing shadow* those at or above 0.5 where the truth is below it. A soft edge crosses 0.5 with a small error, so false + missing can exceed mismatch. MAE is the mean absolute error of the shadow factor over the same receivers.")
}

/// One line for each result that looks backwards beside the entry it refines, saying why.
fn backwards_results(rows: &[Row]) -> Vec<String> {
    let metrics =
        |name: &str| rows.iter().find(|r| r.name == name).and_then(|r| r.result.as_ref().ok()).map(|m| m.metrics);
    let mut notes = Vec::new();
    if let (Some(snap), Some(free)) = (metrics("directional_shadows:snap"), metrics("directional_shadows:visible")) {
        if snap.mismatch_pct > free.mismatch_pct {
            notes.push(format!("*directional_shadows:snap is more wrong than :visible ({:.3}% against {:.3}%) on purpose:* snapping (F2) gives the box an extent no camera rotation can change, so it is larger and its texels coarser; it buys an edge that stays still while the camera moves (see the shimmer in `directional_shadows --path orbit`'s report), not accuracy in one frame.", snap.mismatch_pct, free.mismatch_pct));
        }
    }
    if let (Some(reduced), Some(vsm)) = (metrics("vsm:bleed-reduction"), metrics("vsm")) {
        if reduced.mismatch_pct > vsm.mismatch_pct {
            notes.push(format!("*vsm:bleed-reduction has more pixels wrong than vsm ({:.3}% against {:.3}%) at an MAE of {:.4} against {:.4}:* linstep(A, 1, p) sends every bound below A to full shadow, so blurred penumbra pixels the truth lights fall under 0.5 (false shadow {:.3}% against {:.3}%), while the light that bleeds under stacked occluders (V9) goes; the scenario `compare --scenario bleeding` scores that region.", reduced.mismatch_pct, vsm.mismatch_pct, reduced.mae, vsm.mae, reduced.false_shadow_pct, vsm.false_shadow_pct));
        }
    }
    notes
}

fn json_report(run: &Outcome, frames: u32) -> serde_json::Value {
    let Outcome { rows, scene, common, model, soft, gpu } = *run;
    let techniques: Vec<_> = rows
        .iter()
        .map(|r| match &r.result {
            Ok(m) => json!({
                "name": r.name, "slides": r.slides, "light": r.light, "shadow_maps": m.formats, "bytes": m.bytes,
                "timing_ms": m.timing, "timed_passes": m.timed_passes, "reference": m.metrics, "ao_reference": m.ao,
                "soft_reference": m.soft.as_ref().map(|s| s.metrics), "gl_errors": m.gl_errors,
                "tuned": r.tuned.as_ref().map(Tuned::to_json), "soft_tuned": r.soft_tuned.as_ref().map(Tuned::to_json),
            }),
            Err(e) => json!({ "name": r.name, "slides": r.slides, "light": r.light, "error": e }),
        })
        .collect();
    json!({
        "example": "compare",
        "scene": { "name": scene.name, "triangles": scene.triangle_count(), "bbox": { "min": scene.bounds.min.to_array(), "max": scene.bounds.max.to_array() } },
        "size": [common.size.0, common.size.1],
        "frames": frames,
        "backend": common.backend,
        "gl": { "renderer": gpu.info.renderer, "version": gpu.info.version },
        "reference_model": model,
        "soft_reference_model": soft,
        "techniques": techniques,
        "outputs": if soft.is_some() { json!(["grid.png", "soft_grid.png", "report.md", "report.json", "pareto.png"]) } else { json!(["grid.png", "report.md", "report.json", "pareto.png"]) },
    })
}
