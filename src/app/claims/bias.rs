//! B6. Bias: acne against peter-panning, every method measured against the ray-traced truth.
//!
//! [`sweep`] renders every method of `techniques::bias` with its own parameter swept, at light
//! elevations from 5° to 85° (the scene's light turned about the vertical only in elevation),
//! and counts on each frame
//! - acne: lit receivers darkened away from any shadow edge, as V7 counts them
//!   ([`super::vsm::acne_mask`]) but in a 5×5 window (V7's 13×13 leaves out most of the
//!   objects' faces at 640x360, and the acne on them), as a share of the receivers checked;
//! - peter-panning: contact receivers the bias left lit — receivers whose shadow ray meets its
//!   occluder within [`CONTACT_REACH`] (the region B1 scores its leaks on) that the truth and
//!   the same map unbiased both shadow, as a share of those. The unbiased map's own misses are
//!   the hard map's staircase along the shadow's edge, the same for every bias: counted
//!   against the truth alone they set a floor of 1.5-6% (measured) under every method. A floor
//!   of 1-2.5% stays: staircase texels the unbiased map shadows by its own acne.
//!
//! A method's *acne-free setting* in an elevation band is the smallest parameter of its sweep
//! whose acne stays at most [`ACNE_FREE`] at every elevation of the band; the claims compare
//! the methods' peter-panning there.

use std::rc::Rc;

use glam::Vec3;
use image::RgbaImage;
use serde::Serialize;

use crate::gl::Gpu;
use crate::reference::LightModel;
use crate::report::{grid, ErrorOverlay, Tile, FALSE_SHADOW};
use crate::scene::{Light, Scene};
use crate::techniques::bias::{Bias, BiasMethodParams, Method};
use crate::techniques::{default_params, Technique, TechniqueBuild};

use super::vsm::{acne_among, acne_receivers};
use super::{contact_region, stage, Finding, Lab, Section};
use crate::app::renderer::Renderer;

/// The section's point.
pub static SECTIONS: &[Section] = &[section!(
    "B6",
    "Bias: acne against peter-panning",
    "Five ways to keep a receiver from shadowing itself — a constant and a slope-scaled glPolygonOffset, the normal offset, the receiver plane, the adaptive bias — each swept against the ray-traced truth at light elevations 5°–85° (BEYOND.md B6).",
    "cargo run --release --example bias -- --sweep",
    "bias",
    [b6_no_constant_is_right_everywhere, b6_slope_beats_constant, b6_normal_offset_beats_slope_at_grazing, b6_adaptive_least_peter_panning],
    false
)];

/// How far a contact's occluder may be along the shadow ray (metres, the stages' unit).
pub const CONTACT_REACH: f32 = 0.5;
/// Half the side of [`errors`]' acne window: 5×5 pixels, truth-lit and smooth.
pub const ACNE_WINDOW: usize = 2;
/// At most this share of the checked receivers may be acne for a setting to be acne-free:
/// 0.5% (a few dozen pixels of a 640x360 view; unbiased, the grazing light's acne covers
/// tens of percent).
pub const ACNE_FREE: f64 = 0.005;

/// The light elevations swept, degrees, in three bands.
pub const ELEVATIONS: [f32; 6] = [5.0, 15.0, 30.0, 45.0, 60.0, 85.0];
/// The bands: (name, elevations).
pub const BANDS: [(&str, [f32; 2]); 3] =
    [("grazing 5-15°", [5.0, 15.0]), ("middle 30-45°", [30.0, 45.0]), ("steep 60-85°", [60.0, 85.0])];

/// Each method's swept parameter and its values (the first is "no bias" or nearly).
pub fn parameter(method: Method, quick: bool) -> (&'static str, Vec<f32>) {
    let full: (&str, &[f32]) = match method {
        Method::Constant => ("bias-constant", &[0.0, 16.0, 64.0, 256.0, 1024.0, 4096.0, 16384.0, 65536.0, 262144.0]),
        Method::Slope => ("bias-slope", &[0.0, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0]),
        Method::NormalOffset => ("normal-offset", &[0.0, 0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0]),
        Method::ReceiverPlane | Method::Adaptive => ("epsilon", &[0.0, 1.0, 4.0, 16.0, 64.0, 256.0, 1024.0, 4096.0]),
    };
    let values = if quick { full.1.iter().step_by(3).copied().collect() } else { full.1.to_vec() };
    (full.0, values)
}

/// `base` with `method` and its swept parameter at `value`.
pub fn with_parameter(base: &BiasMethodParams, method: Method, value: f32) -> BiasMethodParams {
    let mut p = BiasMethodParams { method, ..base.clone() };
    match method {
        Method::Constant => p.bias.bias_constant = value,
        Method::Slope => p.bias.bias_slope = value,
        Method::NormalOffset => p.normal_offset = value,
        Method::ReceiverPlane | Method::Adaptive => p.epsilon = value,
    }
    p
}

/// The scene's light direction at `elevation` degrees above the horizon, its azimuth kept
/// (a light straight overhead keeps azimuth +x).
pub fn light_at(scene_light: Vec3, elevation: f32) -> Vec3 {
    let to_light = -scene_light.normalize();
    let flat = Vec3::new(to_light.x, 0.0, to_light.z).try_normalize().unwrap_or(Vec3::X);
    let e = elevation.to_radians();
    -(flat * e.cos() + Vec3::Y * e.sin())
}

/// One frame of the sweep.
#[derive(Clone, Debug, Serialize)]
pub struct SweepRow {
    pub method: Method,
    pub parameter: &'static str,
    pub value: f32,
    pub elevation: f32,
    /// Acne pixels over the receivers checked ([`errors`]).
    pub acne: f64,
    pub acne_checked: usize,
    /// Contact receivers left lit over the contact receivers.
    pub peter_panning: f64,
    pub contact_pixels: usize,
}

/// Acne and peter-panning of one frame (the bias technique's, or any directional one's), the
/// latter on `contacts`, the [`Contacts`] of the same scene, view and light.
pub fn errors(r: &Renderer, contacts: &Contacts) -> anyhow::Result<(f64, usize, f64, usize)> {
    let checked = contacts.acne_checked.len();
    let acne = acne_among(r, &contacts.acne_checked).iter().filter(|a| **a).count() as f64 / checked.max(1) as f64;
    let visibility = r.main_pass.visibility();
    let lit = contacts.pixels.iter().filter(|&&i| visibility[i] >= 0.5).count();
    Ok((acne, checked, lit as f64 / contacts.pixels.len().max(1) as f64, contacts.pixels.len()))
}

/// The receivers peter-panning is counted on: those whose shadow ray meets its occluder
/// within [`CONTACT_REACH`], that the truth shadows and that the same map with no bias at
/// all (the constant method at 0) shadows too. The same for every bias on one scene, view
/// and light, so traced once per elevation.
pub struct Contacts {
    pub pixels: Vec<usize>,
    /// The receivers acne is counted on (`vsm::acne_receivers` with N·L ≥ 0.05 and the
    /// [`ACNE_WINDOW`]): like the contacts, the same for every bias on one scene, view and
    /// light (found once: the sweep's CPU time per setting was mostly this search).
    pub acne_checked: Vec<usize>,
}

impl Contacts {
    pub fn new(
        gpu: &Rc<Gpu>,
        scene: &Scene,
        light: Light,
        size: (u32, u32),
        base: &BiasMethodParams,
    ) -> anyhow::Result<Contacts> {
        Contacts::of(&unbiased_frame(gpu, scene, light, size, base)?)
    }

    /// The contacts of the frame `r` drew with no bias ([`unbiased_frame`]).
    fn of(r: &Renderer) -> anyhow::Result<Contacts> {
        let Light::Directional { direction } = r.technique.light() else {
            anyhow::bail!("acne against peter-panning is measured under a directional light")
        };
        let (unbiased, truth) = (r.main_pass.visibility(), r.reference(LightModel::Hard)?);
        let contact = contact_region(&r.scene, &r.main_pass.receivers(&r.view), direction, CONTACT_REACH);
        let pixels =
            (0..contact.len()).filter(|&i| contact[i] && truth.reference[i] < 0.5 && unbiased[i] < 0.5).collect();
        Ok(Contacts { pixels, acne_checked: acne_receivers(r, 0.05, ACNE_WINDOW)? })
    }
}

/// `base`'s map with no bias at all (the constant method at 0) on `scene` under `light`, one
/// frame drawn.
fn unbiased_frame(
    gpu: &Rc<Gpu>,
    scene: &Scene,
    light: Light,
    size: (u32, u32),
    base: &BiasMethodParams,
) -> anyhow::Result<Renderer> {
    let params = with_parameter(base, Method::Constant, 0.0);
    let mut r = Renderer::new(gpu.clone(), scene.clone(), size, |gpu, scene| {
        Ok(Box::new(Bias::new(gpu, scene, light, params)?) as Box<dyn Technique>)
    })?;
    r.render_frame();
    Ok(r)
}

/// Every method, its parameter swept, at every elevation of `elevations`, on `scene` seen by
/// its camera at `size`, with `base`'s map size and fit. Shows a progress bar.
pub fn sweep(
    gpu: &Rc<Gpu>,
    scene: &Scene,
    size: (u32, u32),
    base: &BiasMethodParams,
    elevations: &[f32],
    quick: bool,
) -> anyhow::Result<Vec<SweepRow>> {
    let runs: usize = Method::ALL.iter().map(|m| parameter(*m, quick).1.len()).sum::<usize>() * elevations.len();
    let bar = crate::report::progress(runs as u64, "bias sweep", "bias sweep [{bar:30}] {pos}/{len} {msg}");
    let mut rows = Vec::new();
    for &elevation in elevations {
        let light = Light::Directional { direction: light_at(scene.light_dir, elevation) };
        // One renderer an elevation, its technique replaced for each setting: the view, its
        // targets and the uploaded scene are the same for all (a new renderer each: 27 s
        // instead of 23 s for the default stage at 640x360, the same rows to the digit).
        let mut r = unbiased_frame(gpu, scene, light, size, base)?;
        let contacts = Contacts::of(&r)?;
        for method in Method::ALL {
            let (name, values) = parameter(method, quick);
            for value in values {
                bar.set_message(format!("{elevation}° {} {name} {value}", crate::params::flag_value(&method)));
                let technique = Bias::new(&r.gpu, &r.scene, light, with_parameter(base, method, value))?;
                r.technique = Box::new(technique);
                // Only what the errors read: the shadow pass and the analysis pass (no timed
                // lean pass, no depth floor).
                r.render_untimed();
                let (acne, acne_checked, peter_panning, contact_pixels) = errors(&r, &contacts)?;
                rows.push(SweepRow {
                    method,
                    parameter: name,
                    value,
                    elevation,
                    acne,
                    acne_checked,
                    peter_panning,
                    contact_pixels,
                });
                bar.inc(1);
            }
        }
    }
    bar.finish_and_clear();
    Ok(rows)
}

/// A method's acne-free setting in a band: the smallest swept value whose acne is at most
/// [`ACNE_FREE`] at each of the band's elevations, with its worst peter-panning there.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Setting {
    pub value: f32,
    pub peter_panning: f64,
    pub acne: f64,
}

pub fn acne_free(rows: &[SweepRow], method: Method, band: &[f32]) -> Option<Setting> {
    let mut values: Vec<f32> = rows.iter().filter(|r| r.method == method).map(|r| r.value).collect();
    values.sort_by(f32::total_cmp);
    values.dedup();
    values.into_iter().find_map(|value| {
        let (peter_panning, acne) = worst(rows, method, value, band)?;
        (acne <= ACNE_FREE).then_some(Setting { value, acne, peter_panning })
    })
}

/// The worst (peter-panning, acne) of `method` at `value` over the sweep's rows at
/// `elevations`; None if the sweep has none.
fn worst(rows: &[SweepRow], method: Method, value: f32, elevations: &[f32]) -> Option<(f64, f64)> {
    let at = rows.iter().filter(|r| r.method == method && r.value == value && elevations.contains(&r.elevation));
    at.fold(None, |w, r| {
        let (pp, acne) = w.unwrap_or((0.0, 0.0));
        Some((f64::max(pp, r.peter_panning), f64::max(acne, r.acne)))
    })
}

/// The plot: one panel per elevation band, acne against peter-panning, a curve per method
/// (its parameter rising along it), each point the band's worst elevation.
pub fn plot(path: &std::path::Path, title: &str, rows: &[SweepRow]) -> anyhow::Result<()> {
    use crate::report::plot::{panels_png, Series};
    const COLORS: [(u8, u8, u8); 5] = [(200, 60, 40), (230, 150, 20), (40, 130, 200), (120, 70, 180), (30, 150, 80)];
    let panels: Vec<(String, Vec<Series>)> = BANDS
        .iter()
        .map(|(band, elevations)| {
            let series = Method::ALL
                .iter()
                .zip(COLORS)
                .map(|(&method, color)| {
                    let (_, values) = parameter(method, false);
                    let points = values
                        .iter()
                        .filter_map(|&v| worst(rows, method, v, elevations))
                        .map(|(pp, acne)| (100.0 * pp, 100.0 * acne))
                        .collect();
                    Series {
                        // The method alone: a narrow legend hides fewer points.
                        label: crate::params::flag_value(&method),
                        points,
                        color,
                        dashed: false,
                    }
                })
                .collect();
            (band.to_string(), series)
        })
        .collect();
    // Peter-panning at or below 0.1% and acne at or below 0.01% drawn at those floors (a log
    // axis has no zero; the sweep's acne-free settings sit on the acne floor).
    panels_png(
        path,
        title,
        "peter-panning: contacts the bias left lit, % (log)",
        "acne: lit receivers darkened, % (log)",
        (0.1, 0.01),
        &panels,
    )
}

/// The sweep as a markdown table, and each band's acne-free settings.
pub fn markdown(rows: &[SweepRow]) -> String {
    let mut md = String::from("| method | parameter | value | elevation ° | acne % | checked px | peter-panning % | contact px |\n|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        md += &format!(
            "| {} | {} | {} | {} | {:.3} | {} | {:.1} | {} |\n",
            crate::params::flag_value(&r.method),
            r.parameter,
            r.value,
            r.elevation,
            100.0 * r.acne,
            r.acne_checked,
            100.0 * r.peter_panning,
            r.contact_pixels
        );
    }
    md += &format!("\n## The acne-free settings (acne at most {}% at each elevation of the band), and their worst peter-panning\n\n| method | {} |\n|---|---|---|---|\n", 100.0 * ACNE_FREE, BANDS.map(|b| b.0).join(" | "));
    for method in Method::ALL {
        let cells: Vec<String> = BANDS
            .iter()
            .map(|(_, band)| match acne_free(rows, method, band) {
                Some(s) => format!("{} = {}: {:.1}%", parameter(method, false).0, s.value, 100.0 * s.peter_panning),
                None => "none in the sweep".into(),
            })
            .collect();
        md += &format!("| {} | {} |\n", crate::params::flag_value(&method), cells.join(" | "));
    }
    md
}

// ---------------------------------------------------------------------------------------------
// The claims, on the default stage and the Stanford bunny
// ---------------------------------------------------------------------------------------------

/// Each scene's name and sweep.
type Sweeps = Rc<[(String, Vec<SweepRow>)]>;

/// The sweep the claims share: the default stage and the bunny, 640x360, computed once.
fn sweeps(lab: &Lab) -> anyhow::Result<Sweeps> {
    lab.memo("b6 sweeps", || {
        let mut out = Vec::new();
        for (name, scene) in [("default stage", stage("default")?), ("bunny", bunny()?)] {
            out.push((name.to_string(), sweep(&lab.gpu, &scene, (640, 360), &default_params(), &ELEVATIONS, false)?));
        }
        Ok(Rc::from(out))
    })
}

/// The Stanford bunny on the ground (the project's copy).
pub fn bunny() -> anyhow::Result<Scene> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models/stanford-bunny-5k.obj");
    Ok(Scene::load(&path.to_string_lossy(), crate::scene::LoadOptions::default())?)
}

// ---------------------------------------------------------------------------------------------
// The example's --sweep
// ---------------------------------------------------------------------------------------------

/// `bias --sweep`: the sweep on the example's own scene and camera (at most 640x360, the
/// example's map size and fit), bias_sweep.png (bias.png is the example's frame) and
/// report.md into `out`, the table as the measurements.
pub fn example_measurements(
    r: &Renderer,
    p: &BiasMethodParams,
    out: &std::path::Path,
) -> anyhow::Result<serde_json::Value> {
    if !p.sweep {
        return Ok(serde_json::Value::Null);
    }
    let (w, h) = (r.view.width as u32, r.view.height as u32);
    let k = (w as f32 / 640.0).max(h as f32 / 360.0).max(1.0);
    let size = (((w as f32 / k) as u32).max(16), ((h as f32 / k) as u32).max(16));
    let mut scene = r.scene.clone();
    scene.camera = r.start;
    let rows = sweep(&r.gpu, &scene, size, p, &ELEVATIONS, false)?;
    std::fs::create_dir_all(out)?;
    plot(
        &out.join("bias_sweep.png"),
        &format!("B6 on {}: acne against peter-panning, each method's parameter swept", scene.name),
        &rows,
    )?;
    let md = format!("# bias --sweep on {} at {}x{}\n\n{}", scene.name, size.0, size.1, markdown(&rows));
    crate::report::write_atomic(&out.join("report.md"), md.as_bytes())?;
    Ok(serde_json::json!({
        "sweep": rows,
        "size": [size.0, size.1],
        "acne_free": acne_free_json(&rows),
        "definitions": {
            "acne": format!("lit receivers darkened where the truth lights every pixel of the {0}x{0} window around them, on smooth receivers facing the light (V7's count in a smaller window), over the receivers checked", 2 * ACNE_WINDOW + 1),
            "peter_panning": format!("contact receivers (shadow ray meets its occluder within {CONTACT_REACH} m) that the truth and the same map unbiased both shadow, left lit, over them"),
            "acne_free": format!("the smallest swept value whose acne is at most {}% at each elevation of the band", 100.0 * ACNE_FREE),
        },
        "files": ["bias_sweep.png", "report.md"],
    }))
}

/// Each method's acne-free setting per band, as JSON.
pub fn acne_free_json(rows: &[SweepRow]) -> serde_json::Value {
    let mut map = serde_json::Map::new();
    for method in Method::ALL {
        let bands: serde_json::Map<String, serde_json::Value> = BANDS
            .iter()
            .map(|(name, band)| (name.to_string(), serde_json::json!(acne_free(rows, method, band))))
            .collect();
        map.insert(crate::params::flag_value(&method), serde_json::Value::Object(bands));
    }
    serde_json::Value::Object(map)
}

/// The sweeps' acne-free peter-panning of `method` over `elevations` on each scene; None
/// where no swept value is acne-free at all of them.
fn free_pp(sweeps: &[(String, Vec<SweepRow>)], method: Method, elevations: &[f32]) -> Vec<Option<f64>> {
    sweeps.iter().map(|(_, rows)| acne_free(rows, method, elevations).map(|s| s.peter_panning)).collect()
}

/// A claim's elevations: a name and the elevations.
type Band<'a> = (&'a str, &'a [f32]);

/// Every elevation at once: the one setting an application ships for a light that moves.
const EVERY_ELEVATION: Band = ("every elevation 5-85°", &ELEVATIONS);

fn pct(v: Option<f64>) -> String {
    v.map(|v| format!("{:.1}%", 100.0 * v)).unwrap_or_else(|| "never acne-free".into())
}

/// Peter-panning within this of another's is a tie: the spread of the floor between the
/// methods at their smallest acne-free settings (measured 0.8-2.4% on the default stage,
/// 1.4-2.6% on the bunny, the normal offset's shifted lookups aside).
pub const TIE: f64 = 0.01;

/// `a` below `b` by more than [`TIE`] (a method never acne-free is worse than any that is).
fn below(a: Option<f64>, b: Option<f64>) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => a < b - TIE,
        (Some(_), None) => true,
        (None, _) => false,
    }
}

/// B6: no constant bias is right at every elevation: on each scene, each swept constant
/// either leaves acne (over [`ACNE_FREE`]) at some elevation or detaches more contacts there
/// than the best acne-free method by over [`RIGHT_MARGIN`].
pub fn b6_no_constant_is_right_everywhere(lab: &Lab) -> anyhow::Result<Finding> {
    let sweeps = sweeps(lab)?;
    let mut f = Finding::judged(true, String::new());
    let mut said = Vec::new();
    let mut holds = true;
    for (scene, rows) in sweeps.iter() {
        let (_, values) = parameter(Method::Constant, false);
        let mut right_somewhere = Vec::new();
        for v in values {
            let right_everywhere = ELEVATIONS.iter().all(|&e| {
                let best = Method::ALL
                    .iter()
                    .filter_map(|&m| {
                        rows.iter()
                            .filter(|r| r.method == m && r.elevation == e && r.acne <= ACNE_FREE)
                            .map(|r| r.peter_panning)
                            .reduce(f64::min)
                    })
                    .fold(1.0, f64::min);
                rows.iter().any(|r| {
                    r.method == Method::Constant
                        && r.value == v
                        && r.elevation == e
                        && r.acne <= ACNE_FREE
                        && r.peter_panning <= best + RIGHT_MARGIN
                })
            });
            if right_everywhere {
                right_somewhere.push(v);
            }
        }
        holds &= right_somewhere.is_empty();
        let mut per_band = Vec::new();
        for (band, elevations) in &BANDS {
            let s = acne_free(rows, Method::Constant, elevations);
            if let Some(s) = s {
                f = f.number(&format!("{scene}: acne-free constant, {band} (units)"), s.value as f64);
            }
            let found = s.map(|s| format!("{} units ({:.1}% detached)", s.value, 100.0 * s.peter_panning));
            per_band.push(format!("{band}: {}", found.unwrap_or("none".into())));
        }
        said.push(format!(
            "{scene}: acne-free constant {}; right at every elevation: {}",
            per_band.join(", "),
            if right_somewhere.is_empty() { "none".to_string() } else { format!("{right_somewhere:?}") }
        ));
    }
    f.verdict = if holds { super::Verdict::Holds } else { super::Verdict::DoesNotHold };
    f.judged_by = format!("{} (holds if on both scenes no swept constant is acne-free, at most {}%, with peter-panning within {:.0} points of the best acne-free method at every elevation)", said.join("; "), 100.0 * ACNE_FREE, 100.0 * RIGHT_MARGIN);
    for (scene, rows) in sweeps.iter() {
        let path =
            std::env::temp_dir().join(format!("shadowlab-b6-{}-{}.png", std::process::id(), scene.replace(' ', "-")));
        plot(
            &path,
            &format!("B6 on the {scene}, 640x360: acne against peter-panning, each method's parameter swept"),
            rows,
        )?;
        let img = image::open(&path)?.to_rgba8();
        let _ = std::fs::remove_file(&path);
        f = f.picture(&format!("bias_sweep_{}.png", scene.replace(' ', "_")), &format!("bias --sweep's bias_sweep.png on the {scene}: per elevation band, each method's curve as its parameter rises (each point the band's worst elevation); down and left is better: a method whose curve drops to no acne before it moves right has room between acne and detachment"), img);
    }
    Ok(f)
}

/// "Right" is within this many (as a fraction) of the best acne-free method's peter-panning.
pub const RIGHT_MARGIN: f64 = 0.05;

/// B6: slope scaling removes acne on slopes for which a constant needs a large value: the
/// slope factor acne-free at every elevation detaches fewer contacts than the constant
/// acne-free at every elevation (which must clear the steepest slope the light grazes, the
/// walls under a high light), on both scenes.
pub fn b6_slope_beats_constant(lab: &Lab) -> anyhow::Result<Finding> {
    compare_methods(
        lab,
        Method::Slope,
        Method::Constant,
        &[EVERY_ELEVATION],
        "the slope factor acne-free at every elevation detaches fewer contacts than the constant acne-free at every elevation",
    )
}

/// B6: the normal offset removes grazing acne with less peter-panning than slope scaling.
pub fn b6_normal_offset_beats_slope_at_grazing(lab: &Lab) -> anyhow::Result<Finding> {
    compare_methods(
        lab,
        Method::NormalOffset,
        Method::Slope,
        &[(BANDS[0].0, &BANDS[0].1)],
        "the normal offset detaches fewer contacts than slope scaling at their acne-free settings",
    )
}

/// B6: the adaptive bias removes acne with the least peter-panning of the five (the
/// paper's claim): at the settings acne-free at every elevation, on both scenes; with the
/// crops where acne and detachment show.
pub fn b6_adaptive_least_peter_panning(lab: &Lab) -> anyhow::Result<Finding> {
    let sweeps = sweeps(lab)?;
    let mut holds = true;
    let mut said = Vec::new();
    let mut f = Finding::judged(true, String::new());
    for method in Method::ALL {
        let pp = free_pp(&sweeps, method, EVERY_ELEVATION.1);
        if method != Method::Adaptive {
            let adaptive = free_pp(&sweeps, Method::Adaptive, EVERY_ELEVATION.1);
            holds &= pp.iter().zip(&adaptive).all(|(t, a)| !below(*t, *a));
        }
        for (i, v) in pp.iter().enumerate() {
            f = f.number(
                &format!(
                    "{}: {} peter-panning %, acne-free at every elevation",
                    sweeps[i].0,
                    crate::params::flag_value(&method)
                ),
                v.map_or(f64::NAN, |v| 100.0 * v),
            );
        }
        said.push(format!(
            "{} {}",
            crate::params::flag_value(&method),
            pp.iter().map(|v| pct(*v)).collect::<Vec<_>>().join(" / ")
        ));
    }
    f.verdict = if holds { super::Verdict::Holds } else { super::Verdict::DoesNotHold };
    f.judged_by = format!("peter-panning at each method's setting acne-free at every elevation, default stage / bunny: {} (holds if no other method's is lower than the adaptive bias's by more than {:.0} point on either scene)", said.join("; "), 100.0 * TIE);
    let (image, shown) = crops(lab)?;
    for (what, acne, detached) in shown {
        f = f
            .number(&format!("15° view: {what} acne %"), acne)
            .number(&format!("15° view: {what} detached %"), detached);
    }
    Ok(f.picture("bias_crops.png", "the default stage under a 15° light, 640x360: red the acne each label counts (lit receivers away from every edge, darkened), orange the other pixels shadowed that the truth lights (the shadow edges' rounding), blue where it lights what the truth shadows (peter-panning at the contacts and detached shadows)", image))
}

/// `better` detaches fewer contacts than `worse` at their acne-free settings, in the bands
/// `bands`, on both scenes.
fn compare_methods(lab: &Lab, better: Method, worse: Method, bands: &[Band], claim: &str) -> anyhow::Result<Finding> {
    let sweeps = sweeps(lab)?;
    let mut holds = true;
    let mut said = Vec::new();
    let mut f = Finding::judged(true, String::new());
    for &(band, elevations) in bands {
        let (x, y) = (free_pp(&sweeps, better, elevations), free_pp(&sweeps, worse, elevations));
        for (i, (a, c)) in x.iter().zip(&y).enumerate() {
            holds &= below(*a, *c);
            let scene = &sweeps[i].0;
            said.push(format!(
                "{scene}, {band}: {} {} against {} {}",
                crate::params::flag_value(&better),
                pct(*a),
                crate::params::flag_value(&worse),
                pct(*c)
            ));
            f = f
                .number(
                    &format!("{scene}: {} peter-panning %, {band}", crate::params::flag_value(&better)),
                    a.map_or(f64::NAN, |v| 100.0 * v),
                )
                .number(
                    &format!("{scene}: {} peter-panning %, {band}", crate::params::flag_value(&worse)),
                    c.map_or(f64::NAN, |v| 100.0 * v),
                );
        }
    }
    f.verdict = if holds { super::Verdict::Holds } else { super::Verdict::DoesNotHold };
    f.judged_by =
        format!("{} (holds if {claim} everywhere listed, by more than {:.0} point)", said.join("; "), 100.0 * TIE);
    Ok(f)
}

/// False shadow the acne figure does not count (at a shadow's edge), in the crops.
const OTHER_FALSE_SHADOW: image::Rgba<u8> = image::Rgba([240, 150, 30, 255]);

/// A crop's setting, its acne % and its detached contacts %.
type Shown = (String, f64, f64);

/// The pictures beside the plot: under a 15° light on the default stage (640x360, whole
/// views), a small constant (acne), the acne-free constant, a large one (detached), the
/// acne-free slope factor, normal offset and adaptive bias, each with its errors painted (red
/// false shadow, blue missing); and each tile's (setting, acne %, detached %).
fn crops(lab: &Lab) -> anyhow::Result<(RgbaImage, Vec<Shown>)> {
    let sweeps = sweeps(lab)?;
    let rows = &sweeps[0].1;
    let scene = stage("default")?;
    let light = Light::Directional { direction: light_at(scene.light_dir, 15.0) };
    let band = &BANDS[0].1;
    let free = |m: Method| {
        acne_free(rows, m, band).map(|s| s.value).unwrap_or_else(|| *parameter(m, false).1.last().unwrap_or(&0.0))
    };
    let variants = [
        (Method::Constant, 64.0),
        (Method::Constant, free(Method::Constant)),
        (Method::Constant, 262144.0),
        (Method::Slope, free(Method::Slope)),
        (Method::NormalOffset, free(Method::NormalOffset)),
        (Method::Adaptive, free(Method::Adaptive)),
    ];
    let contacts = Contacts::new(&lab.gpu, &scene, light, (640, 360), &default_params())?;
    let mut tiles = Vec::new();
    let mut shown = Vec::new();
    for (method, value) in variants {
        let r = lab.build::<Bias>(
            scene.clone(),
            Some(light),
            (640, 360),
            with_parameter(&default_params(), method, value),
        )?;
        let truth = r.reference(LightModel::Hard)?;
        let visibility = r.main_pass.visibility();
        let overlay =
            ErrorOverlay { visibility: &visibility, reference: &truth.reference, mask: &truth.mask, threshold: 0.5 };
        // Red only where the label's acne counts (a lit receiver away from every edge, darkened),
        // so that "acne 0.00%" shows no red; the other false shadow (the edges' rounding) orange.
        let counted = super::vsm::acne_among(&r, &contacts.acne_checked);
        let mut lit = r.main_pass.lit();
        for (i, px) in lit.pixels_mut().enumerate() {
            *px = match overlay.color(i) {
                _ if counted[i] => FALSE_SHADOW,
                Some(FALSE_SHADOW) => OTHER_FALSE_SHADOW,
                Some(c) => c,
                None => *px,
            };
        }
        let (acne, _, pp, _) = errors(&r, &contacts)?;
        let what = format!("{} {value}", crate::params::flag_value(&method));
        let label = format!("{what}: acne {:.2}%, detached {:.1}%", 100.0 * acne, 100.0 * pp);
        tiles.push(Some(Tile { image: lit, label }));
        shown.push((what, 100.0 * acne, 100.0 * pp));
    }
    Ok((grid(tiles, 2, image::Rgba([30, 30, 30, 255])), shown))
}
