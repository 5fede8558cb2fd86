//! B6's sweep: every method of `techniques::bias` with its own parameter swept, at light
//! elevations from 5° to 85°, each frame scored against the ray-traced truth.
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
use serde::Serialize;

use crate::app::renderer::Renderer;
use crate::gl::Gpu;
use crate::reference::LightModel;
use crate::scene::{Light, Scene};
use crate::techniques::bias::{Bias, BiasMethodParams, Method};
use crate::techniques::{Technique, TechniqueBuild};

use super::super::contact_region;
use super::super::vsm::{acne_among, acne_receivers};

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
        Method::Constant => p.map.bias.bias_constant = value,
        Method::Slope => p.map.bias.bias_slope = value,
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
