//! V. Variance shadow maps: the section's rows of the lecture page and the experiments that judge them.

use super::{
    debug_image, region_error, shadow_passes_alone, stacked_region, stage, Finding, Lab, RegionError, Section, Variant,
    SCENARIO_SIZE,
};
use crate::app::renderer::Renderer;
use crate::app::scenarios;
use crate::reference::{self, compare_visibility, LightModel, Tracer};
use crate::scene::Light;
use crate::techniques::moments::MomentParams;
use crate::techniques::vsm::ChebyshevParams;
use crate::techniques::vsm::{Vsm, VsmParams, DEFAULT_REDUCTION};
use crate::techniques::{default_params, Frame, MainPass, TechniqueBuild};
use image::RgbaImage;

/// The section's points, in the lecture's order.
pub static SECTIONS: &[Section] = &[
    section!("V1", "Two moments", "VSM stores the expectation of depth and of its square: a two-component texture (V3's experiment reads them back).", "cargo run --release --example vsm", "vsm", [], true),
    section!("V2", "Moments average linearly", "Both moments of a blend of two distributions are the same blend of their moments, for z and for z²: filtering the map filters the distributions (F8's picture plots such a blend).", "cargo run --release --example vsm", "vsm", [], true),
    section!("V3", "One texel, one depth", "Unfiltered, a texel is a distribution with a single value: E[z] = z, E[z²] = z².", "cargo run --release --example vsm -- --blur 0 --moment-bias false", "vsm", [v3_one_texel_one_depth], true),
    section!("V4", "The variance", "σ² = E[z²] - E[z]² (V3's experiment reads both moments back).", "cargo run --release --example vsm", "vsm", [], true),
    section!("V5", "Chebyshev's bound", "Lighting from μ and σ² by the one-sided Chebyshev (Cantelli) inequality: P(z) = σ² / (σ² + (z - μ)²) for z > μ (techniques::vsm::chebyshev_upper_bound; V9's pictures show where the bound bleeds).", "cargo run --release --example vsm", "vsm", [], true),
    section!("V6", "The algorithm", "Write z and z² into the map; optionally blur it; in the shader read μ and σ²; a receiver nearer than μ is lit, otherwise Chebyshev's bound (V3's picture).", "cargo run --release --example vsm", "vsm", [], true),
    section!("V7", "The moment bias removes almost all acne", "Model the texel as a small plane with linearly varying depth: take the depth's gradient from dFdx/dFdy and store z² + ¼((∂z/∂x)² + (∂z/∂y)²) as the second moment. The lecture says this removes almost all shadow acne.", "cargo run --release --example vsm -- --moment-bias false", "vsm", [v7_moment_bias], false),
    section!("V8", "More memory, light bleeding", "Pros: filterable, fairly simple. Cons: more memory, and light bleeding.", "cargo run --release --example vsm -- --eye=-1.6,1.2,0.2 --target=-4,0,-2.4 --fov 45 --size 640x360", "vsm", [v8_memory_and_bleeding], false),
    section!("V9", "Light bleeding and its partial fix", "Bleeding appears where σ² is large (very different depths in nearby texels). Partial fix: treat small lighting values as 0 and rescale the rest to [0, 1]; the constant depends on the scene.", "cargo run --release --example vsm -- --bleed-reduction 0.3 --eye=-1.6,1.2,0.2 --target=-4,0,-2.4 --fov 45 --size 640x360", "vsm", [v9_bleeding_reduction], false),
];

/// The stored moments of a coarse VSM (128², no blur): a coarse map makes ¼|∇z|² stand far
/// above float32's resolution of z².
fn vsm_moments(lab: &Lab, moment_bias: bool) -> anyhow::Result<(Vec<[f32; 2]>, usize)> {
    use crate::techniques::vsm::{Vsm, VsmParams};
    let scene = stage("default")?;
    let p = VsmParams {
        moment_bias,
        bound: ChebyshevParams { bleed_reduction: 0.0, ..default_params() },
        map: MomentParams { blur: 0, shadow_size: 128, ..default_params() },
    };
    let mut vsm = Vsm::new(&lab.gpu, &scene, Vsm::default_light(&scene), p)?;
    shadow_passes_alone(lab, &scene, &mut vsm)?;
    Ok((vsm.moments(), vsm.map_size() as usize))
}

/// V1, V3: a texel stores (z, z²): read back without the moment bias, E[z²] = E[z]².
pub fn v3_one_texel_one_depth(lab: &Lab) -> anyhow::Result<Finding> {
    let (m, _) = vsm_moments(lab, false)?;
    let written: Vec<&[f32; 2]> = m.iter().filter(|t| t[0] < 1.0).collect();
    let worst = written.iter().map(|t| (t[1] - t[0] * t[0]).abs()).fold(0.0f32, f32::max);
    // The picture as the section's command renders it: unfiltered moments, no moment bias.
    let r = lab.entry("vsm", stage("default")?, None, (640, 360), &["--blur", "0", "--moment-bias", "false"])?;
    Ok(Finding::judged(
        written.len() > 2_000 && worst <= 2e-7,
        format!("{} written texels: |E[z²] - E[z]²| at most {worst:.1e} (holds within 2e-7, float32's rounding of z² near 0.25)", written.len()),
    )
    .number("texels written", written.len() as f64)
    .number("worst |E[z²] - z²|", worst as f64)
    .picture("vsm.png", "the default stage with VSM unfiltered (--blur 0, no moment bias): each texel holds one depth, so Chebyshev's bound is a hard compare and the shadow edges show the map's texels", r.main_pass.lit()))
}

/// V7's formula, read back: with the moment bias, on planar neighbourhoods of the sloped
/// ground, E[z²] − z² is ¼((∂z/∂x)² + (∂z/∂y)²), the gradient from the neighbouring texels.
/// Returns (texels checked, worst relative error).
pub fn v7_gradient_term(lab: &Lab) -> anyhow::Result<(usize, f32)> {
    let (m, n) = vsm_moments(lab, true)?;
    let z = |i: usize, j: usize| m[j * n + i][0];
    let (mut checked, mut worst) = (0, 0.0f32);
    for j in 4..n - 4 {
        for i in 4..n - 4 {
            let nb = [z(i - 1, j), z(i + 1, j), z(i, j - 1), z(i, j + 1), z(i, j)];
            // Planar and written: the second differences vanish.
            if nb.iter().any(|v| *v >= 1.0)
                || (z(i + 1, j) - 2.0 * z(i, j) + z(i - 1, j)).abs() > 1e-7
                || (z(i, j + 1) - 2.0 * z(i, j) + z(i, j - 1)).abs() > 1e-7
            {
                continue;
            }
            let (dx, dy) = ((z(i + 1, j) - z(i - 1, j)) * 0.5, (z(i, j + 1) - z(i, j - 1)) * 0.5);
            let expected = 0.25 * (dx * dx + dy * dy);
            // Well above the rounding of z² (ulp ≈ 3e-8 near 0.25).
            if expected < 2e-6 {
                continue;
            }
            let t = m[j * n + i];
            worst = worst.max(((t[1] - t[0] * t[0]) - expected).abs() / expected);
            checked += 1;
        }
    }
    Ok((checked, worst))
}

/// False shadow (% of receivers facing the light, 1280x720) of VSM with the moment bias off
/// and on, at blur 2 and without blur.
pub fn moment_bias_scores(lab: &Lab) -> anyhow::Result<[(f64, f64); 2]> {
    use crate::techniques::vsm::{Vsm, VsmParams};
    let fs = |moment_bias, blur| -> anyhow::Result<f64> {
        let p = VsmParams {
            moment_bias,
            bound: ChebyshevParams { bleed_reduction: 0.0, ..default_params() },
            map: MomentParams { blur, ..default_params() },
        };
        Ok(lab
            .build::<Vsm>(stage("default")?, None, (1280, 720), p)?
            .reference(LightModel::Hard)?
            .metrics
            .false_shadow_pct)
    };
    Ok([(fs(false, 2)?, fs(true, 2)?), (fs(false, 0)?, fs(true, 0)?)])
}

/// Acne: receivers darkened (shadow factor below 0.99) although the ray-traced truth lights
/// them and everything within 6 pixels, on smooth surfaces (normals within 11° over the 13×13
/// window) facing the light by N·L ≥ `facing`: away from every shadow edge and crease, where
/// only self-shadowing can darken them. Returns (such receivers, how many are darkened).
pub fn acne_pixels(r: &Renderer, facing: f32) -> anyhow::Result<(usize, usize)> {
    let (checked, mask) = acne_mask(r, facing, 6)?;
    Ok((checked, mask.iter().filter(|a| **a).count()))
}

/// [`acne_pixels`]' receivers checked, and per pixel whether it is acne, with the window's
/// half side `radius` (6 there: 13×13).
pub fn acne_mask(r: &Renderer, facing: f32, radius: usize) -> anyhow::Result<(usize, Vec<bool>)> {
    let checked = acne_receivers(r, facing, radius)?;
    Ok((checked.len(), acne_among(r, &checked)))
}

/// The receivers [`acne_mask`] checks, as pixel indices: they depend on the scene, the view,
/// the light and the truth, not on the shadow the technique drew, so a sweep over one view
/// finds them once.
pub fn acne_receivers(r: &Renderer, facing: f32, radius: usize) -> anyhow::Result<Vec<usize>> {
    let truth = r.reference(LightModel::Hard)?;
    let (w, h) = (r.view.width as usize, r.view.height as usize);
    let normals = r.main_pass.normals();
    let receivers = r.main_pass.receivers(&r.view);
    let light = r.technique.light();
    let k = radius;
    let mut checked = Vec::new();
    for y in k..h.saturating_sub(k) {
        for x in k..w.saturating_sub(k) {
            let i = y * w + x;
            let Some((p, _)) = receivers.points[i] else { continue };
            let window = |f: &dyn Fn(usize) -> bool| (y - k..=y + k).all(|yy| (x - k..=x + k).all(|xx| f(yy * w + xx)));
            if normals[i].dot(light.to_light(p)) >= facing
                && window(&|j| truth.mask[j] && truth.reference[j] == 1.0)
                && window(&|j| normals[j].dot(normals[i]) > 0.98)
            {
                checked.push(i);
            }
        }
    }
    Ok(checked)
}

/// Per pixel, whether it is one of `checked` ([`acne_receivers`]) and darkened in `r`'s frame.
pub fn acne_among(r: &Renderer, checked: &[usize]) -> Vec<bool> {
    let vis = r.main_pass.visibility();
    let mut acne = vec![false; vis.len()];
    for &i in checked {
        acne[i] = vis[i] < 0.99;
    }
    acne
}

/// The lit frame with `mask`'s pixels red, cropped to `crop` (x, y, w, h) and magnified by
/// the largest whole factor that keeps it within 640x360, nearest neighbour.
fn marked_crop(lit: &RgbaImage, mask: &[bool], [x, y, cw, ch]: [u32; 4]) -> RgbaImage {
    let mut lit = lit.clone();
    let w = lit.width();
    for (i, _) in mask.iter().enumerate().filter(|(_, a)| **a) {
        lit.put_pixel(i as u32 % w, i as u32 / w, image::Rgba([230, 40, 40, 255]));
    }
    super::magnified(&image::imageops::crop_imm(&lit, x, y, cw, ch).to_image(), crop_zoom(cw, ch))
}

/// How much [`marked_crop`] magnifies a `cw`×`ch` crop of the 640x360 view.
fn crop_zoom(cw: u32, ch: u32) -> u32 {
    (640 / cw).min(360 / ch).max(1)
}

/// V7: the dFdx/dFdy moment bias "removes almost all shadow acne", judged where acne is
/// what goes wrong: the acne scenario's grazing light on the sphere and torus (640x360,
/// unblurred, VSM's variance floor at 1e-12 so that the floor does not hide the acne the
/// bias must remove), the acne pixels ([`acne_pixels`], N·L ≥ 0.05) without and with the
/// bias: at least 90% of them removed. The stored term is checked beside it.
pub fn v7_moment_bias(lab: &Lab) -> anyhow::Result<Finding> {
    use crate::techniques::vsm::{Vsm, VsmParams};
    let (checked, worst) = v7_gradient_term(lab)?;
    let acne = scenarios::scenario("acne")?;
    let mut tiles = Vec::new();
    let mut unbiased = None;
    let mut count = |moment_bias, min_variance: f32| -> anyhow::Result<(usize, usize)> {
        let p = VsmParams {
            moment_bias,
            bound: ChebyshevParams { min_variance, bleed_reduction: 0.0 },
            map: MomentParams { blur: 0, ..default_params() },
        };
        let r = lab.build::<Vsm>(acne.scene()?, None, (640, 360), p)?;
        let (checked, mask) = acne_mask(&r, 0.05, 6)?;
        let n = mask.iter().filter(|a| **a).count();
        let bias = if moment_bias { "with" } else { "without" };
        let label = format!("VSM {bias} the moment bias, floor {min_variance:e}\n{n} acne pixels (red)");
        let (lit, crop) = (r.main_pass.lit(), acne.crop(&r.view));
        tiles.push(crate::report::Tile { image: marked_crop(&lit, &mask, crop), label });
        if !moment_bias && unbiased.is_none() {
            unbiased = Some((lit, mask));
        }
        Ok((checked, n))
    };
    const FLOOR: f32 = 1e-12;
    const WINDOW: (u32, u32) = (160, 90);
    let ((n, off), (_, on)) = (count(false, FLOOR)?, count(true, FLOOR)?);
    let (_, floor) = count(false, 1e-7)?;
    // The fourth cell: where the unbiased acne is densest, magnified 4x, so that its pattern
    // (stripes along the sphere's and torus's slopes) can be seen.
    if let Some((lit, mask)) = unbiased {
        let weight: Vec<f32> = mask.iter().map(|&a| if a { 1.0 } else { 0.0 }).collect();
        let window = crate::report::heaviest_window(&weight, lit.width(), lit.height(), WINDOW);
        let label = format!(
            "without the bias, floor {FLOOR:e}: where the acne\nis densest, magnified {}x",
            crop_zoom(window[2], window[3])
        );
        tiles.push(crate::report::Tile { image: marked_crop(&lit, &mask, window), label });
    }
    let removed = if off > 0 { 100.0 * (1.0 - on as f64 / off as f64) } else { 0.0 };
    Finding::judged(
        off > 0 && removed >= 90.0 && checked > 500 && worst < 0.05,
        format!("under a grazing light, the variance floor at {FLOOR:e}, of {n} lit receivers away from every edge: {off} darkened (acne) without the bias, {on} with it, {removed:.0}% removed (the default variance floor 1e-7 alone leaves {floor}); the stored term matches ¼|∇z|² within {:.1}% on {checked} sloped texels (holds if there is acne and at least 90% of it is removed)", worst * 100.0),
    )
    .number("lit receivers checked", n as f64)
    .number("acne pixels, bias off, floor 1e-12", off as f64)
    .number("acne pixels, bias on, floor 1e-12", on as f64)
    .number("acne pixels, bias off, floor 1e-7", floor as f64)
    .number("% removed by the bias", removed)
    .picture(
        "acne_marked.png",
        &format!(
            "the acne scenario's region, unblurred VSM: the receivers counted as acne in red; the fourth tile magnified {}x",
            crop_zoom(WINDOW.0, WINDOW.1)
        ),
        crate::report::grid(tiles.into_iter().map(Some).collect(), 2, image::Rgba([20, 20, 24, 255])),
    )
    .scenario(lab, "acne.png", "a grazing light; the crops magnified (red: false shadow, blue: missing)", "acne")
}

/// VSM without and with the reduction A = 0.3, as [`Lab::bleeding`]'s variants.
pub(super) const VSM_A0: Variant = ("vsm", "vsm", &["--bleed-reduction", "0"]);
pub(super) const VSM_A3: Variant = ("vsm, A = 0.3", "vsm", &["--bleed-reduction", "0.3"]);

/// Under the stacked occluders ([`Lab::bleeding`]): the picture, and VSM's error without and
/// with the reduction A = 0.3.
pub(super) fn vsm_bleeding(lab: &Lab) -> anyhow::Result<(RgbaImage, RegionError, RegionError)> {
    lab.memo("vsm bleeding", || {
        let (image, e) = lab.bleeding(&[VSM_A0, VSM_A3], 50.0)?;
        Ok((image, e[0], e[1]))
    })
}

/// V8: VSM needs more memory than a depth map (two float32 moments against one 32-bit
/// depth) and bleeds light.
pub fn v8_memory_and_bleeding(lab: &Lab) -> anyhow::Result<Finding> {
    let r = lab.entry("vsm", stage("default")?, None, (320, 180), &["--shadow-size", "1024"])?;
    let depth = lab.entry("pcf:hardware", stage("default")?, None, (320, 180), &["--shadow-size", "1024"])?;
    let bytes = |r: &Renderer| crate::techniques::MapInfo::total_bytes(&r.technique.shadow_maps()) as f64;
    let (vsm, pcf) = (bytes(&r), bytes(&depth));
    let (image, e) = lab.bleeding(&[("pcf, nearest", "pcf:nearest", &[]), VSM_A0], 50.0)?;
    let (hard, off) = (e[0], e[1]);
    Ok(Finding::judged(
        vsm > pcf && off.excess_light > 0.005,
        format!("at 1024²: VSM's maps {:.0} MiB against a depth map's {:.0} MiB; under the stacked occluders ({} px at {}x{}) VSM's excess light is {:.4}, the depth map's {:.4} (holds if more memory and excess light above 0.005)", vsm / 1048576.0, pcf / 1048576.0, off.pixels, SCENARIO_SIZE.0, SCENARIO_SIZE.1, off.excess_light, hard.excess_light),
    )
    .number("VSM map bytes", vsm)
    .number("depth map bytes", pcf)
    .number("excess light under the stacked occluders, VSM", off.excess_light)
    .number("excess light under the stacked occluders, depth map", hard.excess_light)
    .picture(
        "bleeding.png",
        "what VSM pays for filtering: under the stacked occluders the depth map (hard compares) lets almost no light in, VSM does; the light brighter than the truth, amplified 50x (dark: none; heat from blue up to red at 0.02; the filtered shadow's edge, brighter than the hard truth, counts too), beside the window where VSM bleeds most, magnified 4x",
        image,
    ))
}

/// V9: light bleeding where σ² is large, and the reduction (A = 0.3) lowers it.
pub fn v9_bleeding_reduction(lab: &Lab) -> anyhow::Result<Finding> {
    let (image, off, on) = vsm_bleeding(lab)?;
    let r = lab.entry("vsm", stage("default")?, None, (640, 360), &[])?;
    Ok(Finding::judged(
        off.pixels > 1000 && off.excess_light > 0.005 && on.excess_light < off.excess_light && on.mae < off.mae,
        format!("under the stacked occluders ({} px at {}x{}): excess light {:.4} -> {:.4} and MAE {:.4} -> {:.4} with the reduction A = 0.3 (holds if bleeding shows, above 0.005, and the reduction lowers both)", off.pixels, SCENARIO_SIZE.0, SCENARIO_SIZE.1, off.excess_light, on.excess_light, off.mae, on.mae),
    )
    .number("excess light, A = 0", off.excess_light)
    .number("excess light, A = 0.3", on.excess_light)
    .number("MAE, A = 0", off.mae)
    .number("MAE, A = 0.3", on.mae)
    .picture("excess_light.png", "the bleeding made visible: the light VSM lets in under the stacked occluders, amplified 50x (dark: none; heat from blue up to red at 0.02; the filtered shadow's edge, brighter than the hard truth, counts too), without and with the reduction A = 0.3, beside the window where it bleeds most, magnified 4x", image)
    .picture(
        "bleeding.png",
        &format!(
            "the vsm example's own picture of the stacked occluders: bleeding, and the reduction p' = linstep(A, 1, p) at A = {}",
            crate::techniques::vsm::DEFAULT_REDUCTION
        ),
        debug_image(&r, "bleeding.png")?,
    ))
}

// ---------------------------------------------------------------------------------------------
// The vsm example's measurements: V7 and V9 on the frame it drew
// ---------------------------------------------------------------------------------------------

/// V7 and V9 measured on the example's frame, against the ray-traced reference: false shadow
/// with the moment bias off and on (as configured, and unblurred); the bleeding inside the
/// stacked occluders' shadow with the reduction off and on; V8's memory.
pub fn vsm_example_measurements(frame: &Frame, light: Light, params: &VsmParams) -> anyhow::Result<serde_json::Value> {
    let (gpu, scene) = (frame.gpu, frame.scene);
    let configured = Vsm::new(gpu, scene, light, params.clone())?;
    let pass = MainPass::new(&gpu.gl, frame.view.width, frame.view.height)?;
    let mut probe = configured.variant(gpu, scene, params.moment_bias, params.bound.bleed_reduction)?;
    pass.render(frame, &mut probe);
    let receivers = pass.receivers(frame.view);
    let mask = receivers.mask();
    let truth = reference::visibility(&Tracer::new(scene), &receivers, light, LightModel::Hard);
    let render = |mut v: Vsm| -> Vec<f32> {
        pass.render(frame, &mut v);
        pass.visibility()
    };
    let score = |bias: bool, reduction: f32| -> anyhow::Result<Vec<f32>> {
        Ok(render(configured.variant(gpu, scene, bias, reduction)?))
    };
    let mut bias = serde_json::Map::new();
    for (key, unblurred) in [("as_configured", false), ("unblurred", true)] {
        let mut rows = serde_json::Map::new();
        for on in [false, true] {
            let v = if unblurred {
                render(configured.unblurred(gpu, scene, on)?)
            } else {
                score(on, params.bound.bleed_reduction)?
            };
            let m = compare_visibility(&v, &truth, &mask);
            rows.insert(if on { "on" } else { "off" }.into(), serde_json::json!({ "false_shadow_pct": m.false_shadow_pct, "mismatch_pct": m.mismatch_pct, "mae": m.mae }));
        }
        bias.insert(key.into(), serde_json::Value::Object(rows));
    }
    let region = stacked_region(scene, &receivers, configured.shadow.direction);
    let reduction = if params.bound.bleed_reduction > 0.0 { params.bound.bleed_reduction } else { DEFAULT_REDUCTION };
    let bleeding = match &region {
        Some(region) if region.iter().any(|&r| r) => {
            let mut rows = serde_json::Map::new();
            for a in [0.0, reduction] {
                let v = score(params.moment_bias, a)?;
                rows.insert(format!("reduction_{a}"), serde_json::to_value(region_error(&v, &truth, region))?);
            }
            serde_json::Value::Object(rows)
        }
        _ => serde_json::json!("this scene has no stacked_occluders"),
    };
    let map = &configured.shadow.map;
    let depth_bytes = 4 * (params.map.shadow_size as u64).pow(2);
    Ok(serde_json::json!({
        "moment_bias": bias,
        "bleeding_in_stacked_occluder_region": bleeding,
        "bleeding_note": "receivers whose ray to the light crosses the stacked occluders' box; excess_light = mean of max(0, v - v_ref) there",
        "memory": { "moments_bytes": map.targets[0].bytes(), "with_blur_scratch_and_mips": map.bytes(), "depth_map_bytes_same_size": depth_bytes },
    }))
}
