//! The benchmark: every registered technique timed on the same scene and view, and swept
//! along its cost drivers: shadow-map size, filter size (PCF N, blur radius, SSAO samples,
//! Fourier terms, cascades), output size, and scene size. Each point renders one warm-up
//! frame (discarded) then `--frames` timed ones; every pass is CPU time with glFinish around
//! it (GPU timer figures beside it, flagged on llvmpipe), and each shadow pass is reported as
//! a ratio to a bare depth-only draw of the same geometry at the same size in the same run.
//! Writes bench.csv, bench.json and plots into out/bench; `--quick` runs tiny sizes.

use std::ffi::OsString;
use std::path::PathBuf;
use std::process::ExitCode;
use std::rc::Rc;

use anyhow::Context as _;
use clap::{parser::ValueSource, Args, FromArgMatches};
use serde::Serialize;

use crate::gl::Gpu;
use crate::report::plot::{lines_png, loglog_png, Series};
use crate::report::write_atomic;
use crate::scene::Scene;
use crate::techniques::{entries_named, Entry};

use super::cli::{exit_with, load_scene, parse, sentence};
use super::output::write_json;
use super::renderer::Renderer;
use super::CommonArgs;

#[derive(clap::Args, Clone, Debug)]
pub struct BenchArgs {
    /// Tiny sizes and two frames: checks that every technique runs, measures nothing useful
    #[arg(long)]
    pub quick: bool,
    /// Only these registry entries, comma-separated
    #[arg(long)]
    pub techniques: Option<String>,
    /// Instead of the sweeps: the six configurations of the tutorial programs students know best, like for like (LearnOpenGL's shadow mapping at 1024² and 2048² with 3x3 nearest PCF, point shadows at 1024² and 2048² cubes, cascaded shadow mapping with its 5 cascades at 4096² and 1024²) on their scenes (--scene peer-*), and shadowlab's own defaults beside them; 200 frames each unless --frames says otherwise
    #[arg(long)]
    pub peer: bool,
}

/// `bench --peer`'s configurations: (label, registry entry, scene, flags). The first six draw
/// the tutorials' work: their scenes, their filter taps (nine nearest compares, no
/// receiver-plane bias), the cascades tutorial's five cascades ending at 10, 20, 50, 250 and
/// 500 m, each box its slice's corners (no stabilisation), switched hard at each split (no
/// blend band: the tutorial has none; the band's second lookup cost 15–20 % of the 5 × 1024²
/// frame here, 30.5 and 37.9 ms against 26.9 and 29.0). The last two are shadowlab's own
/// defaults on the same stages, beside them. Labels have no commas: they are a column of
/// bench.csv.
#[rustfmt::skip]
pub const PEER_CONFIGURATIONS: [(&str, &str, &str, &[&str]); 8] = [
    ("directional 1024", "pcf:grid", "peer-directional", &["--kernel", "3", "--taps", "nearest", "--plane-bias", "false", "--shadow-size", "1024"]),
    ("directional 2048", "pcf:grid", "peer-directional", &["--kernel", "3", "--taps", "nearest", "--plane-bias", "false", "--shadow-size", "2048"]),
    ("point 1024", "point_shadows", "peer-point", &["--shadow-size", "1024"]),
    ("point 2048", "point_shadows", "peer-point", &["--shadow-size", "2048"]),
    ("cascades 5x4096", "cascaded_shadows", "peer-cascades", &["--cascades", "5", "--split-at", "10,20,50,250,500", "--fit", "tight", "--filter", "nearest", "--kernel", "3", "--blend-band", "0", "--shadow-size", "4096"]),
    ("cascades 5x1024", "cascaded_shadows", "peer-cascades", &["--cascades", "5", "--split-at", "10,20,50,250,500", "--fit", "tight", "--filter", "nearest", "--kernel", "3", "--blend-band", "0", "--shadow-size", "1024"]),
    ("directional 1024 own 2x2 taps + plane bias", "pcf:grid", "peer-directional", &["--kernel", "3", "--shadow-size", "1024"]),
    ("cascades 5x4096 own splits + stable fit + pcf", "cascaded_shadows", "peer-cascades", &["--cascades", "5", "--shadow-size", "4096"]),
];

/// One measured pass of one run.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    pub sweep: String,
    pub entry: String,
    pub technique: String,
    pub scene: String,
    pub size: String,
    pub parameter: String,
    pub value: String,
    pub pass: String,
    pub median_ms: f64,
    pub min_ms: f64,
    pub max_ms: f64,
    pub gpu_timer_ms: Option<f64>,
    /// This pass over the bare depth-only draw of the same geometry at the same size.
    pub floor_ratio: Option<f64>,
}

pub fn main() -> ExitCode {
    exit_with(run)
}

pub fn command() -> clap::Command {
    crate::params::negative_values_reach_the_checks(BenchArgs::augment_args(CommonArgs::augment_args(
        clap::Command::new("bench"),
    )))
    .about("bench: every registered technique timed and swept along its cost drivers")
    .after_help("Writes bench.csv, bench.json and the plots into --out (default out/bench).")
}

/// A point of a sweep: which flags, on which scene, at which output size.
struct Point {
    sweep: &'static str,
    parameter: &'static str,
    value: String,
    flags: Vec<String>,
    scene: String,
    size: (u32, u32),
}

pub fn run(args: Vec<OsString>) -> anyhow::Result<ExitCode> {
    let matches = match parse(command(), args) {
        Ok(m) => m,
        Err(code) => return Ok(code),
    };
    let common = CommonArgs::from_arg_matches(&matches)?;
    let args = BenchArgs::from_arg_matches(&matches)?;
    // Issue 42, S6/S7: bench reads the scene, size, frames and GL flags, nothing else.
    use crate::techniques::idle_when;
    let mut idle =
        idle_when(true, &["timing"], || "bench times each pass, and with --peer also each frame whole".to_string());
    idle.extend(idle_when(
        true,
        &["light_pos", "light_dir", "reference", "reference_soft", "reference_samples", "path", "ui", "window"],
        || "bench times each entry headless, under its own default light, with no reference traced".to_string(),
    ));
    idle.extend(idle_when(args.quick, &["size"], || "--quick renders at 160x90 to check every run works".to_string()));
    idle.extend(idle_when(
        args.peer,
        &["techniques", "scene", "eye", "target", "fov", "camera_near", "camera_far", "raw", "no_ground", "crease"],
        || "--peer runs the tutorials' own configurations on their own stages".to_string(),
    ));
    super::cli::refuse_idle(&command(), &matches, &idle)?;
    let frames = if matches.value_source("frames") == Some(ValueSource::DefaultValue) {
        match (args.quick, args.peer) {
            (true, _) => 2,
            (false, true) => 200,
            (false, false) => 5,
        }
    } else {
        common.frames
    };
    let out = common.out.clone().unwrap_or_else(|| PathBuf::from("out").join("bench"));
    let entries = entries_named(args.techniques.as_deref())?;
    // The scene of every sweep but the scene sweep; a bad model fails before any GL.
    let base = load_scene(&common)?;
    let _lock = crate::report::OutLock::take(&out)?;
    // bench.json is written last, after the plots and the compare sub-run.
    super::output::remove_stale(&out, "bench.json")?;
    let gpu = Rc::new(Gpu::headless(common.backend, common.device.map(|d| d as usize))?);
    let quick = args.quick;
    let size = if quick { (160, 90) } else { common.size };
    let shadow_sizes: &[u32] = if quick { &[64, 128] } else { &[512, 1024, 2048, 4096] };
    let outputs: &[(u32, u32)] = if quick { &[(96, 54), (160, 90)] } else { &[(640, 360), (1280, 720), (1920, 1080)] };
    let dense = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/models/stanford-bunny.obj");
    let scenes: Vec<String> = if quick {
        vec![common.scene.clone()]
    } else {
        vec!["default".into(), "large".into(), dense.to_string_lossy().into_owned()]
    };

    let mut plan: Vec<(&'static Entry, Point)> = Vec::new();
    if args.peer {
        for (label, name, scene, flags) in PEER_CONFIGURATIONS {
            let e = crate::techniques::entry(name).context("a peer configuration names no registry entry")?;
            // --quick: the same configurations at tiny sizes, to check they run.
            let flags: Vec<String> = flags
                .iter()
                .map(|f| match (quick, f.parse::<u32>()) {
                    (true, Ok(n)) if n >= 1024 => (n / 16).to_string(),
                    _ => f.to_string(),
                })
                .collect();
            let point =
                Point { sweep: "peer", parameter: "peer", value: label.into(), flags, scene: scene.into(), size };
            plan.push((e, point));
        }
    }
    for e in entries.iter().filter(|_| !args.peer) {
        let point = |sweep, parameter, value: String, flags: Vec<String>, scene: String, size| Point {
            sweep,
            parameter,
            value,
            flags,
            scene,
            size,
        };
        let has = |flag: &str| accepts(e, flag);
        plan.push((e, point("default", "-", "-".into(), vec![], common.scene.clone(), size)));
        if has("--shadow-size") {
            for n in shadow_sizes {
                plan.push((
                    e,
                    point(
                        "shadow_size",
                        "shadow-size",
                        n.to_string(),
                        vec!["--shadow-size".into(), n.to_string()],
                        common.scene.clone(),
                        size,
                    ),
                ));
            }
        }
        let filters: Vec<(&'static str, Vec<u32>)> = match e.name {
            "pcf:grid" => vec![("kernel", if quick { vec![1, 3] } else { vec![1, 3, 5, 7, 9, 11] })],
            "esm" | "vsm" => vec![("blur", if quick { vec![0, 2] } else { vec![0, 1, 2, 4, 8] })],
            "ssao:hemisphere" => vec![("samples", if quick { vec![8, 16] } else { vec![8, 16, 32, 64] })],
            "convolution_shadows" => vec![("terms", if quick { vec![1, 2] } else { vec![1, 2, 4, 8] })],
            "cascaded_shadows" => vec![("cascades", if quick { vec![1, 2] } else { vec![1, 2, 4, 8] })],
            _ => vec![],
        };
        for (flag, values) in filters {
            for v in values {
                plan.push((
                    e,
                    point(
                        "filter",
                        flag,
                        v.to_string(),
                        vec![format!("--{flag}"), v.to_string()],
                        common.scene.clone(),
                        size,
                    ),
                ));
            }
        }
        for o in outputs {
            plan.push((e, point("output_size", "size", format!("{}x{}", o.0, o.1), vec![], common.scene.clone(), *o)));
        }
        if e.name == "point_shadows" {
            for cull in ["false", "true"] {
                plan.push((
                    e,
                    point(
                        "cull_faces",
                        "cull-faces",
                        cull.into(),
                        vec!["--cull-faces".into(), cull.into()],
                        common.scene.clone(),
                        size,
                    ),
                ));
            }
        }
        for s in &scenes {
            if *s != common.scene {
                plan.push((e, point("scene", "scene", scene_label(s), vec![], s.clone(), size)));
            }
        }
    }

    let bar = crate::report::progress(plan.len() as u64, "bench", "bench [{bar:30}] {pos}/{len} {msg}");
    let mut rows: Vec<Row> = Vec::new();
    let mut failures = Vec::new();
    let mut scene_cache: Vec<(String, Scene)> = vec![(common.scene.clone(), base)];
    for (entry, p) in &plan {
        bar.set_message(format!("{} {}={}", entry.name, p.parameter, p.value));
        let scene = match scene_cache.iter().find(|(n, _)| *n == p.scene) {
            Some((_, s)) => s.clone(),
            None => {
                let s = Scene::load(&p.scene, common.load_options())?;
                scene_cache.push((p.scene.clone(), s.clone()));
                s
            }
        };
        match measure(&gpu, entry, p, scene, frames) {
            Ok(mut r) => rows.append(&mut r),
            Err(e) => failures.push(format!("{} {}={}: {}", entry.name, p.parameter, p.value, sentence(&e))),
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    if rows.is_empty() && !failures.is_empty() {
        anyhow::bail!(
            "every run failed ({} of {}), nothing was measured; the first: {}",
            failures.len(),
            plan.len(),
            failures[0]
        );
    }

    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    write_csv(&out.join("bench.csv"), &rows)?;
    let json = serde_json::json!({
        "example": "bench",
        "gl": { "renderer": gpu.info.renderer, "version": gpu.info.version },
        "gpu_timer_note": if gpu.info.software { "llvmpipe: GL_TIME_ELAPSED under-reports; read median_ms (CPU, glFinish around each pass)" } else { "GL_TIME_ELAPSED beside the CPU times" },
        "frames": frames,
        "quick": quick,
        "rows": rows,
        "failures": failures,
        "peer": args.peer,
        "timed_passes": "frame = the technique's passes + main (the lean main pass: lit colour and depth only); analysis (the main pass again with every readback output) and shadow_floor run after the frame, untimed in it",
        "outputs": if args.peer { &["bench.csv", "bench.json", "peer.md"][..] } else { &["bench.csv", "bench.json", "shadow_size.png", "filter_size.png", "pareto.png"][..] },
    });
    if args.peer {
        write_atomic(&out.join("peer.md"), peer_table(&rows, frames, size, quick).as_bytes())?;
        write_json(&out.join("bench.json"), &json)?;
        for f in &failures {
            println!("bench: failed: {f}");
        }
        println!(
            "bench --peer: {} configurations, wrote bench.csv, bench.json and peer.md to {}",
            plan.len(),
            out.display()
        );
        return Ok(if failures.is_empty() { ExitCode::SUCCESS } else { ExitCode::FAILURE });
    }
    plots(&out, &rows)?;
    // The error-vs-time Pareto comes from the comparison program, on the same scene.
    let compare_out = out.join("compare");
    let mut compare_args: Vec<OsString> = vec![
        "compare".into(),
        "--out".into(),
        compare_out.clone().into(),
        "--scene".into(),
        common.scene.clone().into(),
        "--size".into(),
        format!("{}x{}", size.0, size.1).into(),
        "--frames".into(),
        frames.to_string().into(),
    ];
    if let Some(list) = &args.techniques {
        compare_args.extend(["--techniques".into(), list.into()]);
    }
    // compare makes its own context: this one goes first (one headless context per thread).
    let software = gpu.info.software;
    drop(gpu);
    super::compare::run(compare_args)?;
    std::fs::copy(compare_out.join("pareto.png"), out.join("pareto.png")).context("cannot copy pareto.png")?;
    write_json(&out.join("bench.json"), &json)?;
    if software {
        println!(
            "bench: renderer is llvmpipe: GPU timer figures under-report, the CPU times (glFinish) are the measure"
        );
    }
    for f in &failures {
        println!("bench: failed: {f}");
    }
    println!(
        "bench: {} rows from {} runs, wrote bench.csv, bench.json and plots to {}",
        rows.len(),
        plan.len(),
        out.display()
    );
    Ok(if failures.is_empty() { ExitCode::SUCCESS } else { ExitCode::FAILURE })
}

/// `bench --peer`'s table: each configuration's frame and passes (medians), the shadow pass
/// beside its floor.
fn peer_table(rows: &[Row], frames: u32, size: (u32, u32), quick: bool) -> String {
    let mut text = format!(
        "# bench --peer: {}x{}, {frames} frames, medians in ms (CPU; glFinish around each pass, \
         but \"frame, timed whole\": one glFinish at the frame's end, a whole frame after each frame timed by pass){}\n\n\
         | configuration | entry | frame | frame, timed whole | shadow | shadow floor | shadow / floor | main (lean) | analysis (untimed) |\n\
         |---|---|---|---|---|---|---|---|---|\n",
        size.0,
        size.1,
        if quick { "; --quick: every map size / 16" } else { "" }
    );
    for (label, entry, _, _) in PEER_CONFIGURATIONS {
        let get = |pass: &str| rows.iter().find(|r| r.sweep == "peer" && r.value == label && r.pass == pass);
        let ms = |pass: &str| get(pass).map(|r| format!("{:.2}", r.median_ms)).unwrap_or_else(|| "-".into());
        let ratio = get("shadow").and_then(|r| r.floor_ratio).map(|f| format!("{f:.2}")).unwrap_or_else(|| "-".into());
        text += &format!(
            "| {label} | {entry} | {} | {} | {} | {} | {ratio} | {} | {} |\n",
            ms("frame"),
            ms("frame_whole"),
            ms("shadow"),
            ms("shadow_floor"),
            ms("main"),
            ms("analysis")
        );
    }
    text
}

fn scene_label(s: &str) -> String {
    std::path::Path::new(s).file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_else(|| s.to_string())
}

/// Whether the entry's technique takes `flag`.
fn accepts(e: &Entry, flag: &str) -> bool {
    // Building with a flag the parser does not know fails before any GL: ask the parser.
    let name = flag.trim_start_matches("--");
    e.flag_names().iter().any(|f| f == name)
}

fn measure(gpu: &Rc<Gpu>, entry: &Entry, p: &Point, scene: Scene, frames: u32) -> anyhow::Result<Vec<Row>> {
    let mut r = Renderer::new(gpu.clone(), scene, p.size, |gpu, scene| entry.build(gpu, scene, None, &p.flags))?;
    // One warm-up frame (shader compilation, first uploads), discarded.
    r.render_frame();
    r.timings = Default::default();
    r.gpu_timer = Default::default();
    r.gpu_timer_discarded = 0;
    // A peer configuration is also timed whole (one glFinish at the frame's end, as the
    // tutorials time theirs), a whole frame after each frame timed pass by pass, so both
    // figures see the same state of the machine.
    let mut whole = crate::report::Timings::default();
    for _ in 0..frames {
        r.render_frame();
        if p.sweep == "peer" {
            std::mem::swap(&mut r.timings, &mut whole);
            r.whole_frame = true;
            r.render_frame_with(false);
            r.whole_frame = false;
            std::mem::swap(&mut r.timings, &mut whole);
        }
    }
    for ms in whole.samples_of("frame") {
        r.timings.record("frame_whole", *ms);
    }
    let floor = r.timings.stats("shadow_floor").map(|s| s.median);
    let mut rows = Vec::new();
    for pass in [
        "fit",
        "shadow",
        "shadow_floor",
        "prefilter",
        "prefilter_blur",
        "prefilter_mipmaps",
        "gbuffer",
        "ssao",
        "blur",
        "depth_prepass",
        "depth_reduce",
        "main",
        "frame",
        "frame_whole",
        "analysis",
    ] {
        let Some(s) = r.timings.stats(pass) else { continue };
        rows.push(Row {
            sweep: p.sweep.into(),
            entry: entry.name.into(),
            technique: entry.info.name.into(),
            scene: scene_label(&p.scene),
            size: format!("{}x{}", p.size.0, p.size.1),
            parameter: p.parameter.into(),
            value: p.value.clone(),
            pass: pass.into(),
            median_ms: s.median,
            min_ms: s.min,
            max_ms: s.max,
            gpu_timer_ms: r.gpu_timer.stats(pass).map(|g| g.median),
            floor_ratio: match (pass, floor) {
                ("shadow", Some(f)) if f > 0.0 => Some(s.median / f),
                _ => None,
            },
        });
    }
    let errors = r.gpu.errors();
    if !errors.is_empty() {
        anyhow::bail!("{} GL error(s), the first: {}", errors.len(), errors[0].message);
    }
    Ok(rows)
}

fn write_csv(path: &std::path::Path, rows: &[Row]) -> anyhow::Result<()> {
    let mut text = String::from(
        "sweep,entry,technique,scene,size,parameter,value,pass,median_ms,min_ms,max_ms,gpu_timer_ms,floor_ratio\n",
    );
    let opt = |v: Option<f64>| v.map(|x| format!("{x:.4}")).unwrap_or_default();
    for r in rows {
        text += &format!(
            "{},{},{},{},{},{},{},{},{:.4},{:.4},{:.4},{},{}\n",
            r.sweep,
            r.entry,
            r.technique,
            r.scene,
            r.size,
            r.parameter,
            r.value,
            r.pass,
            r.median_ms,
            r.min_ms,
            r.max_ms,
            opt(r.gpu_timer_ms),
            opt(r.floor_ratio)
        );
    }
    write_atomic(path, text.as_bytes())
}

/// Twenty colours far enough apart to tell lines by (Tableau's tab20): the shadow-size plot
/// draws one line per entry, ~35, solid through the palette and dashed after it.
const PALETTE: [(u8, u8, u8); 20] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
    (174, 199, 232),
    (255, 187, 120),
    (152, 223, 138),
    (255, 152, 150),
    (197, 176, 213),
    (196, 156, 148),
    (247, 182, 210),
    (0, 0, 0),
    (219, 219, 141),
    (158, 218, 229),
];

/// Shadow pass time against shadow-map size (log-log), and the filter sweeps' pass time
/// against their parameter.
fn plots(out: &std::path::Path, rows: &[Row]) -> anyhow::Result<()> {
    let mut series = Vec::new();
    let mut names: Vec<&str> =
        rows.iter().filter(|r| r.sweep == "shadow_size" && r.pass == "shadow").map(|r| r.entry.as_str()).collect();
    names.dedup();
    for (i, name) in names.iter().enumerate() {
        let points: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.sweep == "shadow_size" && r.pass == "shadow" && r.entry == *name)
            .filter_map(|r| Some((r.value.parse::<f64>().ok()?.powi(2), r.median_ms.max(1e-3))))
            .collect();
        series.push(Series {
            label: name.to_string(),
            points,
            color: PALETTE[i % PALETTE.len()],
            dashed: i >= PALETTE.len(),
        });
    }
    if !series.is_empty() {
        loglog_png(
            &out.join("shadow_size.png"),
            "shadow pass against shadow-map texels",
            "texels (side²)",
            "shadow pass (ms, CPU with glFinish)",
            &series,
        )
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    let mut series = Vec::new();
    for (i, (entry, pass)) in [
        ("pcf:grid", "main"),
        ("esm", "prefilter"),
        ("vsm", "prefilter"),
        ("ssao:hemisphere", "ssao"),
        ("convolution_shadows", "shadow"),
        ("cascaded_shadows", "shadow"),
    ]
    .iter()
    .enumerate()
    {
        let points: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.sweep == "filter" && r.entry == *entry && r.pass == *pass)
            .filter_map(|r| Some((r.value.parse::<f64>().ok()?, r.median_ms)))
            .collect();
        if !points.is_empty() {
            let parameter = rows
                .iter()
                .find(|r| r.sweep == "filter" && r.entry == *entry)
                .map(|r| r.parameter.clone())
                .unwrap_or_default();
            series.push(Series {
                label: format!("{entry}: {pass} vs {parameter}"),
                points,
                color: PALETTE[i % PALETTE.len()],
                dashed: false,
            });
        }
    }
    if !series.is_empty() {
        lines_png(
            &out.join("filter_size.png"),
            "pass time against filter size (PCF N, blur radius, SSAO samples, terms M, cascades K)",
            "filter size",
            "pass (ms, CPU with glFinish)",
            &series,
        )
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    Ok(())
}
