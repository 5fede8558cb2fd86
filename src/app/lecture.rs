//! `lecture`: the lecture as one self-contained page, `out/lecture/index.html`. One section
//! per slide point (P1 … A10) and per point of BEYOND.md (B1 … B5), in the lecture's order:
//! the point in the project's words, the command that reruns its experiment, the pictures,
//! the measured numbers and the verdict with the threshold that judged it. The experiments
//! are [`super::claims`], the functions the tests call.

use std::ffi::OsString;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context as _;
use clap::{Args, FromArgMatches};
use indicatif::{ProgressBar, ProgressStyle};

use super::claims::{self as c, Finding, Lab, Verdict};
use super::cli::{exit_with, parse};
use crate::context::Backend;
use crate::report::{save_png, write_atomic};

type Claim = fn(&Lab) -> anyhow::Result<Finding>;

/// One slide point.
pub struct Section {
    pub id: &'static str,
    pub title: &'static str,
    /// The point, in the project's words.
    pub words: &'static str,
    /// Where to see the technique itself (an example's command line), if anywhere.
    pub see: &'static str,
    /// The test that calls the same experiment.
    pub test: &'static str,
    /// The experiments that judge or show it; none for a definition another section shows.
    pub claims: &'static [Claim],
    /// Cheap enough for `--quick` (seconds, not tens of seconds).
    pub quick: bool,
}

macro_rules! section {
    ($id:literal, $title:literal, $words:literal, $see:literal, $test:literal, [$($claim:expr),*], $quick:literal) => {
        Section { id: $id, title: $title, words: $words, see: $see, test: $test, claims: &[$($claim),*], quick: $quick }
    };
}

/// Every point, in the lecture's order, then BEYOND.md's.
pub static SECTIONS: &[Section] = &[
    section!("P1", "Six projections for a point light", "A point light sees in every direction, so its shadow map is a cubemap: six perspective cameras, one per face, and the scene is drawn six times, once into each face (six passes, not one layered pass).", "cargo run --release --example point_shadows", "cube_faces", [c::point_faces], true),
    section!("P2", "One axis per face", "Each face's camera looks along one axis: +X, -X, +Y, -Y, +Z, -Z (the faces of P1's picture).", "cargo run --release --example point_shadows", "cube_faces", [], true),
    section!("P3", "The GL face targets", "The faces are the targets GL_TEXTURE_CUBE_MAP_POSITIVE_X + i, i = 0…5, used by glTexImage2D to allocate each face and by glFramebufferTexture2D to attach the face being drawn (src/techniques/point_shadows.rs; P1's picture is the six faces so filled).", "cargo run --release --example point_shadows", "cube_faces", [], true),
    section!("P4", "Each face's camera is turned to GL's table", "GL defines each face's (s, t) axes in a table (for +X: s = -z, t = -y); the face camera must be rotated about its axis to match, or the shadow lands on the wrong side of the face.", "cargo run --release --example point_shadows", "cube_faces", [c::p4_face_rotation], true),
    section!("P5", "90 degrees, aspect 1", "Each face's projection has a 90-degree field of view on both axes and a square image, so the six frusta tile the sphere of directions exactly.", "cargo run --release --example point_shadows", "lecture", [c::p5_faces_tile_the_sphere], true),
    section!("P6", "near and far from the scene", "near: the smallest distance from the light to the scene (often hard-coded); far for a face: the largest |(V - C)·D| over the scene's vertices V, C the light, D the face's direction. Nothing that matters is clipped.", "cargo run --release --example point_shadows", "lecture", [c::p6_far_from_the_vertices], true),
    section!("P7", "far from the bounding box", "The maximum may be taken over the 8 corners of the scene's bounding box instead of every vertex: cheaper, and never smaller.", "cargo run --release --example point_shadows -- --fit box", "lecture", [c::p7_far_from_the_box], true),
    section!("D1", "One orthographic projection", "A directional light gets one orthographic projection, given by a centre C and axes X, Y, Z.", "cargo run --release --example directional_shadows", "directional_shadows", [c::d_light_camera], true),
    section!("D2", "Z towards the light", "Z is parallel to the direction towards the light; X and Y are perpendicular to it and to each other, and any such pair works (D1's pictures).", "cargo run --release --example directional_shadows -- --axes any", "directional_shadows", [], true),
    section!("D3", "Choosing X and Y for resolution", "X and Y may be turned to give the smallest world area per shadow-map texel: an oriented-bounding-box problem in the light's plane.", "cargo run --release --example directional_shadows -- --axes tight", "directional_shadows", [c::d7_tight_axes], false),
    section!("D4", "The fit from the scene's box", "C = the box's centre; |X| = the largest |(V - C)·X̂| over its 8 corners, and the same for Y and Z (D1's second picture, the outer rectangle).", "cargo run --release --example directional_shadows -- --fit scene", "directional_shadows", [], true),
    section!("D5", "The scene's box is too conservative", "Fitting the whole scene wastes the map on what the camera never sees: only the visible objects and what shadows them must be in it.", "cargo run --release --example directional_shadows -- --fit scene", "directional_shadows", [c::d5_scene_fit_is_conservative], false),
    section!("D6", "Fit what is visible and what shadows it", "Take the region the camera sees, find what can cast a shadow onto it (towards the light), and fit the projection to those.", "cargo run --release --example directional_shadows -- --fit visible", "directional_shadows", [c::d6_visible_fit_keeps_the_casters], false),
    section!("D7", "The tightest X and Y", "Choose X and Y so that the visible region fits as tightly as possible (D3 applied to D6's region).", "cargo run --release --example directional_shadows -- --fit visible --axes tight", "directional_shadows", [c::d7_tight_axes], false),
    section!("F1", "Texels show, more on larger scenes", "Plain shadow mapping shows the map's texels as a staircase on shadow edges; the larger the scene, the larger the texels; worst when the shadow moves.", "cargo run --release --example compare -- --scenario aliasing", "lecture", [c::f1_texels_grow_with_the_scene], false),
    section!("F2", "Move the projection by whole texels", "For a directional light, when the camera moves, move the shadow projection only by whole texels: the staircase stays but stops crawling. It does not help a moving light.", "cargo run --release --example directional_shadows -- --snap --path orbit --frames 8", "directional_shadows", [c::f2_snapping], true),
    section!("F3", "Smooth the shadow", "The second fix: blur the shadow test's result (approximate soft shadows) to hide the texels.", "cargo run --release --example pcf -- --filter grid --kernel 5", "pcf", [c::f3_smoothing_widens_the_penumbra], true),
    section!("F4", "Filtering the depth map is pointless", "Blurring, linearly filtering or mipmapping the depth map itself and comparing against the interpolated depth gives artefacts and hides nothing.", "cargo run --release --example pcf -- --filter linear-depth", "pcf", [c::f4_filtering_depth_is_pointless], false),
    section!("F5", "Hardware PCF reads 4 texels", "A shadow sampler with linear filtering (hardware PCF) blends the compares of the 4 neighbouring texels, and no more.", "cargo run --release --example pcf -- --filter hardware", "pcf", [c::f5_hardware_pcf_is_four_texels], true),
    section!("F6", "A shader blur is O(N²)", "A wider blur in the final shader reads an N x N grid of texels per pixel: a non-separable filter, N² reads.", "cargo run --release --example pcf -- --filter grid --kernel 9", "lecture", [c::f6_grid_cost], false),
    section!("F7", "Wanted: values that filter", "Wanted: a shadow map whose values make sense to interpolate. Then the texture toolbox applies (linear filtering, mipmaps, blur), and the blur can run once after the map is made instead of per pixel in the final shader (E4's and V9's pictures are such maps, blurred beforehand).", "cargo run --release --example vsm -- --blur 2", "lecture", [], true),
    section!("F8", "A texel as a distribution", "Read one texel as a distribution of occluder depths: lighting as a function of the receiver's depth z is a step at the occluder's z0, and a blend (1 - t)·F1 + t·F2 of two such functions is again a distribution.", "", "lecture", [c::f8_distributions], true),
    section!("E1", "The exponential", "ESM approximates the step by F(z) = min(1, exp(C·(z0 - z))) = min(1, exp(-C·z)·exp(C·z0)) (E2's picture is the result).", "cargo run --release --example esm", "esm", [], true),
    section!("E2", "Store exp(C·z0)", "Interpolating those functions is interpolating exp(C·z0), so the map stores exp(C·z0).", "cargo run --release --example esm -- --blur 0", "esm", [c::e2_stored_exponential], true),
    section!("E3", "Multiply by exp(-C·z)", "The shader multiplies the filtered value by exp(-C·z); above 1 (z < z0) the receiver is lit (E2's picture).", "cargo run --release --example esm", "esm", [], true),
    section!("E4", "Filterable, but C is bounded", "Pros: filterable, simple. Cons: needs floating-point storage, and C must be large, which runs into float32's range.", "cargo run --release --example esm -- --c 200 --log-space", "esm", [c::e4_precision_limit], true),
    section!("V1", "Two moments", "VSM stores the expectation of depth and of its square: a two-component texture (V3's experiment reads them back).", "cargo run --release --example vsm", "vsm", [], true),
    section!("V2", "Moments average linearly", "Both moments of a blend of two distributions are the same blend of their moments, for z and for z²: filtering the map filters the distributions (F8's picture plots such a blend).", "cargo run --release --example vsm", "vsm", [], true),
    section!("V3", "One texel, one depth", "Unfiltered, a texel is a distribution with a single value: E[z] = z, E[z²] = z².", "cargo run --release --example vsm -- --blur 0 --moment-bias false", "vsm", [c::v3_one_texel_one_depth], true),
    section!("V4", "The variance", "σ² = E[z²] - E[z]² (V3's experiment reads both moments back).", "cargo run --release --example vsm", "vsm", [], true),
    section!("V5", "Chebyshev's bound", "Lighting from μ and σ² by the one-sided Chebyshev (Cantelli) inequality: P(z) = σ² / (σ² + (z - μ)²) for z > μ (techniques::vsm::chebyshev_upper_bound; V9's pictures show where the bound bleeds).", "cargo run --release --example vsm", "vsm", [], true),
    section!("V6", "The algorithm", "Write z and z² into the map; optionally blur it; in the shader read μ and σ²; a receiver nearer than μ is lit, otherwise Chebyshev's bound (V3's picture).", "cargo run --release --example vsm", "vsm", [], true),
    section!("V7", "The moment bias removes almost all acne", "Model the texel as a small plane with linearly varying depth: take the depth's gradient from dFdx/dFdy and store z² + ¼((∂z/∂x)² + (∂z/∂y)²) as the second moment. The lecture says this removes almost all shadow acne.", "cargo run --release --example vsm -- --moment-bias false", "vsm", [c::v7_moment_bias], false),
    section!("V8", "More memory, light bleeding", "Pros: filterable, fairly simple. Cons: more memory, and light bleeding.", "cargo run --release --example vsm", "vsm", [c::v8_memory_and_bleeding], false),
    section!("V9", "Light bleeding and its partial fix", "Bleeding appears where σ² is large (very different depths in nearby texels). Partial fix: treat small lighting values as 0 and rescale the rest to [0, 1]; the constant depends on the scene.", "cargo run --release --example vsm -- --bleed-reduction 0.3", "vsm", [c::v9_bleeding_reduction], false),
    section!("C1", "Fourier coefficients", "Convolution shadow maps store the Fourier-series coefficients of the step function, sin and cos of c_k·z0 (C2's picture plots the series).", "cargo run --release --example convolution_shadows", "convolution_shadows", [], true),
    section!("C2", "Ringing", "Pros: filterable. Cons: harder to implement; many components per pixel (often 16); ringing (the Gibbs phenomenon).", "cargo run --release --example convolution_shadows -- --attenuation 0 --blur 0", "convolution_shadows", [c::c2_ringing], true),
    section!("L1", "Large scenes outgrow one map", "On a very large scene even an 8k shadow map with good filtering is not enough.", "cargo run --release --example psm -- --scene large --variant uniform --shadow-size 8192", "lecture", [c::l1_8k_is_not_enough], false),
    section!("L2", "Two answers", "Two classic answers: a non-uniform mapping of texels to the world (PSM, L3) or more than one shadow map (cascades, L5). L3's and L5's pictures show both.", "", "lecture", [], true),
    section!("L3", "Perspective shadow maps", "PSM applies a perspective transform when making the map, so that more texels go to what is near the camera.", "cargo run --release --example psm -- --scene large", "psm", [c::l3_psm_puts_texels_near_the_camera], false),
    section!("L4", "PSM's worst case", "PSM often solves the precision problem, but is hard to get right and has many cases where it barely works, for example the camera looking towards the light.", "cargo run --release --example compare -- --scenario large", "psm", [c::l4_psm_worst_case], false),
    section!("L5", "Cascaded shadow maps", "Several maps: one for the nearest objects, one for the middle distance, one for far away, and so on.", "cargo run --release --example cascaded_shadows -- --scene large", "cascaded_shadows", [c::l5_cascades_beat_one_map], false),
    section!("L6", "Simple, but the transitions need care", "Pros: simple, combines with VSM, ESM and the rest; the most used technique today. Cons: much memory, and the switch between cascades needs care.", "cargo run --release --example cascaded_shadows -- --blend-band 0", "cascaded_shadows", [c::l6_cascade_transitions], false),
    section!("A1", "Ambient occlusion", "Ambient light comes from everywhere, a stand-in for the many bounces of the rendering equation. Being light, it can be shadowed: corners, recesses, cracks and joints darken.", "cargo run --release --example compare -- --scenario ao", "scenarios", [c::a_ambient_occlusion], false),
    section!("A2", "Baking ignores the other objects", "Bake AO into a texture per model and multiply ambient light by it: fast, but blind to occlusion between different objects and to animation.", "cargo run --release --example ao_bake -- --bake per-object", "ao_bake", [c::a2_baking_misses_other_objects], true),
    section!("A3", "AO on the fly", "On the fly, from heuristics: SSAO, HBAO, HBAO+, HDAO, VXAO… Works on any scene; harder, slower, parameters tuned per scene (A1's picture).", "cargo run --release --example ssao", "ssao", [], true),
    section!("A4", "Screen-space AO", "SSAO (Crytek, 2007) uses only what reaches the screen: the depth buffer, not the geometry or renders from elsewhere (A1's picture sets it beside ray-traced AO).", "cargo run --release --example ssao -- --variant crytek", "ssao", [], true),
    section!("A5", "The hemisphere's occupied volume", "How much of a hemisphere around the shaded point the surrounding geometry fills approximates its AO.", "cargo run --release --example ssao -- --reference", "ssao", [c::a5_hemisphere_estimate], false),
    section!("A6", "Monte Carlo against the depth buffer", "The exact volume is expensive: estimate it with random points in the hemisphere, each compared with the depth buffer (A5's experiment is that estimate).", "cargo run --release --example ssao", "ssao", [], true),
    section!("A7", "The points in a texture", "The point set is fixed and passed as a small texture whose texels hold the points' coordinates.", "cargo run --release --example ssao", "ssao", [c::a7_kernel_texture], true),
    section!("A8", "Banding", "The same set everywhere gives banding: K of N points visible takes only N + 1 values.", "cargo run --release --example ssao -- --rotation off --blur off --samples 8", "ssao", [c::a8_banding], true),
    section!("A9", "Rotation trades bands for noise", "Rotate the set about the normal by a per-pixel random angle (from a texture or a hash): noise instead of bands, less visible and blurrable.", "cargo run --release --example ssao -- --blur off", "ssao", [c::a9_rotation_gives_noise], true),
    section!("A10", "Banding, noise, blur", "The slide's three pictures: few samples band; rotation gives noise; blurred, it is acceptable.", "cargo run --release --example ssao", "ssao", [c::a10_blur], true),
    section!("B1", "Exponential variance shadow maps", "Warp depth with exp(c⁺z) and -exp(-c⁻z), store both warps' two moments, filter like VSM, take the smaller Chebyshev bound (BEYOND.md B1).", "cargo run --release --example evsm", "evsm", [c::b1_evsm_bleeds_less, c::b1_evsm_leaks_less_at_contacts, c::b1_evsm_memory], false),
    section!("B2", "Moment shadow maps", "Four moments (z, z², z³, z⁴), filtered like VSM, reconstructed by the Hamburger 4MSM algorithm (BEYOND.md B2).", "cargo run --release --example msm", "msm", [c::b2_msm_bleeds_less_than_vsm, c::b2_msm_against_evsm2], false),
    section!("B3", "Percentage-closer soft shadows", "A blocker search, the penumbra's width by similar triangles, then PCF that wide: shadows that harden at contact (BEYOND.md B3).", "cargo run --release --example pcss -- --reference-soft 2", "pcss", [c::b3_contact_hardening, c::b3_pcss_beats_fixed_pcf], false),
    section!("B4", "Sample distribution shadow maps", "Split the cascades between the nearest and farthest depth the camera actually sees, reduced on the GPU, and fit each cascade to its samples (BEYOND.md B4).", "cargo run --release --example cascaded_shadows -- --split-range depth --partition tight", "cascaded_shadows", [c::b4_sdsm_beats_the_practical_split], false),
    section!("B5", "Ground-truth AO", "Per pixel, a few slices; in each the highest horizon both ways, clamped to the normal's hemisphere, and the cosine-weighted visible arc in closed form (BEYOND.md B5).", "cargo run --release --example gtao -- --reference", "gtao", [c::b5_gtao_beats_ssao], false),
];

#[derive(clap::Args, Clone, Debug)]
pub struct LectureArgs {
    /// Directory for index.html and its pictures (default out/lecture)
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Only the sections that take seconds (the others are listed, not run)
    #[arg(long)]
    pub quick: bool,
    /// Only these sections, comma-separated ids (e.g. V7,B1)
    #[arg(long)]
    pub only: Option<String>,
    /// Where GL comes from: egl (headless device platform) or osmesa (libOSMesa)
    #[arg(long, value_enum, default_value_t = Backend::Egl)]
    pub backend: Backend,
}

pub fn main() -> ExitCode {
    exit_with(run)
}

pub fn command() -> clap::Command {
    LectureArgs::augment_args(clap::Command::new("lecture"))
        .about("lecture: every slide's claim with its experiment, pictures, numbers and verdict, as one page")
        .after_help("Writes index.html, style.css and the pictures into --out (default out/lecture).")
}

/// What one section found: its findings, or why it was not run.
enum Outcome {
    Found(Vec<Finding>),
    Skipped(&'static str),
}

pub fn run(args: Vec<OsString>) -> anyhow::Result<ExitCode> {
    let matches = match parse(command(), args) {
        Ok(m) => m,
        Err(code) => return Ok(code),
    };
    let args = LectureArgs::from_arg_matches(&matches)?;
    let only: Option<Vec<String>> =
        args.only.as_ref().map(|s| s.split(',').map(|id| id.trim().to_uppercase()).collect());
    if let Some(ids) = &only {
        if let Some(bad) = ids.iter().find(|id| !SECTIONS.iter().any(|s| s.id == id.as_str())) {
            anyhow::bail!("--only: there is no section {bad}; the ids are P1-P7, D1-D7, F1-F8, E1-E4, V1-V9, C1-C2, L1-L6, A1-A10 and B1-B5");
        }
    }
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("out").join("lecture"));
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let start = Instant::now();
    let lab = Lab::new(args.backend)?;
    let bar = ProgressBar::new(SECTIONS.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("lecture [{bar:40}] {pos}/{len} {msg} {elapsed}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let mut outcomes = Vec::new();
    for s in SECTIONS {
        bar.set_message(s.id);
        let outcome = if only.as_ref().is_some_and(|ids| !ids.iter().any(|id| id == s.id)) {
            Outcome::Skipped("not asked for (--only)")
        } else if args.quick && !s.quick {
            Outcome::Skipped("not run with --quick")
        } else {
            let mut found = Vec::new();
            for claim in s.claims {
                found.push(c::run(&lab, *claim).with_context(|| format!("section {}", s.id))?);
            }
            Outcome::Found(found)
        };
        outcomes.push(outcome);
        bar.inc(1);
    }
    bar.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    let html = page(&out, &outcomes, seconds, &args, &lab)?;
    write_atomic(&out.join("style.css"), STYLE.as_bytes())?;
    write_atomic(&out.join("index.html"), html.as_bytes())?;
    let errors: usize = outcomes
        .iter()
        .filter_map(|o| match o {
            Outcome::Found(f) => Some(f.iter().map(|f| f.gl_errors).sum::<usize>()),
            Outcome::Skipped(_) => None,
        })
        .sum();
    println!("lecture: wrote {} in {seconds:.0} s ({errors} GL errors)", out.join("index.html").display());
    Ok(if errors == 0 { ExitCode::SUCCESS } else { ExitCode::FAILURE })
}

/// A section's verdict over its findings: definition when none is judged, else holds only
/// if every judged one holds.
fn section_verdict(findings: &[Finding]) -> Verdict {
    let judged: Vec<_> = findings.iter().filter(|f| f.verdict != Verdict::Definition).collect();
    if judged.is_empty() {
        Verdict::Definition
    } else if judged.iter().all(|f| f.holds()) {
        Verdict::Holds
    } else {
        Verdict::DoesNotHold
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// "V3's picture", "E4's and V9's pictures", "C2's experiment": the id becomes a link to
/// its section, for the definitions that another section shows.
fn link_pictures(words: &str) -> String {
    let mut out = words.to_string();
    for s in SECTIONS {
        let mention = format!("{}'s", s.id);
        if out.contains(&mention) {
            out = out.replace(&mention, &format!("<a href=\"#{0}\">{0}</a>'s", s.id));
        }
    }
    out
}

fn verdict_class(v: Option<Verdict>) -> &'static str {
    match v {
        Some(Verdict::Holds) => "holds",
        Some(Verdict::DoesNotHold) => "fails",
        Some(Verdict::Definition) => "definition",
        None => "skipped",
    }
}

/// A number as the page shows it: integers plainly, the rest with 4 significant digits.
fn show(v: f64) -> String {
    if v.fract() == 0.0 && v.abs() < 1e12 {
        format!("{v:.0}")
    } else if v != 0.0 && (v.abs() < 1e-3 || v.abs() >= 1e6) {
        format!("{v:.3e}")
    } else {
        let digits = (3 - v.abs().log10().floor() as i32).clamp(0, 6) as usize;
        format!("{v:.digits$}")
    }
}

fn page(out: &Path, outcomes: &[Outcome], seconds: f64, args: &LectureArgs, lab: &Lab) -> anyhow::Result<String> {
    let verdicts: Vec<Option<Verdict>> = outcomes
        .iter()
        .map(|o| match o {
            Outcome::Found(f) => Some(section_verdict(f)),
            Outcome::Skipped(_) => None,
        })
        .collect();
    let count = |v: Verdict| verdicts.iter().filter(|x| **x == Some(v)).count();
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>shadowlab: the lecture, checked</title>\n<link rel=\"stylesheet\" href=\"style.css\">\n</head>\n<body>\n<header>\n<h1>Shadow maps and ambient occlusion: the lecture, checked</h1>\n<p>Every point of the lecture (P1 … A10) and of what the best engines add beyond it (B1 … B5), each with the experiment that checks it against a ray-traced ground truth, its pictures, its numbers and a verdict. The experiments are the functions the test suite calls (<code>src/app/claims.rs</code>), so the page and the suite agree. Made by <code>cargo run --release --example lecture{}</code> in {seconds:.0} s on {} ({}): {} hold, {} do not hold, {} definitions{}.</p>\n</header>\n",
        if args.quick { " -- --quick" } else { "" },
        escape(&lab.gpu.info.renderer),
        escape(&lab.gpu.info.version),
        count(Verdict::Holds),
        count(Verdict::DoesNotHold),
        count(Verdict::Definition),
        match verdicts.iter().filter(|v| v.is_none()).count() {
            0 => String::new(),
            n => format!(", {n} not run"),
        }
    );
    h += "<nav>\n<h2>Contents</h2>\n<ul class=\"toc\">\n";
    for (s, v) in SECTIONS.iter().zip(&verdicts) {
        let label = v.map_or("not run", Verdict::label);
        let _ = writeln!(
            h,
            "<li><a href=\"#{id}\"><b>{id}</b> {}</a> <span class=\"badge {}\">{label}</span></li>",
            escape(s.title),
            verdict_class(*v),
            id = s.id
        );
    }
    h += "</ul>\n</nav>\n<main>\n";
    for ((s, outcome), v) in SECTIONS.iter().zip(outcomes).zip(&verdicts) {
        let _ = writeln!(
            h,
            "<section id=\"{id}\">\n<h2>{id}. {} <span class=\"badge {}\">{}</span></h2>\n<p class=\"words\">{}</p>",
            escape(s.title),
            verdict_class(*v),
            v.map_or("not run", Verdict::label),
            link_pictures(&escape(s.words)),
            id = s.id
        );
        let mut commands = String::new();
        if !s.claims.is_empty() {
            let _ = writeln!(commands, "cargo run --release --example lecture -- --only {}", s.id);
            let _ = writeln!(commands, "cargo test --release --test {}", s.test);
        }
        if !s.see.is_empty() {
            let _ = writeln!(commands, "{}", s.see);
        }
        if !commands.is_empty() {
            let _ = writeln!(h, "<p class=\"label\">Rerun it</p>\n<pre>{}</pre>", escape(commands.trim_end()));
        }
        match outcome {
            Outcome::Skipped(why) => {
                let _ = writeln!(h, "<p class=\"skipped\">Experiment {why}.</p>");
            }
            Outcome::Found(findings) => {
                for f in findings {
                    write_finding(&mut h, out, s.id, f)?;
                }
            }
        }
        h += "</section>\n";
    }
    h += "</main>\n<footer><p>Pictures: <span id=\"loaded\">not counted (scripts off)</span>.</p></footer>\n";
    // Counts the pictures that decoded, for the reader and for the headless-browser test.
    h += "<script>\nwindow.addEventListener('load', function () {\n  var all = document.images, ok = 0;\n  for (var i = 0; i < all.length; i++) { if (all[i].complete && all[i].naturalWidth > 0) ok++; }\n  document.body.setAttribute('data-images', ok + '/' + all.length);\n  document.getElementById('loaded').textContent = ok + ' of ' + all.length + ' loaded';\n});\n</script>\n</body>\n</html>\n";
    Ok(h)
}

fn write_finding(h: &mut String, out: &Path, id: &str, f: &Finding) -> anyhow::Result<()> {
    if !f.pictures.is_empty() {
        *h += "<div class=\"figures\">\n";
    }
    for p in &f.pictures {
        let file = format!("{}-{}", id.to_lowercase(), p.file);
        save_png(&out.join(&file), &p.image)?;
        let _ = writeln!(
            h,
            "<figure{}><a href=\"{file}\"><img src=\"{file}\" alt=\"{cap}\" width=\"{}\" height=\"{}\"></a><figcaption>{cap}</figcaption></figure>",
            // A strip much wider than tall takes the whole row.
            if p.image.width() > 5 * p.image.height() / 2 { " class=\"wide\"" } else { "" },
            p.image.width(),
            p.image.height(),
            cap = escape(&p.caption)
        );
    }
    if !f.pictures.is_empty() {
        *h += "</div>\n";
    }
    if !f.numbers.is_empty() {
        *h += "<table class=\"numbers\">\n";
        for (what, value) in &f.numbers {
            let _ = writeln!(h, "<tr><td>{}</td><td>{}</td></tr>", escape(what), show(*value));
        }
        let _ = writeln!(h, "<tr><td>GL errors</td><td>{}</td></tr>\n</table>", f.gl_errors);
    }
    let _ = writeln!(
        h,
        "<p class=\"verdict {}\"><b>{}</b>: {}</p>",
        verdict_class(Some(f.verdict)),
        f.verdict.label(),
        escape(&f.judged_by)
    );
    Ok(())
}

const STYLE: &str = "body { font-family: sans-serif; max-width: 70em; margin: 0 auto; padding: 1em; color: #222; line-height: 1.45; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; margin-top: 1.8em; border-bottom: 1px solid #ccc; }
nav h2 { border: none; }
ul.toc { columns: 3 18em; list-style: none; padding: 0; font-size: 0.92em; }
ul.toc li { break-inside: avoid; padding: 0.12em 0; }
ul.toc a { text-decoration: none; color: #1a3d8f; }
table { border-collapse: collapse; margin: 0.6em 0; }
td, th { border: 1px solid #ddd; padding: 0.2em 0.6em; text-align: left; vertical-align: top; }
table.numbers td { vertical-align: baseline; } table.numbers td:last-child { font-family: monospace; text-align: right; }
pre { background: #f4f4f4; padding: 0.6em; overflow-x: auto; }
div.figures { display: flex; flex-wrap: wrap; gap: 0.8em; align-items: flex-start; }
figure { margin: 0.4em 0; flex: 1 1 20em; max-width: 100%; } figure.wide { flex-basis: 100%; } img { width: 100%; height: auto; border: 1px solid #ccc; }
figcaption { font-size: 0.9em; color: #555; }
.label { font-weight: bold; margin-bottom: 0.2em; }
.badge { font-size: 0.75em; padding: 0.1em 0.5em; border-radius: 0.3em; vertical-align: middle; }
.holds { background: #dff3df; } .fails { background: #f8dcdc; } .definition { background: #e4e9f5; } .skipped { background: #eee; color: #666; }
p.verdict { padding: 0.4em 0.6em; }
";
