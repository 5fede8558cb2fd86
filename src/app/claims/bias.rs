//! B6. Bias: acne against peter-panning, every method measured against the ray-traced truth.
//!
//! The claims compare the methods' peter-panning at each one's acne-free setting, on the sweep
//! of claims/bias/sweep.rs (which says what it counts and how) over the default stage and the
//! Stanford bunny; `bias --sweep` runs the same sweep on the example's own scene.

mod sweep;

use std::rc::Rc;

use image::RgbaImage;

use crate::reference::LightModel;
use crate::report::{grid, ErrorOverlay, Tile, FALSE_SHADOW};
use crate::scene::{Light, Scene};
use crate::techniques::bias::{Bias, BiasMethodParams, Method};
use crate::techniques::default_params;

use super::{stage, Finding, Lab, Section};
use crate::app::renderer::Renderer;

pub use sweep::{
    acne_free, errors, light_at, markdown, parameter, plot, sweep, with_parameter, Contacts, Setting, SweepRow,
    ACNE_FREE, ACNE_WINDOW, BANDS, CONTACT_REACH, ELEVATIONS,
};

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
    for (what, setting, acne, detached) in shown {
        f = f
            .number(&format!("15° view: {what}, the setting"), setting)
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
type Shown = (String, f64, f64, f64);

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
        shown.push((what, value as f64, 100.0 * acne, 100.0 * pp));
    }
    Ok((grid(tiles, 2, image::Rgba([30, 30, 30, 255])), shown))
}
