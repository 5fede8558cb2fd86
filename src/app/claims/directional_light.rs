//! D. Directional light: the orthographic fit: the section's rows of the lecture page and the experiments that judge them.

use super::{debug_image, stage, Density, Finding, Lab, Section, Variant};
use image::RgbaImage;

/// The section's points, in the lecture's order.
pub static SECTIONS: &[Section] = &[
    section!("D1", "One orthographic projection", "A directional light gets one orthographic projection, given by a centre C and axes X, Y, Z.", "cargo run --release --example directional_shadows", "directional_shadows", [d_light_camera], true),
    section!("D2", "Z towards the light", "Z is parallel to the direction towards the light; X and Y are perpendicular to it and to each other, and any such pair works (D1's pictures).", "cargo run --release --example directional_shadows -- --axes any", "directional_shadows", [], true),
    section!("D3", "Choosing X and Y for resolution", "X and Y may be turned to give the smallest world area per shadow-map texel: an oriented-bounding-box problem in the light's plane.", "cargo run --release --example directional_shadows -- --fit visible --axes tight --shadow-size 1024 --size 640x360", "directional_shadows", [d7_tight_axes], false),
    section!("D4", "The fit from the scene's box", "C = the box's centre; |X| = the largest |(V - C)·X̂| over its 8 corners, and the same for Y and Z (D1's second picture, the white rectangle).", "cargo run --release --example directional_shadows -- --fit scene", "directional_shadows", [], true),
    section!("D5", "The scene's box is too conservative", "Fitting the whole scene wastes the map on what the camera never sees: only the visible objects and what shadows them must be in it.", "cargo run --release --example directional_shadows -- --fit scene --axes any --shadow-size 1024 --eye=0.2,3.0,-2.2 --target=0.6,0,-3.9 --fov 35 --size 640x360", "directional_shadows", [d5_scene_fit_is_conservative], false),
    section!("D6", "Fit what is visible and what shadows it", "Take the region the camera sees, find what can cast a shadow onto it (towards the light), and fit the projection to those.", "cargo run --release --example directional_shadows -- --fit visible --axes any --shadow-size 1024 --eye=0.2,3.0,-2.2 --target=0.6,0,-3.9 --fov 35 --size 640x360 --reference", "directional_shadows", [d6_visible_fit_keeps_the_casters], false),
    section!("D7", "The tightest X and Y", "Choose X and Y so that the visible region fits as tightly as possible (D3 applied to D6's region).", "cargo run --release --example directional_shadows -- --fit visible --axes tight --shadow-size 1024 --size 640x360", "directional_shadows", [d7_tight_axes], false),
];

/// The view and map every D experiment measures at: the default stage at 640x360, 1024² maps.
const SIZE: (u32, u32) = (640, 360);
const MAP: &[&str] = &["--shadow-size", "1024"];

/// The fits the section compares, as registry entries: the scene's box, the visible receivers
/// and their casters with fixed axes, and with the tight axes.
const SCENE_BOX: Variant = ("scene box", "directional_shadows:scene", MAP);
const VISIBLE: Variant = ("visible fit, fixed axes", "directional_shadows:visible", MAP);
const TIGHT: Variant = ("visible fit, tight axes", "directional_shadows:visible+tight", MAP);

fn default_stage() -> anyhow::Result<crate::scene::Scene> {
    stage("default")
}

/// D5's and D6's view (the sections' commands gives the same: `--eye=0.2,3.0,-2.2 --target=0.6,0,-3.9
/// --fov 35`): the ground where the pillar's shadow falls, the pillar itself out of the frame,
/// so that the visible fit must find the caster beyond what the camera sees.
fn off_screen_caster() -> anyhow::Result<crate::scene::Scene> {
    let mut scene = stage("default")?;
    scene.camera.eye = glam::Vec3::new(0.2, 3.0, -2.2);
    scene.camera.target = glam::Vec3::new(0.6, 0.0, -3.9);
    scene.camera.fov_y_deg = 35.0;
    Ok(scene)
}

/// Two fits' density pictures and their numbers (the picture's labels print the same).
fn density_pair(
    lab: &Lab,
    key: &'static str,
    scene: fn() -> anyhow::Result<crate::scene::Scene>,
    a: Variant,
    b: Variant,
) -> anyhow::Result<(RgbaImage, [Density; 2])> {
    lab.memo(key, || {
        let (image, d) = lab.density_views(&scene()?, None, SIZE, &[a, b], 2)?;
        Ok((image, [d[0], d[1]]))
    })
}

/// D1, D2, D4: the orthographic light camera and the fit from the scene's bounding box
/// (definitions, shown: the light's view and the fits drawn over the stage).
pub fn d_light_camera(lab: &Lab) -> anyhow::Result<Finding> {
    // The densities fits.png prints, as D5 and D7 measure them (the same fits, view and map);
    // their own pictures are D5's and D7's, so their labels are not this section's.
    let (_, [scene, visible]) = density_pair(lab, "d1 densities", default_stage, SCENE_BOX, VISIBLE)?;
    let (_, [_, tight]) = density_pair(lab, "d7 densities", default_stage, VISIBLE, TIGHT)?;
    let _ = crate::report::take_texts();
    let r = lab.entry("directional_shadows:visible", stage("default")?, None, SIZE, MAP)?;
    Ok(Finding::definition("one orthographic projection: a centre C and axes X, Y, Z with Z towards the light")
        .number("px per texel, scene box", scene.median as f64)
        .number("px per texel, visible fit", visible.median as f64)
        .number("px per texel, tight axes", tight.median as f64)
        .picture(
            "shadow_map.png",
            &format!("the light's view: the directional shadow map (the view {}x{})", SIZE.0, SIZE.1),
            debug_image(&r, "shadow_map.png")?,
        )
        .picture(
            "fits.png",
            &format!("the fits seen from the light, over the depth map of the scene's box fit: the box (D4, white), the visible receivers and their casters with fixed axes (D6, cyan) and with the tight axes (D7, magenta), each with its median screen pixels per texel in the view {}x{}", SIZE.0, SIZE.1),
            debug_image(&r, "fits.png")?,
        ))
}

/// D3, D7: choosing X and Y along the minimum-area rectangle gives no fewer texels per
/// screen pixel than the fixed pair.
pub fn d7_tight_axes(lab: &Lab) -> anyhow::Result<Finding> {
    let (image, [visible, tight]) = density_pair(lab, "d7 densities", default_stage, VISIBLE, TIGHT)?;
    Ok(Finding::judged(
        tight.median < visible.median,
        format!("median screen pixels per texel at {}x{}, 1024²: visible fit with fixed axes {:.2}, with the tight axes {:.2} (holds if the tight axes give fewer pixels per texel: smaller texels)", SIZE.0, SIZE.1, visible.median, tight.median),
    )
    .number("px per texel, fixed axes", visible.median as f64)
    .number("px per texel, tight axes", tight.median as f64)
    .picture(
        "tight_axes.png",
        "screen pixels per texel (blue: sharp, red: blocky), the visible fit with the fixed axes and with the tight ones",
        image,
    ))
}

/// D5: the scene's bounding box is too conservative: fitting the visible receivers and
/// their casters gives smaller texels.
pub fn d5_scene_fit_is_conservative(lab: &Lab) -> anyhow::Result<Finding> {
    // Where the camera sees a few square metres of a 12 m stage, as D6's view does: the box
    // spreads the map over the whole stage, the visible fit over what is seen and its casters.
    let (image, [scene, visible]) = density_pair(lab, "d5 densities", off_screen_caster, SCENE_BOX, VISIBLE)?;
    let gain = scene.median / visible.median;
    Ok(Finding::judged(
        gain > 1.0,
        format!("median screen pixels per texel at {}x{}, 1024²: scene box {:.2}, visible fit {:.2}, {gain:.2}x (holds if the box's texels are larger)", SIZE.0, SIZE.1, scene.median, visible.median),
    )
    .number("px per texel, scene box", scene.median as f64)
    .number("px per texel, visible fit", visible.median as f64)
    .number("px per texel p95, scene box", scene.p95 as f64)
    .number("px per texel p95, visible fit", visible.p95 as f64)
    .picture(
        "box_against_visible.png",
        &format!("screen pixels per texel (blue: sharp, red: blocky) where the camera sees a patch of the stage (D6's view): the scene's box fit against the visible fit, whose texels are {gain:.1}x smaller on screen"),
        image,
    ))
}

/// D6: the fit to what the camera sees and what can shadow it loses no shadow: its missing
/// shadow against the ray-traced truth is no worse than the whole scene's fit.
pub fn d6_visible_fit_keeps_the_casters(lab: &Lab) -> anyhow::Result<Finding> {
    let (image, m) = lab.error_views(&off_screen_caster()?, None, SIZE, &[SCENE_BOX, VISIBLE], 2)?;
    let (scene, visible) = (m[0].missing_shadow_pct, m[1].missing_shadow_pct);
    Ok(Finding::judged(
        visible <= scene + 0.01,
        format!("missing shadow against the ray-traced truth at {}x{}: scene box {scene:.2}% of receivers, visible fit {visible:.2}% (holds if the visible fit misses no more, within 0.01 points)", SIZE.0, SIZE.1),
    )
    .number("missing shadow %, scene box", scene)
    .number("missing shadow %, visible fit", visible)
    .number("false shadow %, scene box", m[0].false_shadow_pct)
    .number("false shadow %, visible fit", m[1].false_shadow_pct)
    .picture(
        "missing_shadow.png",
        "the ground where the pillar's shadow falls, the pillar out of the frame: the error against the ray-traced truth, the scene's box fit against the visible fit, which keeps the caster it cannot see (blue would be a shadow the fit lost)",
        image,
    ))
}
