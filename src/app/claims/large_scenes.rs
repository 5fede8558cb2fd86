//! L. Large scenes: the section's rows of the lecture page and the experiments that judge them.

use super::{debug_image, stage, Density, Finding, Lab, Section, Variant};
use crate::reference::LightModel;
use crate::scene::{Camera, Light, MeshBuilder, Scene};
use crate::techniques::{default_params, TechniqueBuild};
use anyhow::Context as _;
use glam::Vec3;
use image::RgbaImage;

use crate::techniques::psm::{Psm, PsmParams};
use crate::techniques::Frame;

/// The section's points, in the lecture's order.
pub static SECTIONS: &[Section] = &[
    section!("L1", "Large scenes outgrow one map", "On a very large scene even an 8k shadow map with good filtering is not enough.", "cargo run --release --example psm -- --scene large --variant uniform --shadow-size 8192 --size 640x360", "lecture", [l1_8k_is_not_enough], false),
    section!("L2", "Two answers", "Two classic answers: a non-uniform mapping of texels to the world (PSM, L3) or more than one shadow map (cascades, L5). L3's and L5's pictures show both.", "", "lecture", [], true),
    section!("L3", "Perspective shadow maps", "PSM applies a perspective transform when making the map, so that more texels go to what is near the camera.", "cargo run --release --example psm -- --scene large --shadow-size 1024 --size 640x360", "psm", [l3_psm_puts_texels_near_the_camera], false),
    section!("L4", "PSM's worst case", "PSM often solves the precision problem, but is hard to get right and has many cases where it barely works, for example the camera looking towards the light.", "cargo run --release --example psm -- --scene large --shadow-size 1024 --size 640x360", "psm", [l4_psm_worst_case], false),
    section!("L5", "Cascaded shadow maps", "Several maps: one for the nearest objects, one for the middle distance, one for far away, and so on.", "cargo run --release --example cascaded_shadows -- --scene large", "cascaded_shadows", [l5_cascades_beat_one_map], false),
    section!("L6", "Simple, but the transitions need care", "Pros: simple, combines with VSM, ESM and the rest; the most used technique today. Cons: much memory, and the switch between cascades needs care.", "cargo run --release --example cascaded_shadows -- --blend-band 0", "cascaded_shadows", [l6_cascade_transitions], false),
];

/// The view every density on the street is measured at.
const SIZE: (u32, u32) = (640, 360);

/// `psm`'s three variants at 1024², as a picture's variants.
const VARIANTS: [Variant; 3] = [
    ("uniform", "psm:uniform", &["--shadow-size", "1024"]),
    ("psm", "psm:psm", &["--shadow-size", "1024"]),
    ("lispsm", "psm:lispsm", &["--shadow-size", "1024"]),
];

/// L1: on the street even an 8192² map, fitted to what the camera sees, leaves texels
/// larger than a pixel in the near view: the 95th percentile of screen pixels per texel.
pub fn l1_8k_is_not_enough(lab: &Lab) -> anyhow::Result<Finding> {
    let (image, d) = lab.density_views(
        &stage("large")?,
        None,
        SIZE,
        &[
            ("uniform, 1024²", "psm:uniform", &["--shadow-size", "1024"]),
            ("uniform, 8192²", "psm:uniform", &["--shadow-size", "8192"]),
        ],
        2,
    )?;
    let (median, p95) = (d[1].median, d[1].p95);
    Ok(Finding::judged(
        p95 > 1.0,
        format!("an 8192² uniform map fitted to the street's visible region, {}x{}: median {median:.2}, 95th percentile {p95:.2} screen pixels per texel (holds if the 95th percentile is above 1: there a texel covers several pixels and the staircase shows)", SIZE.0, SIZE.1),
    )
    .number("px per texel, median, 8192²", median as f64)
    .number("px per texel, p95, 8192²", p95 as f64)
    .number("px per texel, median, 1024²", d[0].median as f64)
    .number("px per texel, p95, 1024²", d[0].p95 as f64)
    .picture(
        "texels.png",
        "screen pixels per texel on the street (blue: sharp, red: blocky; 1 = a texel a pixel), the uniform map fitted to the visible region at 1024² and at 8192²: the near street stays red",
        image,
    ))
}

/// L3: a perspective warp gives the texels to what is near the camera: on the street, in the
/// good view (the light from the side), PSM and LiSPSM beat the uniform map's median and
/// 95th-percentile pixels per texel (1024²).
pub fn l3_psm_puts_texels_near_the_camera(lab: &Lab) -> anyhow::Result<Finding> {
    let (image, d) = lab.density_views(&stage("large")?, None, SIZE, &VARIANTS, 2)?;
    let [uniform, psm, lispsm] = [d[0], d[1], d[2]];
    let beats = |v: Density| v.median < uniform.median && v.p95 < uniform.p95;
    Ok(Finding::judged(
        beats(psm) && beats(lispsm),
        format!("screen pixels per texel (median / p95) at {}x{}, 1024²: uniform {:.2} / {:.2}, PSM {:.2} / {:.2}, LiSPSM {:.2} / {:.2} (holds if both warps beat the uniform map on both)", SIZE.0, SIZE.1, uniform.median, uniform.p95, psm.median, psm.p95, lispsm.median, lispsm.p95),
    )
    .number("px per texel median, uniform", uniform.median as f64)
    .number("px per texel median, PSM", psm.median as f64)
    .number("px per texel median, LiSPSM", lispsm.median as f64)
    .number("px per texel p95, uniform", uniform.p95 as f64)
    .number("px per texel p95, PSM", psm.p95 as f64)
    .number("px per texel p95, LiSPSM", lispsm.p95 as f64)
    .picture("density.png", "the street, the light from the side: screen pixels per texel of the uniform map, PSM and LiSPSM (blue: sharp, red: blocky); the warps turn the near street blue", image))
}

/// L4's worst view of `scene` (the street): the light in front of the camera, 27° over the
/// horizon.
pub fn worst_light(scene: &Scene) -> Light {
    let f = scene.camera.target - scene.camera.eye;
    let ahead = Vec3::new(f.x, 0.0, f.z).normalize();
    Light::Directional { direction: (-ahead * 0.89 - Vec3::Y * 0.45).normalize() }
}

/// L4's worst view on `scene`: the density picture of the uniform map, PSM and LiSPSM
/// (1024²), and their medians.
pub fn worst_view_density(lab: &Lab, scene: Scene) -> anyhow::Result<(RgbaImage, [Density; 3])> {
    let (image, d) = lab.density_views(&scene, Some(worst_light(&scene)), SIZE, &VARIANTS, 2)?;
    Ok((image, [d[0], d[1], d[2]]))
}

/// L4: the camera looking towards the light, PSM barely helps: its gain over the uniform map
/// (median pixels per texel) stays under 2x (LiSPSM's shown beside it).
pub fn l4_psm_worst_case(lab: &Lab) -> anyhow::Result<Finding> {
    let (image, d) = worst_view_density(lab, stage("large")?)?;
    let [uniform, psm, lispsm] = d.map(|d| d.median);
    let (gain, lgain) = (uniform / psm, uniform / lispsm);
    Ok(Finding::judged(
        gain < 2.0,
        format!("camera looking towards the light, {}x{}, 1024²: median screen pixels per texel uniform {uniform:.2}, PSM {psm:.2} ({gain:.2}x), LiSPSM {lispsm:.2} ({lgain:.2}x) (holds if PSM gains under 2x)", SIZE.0, SIZE.1),
    )
    .number("px per texel median, uniform", uniform as f64)
    .number("px per texel median, PSM", psm as f64)
    .number("px per texel median, LiSPSM", lispsm as f64)
    .number("PSM gain over uniform", gain as f64)
    .number("LiSPSM gain over uniform", lgain as f64)
    .number("px per texel p95, uniform", d[0].p95 as f64)
    .number("px per texel p95, PSM", d[1].p95 as f64)
    .number("px per texel p95, LiSPSM", d[2].p95 as f64)
    .picture("density.png", "the camera looking down the street towards the light (27° over the horizon): screen pixels per texel of the uniform map, PSM and LiSPSM; the warp has little to give where the light comes from ahead", image))
}

/// L5: several maps, the nearest objects in the first: four 1024² cascades against one 2048²
/// map (the same memory) on the street, median and p95 pixels per texel.
pub fn l5_cascades_beat_one_map(lab: &Lab) -> anyhow::Result<Finding> {
    let density = |cascades: u32, size: u32| -> anyhow::Result<(f32, f32)> {
        let r = lab.entry(
            "cascaded_shadows",
            stage("large")?,
            None,
            (640, 360),
            &["--cascades", &cascades.to_string(), "--shadow-size", &size.to_string()],
        )?;
        let d = r.main_pass.texel_density().context("texel density")?;
        Ok((d.0, d.1))
    };
    let (one, four) = (density(1, 2048)?, density(4, 1024)?);
    let r = lab.entry("cascaded_shadows", stage("large")?, None, (640, 360), &[])?;
    Ok(Finding::judged(
        four.0 < one.0 && four.1 < one.1,
        format!("screen pixels per texel (median / p95): one 2048² map {:.2} / {:.1}, four 1024² cascades {:.2} / {:.1} (holds if the cascades win on both at the same memory)", one.0, one.1, four.0, four.1),
    )
    .number("px per texel median, one 2048²", one.0 as f64)
    .number("px per texel median, four 1024²", four.0 as f64)
    .picture("cascades.png", "the street's cascades, coloured by cascade", debug_image(&r, "cascades.png")?))
}

/// A ground and a wall 1 km long seen along it: its shadow edge crosses every cascade.
pub fn long_wall_scene() -> Scene {
    let meshes = vec![
        MeshBuilder::new("ground", Vec3::splat(0.7))
            .quad(Vec3::new(-100.0, 0.0, 50.0), Vec3::X * 200.0, -Vec3::Z * 1150.0, 8)
            .finish(),
        MeshBuilder::new("wall", Vec3::splat(0.6))
            .cuboid(Vec3::new(0.15, 2.5, -500.0), Vec3::new(0.15, 2.5, 500.0))
            .finish(),
    ];
    let camera = Camera::looking_at(Vec3::new(-3.0, 2.0, 20.0), Vec3::new(-6.0, 0.0, -150.0), 50.0, 1200.0);
    Scene::new("wall", meshes, camera, Vec3::Y * 10.0, Vec3::new(-1.0, -1.0, 0.0))
}

/// Along the long wall's shadow edge (one pixel per row, 480x360, 4 cascades of 512²): the
/// largest step of the shadow factor between rows inside one cascade, the steps across
/// cascade transitions, and the rows on the edge.
pub fn cascade_steps(lab: &Lab, blend_band: f32) -> anyhow::Result<(f32, Vec<f32>, usize)> {
    use crate::techniques::cascaded_shadows::{CascadeParams, CascadedShadows};
    let (w, h) = (480usize, 360usize);
    let p =
        CascadeParams { cascades: 4, shadow_size: 512, shadow_distance: Some(300.0), blend_band, ..default_params() };
    let r = lab.build::<CascadedShadows>(long_wall_scene(), None, (w as u32, h as u32), p)?;
    let truth = r.reference(LightModel::Hard)?;
    let (vis, aux) = (r.main_pass.visibility(), r.main_pass.aux());
    let mut line = Vec::new();
    for y in 0..h {
        let row = |x: usize| y * w + x;
        if let Some(x) = (1..w).find(|&x| {
            truth.mask[row(x)]
                && truth.mask[row(x - 1)]
                && truth.reference[row(x - 1)] == 1.0
                && truth.reference[row(x)] == 0.0
        }) {
            // (shadow factor, cascade index, inside the shadow distance)
            line.push((vis[row(x)], aux[row(x)][2].round() as i32, aux[row(x)][1] > 0.5));
        }
    }
    let steps: Vec<(f32, bool)> =
        line.windows(2).filter(|p| p[0].2 && p[1].2).map(|p| ((p[1].0 - p[0].0).abs(), p[0].1 != p[1].1)).collect();
    let inside = steps.iter().filter(|s| !s.1).map(|s| s.0).fold(0.0f32, f32::max);
    Ok((inside, steps.iter().filter(|s| s.1).map(|s| s.0).collect(), line.len()))
}

/// L6: the transition between cascades needs care: without a blend band the shadow edge
/// jumps where the cascade changes; with a band of 0.2 no step across a transition exceeds
/// the steps inside a cascade. And the memory: the cascades' maps against one map's.
pub fn l6_cascade_transitions(lab: &Lab) -> anyhow::Result<Finding> {
    let (inside, across, rows) = cascade_steps(lab, 0.2)?;
    let (_, hard, _) = cascade_steps(lab, 0.0)?;
    let max = |v: &[f32]| v.iter().copied().fold(0.0f32, f32::max);
    let seamless = across.iter().all(|a| *a <= inside + 1.0 / 255.0);
    Ok(Finding::judged(
        rows > 60 && across.len() >= 2 && seamless && max(&across) < max(&hard),
        format!("along the wall's shadow edge ({rows} rows, {} transitions): the largest step across a transition is {:.3} with a blend band of 0.2 and {:.3} without; inside a cascade at most {inside:.3} (holds if the band leaves no step above those inside a cascade, and the hard switch steps higher)", across.len(), max(&across), max(&hard)),
    )
    .number("largest step across a transition, band 0.2", max(&across) as f64)
    .number("largest step across a transition, no band", max(&hard) as f64)
    .number("largest step inside a cascade", inside as f64)
    .animation(
        "transition.png",
        "animated, 16 frames looping: the camera moves towards the long wall; the shadow factor, tinted by the cascade that drew it (red, green, blue, yellow: nearest first): the boundaries slide along the wall's shadow edge; without a blend band the edge jumps at each boundary, with a band of 0.2 it stays smooth",
        lab.along_path(&long_wall_scene(), (480, 360), crate::scene::CameraPath::Dolly, 16, &[
            ("no blend band", "cascaded_shadows", &["--cascades", "4", "--shadow-size", "512", "--shadow-distance", "300", "--blend-band", "0"]),
            ("blend band 0.2", "cascaded_shadows", &["--cascades", "4", "--shadow-size", "512", "--shadow-distance", "300", "--blend-band", "0.2"]),
        ], |r| {
            // The shadow factor tinted by the cascade that drew it, so that the boundaries
            // show sliding along the edge.
            let (vis, aux) = (r.main_pass.visibility(), r.main_pass.aux());
            let tints = [[1.0, 0.55, 0.5], [0.55, 1.0, 0.55], [0.55, 0.65, 1.0], [1.0, 0.95, 0.5]];
            let (w, h) = (r.view.width as u32, r.view.height as u32);
            image::RgbaImage::from_fn(w, h, |x, y| {
                let i = (y * w + x) as usize;
                if aux[i][1] < 0.5 {
                    // Sky, or beyond the shadow distance.
                    return image::Rgba([30, 30, 36, 255]);
                }
                let t = tints[(aux[i][2].round().max(0.0) as usize).min(3)];
                let v = 40.0 + 215.0 * vis[i].clamp(0.0, 1.0);
                image::Rgba([(v * t[0]) as u8, (v * t[1]) as u8, (v * t[2]) as u8, 255])
            })
        })?,
        200,
    ))
}

// ---------------------------------------------------------------------------------------------
// The psm example's measurements: L3 and L4 on the frame it drew
// ---------------------------------------------------------------------------------------------

/// texel_density (median, p95) for every variant in both of L4's views of the example's
/// camera (the numbers `psm_variants.png` labels its tiles with).
pub fn psm_example_measurements(frame: &Frame, light: Light, params: &PsmParams) -> anyhow::Result<serde_json::Value> {
    let (_, table) = Psm::new(frame.gpu, frame.scene, light, params.clone())?.grid(frame)?;
    Ok(serde_json::json!({ "texel_density_by_view": table }))
}
