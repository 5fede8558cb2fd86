//! B. Beyond the lecture: the section's rows of the lecture page and the experiments that judge them.

use crate::reference::LightModel;
use crate::report::{grid, Tile, Timings};
use crate::scene::Light;
use crate::techniques::evsm::{Evsm, EvsmParams, C_FLOAT32_LIMIT, OVERFLOWING_C};
use crate::techniques::{default_params, Frame, Technique, TechniqueBuild};
use anyhow::Context as _;

use super::ambient_occlusion::{ao_grid, ao_views, crop_to_content};
use super::vsm::{VSM_A0, VSM_A3};
use super::SCENARIO_SIZE;
use super::{
    contact_region, debug_image, region_error_in, stage, Finding, Lab, RegionError, Section, Variant, Verdict,
};
use image::RgbaImage;

use crate::app::renderer::Renderer;
use crate::techniques::pcss::{contact_hardening, Pcss, PcssParams};

/// The section's points, in the lecture's order.
pub static SECTIONS: &[Section] = &[
    section!("B1", "Exponential variance shadow maps", "Warp depth with exp(c⁺z) and -exp(-c⁻z), store both warps' two moments, filter like VSM, take the smaller Chebyshev bound (BEYOND.md B1).", "cargo run --release --example evsm -- --eye=-1.6,1.2,0.2 --target=-4,0,-2.4 --fov 45 --size 640x360", "evsm", [b1_evsm_bleeds_less, b1_evsm_leaks_less_at_contacts, b1_evsm_memory], false),
    section!("B2", "Moment shadow maps", "Four moments (z, z², z³, z⁴), filtered like VSM, reconstructed by the Hamburger 4MSM algorithm (BEYOND.md B2).", "cargo run --release --example msm -- --eye=-1.6,1.2,0.2 --target=-4,0,-2.4 --fov 45 --size 640x360", "msm", [b2_msm_bleeds_less_than_vsm, b2_msm_against_evsm2], false),
    section!("B3", "Percentage-closer soft shadows", "A blocker search, the penumbra's width by similar triangles, then PCF that wide: shadows that harden at contact (BEYOND.md B3).", "cargo run --release --example pcss -- --reference-soft 2", "pcss", [b3_contact_hardening, b3_pcss_beats_fixed_pcf], false),
    section!("B4", "Sample distribution shadow maps", "Split the cascades between the nearest and farthest depth the camera actually sees, reduced on the GPU, and fit each cascade to its samples (BEYOND.md B4).", "cargo run --release --example cascaded_shadows -- --split-range depth --partition tight", "cascaded_shadows", [b4_sdsm_beats_the_practical_split], false),
    section!("B5", "Ground-truth AO", "Per pixel, a few slices; in each the highest horizon both ways, clamped to the normal's hemisphere, and the cosine-weighted visible arc in closed form (BEYOND.md B5).", "cargo run --release --example gtao -- --reference", "gtao", [b5_gtao_beats_ssao], false),
];

/// B1: EVSM4 bleeds less than VSM under the stacked occluders, without and with the
/// reduction A = 0.3.
pub fn b1_evsm_bleeds_less(lab: &Lab) -> anyhow::Result<Finding> {
    let (image, e) = lab.bleeding(
        &[
            VSM_A0,
            ("evsm4", "evsm", &["--bleed-reduction", "0"]),
            VSM_A3,
            ("evsm4, A = 0.3", "evsm", &["--bleed-reduction", "0.3"]),
        ],
        50.0,
    )?;
    let [v0, e0, v3, e3] = [e[0], e[1], e[2], e[3]];
    let r = lab.entry("evsm", stage("default")?, None, (640, 360), &[])?;
    let f = Finding::judged(
        v0.pixels > 1000 && e0.excess_light < v0.excess_light && e3.excess_light < v3.excess_light,
        format!("excess light under the stacked occluders ({} px at {}x{}): VSM {:.4}, EVSM4 {:.4} at A = 0; {:.4} and {:.4} at A = 0.3 (holds if EVSM4 is lower at both)", v0.pixels, SCENARIO_SIZE.0, SCENARIO_SIZE.1, v0.excess_light, e0.excess_light, v3.excess_light, e3.excess_light),
    )
    .number("excess light VSM, A = 0", v0.excess_light)
    .number("excess light EVSM4, A = 0", e0.excess_light)
    .number("excess light VSM, A = 0.3", v3.excess_light)
    .number("excess light EVSM4, A = 0.3", e3.excess_light)
    .picture("excess_light.png", "the light VSM and EVSM4 let in under the stacked occluders, without and with the reduction A = 0.3, amplified 50x (dark: none; heat from blue up to red at 0.02; the filtered shadow's edge, brighter than the hard truth, counts too), beside the window where VSM bleeds most, magnified 4x", image);
    // overflow.png and the non-finite texels it prints, from the one call that draws it (drawn
    // after excess_light.png is added: a picture takes the labels drawn since the last one).
    let frame = r.frame();
    let configured = Evsm::new(frame.gpu, frame.scene, r.technique.light(), default_params())?;
    let (overflow, [at_limit, past]) = configured.overflow_image(&frame)?;
    Ok(f.number("c+ at the float32 limit", C_FLOAT32_LIMIT as f64)
        .number("non-finite texels at the limit", at_limit as f64)
        .number("c+ past the limit", OVERFLOWING_C as f64)
        .number("non-finite texels past the limit", past as f64)
        .picture("overflow.png", "EVSM's exponent against float32: at the limit and past it", overflow))
}

/// Mean excess light on receivers whose shadow ray meets its occluder within 15 cm (the
/// contacts), 1280x720, of registry entry `name` with `extra`.
fn contact_leak(lab: &Lab, name: &str, extra: &[&str]) -> anyhow::Result<RegionError> {
    let r = lab.entry(name, stage("default")?, None, (1280, 720), extra)?;
    region_error_in(&r, |scene, receivers| contact_region(scene, receivers, scene.light_dir, 0.15))
}

/// B1: EVSM4 leaks less light at contacts than ESM at the same blur (2 texels).
pub fn b1_evsm_leaks_less_at_contacts(lab: &Lab) -> anyhow::Result<Finding> {
    let esm = contact_leak(lab, "esm", &["--blur", "2"])?;
    let evsm = contact_leak(lab, "evsm", &["--blur", "2"])?;
    Finding::judged(
        esm.pixels > 1000 && evsm.excess_light < esm.excess_light,
        format!(
            "excess light at the contacts ({} px): ESM {:.4}, EVSM4 {:.4} at blur 2 (holds if EVSM4 is lower)",
            esm.pixels, esm.excess_light, evsm.excess_light
        ),
    )
    .number("contact excess light, ESM", esm.excess_light)
    .number("contact excess light, EVSM4", evsm.excess_light)
    .scenario(lab, "contact.png", "the floating plate and the boxes' feet from a low camera", "contact")
}

/// B1: EVSM2 takes VSM's memory, EVSM4 twice.
pub fn b1_evsm_memory(lab: &Lab) -> anyhow::Result<Finding> {
    let bytes = |name: &str| -> anyhow::Result<u64> {
        let r = lab.entry(name, stage("default")?, None, (160, 90), &[])?;
        Ok(crate::techniques::MapInfo::total_bytes(&r.technique.shadow_maps()))
    };
    let (vsm, evsm2, evsm4) = (bytes("vsm")?, bytes("evsm:2")?, bytes("evsm")?);
    Ok(Finding::judged(
        evsm2 == vsm && evsm4 == 2 * vsm,
        format!(
            "shadow maps with the blur's scratch: VSM {} MiB, EVSM2 {} MiB, EVSM4 {} MiB (holds if exactly 1x and 2x)",
            vsm >> 20,
            evsm2 >> 20,
            evsm4 >> 20
        ),
    )
    .number("VSM bytes", vsm as f64)
    .number("EVSM2 bytes", evsm2 as f64)
    .number("EVSM4 bytes", evsm4 as f64))
}

/// B2's experiment: VSM, EVSM2, EVSM4 and MSM under the stacked occluders ([`Lab::bleeding`]).
fn b2_bleeding(lab: &Lab) -> anyhow::Result<(RgbaImage, [RegionError; 4])> {
    lab.memo("b2 bleeding", || {
        let (image, e) =
            lab.bleeding(&[VSM_A0, ("evsm2", "evsm:2", &[]), ("evsm4", "evsm", &[]), ("msm", "msm", &[])], 50.0)?;
        Ok((image, [e[0], e[1], e[2], e[3]]))
    })
}

/// B2: MSM bleeds less than VSM under the stacked occluders.
pub fn b2_msm_bleeds_less_than_vsm(lab: &Lab) -> anyhow::Result<Finding> {
    let (image, [vsm, evsm2, evsm4, msm]) = b2_bleeding(lab)?;
    let cut = 100.0 * (1.0 - msm.excess_light / vsm.excess_light);
    let r = lab.entry("msm", stage("default")?, None, (640, 360), &[])?;
    let f = Finding::judged(
        msm.excess_light < vsm.excess_light,
        format!("excess light under the stacked occluders ({} px at {}x{}): VSM {:.4}, MSM {:.4}, {cut:.0}% less (holds if lower; BEYOND says \"far less\": judge the size yourself)", vsm.pixels, SCENARIO_SIZE.0, SCENARIO_SIZE.1, vsm.excess_light, msm.excess_light),
    )
    .number("excess light VSM", vsm.excess_light)
    .number("excess light MSM", msm.excess_light)
    .number("excess light EVSM2", evsm2.excess_light)
    .number("excess light EVSM4", evsm4.excess_light)
    .picture("excess_light.png", "the light each technique lets in under the stacked occluders, amplified 50x (dark: none; heat from blue up to red at 0.02; the filtered shadow's edge, brighter than the hard truth, counts too), beside the window where VSM bleeds most, magnified 4x", image);
    // quantization_error.png and the pixels it prints, from the one call that draws it (after
    // excess_light.png is added: a picture takes the labels drawn since the last one).
    let frame = r.frame();
    let defaults = crate::techniques::msm::Msm::new(frame.gpu, frame.scene, r.technique.light(), default_params())?;
    let (quantization, off, compared) = defaults.quantization_error_image(&frame)?;
    Ok(f.number("moment bias α, RGBA32F", crate::techniques::msm::ALPHA_FLOAT32 as f64)
    .number("moment bias α, RGBA16", crate::techniques::msm::ALPHA_QUANTIZED as f64)
    .number("pixels compared at 16 and 32 bits", compared as f64)
    .number("pixels off, optimized basis at 16 bits", off[0] as f64)
    .number("pixels off, plain moments at 16 bits", off[1] as f64)
    .picture("quantization_error.png", &format!("the msm example's own picture, 640x360: where MSM's shadow at 16 bits differs from its shadow at 32 bits, through the optimized basis and as plain moments (the difference amplified 20x: dark blue none, red {} and more)", crate::techniques::msm::QUANTIZATION_OFF), quantization))
}

/// B2: MSM bleeds less than EVSM2 (at EVSM4's memory).
pub fn b2_msm_against_evsm2(lab: &Lab) -> anyhow::Result<Finding> {
    let (_, [_, evsm2, _, msm]) = b2_bleeding(lab)?;
    Ok(Finding::judged(
        msm.excess_light < evsm2.excess_light,
        format!(
            "excess light under the stacked occluders (B2's first picture): MSM {:.4}, EVSM2 {:.4} (holds if MSM is lower)",
            msm.excess_light, evsm2.excess_light
        ),
    )
    .number("excess light MSM", msm.excess_light)
    .number("excess light EVSM2", evsm2.excess_light))
}

/// PCSS's penumbra may be this many times wider or narrower than the soft reference's.
/// Measured (1024² map, defaults, the `gaps` stage): directional 2°: 1.25× at the 0.25 m gap,
/// 1.11× at 1 m; point light of radius 0.3: 1.44×, 1.21× (the averaged blocker depth
/// over-estimates the gap where the search also finds the plate's far side).
pub const PCSS_WIDTH_FACTOR: f32 = 1.6;

/// B3: contact hardening: the penumbra's 10–90% width at gaps 0.25 m and 1 m, PCSS beside
/// the soft reference, directional (2°) and point (R = 0.3).
pub fn b3_contact_hardening(lab: &Lab) -> anyhow::Result<Finding> {
    use crate::techniques::pcss::{contact_view, PcssParams};
    use crate::techniques::LightKind;
    let mut f = Finding::judged(true, String::new());
    let mut holds = true;
    let mut said = Vec::new();
    let mut tiles = Vec::new();
    for (kind, params) in [
        (LightKind::Directional, default_params::<PcssParams>()),
        (LightKind::Point, PcssParams { light_size: 0.3, ..default_params() }),
    ] {
        // contact_hardening's measurement, with its pictures: the widths the table gives are
        // the ones the picture prints.
        let view = contact_view(&lab.gpu, &params, kind, (1024, 512), 256)?;
        let w = &view.widths;
        let (pn, pf, rn, rf) = (
            w[0].pcss.metres().unwrap_or(0.0),
            w[1].pcss.metres().unwrap_or(0.0),
            w[0].reference.metres().unwrap_or(0.0),
            w[1].reference.metres().unwrap_or(0.0),
        );
        let near_truth = |p: f32, r: f32| p < r * PCSS_WIDTH_FACTOR && r < p * PCSS_WIDTH_FACTOR;
        holds &= rf > 2.0 * rn && pf > 2.0 * pn && near_truth(pn, rn) && near_truth(pf, rf);
        said.push(format!(
            "{kind:?}: {:.1} / {:.1} mm at {} m, {:.1} / {:.1} mm at {} m",
            pn * 1e3,
            rn * 1e3,
            w[0].gap,
            pf * 1e3,
            rf * 1e3,
            w[1].gap
        ));
        let mm = |a: f32, b: f32| format!("{:.1} mm at {} m, {:.1} mm at {} m", a * 1e3, w[0].gap, b * 1e3, w[1].gap);
        if kind == LightKind::Directional {
            tiles.push(Some(Tile { image: view.lit, label: format!("pcss, directional light ({})", mm(pn, pf)) }));
            let label = format!("soft reference ({})", mm(rn, rf));
            tiles.push(Some(Tile { image: view.reference, label }));
        }
        let k = format!("{kind:?}").to_lowercase();
        f = f
            .number(&format!("{k} PCSS width near (m)"), pn as f64)
            .number(&format!("{k} reference width near (m)"), rn as f64);
        f = f
            .number(&format!("{k} PCSS width far (m)"), pf as f64)
            .number(&format!("{k} reference width far (m)"), rf as f64);
    }
    f.verdict = if holds { Verdict::Holds } else { Verdict::DoesNotHold };
    f.judged_by = format!("10-90% penumbra width, PCSS / soft reference: {} (holds if both widen over 2x from the near gap to the far one and PCSS stays within {PCSS_WIDTH_FACTOR}x of the truth)", said.join("; "));
    Ok(f.picture(
        "pcss_contact.png",
        "the gaps stage from above, 1024x512, the frame measured: PCSS against the soft reference (256 rays a pixel) at the two gaps, each label the 10-90% penumbra widths measured there",
        grid(tiles, 1, image::Rgba([0, 0, 0, 255])),
    ))
}

/// B3: PCSS's MAE against the 2° soft reference (640x360) below fixed-width PCF's at its best
/// width (N = 1, 3, …, 15).
pub fn b3_pcss_beats_fixed_pcf(lab: &Lab) -> anyhow::Result<Finding> {
    let model = LightModel::Soft { radius: 2.0, samples: 64 };
    let pcss =
        lab.entry("pcss", stage("default")?, None, (640, 360), &["--light-angle", "2"])?.reference(model)?.metrics.mae;
    let mut best = (f64::INFINITY, 0);
    let mut f = Finding::judged(true, String::new());
    for kernel in (1..=15).step_by(2) {
        let mae = lab
            .entry("pcf:grid", stage("default")?, None, (640, 360), &["--kernel", &kernel.to_string()])?
            .reference(model)?
            .metrics
            .mae;
        f = f.number(&format!("MAE, PCF {kernel}x{kernel}"), mae);
        if mae < best.0 {
            best = (mae, kernel);
        }
    }
    f.verdict = if pcss < best.0 { Verdict::Holds } else { Verdict::DoesNotHold };
    f.judged_by = format!("MAE against the 2 deg soft reference: PCSS {pcss:.5}, the best fixed PCF ({0}x{0}) {1:.5} (holds if PCSS is lower)", best.1, best.0);
    let gaps = penumbra_crops(lab, best.1, model)?;
    f.number("MAE, PCSS", pcss).picture(
        "gaps.png",
        &format!("the gaps stage (plates at different heights over the ground), where the penumbras differ most, magnified 4x: the shadow factor of the 2 deg soft reference, of PCSS and of the best fixed PCF ({0}x{0}) on the default stage: PCSS's penumbra widens with the gap, the fixed kernel's does not", best.1),
        gaps,
    )
    .scenario(lab, "soft.png", "a 2 deg sun; PCSS, PCF, VSM, ESM and MSM against the soft reference", "soft")
}

/// B3's crops: on the `gaps` stage (640x360), the window where PCSS and the fixed PCF
/// (`kernel`) differ most, magnified 4x: the soft reference's, PCSS's and the PCF's shadow
/// factor side by side.
fn penumbra_crops(lab: &Lab, kernel: u32, model: LightModel) -> anyhow::Result<image::RgbaImage> {
    let pcss = lab.entry("pcss", stage("gaps")?, None, (640, 360), &["--light-angle", "2"])?;
    let pcf = lab.entry("pcf:grid", stage("gaps")?, None, (640, 360), &["--kernel", &kernel.to_string()])?;
    let truth = pcss.reference(model)?;
    let (a, b) = (pcss.main_pass.visibility(), pcf.main_pass.visibility());
    let differ: Vec<f32> = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).collect();
    let [x, y, cw, ch] = crate::report::heaviest_window(&differ, 640, 360, (106, 60));
    let crop = |v: &[f32], label: String| {
        let img = crate::report::gray_image(v, 640, 360);
        let img = image::imageops::crop_imm(&img, x, y, cw, ch).to_image();
        Some(crate::report::Tile { image: super::magnified(&img, 4), label })
    };
    let tiles = vec![
        crop(&truth.reference, "soft reference, 2 deg".into()),
        crop(&a, "PCSS".into()),
        crop(&b, format!("PCF {kernel}x{kernel}")),
    ];
    Ok(crate::report::grid(tiles, 3, image::Rgba([20, 20, 24, 255])))
}

/// Mismatch (% of receivers) and median / p95 pixels per texel of 4 cascades of 1024² on
/// `scene` at `size` with the split range and partition given (B4's variants; the tests
/// measure more of them).
pub fn cascade_score(
    lab: &Lab,
    scene: &str,
    split: &str,
    partition: &str,
    size: (u32, u32),
) -> anyhow::Result<(f64, f32, f32)> {
    let flags = ["--cascades", "4", "--shadow-size", "1024", "--split-range", split, "--partition", partition];
    let r = lab.entry("cascaded_shadows", stage(scene)?, None, size, &flags)?;
    let d = r.main_pass.texel_density().context("texel density")?;
    Ok((r.reference(LightModel::Hard)?.metrics.mismatch_pct, d.0, d.1))
}

/// Four 1024² cascades with the split range and partition given, as a picture's variant.
fn cascades(label: &'static str, split: &'static str) -> Variant<'static> {
    let flags: &'static [&'static str] = match split {
        "planes" => &["--cascades", "4", "--shadow-size", "1024", "--split-range", "planes", "--partition", "slice"],
        _ => &["--cascades", "4", "--shadow-size", "1024", "--split-range", "depth", "--partition", "tight"],
    };
    (label, "cascaded_shadows", flags)
}

/// B4: SDSM (cascades split between the nearest and farthest visible depth, tight
/// partitions) scores better than the practical split of [near, far] at the same memory: on
/// the default stage by mismatch, on the street by texel density (both 640x360).
pub fn b4_sdsm_beats_the_practical_split(lab: &Lab) -> anyhow::Result<Finding> {
    let variants = [cascades("practical split", "planes"), cascades("SDSM", "depth")];
    let (errors, m) = lab.error_views(&stage("default")?, None, (640, 360), &variants, 2)?;
    let (density, d) = lab.density_views(&stage("large")?, None, (640, 360), &variants, 2)?;
    let (planes, sdsm) = (m[0].mismatch_pct, m[1].mismatch_pct);
    let (lp, ls) = (d[0], d[1]);
    Ok(Finding::judged(
        sdsm < planes && ls.median < lp.median && ls.p95 < lp.p95,
        format!("at 640x360: default stage mismatch, practical split {planes:.2}%, SDSM {sdsm:.2}%; street px per texel (median / p95): practical {:.2} / {:.2}, SDSM {:.2} / {:.2} (holds if SDSM wins all three)", lp.median, lp.p95, ls.median, ls.p95),
    )
    .number("mismatch %, practical split, default", planes)
    .number("mismatch %, SDSM, default", sdsm)
    .number("false shadow %, practical split, default", m[0].false_shadow_pct)
    .number("false shadow %, SDSM, default", m[1].false_shadow_pct)
    .number("missing shadow %, practical split, default", m[0].missing_shadow_pct)
    .number("missing shadow %, SDSM, default", m[1].missing_shadow_pct)
    .number("px per texel median, practical, street", lp.median as f64)
    .number("px per texel median, SDSM, street", ls.median as f64)
    .number("px per texel p95, practical, street", lp.p95 as f64)
    .number("px per texel p95, SDSM, street", ls.p95 as f64)
    .picture(
        "street_texels.png",
        "screen pixels per texel on the street (blue: sharp, red: blocky), four 1024² cascades split over [near, far] against SDSM's split over the visible depths",
        density,
    )
    .picture(
        "default_errors.png",
        "the default stage's error against the ray-traced truth (red: false shadow, blue: missing), the same two splits",
        errors,
    ))
}

/// B5: GTAO's MAE below and correlation above both SSAO variants at equal samples per pixel
/// and radius, against ray-traced AO on the default view.
pub fn b5_gtao_beats_ssao(lab: &Lab) -> anyhow::Result<Finding> {
    let ([g, h, c], views) = ao_views(lab)?;
    let (picture, note) = ao_grid(&views, &[0, 1, 2, 3]);
    let r = lab.entry("gtao", stage("default")?, None, (640, 360), &[])?;
    Ok(Finding::judged(
        g.0 < h.0 && g.0 < c.0 && g.1 > h.1 && g.1 > c.1,
        format!("against ray-traced AO: GTAO MAE {:.4}, correlation {:.3}; SSAO hemisphere {:.4}, {:.3}; SSAO crytek {:.4}, {:.3} (holds if GTAO is best on both)", g.0, g.1, h.0, h.1, c.0, c.1),
    )
    .number("MAE GTAO", g.0)
    .number("correlation GTAO", g.1)
    .number("MAE SSAO hemisphere", h.0)
    .number("MAE SSAO crytek", c.0)
    .picture("gtao_ssao.png", &format!("the default view at 640x360, the very frames scored: ray-traced AO, GTAO and the two SSAO variants at GTAO's samples per pixel and radius (white: open, black: occluded; {note})"), picture)
    .picture("gtao_blurred.png", "GTAO on the default stage, blurred", crop_to_content(&debug_image(&r, "blurred.png")?)))
}

// ---------------------------------------------------------------------------------------------
// The evsm example's measurements: the float32 limit on the frame it drew
// ---------------------------------------------------------------------------------------------

/// The float32 limit measured on the example's map: non-finite texels at the configured
/// exponent, at the limit and past it, and the largest finite exponent by bisection.
pub fn evsm_example_measurements(
    frame: &Frame,
    light: Light,
    params: &EvsmParams,
) -> anyhow::Result<serde_json::Value> {
    let (gpu, scene) = (frame.gpu, frame.scene);
    let configured = Evsm::new(gpu, scene, light, params.clone())?;
    let non_finite_at = |c: f32| -> anyhow::Result<usize> {
        let mut v = configured.with_exponent(gpu, scene, c)?;
        v.render_shadows(frame, &mut Timings::default());
        Ok(v.non_finite_texels())
    };
    let mut overflow = serde_json::Map::new();
    for c in [params.c_pos, C_FLOAT32_LIMIT, OVERFLOWING_C] {
        overflow.insert(format!("c_pos_{c}"), serde_json::json!(non_finite_at(c)?));
    }
    // The largest exponent whose map stays finite here, by bisection (a GPU's exp and the
    // blur's sums round, so the bound is not exactly the theoretical one).
    let (mut lo, mut hi) = (0.0f32, OVERFLOWING_C);
    for _ in 0..12 {
        let mid = 0.5 * (lo + hi);
        if non_finite_at(mid)? == 0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    // B1's figures: the excess light under the stacked occluders without and with VSM's
    // reduction (the section's command sees them from the bleeding scenario's camera).
    let reduction = if params.bound.bleed_reduction > 0.0 {
        params.bound.bleed_reduction
    } else {
        crate::techniques::vsm::DEFAULT_REDUCTION
    };
    let mut variants: Vec<(String, Box<dyn Technique>)> = Vec::new();
    for a in [0.0, reduction] {
        let mut p = params.clone();
        p.bound.bleed_reduction = a;
        variants.push((format!("reduction_{a}"), Box::new(Evsm::new(gpu, scene, light, p)?)));
    }
    let bleeding = super::stacked_bleeding_of(frame, light, variants)?;
    Ok(serde_json::json!({
        "bleeding_in_stacked_occluder_region": bleeding,
        "bleeding_note": "receivers whose ray to the light crosses the stacked occluders' box; excess_light = mean of max(0, v - v_ref) there",
        "float32_limit_c": C_FLOAT32_LIMIT,
        "largest_finite_c_pos_measured": lo,
        "non_finite_texels": overflow,
        "memory": { "moments_bytes": configured.moments_bytes(), "with_blur_scratch_and_mips": configured.map_bytes() },
    }))
}

/// The msm example's measurements: its technique's own, and B2's figure, the excess light under
/// the stacked occluders as configured (the section's command sees them from the bleeding
/// scenario's camera).
pub fn msm_example_measurements(
    r: &Renderer,
    params: &crate::techniques::msm::MsmParams,
) -> anyhow::Result<serde_json::Value> {
    let frame = r.frame();
    let mut measurements = r.technique.measurements(&frame, &r.main_pass)?;
    if measurements.is_null() {
        measurements = serde_json::json!({});
    }
    let light = r.technique.light();
    let msm = crate::techniques::msm::Msm::new(frame.gpu, frame.scene, light, params.clone())?;
    measurements["bleeding_in_stacked_occluder_region"] =
        super::stacked_bleeding_of(&frame, light, vec![("as_configured".into(), Box::new(msm))])?;
    measurements["bleeding_note"] = "receivers whose ray to the light crosses the stacked occluders' box; excess_light = mean of max(0, v - v_ref) there".into();
    Ok(measurements)
}

/// The pcss example's measurements: its technique's step costs on the frame drawn, and B3's
/// contact hardening on the `gaps` stage with the example's light size.
pub fn pcss_example_measurements(r: &Renderer, params: &PcssParams) -> anyhow::Result<serde_json::Value> {
    let frame = r.frame();
    let mut measurements = r.technique.measurements(&frame, &r.main_pass)?;
    let kind = Pcss::new(frame.gpu, frame.scene, r.technique.light(), params.clone())?.light_kind();
    measurements["penumbra"] = serde_json::json!(contact_hardening(frame.gpu, params, kind)?);
    measurements["penumbra_note"] = "10%-90% width of the shadow edge on the ground of the `gaps` stage, seen from straight above at 1024x512, for each plate's gap; the reference traces the same light with 256 rays per pixel (contact.png shows it at 512x256, 64 rays)".into();
    Ok(measurements)
}
