//! ssao (A3–A10) on real GL: banding without rotation (A8), noise with it and less after the
//! blur (A9, A10), no self-occlusion on an open plane, the niche's corner darker than the
//! open floor, the golden image.

mod common;

use shadowlab::app::claims;

use glam::Vec3;
use shadowlab::report::Timings;
use shadowlab::scene::View;
use shadowlab::scene::{LoadOptions, Scene};
use shadowlab::techniques::ssao::{Ssao, SsaoParams, Variant};
use shadowlab::techniques::{default_params, Frame, Technique, TechniqueBuild};

const W: usize = 320;
const H: usize = 180;

/// The AO buffer (GL row order) of `p` on `scene`, and the view.
fn ao(scene: &Scene, p: SsaoParams) -> (Vec<f32>, View) {
    let gpu = common::egl();
    let mesh = scene.upload(&gpu.gl);
    let view = View::new(scene.camera, W as i32, H as i32);
    let frame = Frame { gpu: &gpu, scene, mesh: &mesh, view: &view };
    let mut s = Ssao::new(&gpu, scene, Ssao::default_light(scene), p).unwrap();
    s.render_shadows(&frame, &mut Timings::default());
    common::assert_no_gl_errors(&gpu);
    (s.ao_buffer(), view)
}

/// A8, A9, A10 where a floor meets a wall (the range check off: its fading weights are not
/// part of A8's count). Without rotation K of N visible points takes at most N + 1 values,
/// in wide bands: neighbouring pixels rarely differ. Rotated, each pixel still takes one of
/// those N + 1 values (K/N is K/N whatever the rotation), but the bands break into noise:
/// neighbours differ far more often. Blurred, the local variance falls.
#[test]
fn banding_then_noise_then_blur() {
    let _lock = common::gl_lock();
    let lab = common::lab();
    let b = claims::ambient_occlusion::banding(&lab).unwrap();
    eprintln!("{b:?}");
    common::claim_holds(&lab, "A8", claims::ambient_occlusion::a8_banding);
    common::claim_holds(&lab, "A9", claims::ambient_occlusion::a9_rotation_gives_noise);
    let a10 = common::claim_holds(&lab, "A10", claims::ambient_occlusion::a10_blur);
    // A10's three pictures: one crop, magnified by a whole factor, nearest neighbour (each
    // k×k block one colour), so they compare pixel for pixel.
    let sizes: Vec<(u32, u32)> = a10.pictures.iter().map(|p| p.image.dimensions()).collect();
    assert_eq!(sizes.len(), 3);
    assert!(sizes.iter().all(|s| *s == sizes[0]), "A10's pictures are cropped differently: {sizes:?}");
    for p in &a10.pictures {
        let k: u32 = p
            .caption
            .split("magnified ")
            .nth(1)
            .and_then(|t| t.split('x').next())
            .and_then(|k| k.parse().ok())
            .unwrap();
        let img = &p.image;
        assert_eq!((img.width() % k, img.height() % k), (0, 0), "{}", p.file);
        let blocky = (0..img.height())
            .all(|y| (0..img.width()).all(|x| img.get_pixel(x, y) == img.get_pixel(x - x % k, y - y % k)));
        assert!(blocky, "{} is not a nearest-neighbour {k}x magnification", p.file);
    }
}

/// A flat, unoccluded plane gets AO ≈ 1 for both variants with the default bias.
#[test]
fn an_open_plane_is_not_occluded() {
    let _lock = common::gl_lock();
    for variant in [Variant::Hemisphere, Variant::Crytek] {
        let (v, _) = ao(&common::open_plane(), SsaoParams { variant, ..default_params() });
        let region: Vec<f32> =
            (0..H / 2).flat_map(|y| (0..W).map(move |x| (y, x))).map(|(y, x)| v[y * W + x]).collect();
        let mean = region.iter().sum::<f32>() / region.len() as f32;
        let min = region.iter().copied().fold(1.0f32, f32::min);
        eprintln!("{variant:?}: open plane AO mean {mean:.4}, min {min:.3}");
        assert!(mean > 0.98, "{variant:?}: the open plane occludes itself (mean AO {mean})");
    }
}

/// A1: the niche's inner corner (two walls and the floor) is darker than the open floor.
#[test]
fn the_niche_corner_is_darker_than_the_open_floor() {
    let _lock = common::gl_lock();
    let mut scene = Scene::load("default", LoadOptions::default()).unwrap();
    let niche = scene.meshes.iter().find(|m| m.name == "niche").unwrap();
    let b = shadowlab::scene::Aabb::from_points(niche.positions.iter().copied());
    // Look into the cubby from in front of its opening (+x).
    let corner = Vec3::new(b.min.x + 0.16, 0.02, b.max.z - 0.16);
    scene.camera.eye = Vec3::new(b.max.x + 2.5, 1.2, b.center().z + 0.3);
    scene.camera.target = Vec3::new(b.min.x, 0.3, b.center().z);
    let open = Vec3::new(b.max.x + 1.0, 0.0, b.center().z + 0.6);
    let (v, view) = ao(&scene, default_params());
    let at = |p: Vec3| {
        let c = view.view_projection().project_point3(p);
        let (x, y) = (((c.x * 0.5 + 0.5) * W as f32) as usize, ((c.y * 0.5 + 0.5) * H as f32) as usize);
        let mut sum = 0.0;
        for dy in 0..3 {
            for dx in 0..3 {
                sum += v[(y + dy - 1).min(H - 1) * W + (x + dx - 1).min(W - 1)];
            }
        }
        sum / 9.0
    };
    let (c, o) = (at(corner), at(open));
    eprintln!("AO in the niche's corner {c:.3}, on the open floor {o:.3}");
    assert!(c < o - 0.1, "corner {c} not darker than the floor {o}");
}

/// A7, read back from GL: the kernel texture holds exactly the fixed point set of the seed,
/// in the hemisphere around the normal (z > 0) or the whole ball (crytek), scaled towards the
/// centre (lerp(0.1, 1, (i/N)²)) so near geometry counts more. Measured for the default
/// N = 16, seed 7: mean length by quarter 0.075, 0.164, 0.293, 0.623; 13 of 16 points within
/// 0.5 of the centre (a uniform ball would have 2); crytek puts 8 below the tangent plane.
#[test]
fn the_kernel_texture_holds_the_seeded_points_denser_near_the_centre() {
    let _lock = common::gl_lock();
    let stage = common::Stage::new(64, 36);
    for variant in [Variant::Hemisphere, Variant::Crytek] {
        let p = SsaoParams { variant, ..default_params() };
        let s = Ssao::new(&stage.gpu, &stage.scene, Ssao::default_light(&stage.scene), p.clone()).unwrap();
        let texels = shadowlab::gl::read_texture_channels(&stage.gpu.gl, s.kernel_texture(), glow::RGBA, 4);
        let points: Vec<Vec3> = texels.chunks_exact(4).map(|t| Vec3::new(t[0], t[1], t[2])).collect();
        assert_eq!(
            points,
            shadowlab::techniques::ssao::kernel(p.samples as usize, variant, p.seed),
            "{variant:?}: the texture is not the seeded set"
        );
        let n = points.len();
        let lengths: Vec<f32> = points.iter().map(|p| p.length()).collect();
        let quarter = |q: usize| lengths[q * n / 4..(q + 1) * n / 4].iter().sum::<f32>() / (n / 4) as f32;
        let near = lengths.iter().filter(|l| **l < 0.5).count();
        let below = points.iter().filter(|p| p.z < 0.0).count();
        eprintln!("{variant:?}: {n} points, mean length by quarter {:.3} {:.3} {:.3} {:.3}; {near} within 0.5 of the centre, {below} below the tangent plane", quarter(0), quarter(1), quarter(2), quarter(3));
        assert!(lengths.iter().all(|l| *l <= 1.0 && *l > 0.0));
        assert!(
            quarter(0) < quarter(1) && quarter(1) < quarter(2) && quarter(2) < quarter(3),
            "not scaled towards the centre"
        );
        assert!(near * 2 > n, "{near} of {n} points within 0.5 of the centre");
        if variant == Variant::Hemisphere {
            assert_eq!(below, 0, "hemisphere points below the tangent plane");
        } else {
            assert!(below * 4 > n, "the crytek ball has only {below} of {n} points below the plane");
        }
    }
    common::assert_no_gl_errors(&stage.gpu);
}
