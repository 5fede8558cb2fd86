//! P. Point light: the cubemap's six projections: the section's rows of the lecture page and the experiments that judge them.

use super::{debug_image, stage, Finding, Lab, Section};
use crate::gl::Gpu;
use crate::projection::{cube, fit_point_faces};
use crate::scene::Scene;
use glam::Vec3;

use crate::report::{grid, Tile};

/// The section's points, in the lecture's order.
pub static SECTIONS: &[Section] = &[
    section!("P1", "Six projections for a point light", "A point light sees in every direction, so its shadow map is a cubemap: six perspective cameras, one per face, and the scene is drawn six times, once into each face (six passes, not one layered pass).", "cargo run --release --example point_shadows", "cube_faces", [point_faces], true),
    section!("P2", "One axis per face", "Each face's camera looks along one axis: +X, -X, +Y, -Y, +Z, -Z (the faces of P1's picture).", "cargo run --release --example point_shadows", "cube_faces", [], true),
    section!("P3", "The GL face targets", "The faces are the targets GL_TEXTURE_CUBE_MAP_POSITIVE_X + i, i = 0…5, used by glTexImage2D to allocate each face and by glFramebufferTexture2D to attach the face being drawn (src/techniques/point_shadows.rs; P1's picture is the six faces so filled).", "cargo run --release --example point_shadows", "cube_faces", [], true),
    section!("P4", "Each face's camera is turned to GL's table", "GL defines each face's (s, t) axes in a table (for +X: s = -z, t = -y); the face camera must be rotated about its axis to match, or the shadow lands on the wrong side of the face.", "cargo run --release --example point_shadows", "cube_faces", [p4_face_rotation], true),
    section!("P5", "90 degrees, aspect 1", "Each face's projection has a 90-degree field of view on both axes and a square image, so the six frusta tile the sphere of directions exactly.", "cargo run --release --example point_shadows", "lecture", [p5_faces_tile_the_sphere], true),
    section!("P6", "near and far from the scene", "near: the smallest distance from the light to the scene (often hard-coded); far for a face: the largest |(V - C)·D| over the scene's vertices V, C the light, D the face's direction. Nothing that matters is clipped.", "cargo run --release --example point_shadows -- --fit vertices", "lecture", [p6_far_from_the_vertices], true),
    section!("P7", "far from the bounding box", "The maximum may be taken over the 8 corners of the scene's bounding box instead of every vertex: cheaper, and never smaller.", "cargo run --release --example point_shadows -- --fit bounds", "lecture", [p7_far_from_the_box], true),
];

/// P1–P3: the six faces, drawn into the GL targets in turn (definitions, shown).
pub fn point_faces(lab: &Lab) -> anyhow::Result<Finding> {
    let r = lab.entry("point_shadows", stage("default")?, None, (640, 360), &["--shadow-size", "256"])?;
    Ok(Finding::definition(
        "six perspective projections, one per face, drawn in six passes into GL_TEXTURE_CUBE_MAP_POSITIVE_X + i",
    )
    .number("faces", cube::FACES.len() as f64)
    .picture(
        "cube_cross.png",
        "the six faces of the cube shadow map, unfolded (+X, -X, +Y, -Y, +Z, -Z)",
        debug_image(&r, "cube_cross.png")?,
    )
    .picture("point_shadows.png", "the default stage lit by the point light", r.main_pass.lit()))
}

/// A direction's (face, s, t) through a face's view-projection: where that face's camera
/// puts it, in [0, 1]².
fn through_face(vp: glam::Mat4, d: Vec3) -> (f32, f32) {
    let c = vp.project_point3(d);
    (c.x * 0.5 + 0.5, c.y * 0.5 + 0.5)
}

/// P4: each face's camera must be turned to GL's table. Measured on the CPU for random
/// directions: the face camera's (s, t) against GL's cube lookup, for the project's face
/// cameras and for the unrotated ones (a look-at with up = +Y, +Z for the ±Y faces); and on
/// the GPU, the directions a cube map written through the project's cameras returns.
pub fn p4_face_rotation(lab: &Lab) -> anyhow::Result<Finding> {
    let proj = cube::face_projection(0.1, 10.0);
    let mut lcg = crate::scene::Lcg32(777);
    let mut rand = || lcg.uniform() * 2.0 - 1.0;
    let (mut worst_ours, mut wrong_naive, mut n) = (0.0f32, 0usize, 0usize);
    for _ in 0..6000 {
        let d = Vec3::new(rand(), rand(), rand()).normalize_or(Vec3::X);
        let (face, s, t) = cube::gl_cube_lookup(d);
        let ours = through_face(proj * cube::face_view(Vec3::ZERO, face), d);
        worst_ours = worst_ours.max((ours.0 - s).abs().max((ours.1 - t).abs()));
        let axis = cube::FACES[face].forward;
        let up = if axis.y.abs() > 0.5 { Vec3::Z } else { Vec3::Y };
        let naive = through_face(proj * glam::camera::rh::view::look_at_mat4(Vec3::ZERO, axis, up), d);
        if (naive.0 - s).abs().max((naive.1 - t).abs()) > 0.01 {
            wrong_naive += 1;
        }
        n += 1;
    }
    let gpu_worst = cube_directions_worst_error(&lab.gpu)?;
    let naive_pct = 100.0 * wrong_naive as f64 / n as f64;
    Ok(Finding::judged(
        worst_ours < 1e-4 && gpu_worst < 2.0 && naive_pct > 50.0,
        format!("with GL's rotations the face cameras put every direction where GL samples it (worst {worst_ours:.1e} in s, t on the CPU; {gpu_worst:.2} deg on the GPU, under a texel's 1.8 deg); unrotated, {naive_pct:.0}% of directions land elsewhere (holds if under 1e-4 and 2 deg, and over half wrong unrotated)"),
    )
    .number("worst (s, t) error, rotated", worst_ours as f64)
    .number("worst direction error on the GPU (deg)", gpu_worst as f64)
    .number("% of directions misplaced, unrotated", naive_pct)
    .picture("rotation.png", "each face's texels (s, t) sent through its camera and looked up as GL does: dark where GL finds the same texel, heat up to red where it finds another (a wrong face is red); with GL's rotations (top row) and with plain look-at cameras (bottom row)", rotation_picture()))
}

/// P4's picture: for each face (columns) and each camera (rows: the project's, the plain
/// look-at), the error of GL's lookup of the direction a texel's camera ray takes.
fn rotation_picture() -> image::RgbaImage {
    const SIDE: u32 = 210;
    let proj = cube::face_projection(0.1, 10.0);
    let mut tiles = Vec::new();
    for ours in [true, false] {
        for face in 0..6 {
            let axis = cube::FACES[face].forward;
            let up = if axis.y.abs() > 0.5 { Vec3::Z } else { Vec3::Y };
            let view = if ours {
                cube::face_view(Vec3::ZERO, face)
            } else {
                glam::camera::rh::view::look_at_mat4(Vec3::ZERO, axis, up)
            };
            let to_world = (proj * view).inverse();
            let image = image::RgbaImage::from_fn(SIDE, SIDE, |x, y| {
                let (s, t) = ((x as f32 + 0.5) / SIDE as f32, 1.0 - (y as f32 + 0.5) / SIDE as f32);
                let d = to_world.project_point3(Vec3::new(s * 2.0 - 1.0, t * 2.0 - 1.0, 0.5)).normalize();
                let (f, gs, gt) = cube::gl_cube_lookup(d);
                let error = if f == face { (gs - s).abs().max((gt - t).abs()) } else { 1.0 };
                if error < 1e-3 {
                    image::Rgba([30, 34, 48, 255])
                } else {
                    crate::report::heat_color(0.4 + 0.6 * error.min(1.0))
                }
            });
            let camera = if ours { "ours" } else { "look-at" };
            tiles.push(Some(Tile { image, label: format!("{} {camera}", cube::FACES[face].name) }));
        }
    }
    grid(tiles, 6, image::Rgba([20, 20, 24, 255]))
}

/// Writes each texel's direction into a cube map through the face cameras and reads 1024
/// random directions back through GL's sampler: the worst angle between asked and stored.
pub fn cube_directions_worst_error(gpu: &Gpu) -> anyhow::Result<f32> {
    use crate::gl::{read_rgba_f32, Framebuffer, FullscreenTriangle, RenderState, Texture};
    let gl = &gpu.gl;
    const SIZE: i32 = 64;
    let light = Vec3::new(0.7, 2.0, -1.3);
    let faces = fit_point_faces(light, &[light + Vec3::splat(5.0)], 0.1);
    let cube = Texture::new_cube(gl, glow::RGBA32F, SIZE);
    let write = crate::shader::program(gl, "common/fullscreen.vert", "test/cube_direction.frag", &[])?;
    let triangle = FullscreenTriangle::new(gl);
    write.bind();
    write.set_vec3("uLightPos", light);
    for f in &faces {
        let fb = Framebuffer::builder(gl, SIZE, SIZE)
            .color_target(glow::TEXTURE_CUBE_MAP_POSITIVE_X + f.face as u32, &cube)
            .build()?;
        fb.begin(RenderState::FULLSCREEN);
        write.set_mat4("uInverseViewProjection", &f.view_projection().inverse());
        triangle.draw();
    }
    let target = Texture::new_2d(gl, glow::RGBA32F, 64, 1);
    let fb = Framebuffer::builder(gl, 64, 1).color(&target).build()?;
    let read = crate::shader::program(gl, "common/fullscreen.vert", "test/sample_cube.frag", &[])?;
    let mut lcg = crate::scene::Lcg32(12345);
    let mut rand = || lcg.uniform() * 2.0 - 1.0;
    let mut worst: f32 = 0.0;
    for batch in 0..16 {
        let dirs: Vec<Vec3> = (0..64)
            .map(|i| {
                if batch == 0 && i < 6 {
                    // Near each axis, where a wrong rotation shows first.
                    [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z][i] * 0.9 + Vec3::new(0.05, 0.08, 0.11)
                } else {
                    Vec3::new(rand(), rand(), rand()).normalize_or(Vec3::X)
                }
            })
            .collect();
        fb.begin(RenderState::FULLSCREEN.with_seamless_cube_map());
        read.bind();
        read.set_texture("uCube", &cube);
        read.set_vec3_array("uDirections[0]", &dirs);
        triangle.draw();
        let got = read_rgba_f32(gl, &fb, 0);
        for (i, d) in dirs.iter().enumerate() {
            let g = Vec3::new(got[i * 4], got[i * 4 + 1], got[i * 4 + 2]);
            worst = worst.max(d.normalize().dot(g.normalize()).clamp(-1.0, 1.0).acos().to_degrees());
        }
    }
    Ok(worst)
}

/// P5: with a 90° field of view and aspect 1, the six frusta tile the sphere of directions:
/// every direction falls inside exactly one face (away from the shared edges).
pub fn p5_faces_tile_the_sphere(_lab: &Lab) -> anyhow::Result<Finding> {
    let proj = cube::face_projection(0.1, 10.0);
    let vps: Vec<glam::Mat4> = (0..6).map(|f| proj * cube::face_view(Vec3::ZERO, f)).collect();
    let mut lcg = crate::scene::Lcg32(99);
    let mut rand = || lcg.uniform() * 2.0 - 1.0;
    let (mut once, mut n) = (0, 0);
    for _ in 0..20000 {
        let d = Vec3::new(rand(), rand(), rand()).normalize_or(Vec3::X);
        // Off the edges by 0.1°: there two faces share the direction.
        let sorted = {
            let mut a = d.abs().to_array();
            a.sort_by(f32::total_cmp);
            a
        };
        if sorted[2] - sorted[1] < 0.002 {
            continue;
        }
        let inside = vps
            .iter()
            .filter(|vp| {
                let c = **vp * d.extend(1.0);
                c.w > 0.0 && c.x.abs() <= c.w && c.y.abs() <= c.w
            })
            .count();
        once += usize::from(inside == 1);
        n += 1;
    }
    let pct = 100.0 * once as f64 / n as f64;
    Ok(Finding::judged(
        pct == 100.0,
        format!("{pct:.2}% of {n} random directions fall in exactly one face's frustum (holds at 100%)"),
    )
    .number("% of directions in exactly one face", pct)
    .picture("sphere.png", "every direction of the sphere (longitude across, latitude up), coloured by the one face whose frustum holds it; red would be a direction in none or in two", {
        let colors = [[220, 80, 70], [120, 40, 35], [80, 200, 90], [30, 100, 40], [80, 120, 230], [35, 50, 120]];
        let mut img = image::RgbaImage::from_fn(1024, 512, |x, y| {
            let lon = (x as f32 + 0.5) / 1024.0 * std::f32::consts::TAU - std::f32::consts::PI;
            let lat = std::f32::consts::FRAC_PI_2 - (y as f32 + 0.5) / 512.0 * std::f32::consts::PI;
            let d = Vec3::new(lat.cos() * lon.sin(), lat.sin(), lat.cos() * lon.cos());
            let inside: Vec<usize> = (0..6)
                .filter(|&f| {
                    let c = vps[f] * d.extend(1.0);
                    c.w > 0.0 && c.x.abs() <= c.w && c.y.abs() <= c.w
                })
                .collect();
            match inside[..] {
                [f] => image::Rgba([colors[f][0], colors[f][1], colors[f][2], 255]),
                // On a shared edge (to float precision) two frusta hold it: drawn as its first.
                [f, _] => image::Rgba([colors[f][0], colors[f][1], colors[f][2], 255]),
                _ => image::Rgba([255, 0, 0, 255]),
            }
        });
        for (f, at) in [(0usize, (0.75, 0.5)), (1, (0.25, 0.5)), (2, (0.5, 0.08)), (3, (0.5, 0.92)), (4, (0.5, 0.5)), (5, (0.02, 0.5))] {
            crate::report::draw_label(&mut img, (at.0 * 1024.0) as u32, (at.1 * 512.0) as u32 - 12, cube::FACES[f].name, 2);
        }
        img
    }))
}

/// P6's and P7's picture: per face (+X … −Z), a bar each for the farthest vertex the face
/// sees, far from the vertices and (P7's, `with_box`) far from the bounding box's corners.
fn far_bars(scene: &Scene, title: &str, with_box: bool) -> anyhow::Result<image::RgbaImage> {
    use crate::report::plot::{bars_png, Series};
    let (points, light, corners) = point_stage(scene);
    let (from_vertices, from_box) = (fit_point_faces(light, &points, 0.05), fit_point_faces(light, &corners, 0.05));
    let farthest: Vec<(f64, f64)> = from_vertices
        .iter()
        .map(|f| {
            let d = cube::FACES[f.face].forward;
            let seen = points.iter().map(|p| *p - light).filter(|v| {
                let along = v.dot(d);
                along > 0.0 && (*v - d * along).abs().max_element() <= along
            });
            (f.face as f64, seen.map(|v| v.dot(d)).fold(0.0f32, f32::max) as f64)
        })
        .collect();
    let per_face = |faces: &[cube::CubeFace]| faces.iter().map(|f| (f.face as f64, f.far as f64)).collect();
    let series = |label: &str, points, color| Series { label: label.into(), points, color, dashed: false };
    let path = std::env::temp_dir().join(format!("shadowlab-far-{}.png", std::process::id()));
    let names: Vec<&str> = cube::FACES.iter().map(|f| f.name).collect();
    bars_png(
        &path,
        title,
        &names,
        "distance along the face's axis (m)",
        &[
            series("the farthest vertex the face sees", farthest, (40, 160, 70)),
            series("far from the vertices (P6)", per_face(&from_vertices), (40, 90, 240)),
            series("far from the box's 8 corners (P7)", per_face(&from_box), (220, 90, 40)),
        ][..if with_box { 3 } else { 2 }],
    )?;
    let plot = image::open(&path)?.to_rgba8();
    let _ = std::fs::remove_file(&path);
    Ok(plot)
}

/// A scene's vertices, its point light's position and its bounding box's 8 corners.
fn point_stage(scene: &Scene) -> (Vec<Vec3>, Vec3, Vec<Vec3>) {
    let points: Vec<Vec3> = scene.meshes.iter().flat_map(|m| m.positions.iter().copied()).collect();
    let b = scene.bounds;
    let corners = (0..8).map(|i| Vec3::select(glam::BVec3::new(i & 1 == 0, i & 2 == 0, i & 4 == 0), b.min, b.max));
    (points, scene.point_light, corners.collect())
}

/// P6: far = max over the vertices of |(V − C)·D| clips nothing, and nothing looser is
/// needed: no vertex lies beyond a face's far plane, and some vertex lies within 1% of it.
pub fn p6_far_from_the_vertices(_lab: &Lab) -> anyhow::Result<Finding> {
    let scene = stage("default")?;
    let (points, light, _) = point_stage(&scene);
    let faces = fit_point_faces(light, &points, 0.05);
    let (mut beyond, mut tight_faces) = (0, 0);
    for f in &faces {
        let d = cube::FACES[f.face].forward;
        let depths: Vec<f32> = points
            .iter()
            .filter(|p| {
                // Only what the face sees: inside its 90° frustum.
                let v = **p - light;
                let along = v.dot(d);
                along > 0.0 && (v - d * along).abs().max_element() <= along
            })
            .map(|p| (*p - light).dot(d))
            .collect();
        beyond += depths.iter().filter(|z| **z > f.far).count();
        if depths.iter().any(|z| *z > f.far * 0.99 / (1.0 + cube::FAR_MARGIN)) {
            tight_faces += 1;
        }
    }
    Ok(Finding::judged(
        beyond == 0 && tight_faces > 0,
        format!("{beyond} of {} vertices beyond their face's far plane; on {tight_faces} of 6 faces a vertex lies within 1% of it (holds with none beyond and at least one face tight)", points.len()),
    )
    .number("vertices beyond far", beyond as f64)
    .number("faces with a vertex within 1% of far", tight_faces as f64)
    .picture("far.png", "far per face on the default stage: the blue bar (far from the vertices) reaches each face's farthest visible vertex (green) or beyond it, where a vertex outside the face's frustum sets it", far_bars(&scene, "far per face, default stage", false)?))
}

/// P7: the 8 corners of the bounding box bound the same maximum from above: far from the
/// corners is never below far from the vertices (and how much looser it is).
pub fn p7_far_from_the_box(_lab: &Lab) -> anyhow::Result<Finding> {
    let scene = stage("default")?;
    let (points, light, corners) = point_stage(&scene);
    let (from_vertices, from_box) = (fit_point_faces(light, &points, 0.05), fit_point_faces(light, &corners, 0.05));
    let ratios: Vec<f32> = from_vertices.iter().zip(&from_box).map(|(v, b)| b.far / v.far).collect();
    let lowest = ratios.iter().copied().fold(f32::INFINITY, f32::min);
    let highest = ratios.iter().copied().fold(0.0f32, f32::max);
    Ok(Finding::judged(
        lowest >= 1.0,
        format!("far from the 8 corners / far from the {} vertices, per face: {lowest:.2}x to {highest:.2}x (holds if never below 1: the box clips nothing; the faces look along the world's axes, along which the box reaches exactly as far as the vertices, so the two agree on any scene and the box only saves the walk over the vertices)", points.len()),
    )
    .number("smallest far ratio (box / vertices)", lowest as f64)
    .number("largest far ratio (box / vertices)", highest as f64)
    .picture("far_box.png", &format!("far per face, default stage: the orange bar (far from the box's 8 corners) equals the blue one (far from the vertices), {lowest:.2}x to {highest:.2}x; on any scene, since the cube's faces look along the world's axes and the box's extent along an axis is its vertices' own; both leave the slack above the green bar, the farthest vertex each face sees"), far_bars(&scene, "far per face: the box against the vertices", true)?))
}
