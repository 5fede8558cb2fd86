//! E. Exponential shadow maps: the section's rows of the lecture page and the experiments that judge them.

use super::{debug_image, shadow_passes_alone, stage, Finding, Lab, Section};
use crate::reference::{self, LightModel, Tracer};
use crate::report::Timings;
use crate::scene::Light;
use crate::techniques::esm::Esm;
use crate::techniques::esm::EsmParams;
use crate::techniques::moments::{MomentFilter, MomentParams};
use crate::techniques::{default_params, Frame, MainPass, Technique, TechniqueBuild};

/// The section's points, in the lecture's order.
pub static SECTIONS: &[Section] = &[
    section!("E1", "The exponential", "ESM approximates the step by F(z) = min(1, exp(C·(z0 - z))) = min(1, exp(-C·z)·exp(C·z0)) (E2's picture is the result).", "cargo run --release --example esm", "esm", [], true),
    section!("E2", "Store exp(C·z0)", "Interpolating those functions is interpolating exp(C·z0), so the map stores exp(C·z0).", "cargo run --release --example esm -- --c 40 --blur 0 --shadow-size 512 --size 640x360", "esm", [e2_stored_exponential], true),
    section!("E3", "Multiply by exp(-C·z)", "The shader multiplies the filtered value by exp(-C·z); above 1 (z < z0) the receiver is lit (E2's picture).", "cargo run --release --example esm", "esm", [], true),
    section!("E4", "Filterable, but C is bounded", "Pros: filterable, simple. Cons: needs floating-point storage, and C must be large, which runs into float32's range.", "cargo run --release --example esm -- --c 200 --log-space", "esm", [e4_precision_limit], true),
];

/// E1–E3: the stored map is exp(C·z0) (read back, no blur, C = 40, 512² map).
pub fn e2_stored_exponential(lab: &Lab) -> anyhow::Result<Finding> {
    use crate::techniques::esm::{Esm, EsmParams};
    let scene = stage("default")?;
    let c = 40.0f32;
    let p = EsmParams { c, log_space: false, map: MomentParams { shadow_size: 512, blur: 0, ..default_params() } };
    let mut esm = Esm::new(&lab.gpu, &scene, Esm::default_light(&scene), p)?;
    shadow_passes_alone(lab, &scene, &mut esm)?;
    let (map, depth) = esm.map_and_depth();
    let (mut written, mut worst) = (0, 0.0f32);
    for (m, d) in map.iter().zip(&depth) {
        let expected = (c * d).exp();
        worst = worst.max((m - expected).abs() / expected);
        written += usize::from(*d < 1.0);
    }
    // The picture at the experiment's settings, as the section's command renders it.
    let r =
        lab.entry("esm", stage("default")?, None, (640, 360), &["--c", "40", "--blur", "0", "--shadow-size", "512"])?;
    Ok(Finding::judged(
        written > 10_000 && worst < 1e-5,
        format!("{written} texels written; the worst relative difference between a texel and exp(C z0) is {worst:.1e} (holds under 1e-5, float32's rounding)"),
    )
    .number("texels written", written as f64)
    .number("worst relative error against exp(C z0)", worst as f64)
    .picture("esm.png", "the default stage with the map read back above: ESM at C = 40, unblurred, 512², 640x360 (the edges show the map's texels, softened only by the exponential's falloff)", r.main_pass.lit()))
}

/// Texels of a blurred ESM map (512²) of `frame`'s stage that are not finite numbers at
/// exponent `c`.
/// Non-finite texels of ESM's blurred map with exponent `c` (plain or in log space), the map
/// as the esm example makes it (its default size), fitted to `frame`.
fn esm_non_finite(frame: &crate::techniques::Frame, c: f32, log_space: bool) -> anyhow::Result<usize> {
    use crate::techniques::esm::{Esm, EsmParams};
    let p = EsmParams { c, log_space, ..default_params() };
    let mut esm = Esm::overflowing(frame.gpu, frame.scene, Esm::default_light(frame.scene), p)?;
    esm.render_shadows(frame, &mut crate::report::Timings::default());
    Ok(esm.non_finite_texels())
}

/// E4: filterable, but C is bounded by float32: the blurred map stays finite up to C = 80
/// and overflows at C = 200, where storing C·z0 (log space) holds. The counts are of the very
/// maps `precision.png` shows (the esm example's frame at 640x360, its 1024² map), so the
/// picture's label and the numbers are one experiment.
pub fn e4_precision_limit(lab: &Lab) -> anyhow::Result<Finding> {
    let r = lab.entry("esm", stage("default")?, None, (640, 360), &[])?;
    let frame = r.frame();
    let finite: Vec<usize> =
        [10.0, 40.0, 80.0].iter().map(|&c| esm_non_finite(&frame, c, false)).collect::<anyhow::Result<_>>()?;
    // C = 200 both ways: the counts precision.png prints, from the same call that draws it.
    let defaults: EsmParams = default_params();
    let esm = crate::techniques::esm::Esm::new(frame.gpu, frame.scene, r.technique.light(), defaults.clone())?;
    let (precision, [plain, log]) = esm.precision_image(&frame)?;
    Ok(Finding::judged(
        finite.iter().all(|n| *n == 0) && plain > 0 && log == 0,
        format!("non-finite texels of the blurred map: {:?} at C = 10, 40, 80; {plain} at C = 200 in float32, {log} in log space (holds if finite to 80 and overflowing at 200)", finite),
    )
    .number("non-finite texels, C = 80", finite[2] as f64)
    .number("non-finite texels, C = 200", plain as f64)
    .number("non-finite texels, C = 200, log space", log as f64)
    .picture(
        "blur_compare.png",
        &format!(
            "filtering works: the blurred exponential map against the blurred depth compared (F4), both blurred at the esm example's radius {}, C = {}",
            defaults.map.blur, defaults.c
        ),
        debug_image(&r, "blur_compare.png")?,
    )
    .picture("precision.png", "the precision limit: C = 200 stored as exp(C z0) overflows float32; stored in log space it holds", precision))
}

// ---------------------------------------------------------------------------------------------
// The esm example's measurements: E4 both ways on the frame it drew
// ---------------------------------------------------------------------------------------------

/// E4 both ways: non-finite texels of the example's map before and after the prefilter, and
/// of the blurred map per C, plain and in log space; and the light leaking into shadow per C,
/// against the ray-traced reference.
pub fn esm_example_measurements(frame: &Frame, light: Light, params: &EsmParams) -> anyhow::Result<serde_json::Value> {
    let (gpu, scene) = (frame.gpu, frame.scene);
    // The example's map, before and after the prefilter.
    let mut configured = Esm::new(gpu, scene, light, params.clone())?;
    configured.render_shadows(frame, &mut Timings::default());
    configured.store(frame);
    let raw = configured.non_finite_texels();
    configured.shadow.map.prefilter(gpu, &mut Timings::default());
    let filtered = configured.non_finite_texels();

    let mut precision = Vec::new();
    for c in [40.0, 80.0, 88.0, 89.0, 100.0, 200.0] {
        for log_space in [false, true] {
            let mut v = configured.variant(gpu, scene, c, log_space)?;
            v.render_shadows(frame, &mut Timings::default());
            precision.push(
                serde_json::json!({ "c": c, "log_space": log_space, "non_finite_texels": v.non_finite_texels() }),
            );
        }
    }

    // Leak (E4's other side): of the receivers the reference shadows, how lit ESM makes them.
    let leak = {
        let pass = MainPass::new(&gpu.gl, frame.view.width, frame.view.height)?;
        let mut probe = configured.variant(gpu, scene, params.c, params.log_space)?;
        pass.render(frame, &mut probe);
        let receivers = pass.receivers(frame.view);
        let truth = reference::visibility(&Tracer::new(scene), &receivers, light, LightModel::Hard);
        let shadowed: Vec<usize> =
            (0..truth.len()).filter(|&i| receivers.points[i].is_some() && truth[i] < 0.5).collect();
        let mut rows = Vec::new();
        for c in [5.0, 10.0, 20.0, 40.0, 80.0, params.c] {
            let mut v = configured.variant(gpu, scene, c, true)?;
            pass.render(frame, &mut v);
            let vis = pass.visibility();
            let mean = shadowed.iter().map(|&i| vis[i] as f64).sum::<f64>() / shadowed.len().max(1) as f64;
            let lit = shadowed.iter().filter(|&&i| vis[i] > 0.5).count() as f64 / shadowed.len().max(1) as f64 * 100.0;
            rows.push(serde_json::json!({ "c": c, "mean_visibility_in_shadow": mean, "lit_in_shadow_pct": lit }));
        }
        rows
    };

    Ok(serde_json::json!({
        "c": params.c,
        "non_finite_texels": { "before_prefilter": raw, "after_prefilter": filtered },
        "overflow_by_c": precision,
        "leak_by_c": leak,
        "leak_note": "receivers the ray-traced reference shadows: mean ESM visibility there and the share ESM lights (> 0.5); log-space maps, so large C does not overflow",
    }))
}
