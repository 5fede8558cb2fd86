//! A. Ambient occlusion: the section's rows of the lecture page and the experiments that judge them.

use super::{debug_image, on_stage, stage, Finding, Lab, Section};
use crate::app::renderer::Renderer;
use crate::reference::LightModel;
use crate::scene::{Camera, MeshBuilder, Scene};
use crate::techniques::{default_params, Technique, TechniqueBuild};
use anyhow::Context as _;
use glam::Vec3;
use image::RgbaImage;

use crate::report::{grid, Tile, Timings};
use crate::scene::Light;
use crate::techniques::gtao::{Gtao, GtaoParams};
use crate::techniques::ssao::{Ssao, SsaoParams};
use crate::techniques::Frame;

/// The section's points, in the lecture's order.
pub static SECTIONS: &[Section] = &[
    section!("A1", "Ambient occlusion", "Ambient light comes from everywhere, a stand-in for the many bounces of the rendering equation. Being light, it can be shadowed: corners, recesses, cracks and joints darken.", "cargo run --release --example compare -- --scenario ao --size 640x360", "scenarios", [a_ambient_occlusion], false),
    section!("A2", "Baking ignores the other objects", "Bake AO into a texture per model and multiply ambient light by it: fast, but blind to occlusion between different objects and to animation.", "cargo run --release --example ao_bake -- --bake per-object", "ao_bake", [a2_baking_misses_other_objects], true),
    section!("A3", "AO on the fly", "On the fly, from heuristics: SSAO, HBAO, HBAO+, HDAO, VXAO… Works on any scene; harder, slower, parameters tuned per scene (A1's picture).", "cargo run --release --example ssao", "ssao", [], true),
    section!("A4", "Screen-space AO", "SSAO (Crytek, 2007) uses only what reaches the screen: the depth buffer, not the geometry or renders from elsewhere (A1's picture sets it beside ray-traced AO).", "cargo run --release --example ssao -- --variant crytek", "ssao", [], true),
    section!("A5", "The hemisphere's occupied volume", "How much of a hemisphere around the shaded point the surrounding geometry fills approximates its AO.", "cargo run --release --example ssao -- --reference", "ssao", [a5_hemisphere_estimate], false),
    section!("A6", "Monte Carlo against the depth buffer", "The exact volume is expensive: estimate it with random points in the hemisphere, each compared with the depth buffer (A5's experiment is that estimate).", "cargo run --release --example ssao", "ssao", [], true),
    section!("A7", "The points in a texture", "The point set is fixed and passed as a small texture whose texels hold the points' coordinates.", "cargo run --release --example ssao", "ssao", [a7_kernel_texture], true),
    section!("A8", "Banding", "The same set everywhere gives banding: K of N points visible takes only N + 1 values.", "cargo run --release --example ssao -- --rotation off --blur off --samples 8", "ssao", [a8_banding], true),
    section!("A9", "Rotation trades bands for noise", "Rotate the set about the normal by a per-pixel random angle (from a texture or a hash): noise instead of bands, less visible and blurrable.", "cargo run --release --example ssao -- --blur off", "ssao", [a9_rotation_gives_noise], true),
    section!("A10", "Banding, noise, blur", "The slide's three pictures: few samples band; rotation gives noise; blurred, it is acceptable.", "cargo run --release --example ssao", "ssao", [a10_blur], true),
];

/// A1, A3, A4: what AO darkens, from screen-space AO, GTAO and baking against ray-traced AO
/// (definitions, shown).
pub fn a_ambient_occlusion(lab: &Lab) -> anyhow::Result<Finding> {
    Finding::definition("ambient light shadowed: corners, recesses and joints darken")
        .scenario(lab, "ao.png", "compare --scenario ao: the niche and its floor; ray-traced AO first, then SSAO, GTAO and baked AO, the crops magnified (red: darker than the truth by 0.15, blue: lighter)", "ao")
}

/// A2: baking each object alone ignores occlusion between objects: the ground beside a box,
/// baked per object, stays fully open; baked with the scene it darkens.
pub fn a2_baking_misses_other_objects(lab: &Lab) -> anyhow::Result<Finding> {
    use crate::reference::bake::{bake_scene, texel_points, BakeMode, BakeParams};
    let ground = MeshBuilder::new("ground", Vec3::ONE)
        .quad(Vec3::new(-3.0, 0.0, 3.0), Vec3::X * 6.0, -Vec3::Z * 6.0, 24)
        .finish();
    let boxed = MeshBuilder::new("box", Vec3::ONE).block(0.0, 0.0, 0.0, Vec3::ONE).finish();
    let camera = Camera::looking_at(Vec3::new(0.0, 5.0, 10.0), Vec3::ZERO, 45.0, 50.0);
    let s = Scene::new("bake test", vec![ground, boxed], camera, Vec3::Y * 5.0, -Vec3::Y);
    let params = BakeParams { radius: 0.5, samples: 64 };
    let (alone, _) = bake_scene(&s, BakeMode::PerObject, params);
    let (together, _) = bake_scene(&s, BakeMode::Scene, params);
    let points = texel_points(&s.meshes[0], alone[0].0);
    // Ground texels within 5 cm of the box's foot.
    let near: Vec<usize> = (0..points.len())
        .filter(|&i| points[i].is_some_and(|p| (0.5..0.55).contains(&p.x.abs().max(p.z.abs()))))
        .collect();
    let mean = |v: &[f32]| near.iter().map(|&i| v[i]).sum::<f32>() / near.len().max(1) as f32;
    let (a, t) = (mean(&alone[0].1), mean(&together[0].1));
    let open = near.iter().all(|&i| alone[0].1[i] == 1.0);
    Ok(Finding::judged(
        near.len() > 50 && open && t < 0.8,
        format!("the ground within 5 cm of a box ({} texels): AO {a:.3} baked per object (every texel 1: the box unseen), {t:.3} baked with the scene (holds if per object sees nothing and the scene's bake darkens it below 0.8)", near.len()),
    )
    .number("ground AO beside the box, per object", a as f64)
    .number("ground AO beside the box, scene", t as f64)
    .picture("ground.png", "the ground's baked AO seen from above, each texel where it lies (dark red: no texel; the box's footprint, where the ground is hidden under it, outlined in yellow and left out): baked alone it is white, the box unseen; baked with the scene it darkens around the box's foot", {
        // Each ground texel's AO splatted where it lies, the ground [-3, 3]² seen from above.
        let tile = |values: &[f32], label: &str| {
            let mut image = RgbaImage::from_pixel(320, 320, image::Rgba([90, 60, 60, 255]));
            let at = |v: f32| ((v + 3.0) / 6.0 * 320.0) as i32;
            for (p, v) in points.iter().zip(values) {
                // Under the box the ground is hidden: its AO is never seen, so not shown.
                let Some(p) = p.filter(|p| p.x.abs().max(p.z.abs()) > 0.5) else { continue };
                let (px, py) = (at(p.x), at(p.z));
                let g = (v.clamp(0.0, 1.0) * 255.0) as u8;
                for (dx, dy) in (-4..=4).flat_map(|dx| (-4..=4).map(move |dy| (dx, dy))) {
                    let (x, y) = (px + dx, py + dy);
                    if (0..320).contains(&x) && (0..320).contains(&y) {
                        image.put_pixel(x as u32, y as u32, image::Rgba([g, g, g, 255]));
                    }
                }
            }
            let (lo, hi) = (at(-0.5), at(0.5));
            for t in lo..=hi {
                for (x, y) in [(t, lo), (t, hi), (lo, t), (hi, t)] {
                    image.put_pixel(x as u32, y as u32, image::Rgba([255, 210, 0, 255]));
                }
            }
            Some(crate::report::Tile { image, label: label.to_string() })
        };
        crate::report::grid(
            vec![tile(&alone[0].1, "baked per object"), tile(&together[0].1, "baked with the scene")],
            2,
            image::Rgba([20, 20, 24, 255]),
        )
    })
    .picture("bake_compare.png", "the ao_bake example's own picture of the default stage, 640x360: baked per object beside baked with the scene; per object, nothing darkens the ground where the objects stand on it", {
        let r = lab.entry("ao_bake", stage("default")?, None, (640, 360), &[])?;
        debug_image(&r, "bake_compare.png")?
    }))
}

/// The banding experiment of A8–A10 on a floor and a wall (320x180, N = 8, radius 1, no
/// range check): distinct values and neighbour differences without and with the rotation,
/// local variance before and after the blur.
#[derive(Clone, Copy, Debug)]
pub struct Banding {
    pub samples: usize,
    pub distinct_fixed: usize,
    pub distinct_rotated: usize,
    pub neighbours_differ_fixed: f32,
    pub neighbours_differ_rotated: f32,
    pub variance_noisy: f32,
    pub variance_blurred: f32,
}

fn floor_and_wall() -> Scene {
    let ground = MeshBuilder::new("ground", Vec3::splat(0.7))
        .quad(Vec3::new(-20.0, 0.0, 20.0), Vec3::X * 40.0, -Vec3::Z * 22.0, 8)
        .finish();
    let wall = MeshBuilder::new("wall", Vec3::splat(0.6))
        .quad(Vec3::new(-20.0, 0.0, -2.0), Vec3::X * 40.0, Vec3::Y * 10.0, 4)
        .finish();
    let camera = Camera::looking_at(Vec3::new(0.5, 2.5, 3.0), Vec3::new(0.0, 0.3, -2.0), 50.0, 100.0);
    Scene::new("floor and wall", vec![ground, wall], camera, Vec3::Y * 5.0, Vec3::new(-0.3, -1.0, -0.2))
}

pub fn banding(lab: &Lab) -> anyhow::Result<Banding> {
    use crate::techniques::ssao::{Blur, Rotation, Ssao, SsaoParams};
    const W: usize = 320;
    const H: usize = 180;
    lab.memo("banding", || {
        let scene = floor_and_wall();
        let n = 8;
        let (fixed, noisy, blurred) = on_stage(lab, &scene, (W as i32, H as i32), |frame| {
            let ao = |rotation, blur| -> anyhow::Result<Vec<f32>> {
                let p = SsaoParams { rotation, blur, samples: n, range_check: false, radius: 1.0, ..default_params() };
                let mut s = Ssao::new(&lab.gpu, &scene, Ssao::default_light(&scene), p)?;
                s.render_shadows(frame, &mut crate::report::Timings::default());
                Ok(s.ao_buffer())
            };
            Ok((ao(Rotation::Off, Blur::Off)?, ao(Rotation::Texture, Blur::Off)?, ao(Rotation::Texture, Blur::Box)?))
        })?;
        let distinct = |v: &[f32]| {
            let mut q: Vec<i64> = v.iter().map(|a| (*a as f64 * 1e5).round() as i64).collect();
            q.sort();
            q.dedup();
            q.len()
        };
        // Mean over 5×5 windows of the variance inside the window: noise, not the image's
        // slow change.
        let local_variance = |v: &[f32]| {
            let (mut total, mut count) = (0.0, 0);
            for y in 2..H - 2 {
                for x in 2..W - 2 {
                    let vals: Vec<f32> = (0..25).map(|k| v[(y + k / 5 - 2) * W + x + k % 5 - 2]).collect();
                    let mean = vals.iter().sum::<f32>() / 25.0;
                    total += vals.iter().map(|a| (a - mean).powi(2)).sum::<f32>() / 25.0;
                    count += 1;
                }
            }
            total / count as f32
        };
        // The fraction of horizontally or vertically adjacent pixels that differ: bands are
        // large flat areas, noise changes from pixel to pixel.
        let differs = |v: &[f32]| {
            let (mut d, mut n) = (0, 0);
            for y in 0..H - 1 {
                for x in 0..W - 1 {
                    let i = y * W + x;
                    for j in [i + 1, i + W] {
                        n += 1;
                        d += usize::from((v[i] - v[j]).abs() > 1e-5);
                    }
                }
            }
            d as f32 / n as f32
        };
        Ok(Banding {
            samples: n as usize,
            distinct_fixed: distinct(&fixed),
            distinct_rotated: distinct(&noisy),
            neighbours_differ_fixed: differs(&fixed),
            neighbours_differ_rotated: differs(&noisy),
            variance_noisy: local_variance(&noisy),
            variance_blurred: local_variance(&blurred),
        })
    })
}

/// `img` cropped to what differs from its top-left pixel (the sky, or unoccluded white) by
/// more than 12 of 255 in a channel, with a margin of 6 pixels: AO pictures of a whole stage
/// are mostly white.
pub fn crop_to_content(img: &RgbaImage) -> RgbaImage {
    let [x, y, w, h] = content_box(img);
    image::imageops::crop_imm(img, x, y, w, h).to_image()
}

/// The box [x, y, w, h] around what differs from the image's corner pixel (the background),
/// 6 pixels of margin; the whole image when nothing does.
fn content_box(img: &RgbaImage) -> [u32; 4] {
    let bg = *img.get_pixel(0, 0);
    let (mut x0, mut y0, mut x1, mut y1) = (u32::MAX, u32::MAX, 0, 0);
    for (x, y, p) in img.enumerate_pixels() {
        if p.0.iter().zip(bg.0).take(3).any(|(a, b)| a.abs_diff(b) > 12) {
            (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
        }
    }
    if x0 > x1 {
        return [0, 0, img.width(), img.height()];
    }
    let (x0, y0) = (x0.saturating_sub(6), y0.saturating_sub(6));
    let (x1, y1) = ((x1 + 6).min(img.width() - 1), (y1 + 6).min(img.height() - 1));
    [x0, y0, x1 - x0 + 1, y1 - y0 + 1]
}

/// SSAO's three pictures of the slide (A10): banding, noise, blurred. Each section shows
/// them on one crop (the box around what any of the three shows), magnified by a whole factor
/// to about 1280 pixels wide, nearest neighbour, so the three compare pixel for pixel.
fn ssao_pictures(lab: &Lab, f: Finding, which: &[&str]) -> anyhow::Result<Finding> {
    let r = lab.entry("ssao:hemisphere", stage("default")?, None, (640, 360), &[])?;
    let all = ["banding.png", "noise.png", "blurred.png"].map(|file| debug_image(&r, file));
    let boxes: Vec<[u32; 4]> = all.iter().flatten().map(content_box).collect();
    let [x0, y0] = [0, 1].map(|k| boxes.iter().map(|b| b[k]).min().unwrap_or(0));
    let [x1, y1] = [0, 1].map(|k| boxes.iter().map(|b| b[k] + b[k + 2]).max().unwrap_or(1));
    let (w, h) = (x1 - x0, y1 - y0);
    let k = (1280 / w.max(1)).max(1);
    let mut crops = Vec::new();
    for image in all {
        crops.push(image::imageops::crop_imm(&image?, x0, y0, w, h).to_image());
    }
    let (lo, hi) = stretch_contrast(&mut crops);
    let mut f = f;
    for (file, crop) in ["banding.png", "noise.png", "blurred.png"].iter().zip(crops) {
        if !which.contains(file) {
            continue;
        }
        let caption = match *file {
            "banding.png" => "8 samples, one fixed set: banding",
            "noise.png" => "the set rotated per pixel: noise",
            _ => "rotated and blurred: acceptable",
        };
        f = f.picture(
            file,
            &format!("{caption} (magnified {k}x, nearest neighbour; contrast stretched: AO {lo:.2} black to {hi:.2} white; the same crop and stretch in A8-A10)"),
            super::magnified(&crop, k),
        );
    }
    Ok(f)
}

/// A8: one fixed set of N points everywhere: K/N takes at most N + 1 values.
pub fn a8_banding(lab: &Lab) -> anyhow::Result<Finding> {
    let b = banding(lab)?;
    let f = Finding::judged(
        b.distinct_fixed <= b.samples + 1,
        format!(
            "N = {}: the unrotated AO takes {} distinct values over the image (holds if at most N + 1 = {})",
            b.samples,
            b.distinct_fixed,
            b.samples + 1
        ),
    )
    .number("distinct AO values, fixed set", b.distinct_fixed as f64)
    .number("N + 1", (b.samples + 1) as f64);
    ssao_pictures(lab, f, &["banding.png"])
}

/// A9: rotating the set per pixel trades the bands for noise: still at most N + 1 values,
/// but adjacent pixels differ over 4× as often.
pub fn a9_rotation_gives_noise(lab: &Lab) -> anyhow::Result<Finding> {
    let b = banding(lab)?;
    let f = Finding::judged(
        b.distinct_rotated <= b.samples + 1 && b.neighbours_differ_rotated > 4.0 * b.neighbours_differ_fixed,
        format!("adjacent pixels differ {:.1}% of the time rotated against {:.1}% with the fixed set ({} values, at most N + 1) (holds if over 4x as often)", 100.0 * b.neighbours_differ_rotated, 100.0 * b.neighbours_differ_fixed, b.distinct_rotated),
    )
    .number("% of neighbours differing, fixed", 100.0 * b.neighbours_differ_fixed as f64)
    .number("% of neighbours differing, rotated", 100.0 * b.neighbours_differ_rotated as f64);
    let f = ssao_pictures(lab, f, &["noise.png"])?;
    Ok(f.animation(
        "orbit.png",
        "animated, 12 frames looping: the camera orbits; SSAO's AO (8 samples, unblurred, 320x180, magnified 2x): the fixed set's bands move with the surfaces, the rotated set's noise with the screen",
        lab.along_path(&stage("default")?, (320, 180), crate::scene::CameraPath::Orbit, 12, &[
            ("fixed set (banding)", "ssao:hemisphere", &["--samples", "8", "--rotation", "off", "--blur", "off"]),
            ("rotated (noise)", "ssao:hemisphere", &["--samples", "8", "--rotation", "texture", "--blur", "off"]),
        ], |r| {
            let (w, h) = (r.view.width as u32, r.view.height as u32);
            super::magnified(&crate::report::gray_image(&r.main_pass.visibility(), w, h), 2)
        })?,
        150,
    ))
}

/// A10: the blur removes most of the noise: local variance at least halved.
pub fn a10_blur(lab: &Lab) -> anyhow::Result<Finding> {
    let b = banding(lab)?;
    let f = Finding::judged(
        b.variance_blurred < 0.5 * b.variance_noisy,
        format!(
            "mean 5x5 local variance {:.5} rotated, {:.5} rotated and blurred (holds if the blur at least halves it)",
            b.variance_noisy, b.variance_blurred
        ),
    )
    .number("local variance, rotated", b.variance_noisy as f64)
    .number("local variance, blurred", b.variance_blurred as f64);
    ssao_pictures(lab, f, &["banding.png", "noise.png", "blurred.png"])
}

/// The AO images of [`ao_views`] with their labels: the ray-traced AO, GTAO, SSAO hemisphere,
/// SSAO crytek.
pub(super) type AoViews = Vec<(RgbaImage, String)>;

/// AO error against ray-traced AO (MAE, correlation) on the default view, 640x360, of GTAO
/// and the two SSAO variants at GTAO's samples per pixel and radius, and from the same frames
/// their images to picture: the ray-traced AO, then GTAO and the two SSAO variants, each
/// labelled with its score (white: open, black: occluded).
/// The labels are drawn by the caller's grid, so that they count as its picture's text.
pub(super) fn ao_views(lab: &Lab) -> anyhow::Result<([(f64, f64); 3], AoViews)> {
    use crate::techniques::gtao::{Gtao, GtaoParams};
    use crate::techniques::ssao::{Ssao, SsaoParams, Variant};
    lab.memo("ao scores", || {
        let g: GtaoParams = default_params();
        let (w, h) = (640, 360);
        let mut tiles = Vec::new();
        let mut score = |name: &str, r: Renderer| -> anyhow::Result<(f64, f64)> {
            let reference = r.reference(LightModel::Hard)?;
            let ao = reference.ao.context("an AO reference")?;
            if tiles.is_empty() {
                tiles.push((crate::report::gray_image(&reference.reference, w, h), "ray-traced AO (the truth)".into()));
            }
            let label = format!("{name}\nMAE {:.4}  correlation {:.3}", ao.mae, ao.correlation);
            tiles.push((crate::report::gray_image(&r.main_pass.visibility(), w, h), label));
            Ok((ao.mae, ao.correlation))
        };
        let gtao = score("GTAO", lab.build::<Gtao>(stage("default")?, None, (w, h), g.clone())?)?;
        let mut ssao = |name: &str, variant| -> anyhow::Result<(f64, f64)> {
            let p = SsaoParams { variant, samples: g.samples_per_pixel(), radius: g.radius, ..default_params() };
            score(name, lab.build::<Ssao>(stage("default")?, None, (w, h), p)?)
        };
        let scores = [gtao, ssao("SSAO, hemisphere", Variant::Hemisphere)?, ssao("SSAO, crytek", Variant::Crytek)?];
        Ok((scores, tiles))
    })
}

/// A5, A6: the hemisphere's occupied fraction, estimated by Monte Carlo against the depth
/// buffer, follows ray-traced AO: SSAO's correlation with it.
pub fn a5_hemisphere_estimate(lab: &Lab) -> anyhow::Result<Finding> {
    let ([_, hemisphere, crytek], views) = ao_views(lab)?;
    let (picture, note) = ao_grid(&views, &[2, 0]);
    Ok(Finding::judged(
        hemisphere.1 > 0.5,
        format!("SSAO against ray-traced AO on the default view: hemisphere MAE {:.4}, correlation {:.3}; Crytek's sphere MAE {:.4}, correlation {:.3} (holds if the hemisphere estimate correlates above 0.5)", hemisphere.0, hemisphere.1, crytek.0, crytek.1),
    )
    .number("SSAO hemisphere MAE", hemisphere.0)
    .number("SSAO hemisphere correlation", hemisphere.1)
    .number("SSAO crytek correlation", crytek.1)
    .picture("estimate.png", &format!("the default view's AO at 640x360, the frame scored: SSAO's hemisphere estimate against the depth buffer (GTAO's samples per pixel and radius) beside the ray-traced AO it follows (white: open, black: occluded; {note})"), picture))
}

/// The views of [`ao_views`] at `which`, two a row, labels in the band above each, with one
/// contrast stretch for all of them (see [`stretch_contrast`]), and the caption's note of it.
pub(super) fn ao_grid(views: &AoViews, which: &[usize]) -> (RgbaImage, String) {
    let mut images: Vec<RgbaImage> = which.iter().map(|&i| views[i].0.clone()).collect();
    let (lo, hi) = stretch_contrast(&mut images);
    let tiles = images.into_iter().zip(which).map(|(image, &i)| Some(Tile { image, label: views[i].1.clone() }));
    let note = format!("contrast stretched alike: AO {lo:.2} black to {hi:.2} white");
    (grid(tiles.collect(), 2, image::Rgba([20, 20, 24, 255])), note)
}

/// AO on the default stage is nearly white (most of it is open): one contrast stretch for
/// `images` together, from their 1st percentile to their brightest, so that bands, noise and
/// the differences between techniques show and the images stay comparable. Returns the AO
/// drawn black and white.
fn stretch_contrast(images: &mut [RgbaImage]) -> (f32, f32) {
    let mut values: Vec<f32> = images.iter().flat_map(|c| c.pixels().map(|p| p[0] as f32 / 255.0)).collect();
    let (lo, hi) = (crate::report::percentile(&mut values, 0.01), values.iter().copied().fold(0.0f32, f32::max));
    let stretch = |v: u8| (((v as f32 / 255.0 - lo) / (hi - lo).max(1e-3)).clamp(0.0, 1.0) * 255.0).round() as u8;
    for image in images.iter_mut() {
        image.pixels_mut().for_each(|p| p.0 = [stretch(p[0]), stretch(p[1]), stretch(p[2]), 255]);
    }
    (lo, hi)
}

/// A7: the point set is a small texture whose texels hold the points: read back, it is the
/// seeded set, every point inside the unit hemisphere (definition, checked).
pub fn a7_kernel_texture(lab: &Lab) -> anyhow::Result<Finding> {
    use crate::techniques::ssao::{kernel, Ssao, SsaoParams, Variant};
    let scene = stage("default")?;
    let p: SsaoParams = default_params();
    let s = Ssao::new(&lab.gpu, &scene, Ssao::default_light(&scene), p.clone())?;
    let texels = crate::gl::read_texture_channels(&lab.gpu.gl, s.kernel_texture(), glow::RGBA, 4);
    let points: Vec<Vec3> = texels.chunks_exact(4).map(|t| Vec3::new(t[0], t[1], t[2])).collect();
    let same = points == kernel(p.samples as usize, p.variant, p.seed);
    let inside = points.iter().all(|q| q.length() <= 1.0 && (p.variant == Variant::Crytek || q.z >= 0.0));
    Ok(Finding::judged(
        same && inside,
        format!("the kernel texture read back holds the {} seeded points exactly, all in the unit hemisphere (holds if both)", points.len()),
    )
    .number("points in the texture", points.len() as f64)
    .picture("kernel.png", "the points read back from the kernel texture, seen from above (x, y) and from the side (x, z): inside the unit hemisphere, denser near the centre", kernel_picture(&points)))
}

/// The kernel's points as dots in two 320x320 panels: from above (x, y) and from the side
/// (x, z), the unit circle's outline in grey.
fn kernel_picture(points: &[Vec3]) -> RgbaImage {
    let panel = |axis: fn(Vec3) -> (f32, f32), label: &str| {
        let mut img = RgbaImage::from_pixel(320, 320, image::Rgba([250, 250, 250, 255]));
        let to_px = |v: f32| ((v * 0.45 + 0.5) * 320.0) as i32;
        for a in 0..720 {
            let t = a as f32 / 720.0 * std::f32::consts::TAU;
            img.put_pixel(to_px(t.cos()) as u32, to_px(t.sin()) as u32, image::Rgba([160, 160, 160, 255]));
        }
        for p in points {
            let (x, y) = axis(*p);
            let (px, py) = (to_px(x), to_px(-y));
            for dy in -2..=2 {
                for dx in -2..=2 {
                    let (qx, qy) = (px + dx, py + dy);
                    if (0..320).contains(&qx) && (0..320).contains(&qy) {
                        img.put_pixel(qx as u32, qy as u32, image::Rgba([200, 50, 40, 255]));
                    }
                }
            }
        }
        Some(crate::report::Tile { image: img, label: label.to_string() })
    };
    let tiles = vec![panel(|p| (p.x, p.y), "from above: x, y"), panel(|p| (p.x, p.z), "from the side: x, z (z up)")];
    crate::report::grid(tiles, 2, image::Rgba([20, 20, 24, 255]))
}

// ---------------------------------------------------------------------------------------------
// The ssao and gtao examples' measurements: the passes' cost per sample count
// ---------------------------------------------------------------------------------------------

/// SSAO's pass times for N = 8, 16, 32, 64 samples and the blur's, on the example's frame with
/// its other flags.
pub fn ssao_example_measurements(
    frame: &Frame,
    light: Light,
    params: &SsaoParams,
) -> anyhow::Result<serde_json::Value> {
    let mut rows = Vec::new();
    for n in [8, 16, 32, 64] {
        let mut v = Ssao::new(frame.gpu, frame.scene, light, SsaoParams { samples: n, ..params.clone() })?;
        let t = passes_timed(frame, &mut v);
        rows.push(serde_json::json!({ "samples": n, "ssao_ms": t.stats("ssao").map(|s| s.median), "blur_ms": t.stats("blur").map(|s| s.median), "gbuffer_ms": t.stats("gbuffer").map(|s| s.median) }));
    }
    Ok(
        serde_json::json!({ "passes_ms_by_samples": rows, "note": "median of 7, CPU time with glFinish around each pass" }),
    )
}

/// GTAO's horizon pass time per slices × steps (samples per pixel 8, 16, 32, 64), on the
/// example's frame with its other flags.
pub fn gtao_example_measurements(
    frame: &Frame,
    light: Light,
    params: &GtaoParams,
) -> anyhow::Result<serde_json::Value> {
    let mut rows = Vec::new();
    for (slices, steps) in [(1, 4), (2, 4), (4, 4), (4, 8)] {
        let p = GtaoParams { slices, steps, ..params.clone() };
        let t = passes_timed(frame, &mut Gtao::new(frame.gpu, frame.scene, light, p.clone())?);
        let median = |k: &str| t.stats(k).map(|s| s.median);
        rows.push(serde_json::json!({ "slices": slices, "steps": steps, "samples_per_pixel": p.samples_per_pixel(), "gtao_ms": median("gtao"), "blur_ms": median("blur"), "gbuffer_ms": median("gbuffer") }));
    }
    Ok(
        serde_json::json!({ "passes_ms_by_samples": rows, "note": "median of 7, CPU time with glFinish around each pass" }),
    )
}

/// Seven runs of `technique`'s passes on `frame`, each timed.
fn passes_timed(frame: &Frame, technique: &mut dyn Technique) -> Timings {
    let mut t = Timings::default();
    for _ in 0..7 {
        technique.render_shadows(frame, &mut t);
    }
    t
}
