//! The ground truth on scenes with a known answer. CPU only.

mod common;

use glam::Vec3;
use shadowlab::reference::{ambient_occlusion, visibility, CacheKey, LightModel, Receivers, Tracer};
use shadowlab::scene::{Light, MeshBuilder};
use std::time::Instant;

/// A grid of receivers on the ground (y = 0, normal up), spacing `step`: one "pixel" each.
fn floor_receivers(half: f32, step: f32) -> (Receivers, Vec<Vec3>) {
    let n = (2.0 * half / step) as usize;
    let pts: Vec<Vec3> = (0..n * n)
        .map(|i| Vec3::new(-half + step * (0.5 + (i % n) as f32), 0.0, -half + step * (0.5 + (i / n) as f32)))
        .collect();
    (Receivers::from_points(pts.iter().map(|p| Some((*p, Vec3::Y))).collect(), n, n), pts)
}

/// A square occluder over a plane under a directional light shadows exactly the square's
/// projection along the light, for every receiver more than one pixel from its boundary.
#[test]
fn square_occluder_shadows_its_projection() {
    let square = MeshBuilder::new("square", Vec3::ONE)
        .quad(Vec3::new(-1.0, 1.0, 1.0), Vec3::X * 2.0, -Vec3::Z * 2.0, 1)
        .finish();
    let s = common::scene_of("analytic", vec![common::ground(5.0, 4), square]);
    let tracer = Tracer::new(&s);
    let step = 0.02;
    let (receivers, pts) = floor_receivers(3.0, step);
    let direction = Vec3::new(0.3, -1.0, 0.2).normalize();
    let vis = visibility(&tracer, &receivers, Light::Directional { direction }, LightModel::Hard);
    // Towards the light, the ray from P crosses y = 1 at P + u with u = -d / -d.y.
    let u = -direction / -direction.y;
    let (mut checked, mut shadowed) = (0, 0);
    for (p, v) in pts.iter().zip(&vis) {
        let q = *p + u;
        let inside = 1.0 - q.x.abs().max(q.z.abs()); // > 0 inside the square's projection
        if inside.abs() <= step {
            continue;
        }
        checked += 1;
        let expect = if inside > 0.0 { 0.0 } else { 1.0 };
        if expect == 0.0 {
            shadowed += 1;
        }
        assert_eq!(*v, expect, "receiver {p}: projected to {q}");
    }
    assert!(checked > 40_000 && shadowed > 8_000, "{checked} checked, {shadowed} in shadow");
}

/// A sphere over a plane under a point light shadows the conic region: the receivers whose
/// segment to the light passes within the sphere's radius of its centre.
#[test]
fn sphere_shadows_the_analytic_conic_region() {
    let (c, r) = (Vec3::new(0.0, 1.5, 0.0), 0.5);
    let sphere = MeshBuilder::new("sphere", Vec3::ONE).sphere(c, r, 256, 128).finish();
    let s = common::scene_of("analytic", vec![common::ground(6.0, 4), sphere]);
    let tracer = Tracer::new(&s);
    let light = Vec3::new(0.5, 4.0, 0.3);
    let step = 0.02;
    let (receivers, pts) = floor_receivers(3.0, step);
    let vis = visibility(&tracer, &receivers, Light::Point { position: light }, LightModel::Hard);
    let (mut checked, mut shadowed) = (0, 0);
    for (p, v) in pts.iter().zip(&vis) {
        // Distance from the centre to the segment p -> light.
        let d = light - *p;
        let t = ((c - *p).dot(d) / d.length_squared()).clamp(0.0, 1.0);
        let dist = (*p + d * t).distance(c);
        // The tessellated sphere is within 1e-4 of the true one; keep a pixel's margin.
        if (dist - r).abs() <= step * 0.5 {
            continue;
        }
        checked += 1;
        let expect = if dist < r { 0.0 } else { 1.0 };
        if expect == 0.0 {
            shadowed += 1;
        }
        assert_eq!(*v, expect, "receiver {p}: segment passes {dist} from the centre");
    }
    assert!(checked > 40_000 && shadowed > 1_000, "{checked} checked, {shadowed} in shadow");
}

#[test]
fn an_open_plane_has_no_occlusion() {
    let s = common::scene_of("analytic", vec![common::ground(10.0, 4)]);
    let tracer = Tracer::new(&s);
    let receivers =
        Receivers::from_points(vec![Some((Vec3::ZERO, Vec3::Y)), Some((Vec3::new(2.0, 0.0, -3.0), Vec3::Y))], 2, 1);
    let ao = ambient_occlusion(&tracer, &receivers, 1.0, 256, None);
    assert_eq!(ao, vec![1.0, 1.0]);
}

/// A point on the floor at the foot of an (effectively infinite) wall: the wall's plane
/// holds the normal and cuts the cosine-weighted hemisphere in half.
#[test]
fn the_foot_of_a_wall_has_ao_one_half() {
    let wall = MeshBuilder::new("wall", Vec3::ONE)
        .quad(Vec3::new(0.0, 0.0, 100.0), -Vec3::Z * 200.0, Vec3::Y * 100.0, 1)
        .finish();
    let s = common::scene_of("analytic", vec![common::ground(100.0, 4), wall]);
    let tracer = Tracer::new(&s);
    let receivers = Receivers::from_points(vec![Some((Vec3::new(0.001, 0.0, 0.0), Vec3::Y))], 1, 1);
    let ao = ambient_occlusion(&tracer, &receivers, 1.0, 4096, None);
    assert!((ao[0] - 0.5).abs() < 0.01, "AO {}", ao[0]);
}

/// The AO cache: a second call with the same key reads the first's result — proved by a
/// sentinel written into the cache file (through the cache's writer), which the second call
/// returns — and a scene that
/// differs in one vertex does not read it.
#[test]
fn ao_is_cached_by_scene_view_and_parameters() {
    let dir = std::env::temp_dir().join(format!("shadowlab-cache-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    // Only this test in this binary uses a cache.
    std::env::set_var(shadowlab::reference::CACHE_DIR_ENV, &dir);
    let s = common::scene_of(
        "analytic",
        vec![common::ground(10.0, 4), MeshBuilder::new("box", Vec3::ONE).block(0.0, 0.0, 0.0, Vec3::ONE).finish()],
    );
    let tracer = Tracer::new(&s);
    let receivers = Receivers::from_points(vec![Some((Vec3::new(0.55, 0.0, 0.0), Vec3::Y)); 64], 8, 8);
    let view = glam::Mat4::IDENTITY;
    let first = ambient_occlusion(&tracer, &receivers, 1.0, 64, Some(&CacheKey::new(&s, view, 8, 8)));
    assert!(first[0] < 0.9, "a box beside the point occludes it: {}", first[0]);
    let files: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    assert_eq!(files.len(), 1, "{files:?}");
    // The sentinel goes in through the cache's own writer (a file forged beside it is not
    // trusted: its header would not match).
    shadowlab::reference::write_cache(&files[0], &[0.25; 64]);
    let start = Instant::now();
    let second = ambient_occlusion(&tracer, &receivers, 1.0, 64, Some(&CacheKey::new(&s, view, 8, 8)));
    eprintln!("cached read in {:?}", start.elapsed());
    assert!(second.iter().all(|v| *v == 0.25), "the second call did not read the cache: {}", second[0]);
    // One vertex moved: another key, so the sentinel is not read.
    let mut moved = s.clone();
    moved.meshes[1].positions[0].y += 0.01;
    let third = ambient_occlusion(&Tracer::new(&moved), &receivers, 1.0, 64, Some(&CacheKey::new(&moved, view, 8, 8)));
    assert!(third[0] != 0.25 && (third[0] - first[0]).abs() < 0.05, "{} vs {}", third[0], first[0]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Speed of the references on the default view at 1280x720 (measured, not asserted; run
/// with `cargo test --release --test reference -- --ignored --nocapture`).
#[test]
#[ignore]
fn reference_speed_on_the_default_view() {
    let r = common::render_entry("point_shadows", common::default_scene(), None, (1280, 720), &[]);
    let start = Instant::now();
    let hard = r.reference(LightModel::Hard).unwrap();
    eprintln!("hard visibility (BVH build + 1 ray/pixel): {:.0} ms", start.elapsed().as_secs_f64() * 1e3);
    let start = Instant::now();
    let tracer = Tracer::new(&r.scene);
    let receivers = r.main_pass.receivers(&r.view);
    let ao = ambient_occlusion(&tracer, &receivers, 1.0, 64, None);
    eprintln!("AO, 64 rays/pixel, radius 1: {:.2} s", start.elapsed().as_secs_f64());
    let start = Instant::now();
    let _soft = visibility(&tracer, &receivers, r.technique.light(), LightModel::Soft { radius: 0.2, samples: 64 });
    eprintln!("soft visibility, 64 rays/pixel: {:.2} s", start.elapsed().as_secs_f64());
    assert_eq!(ao.len(), hard.reference.len());
}

/// The soft reference across a straight edge (`--reference-soft R`): a half-plane plate at
/// height h over a line of receivers across its edge, a directional light of angular radius
/// R straight overhead. The reference's rays go along axis + tan R·(u·x + v·y), (x, y)
/// uniform on the unit disk, so at the plate's height they have moved h·tan R·(x, y) sideways:
/// a receiver at distance p beside the edge's foot sees the disk points beyond the chord at
/// c = −p / (h·tan R), the disk's fraction V = (acos c − c·√(1 − c²)) / π. Measured with
/// 256 stratified rays: worst error 0.0217, mean 0.0033 over 401 receivers, which is the
/// stratification's noise (about 16 of the 256 cells straddle the chord).
#[test]
fn the_soft_reference_has_the_disk_lights_penumbra_across_a_straight_edge() {
    let (h, radius_deg) = (1.0f32, 5.0f32);
    let plate = MeshBuilder::new("half-plane", Vec3::ONE)
        .quad(Vec3::new(-20.0, h, 20.0), Vec3::X * 20.0, -Vec3::Z * 40.0, 1)
        .finish();
    let s = common::scene_of("analytic", vec![plate]);
    let tracer = Tracer::new(&s);
    let half_width = h * radius_deg.to_radians().tan();
    let n = 401;
    let ps: Vec<f32> = (0..n).map(|i| half_width * (-1.5 + 3.0 * i as f32 / (n - 1) as f32)).collect();
    let receivers = Receivers::from_points(ps.iter().map(|&p| Some((Vec3::new(p, 0.0, 0.0), Vec3::Y))).collect(), n, 1);
    let vis = visibility(
        &tracer,
        &receivers,
        Light::Directional { direction: -Vec3::Y },
        LightModel::Soft { radius: radius_deg, samples: 256 },
    );
    let exact = |p: f32| {
        let c = (-p / half_width).clamp(-1.0, 1.0);
        (c.acos() - c * (1.0 - c * c).sqrt()) / std::f32::consts::PI
    };
    let errors: Vec<f32> = ps.iter().zip(&vis).map(|(&p, &v)| (v - exact(p)).abs()).collect();
    let worst = errors.iter().copied().fold(0.0, f32::max);
    let mean = errors.iter().sum::<f32>() / n as f32;
    let inside = vis.iter().filter(|v| **v > 0.02 && **v < 0.98).count();
    eprintln!(
        "penumbra across the edge: worst error {worst:.4}, mean {mean:.4}; {inside} of {n} receivers in the penumbra"
    );
    assert!(inside > n / 2, "the penumbra spans the middle third of the line: {inside} receivers");
    assert!(worst < SOFT_WORST && mean < SOFT_MEAN, "worst {worst}, mean {mean}");
}

/// The soft reference's error bounds against the penumbra profile: 1.3x the measured values.
const SOFT_WORST: f32 = 0.0217 * 1.3;
const SOFT_MEAN: f32 = 0.0033 * 1.3;

/// The soft reference through the renderer, at a size CI affords (320x180, 16 rays per pixel,
/// a 3° cone; it used to run only in the ignored speed test): it grows penumbrae around the
/// hard reference's edges and agrees with it away from them. Measured: 405 fractional pixels
/// (hard: 0; bound half that), mean visibility 0.9671 against 0.9671, and 99.99% of the
/// 23,083 pixels 3 px from any hard edge equal to the hard answer.
#[test]
fn the_soft_reference_of_the_default_view_softens_only_the_hard_edges() {
    let _lock = common::gl_lock();
    let r = common::render_entry("pcf:grid", common::default_scene(), None, (320, 180), &[]);
    let hard = r.reference(LightModel::Hard).unwrap();
    let soft = r.reference(LightModel::Soft { radius: 3.0, samples: 16 }).unwrap();
    let (w, h) = (320usize, 180usize);
    let on = |v: &[f32]| -> Vec<f32> { v.iter().zip(&hard.mask).filter(|(_, m)| **m).map(|(v, _)| *v).collect() };
    let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len() as f32;
    let fractional = |v: &[f32]| v.iter().filter(|x| **x > 0.0 && **x < 1.0).count();
    let (hs, ss) = (on(&hard.reference), on(&soft.reference));
    let (mut away, mut same) = (0, 0);
    for y in 3..h - 3 {
        for x in 3..w - 3 {
            let i = y * w + x;
            let uniform = (y - 3..=y + 3).all(|yy| {
                (x - 3..=x + 3).all(|xx| hard.mask[yy * w + xx] && hard.reference[yy * w + xx] == hard.reference[i])
            });
            if uniform {
                away += 1;
                same += (soft.reference[i] == hard.reference[i]) as usize;
            }
        }
    }
    let same_pct = 100.0 * same as f32 / away as f32;
    eprintln!("soft: {} fractional pixels (hard {}), mean {:.4} against {:.4}; {same_pct:.2}% of {away} pixels away from hard edges unchanged", fractional(&ss), fractional(&hs), mean(&ss), mean(&hs));
    assert_eq!(fractional(&hs), 0);
    assert!(fractional(&ss) > 200, "the soft reference drew {} penumbra pixels", fractional(&ss));
    assert!((mean(&ss) - mean(&hs)).abs() < 0.01, "mean {} against {}", mean(&ss), mean(&hs));
    assert!(away > 5000 && same_pct > 99.0, "{same_pct}% of {away}");
}
