//! D. Directional light: the orthographic fit: the section's rows of the lecture page and the experiments that judge them.

use super::{debug_image, stage, Finding, Lab, Section};
use crate::reference::LightModel;
use crate::techniques::default_params;
use anyhow::Context as _;

/// The section's points, in the lecture's order.
pub static SECTIONS: &[Section] = &[
    section!("D1", "One orthographic projection", "A directional light gets one orthographic projection, given by a centre C and axes X, Y, Z.", "cargo run --release --example directional_shadows", "directional_shadows", [d_light_camera], true),
    section!("D2", "Z towards the light", "Z is parallel to the direction towards the light; X and Y are perpendicular to it and to each other, and any such pair works (D1's pictures).", "cargo run --release --example directional_shadows -- --axes any", "directional_shadows", [], true),
    section!("D3", "Choosing X and Y for resolution", "X and Y may be turned to give the smallest world area per shadow-map texel: an oriented-bounding-box problem in the light's plane.", "cargo run --release --example directional_shadows -- --axes tight", "directional_shadows", [d7_tight_axes], false),
    section!("D4", "The fit from the scene's box", "C = the box's centre; |X| = the largest |(V - C)·X̂| over its 8 corners, and the same for Y and Z (D1's second picture, the white rectangle).", "cargo run --release --example directional_shadows -- --fit scene", "directional_shadows", [], true),
    section!("D5", "The scene's box is too conservative", "Fitting the whole scene wastes the map on what the camera never sees: only the visible objects and what shadows them must be in it.", "cargo run --release --example directional_shadows -- --fit scene", "directional_shadows", [d5_scene_fit_is_conservative], false),
    section!("D6", "Fit what is visible and what shadows it", "Take the region the camera sees, find what can cast a shadow onto it (towards the light), and fit the projection to those.", "cargo run --release --example directional_shadows -- --fit visible", "directional_shadows", [d6_visible_fit_keeps_the_casters], false),
    section!("D7", "The tightest X and Y", "Choose X and Y so that the visible region fits as tightly as possible (D3 applied to D6's region).", "cargo run --release --example directional_shadows -- --fit visible --axes tight", "directional_shadows", [d7_tight_axes], false),
];

/// Median screen pixels per shadow-map texel and the missing shadow (% of receivers) of one
/// fit, 1280x720, 1024² map.
#[derive(Clone, Copy)]
struct FitScore {
    density: f32,
    missing_pct: f64,
}

fn fits(lab: &Lab) -> anyhow::Result<[FitScore; 3]> {
    use crate::techniques::directional_shadows::{Axes, DirectionalShadowParams, DirectionalShadows, Fit, FitParams};
    lab.memo("fits", || {
        let score = |fit, axes| -> anyhow::Result<FitScore> {
            let d: DirectionalShadowParams = default_params();
            let p = DirectionalShadowParams {
                fit: FitParams { fit, axes, snap: false, ..d.fit.clone() },
                shadow_size: 1024,
                ..d
            };
            let r = lab.build::<DirectionalShadows>(stage("default")?, None, (1280, 720), p)?;
            let density = r.main_pass.texel_density().context("texel density")?.0;
            Ok(FitScore { density, missing_pct: r.reference(LightModel::Hard)?.metrics.missing_shadow_pct })
        };
        Ok([score(Fit::Scene, Axes::Any)?, score(Fit::Visible, Axes::Any)?, score(Fit::Visible, Axes::Tight)?])
    })
}

/// D1, D2, D4: the orthographic light camera and the fit from the scene's bounding box
/// (definitions, shown: the light's view and the fits drawn over the stage).
pub fn d_light_camera(lab: &Lab) -> anyhow::Result<Finding> {
    let r = lab.entry("directional_shadows:visible", stage("default")?, None, (640, 360), &[])?;
    Ok(Finding::definition("one orthographic projection: a centre C and axes X, Y, Z with Z towards the light")
        .picture("shadow_map.png", "the light's view: the directional shadow map", debug_image(&r, "shadow_map.png")?)
        .picture(
            "fits.png",
            "the fits seen from the light, over the depth map of the scene's box fit: the box (D4, white), the visible receivers and their casters with fixed axes (D6, cyan) and with the tight axes (D7, magenta), each with its median screen pixels per texel",
            debug_image(&r, "fits.png")?,
        ))
}

/// D3, D7: choosing X and Y along the minimum-area rectangle gives no fewer texels per
/// screen pixel than the fixed pair.
pub fn d7_tight_axes(lab: &Lab) -> anyhow::Result<Finding> {
    let [_, visible, tight] = fits(lab)?;
    Ok(Finding::judged(
        tight.density < visible.density,
        format!("median screen pixels per texel: visible fit with fixed axes {:.3}, with the tight axes {:.3} (holds if the tight axes give fewer pixels per texel: smaller texels)", visible.density, tight.density),
    )
    .number("px per texel, fixed axes", visible.density as f64)
    .number("px per texel, tight axes", tight.density as f64)
    .picture(
        "tight_axes.png",
        "screen pixels per texel (blue: sharp, red: blocky), the visible fit with the fixed axes and with the tight ones, 640x360 (the numbers: 1280x720)",
        lab.density_views(&stage("default")?, None, (640, 360), &[
            ("visible fit, fixed axes", "directional_shadows:visible", &["--shadow-size", "1024"]),
            ("visible fit, tight axes", "directional_shadows:visible+tight", &["--shadow-size", "1024"]),
        ], 2)?,
    ))
}

/// D5: the scene's bounding box is too conservative: fitting the visible receivers and
/// their casters gives smaller texels.
pub fn d5_scene_fit_is_conservative(lab: &Lab) -> anyhow::Result<Finding> {
    let [scene, visible, _] = fits(lab)?;
    let gain = scene.density / visible.density;
    Ok(Finding::judged(
        gain > 1.0,
        format!("median screen pixels per texel: scene box {:.3}, visible fit {:.3}, {gain:.2}x (holds if the box's texels are larger)", scene.density, visible.density),
    )
    .number("px per texel, scene box", scene.density as f64)
    .number("px per texel, visible fit", visible.density as f64)
    .picture(
        "box_against_visible.png",
        "screen pixels per texel (blue: sharp, red: blocky), the scene's box fit against the visible fit, 640x360 (the numbers: 1280x720)",
        lab.density_views(&stage("default")?, None, (640, 360), &[
            ("scene box", "directional_shadows:scene", &["--shadow-size", "1024"]),
            ("visible fit", "directional_shadows:visible", &["--shadow-size", "1024"]),
        ], 2)?,
    ))
}

/// D6: the fit to what the camera sees and what can shadow it loses no shadow: its missing
/// shadow against the ray-traced truth is no worse than the whole scene's fit.
pub fn d6_visible_fit_keeps_the_casters(lab: &Lab) -> anyhow::Result<Finding> {
    let [scene, visible, _] = fits(lab)?;
    Ok(Finding::judged(
        visible.missing_pct <= scene.missing_pct + 0.01,
        format!("missing shadow against the ray-traced truth: scene box {:.3}% of receivers, visible fit {:.3}% (holds if the visible fit misses no more, within 0.01 points)", scene.missing_pct, visible.missing_pct),
    )
    .number("missing shadow %, scene box", scene.missing_pct)
    .number("missing shadow %, visible fit", visible.missing_pct)
    .picture(
        "missing_shadow.png",
        "the error against the ray-traced truth, the scene's box fit against the visible fit (blue would be a shadow the fit lost), 640x360 (the numbers: 1280x720)",
        lab.error_views(&stage("default")?, None, (640, 360), &[
            ("scene box", "directional_shadows:scene", &["--shadow-size", "1024"]),
            ("visible fit", "directional_shadows:visible", &["--shadow-size", "1024"]),
        ], 2)?,
    ))
}
