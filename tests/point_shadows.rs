//! point_shadows (P1–P7) on real GL (golden frame: tests/golden.rs): zero GL errors, agreement with CPU rays
//! away from shadow edges, and EGL and OSMesa giving the same picture.

mod common;

use shadowlab::app::Renderer;
use shadowlab::reference::LightModel;
use shadowlab::techniques::default_params;
use shadowlab::techniques::point_shadows::{PointShadowParams, PointShadows};

const SIZE: (u32, u32) = (320, 180);

fn render(params: PointShadowParams) -> Renderer {
    common::render::<PointShadows>(SIZE, params)
}

fn small() -> PointShadowParams {
    PointShadowParams { shadow_size: 256, ..default_params() }
}

#[test]
fn renders_the_default_scene_and_its_debug_images_with_no_gl_errors() {
    let _lock = common::gl_lock();
    let r = render(small());
    let lit = r.main_pass.lit();
    let debug = r.technique.debug_images(&r.frame()).expect("the debug pictures");
    assert_eq!(debug.len(), 1, "cube_cross.png");
    common::assert_no_gl_errors(&r.gpu);
    // Something is in shadow and something is lit.
    let vis = r.main_pass.visibility();
    let shadowed = vis.iter().filter(|v| **v < 0.5).count() as f32 / vis.len() as f32;
    assert!((0.02..0.6).contains(&shadowed), "{:.1}% of pixels shadowed", shadowed * 100.0);
    assert!(lit.pixels().any(|p| p != lit.get_pixel(0, 0)), "blank image");
}

/// For pixels of the default view whose 5x5 neighbourhood is all lit or all shadowed, a CPU
/// ray from the receiver (the depth buffer unprojected) to the light agrees with the render.
#[test]
fn visibility_agrees_with_cpu_rays_away_from_shadow_edges() {
    let _lock = common::gl_lock();
    let r = render(small());
    let (w, h) = (SIZE.0 as usize, SIZE.1 as usize);
    let vis = r.main_pass.visibility();
    let truth = r.reference(LightModel::Hard).unwrap().reference;
    let (mut checked, mut disagree, mut lit, mut dark) = (0, Vec::new(), 0, 0);
    let depth = r.main_pass.depth();
    for y in (4..h - 4).step_by(5) {
        for x in (4..w - 4).step_by(5) {
            let i = y * w + x;
            let v = vis[i] > 0.5;
            let uniform = (y - 2..=y + 2)
                .all(|yy| (x - 2..=x + 2).all(|xx| (vis[yy * w + xx] > 0.5) == v && depth[yy * w + xx] < 1.0));
            if !uniform {
                continue;
            }
            checked += 1;
            let t = truth[i] > 0.5;
            if t {
                lit += 1
            } else {
                dark += 1
            }
            if t != v {
                disagree.push((x, y, v, t));
            }
        }
    }
    eprintln!(
        "{checked} pixels checked ({lit} lit, {dark} shadowed by the rays), {} disagree: {disagree:?}",
        disagree.len()
    );
    assert!(checked > 150 && lit > 20 && dark > 20, "too few pixels to judge: {checked} ({lit} lit, {dark} dark)");
    assert!(disagree.is_empty(), "rendered visibility disagrees with CPU rays at {disagree:?}");
}

/// EGL (llvmpipe through the device platform) and OSMesa render the same image.
#[test]
fn egl_and_osmesa_agree() {
    if !common::osmesa_available() {
        common::skipped("libOSMesa.so.8 is not installed (apt-get install libosmesa6)");
        return;
    }
    let _lock = common::gl_lock();
    let dir = std::env::temp_dir().join(format!("shadowlab-backends-{}", std::process::id()));
    let mut images = Vec::new();
    for backend in ["egl", "osmesa"] {
        let out = dir.join(backend);
        let (code, log) = common::run_example(
            "point_shadows",
            &["--backend", backend, "--size", "320x180", "--shadow-size", "256", "--out", out.to_str().unwrap()],
        );
        assert_eq!(code, 0, "{backend}: {log}");
        images.push(image::open(out.join("point_shadows.png")).unwrap().to_rgba8());
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
        assert_eq!(report["backend"], backend);
        assert_eq!(report["gl"]["errors"].as_array().map(Vec::len), Some(0));
    }
    let (mean, p99, _) = common::flip(&images[0], &images[1]);
    eprintln!("EGL vs OSMesa: mean FLIP {mean:.5}, p99 {p99:.4}");
    assert!(mean < 0.01, "EGL and OSMesa differ: mean FLIP {mean}");
    let _ = std::fs::remove_dir_all(dir);
}

/// Per-face culling (on by default) draws fewer objects and changes no pixel: a face's
/// frustum test is conservative. On the default stage, the Cornell box (its walls, boxes and
/// light are separate objects) and the street. Each frame is read before the next context
/// is made (a context is current from when it is made until the next one is).
#[test]
fn per_face_culling_changes_nothing_but_the_work() {
    use shadowlab::scene::{LoadOptions, Scene};
    let _lock = common::gl_lock();
    assert!(small().cull_faces, "per-face culling is the default");
    let cornell = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/models/CornellBox-Original.obj");
    for name in ["default", cornell, "large"] {
        let frame = |params: PointShadowParams| {
            let scene = Scene::load(name, LoadOptions::default()).unwrap();
            let r = common::render_in::<PointShadows>(scene, None, SIZE, params);
            let drawn = r.technique.report()["objects_drawn_in_six_faces"].as_u64().unwrap();
            (r.main_pass.visibility(), drawn)
        };
        let (plain, all) = frame(PointShadowParams { cull_faces: false, ..small() });
        let (culled, drawn) = frame(small());
        let moved = plain.iter().zip(&culled).filter(|(a, b)| a != b).count();
        let dark = plain.iter().filter(|v| **v < 0.5).count();
        eprintln!("{name}: {drawn} of {all} object draws, {moved} of {} pixels moved ({dark} in shadow)", plain.len());
        assert!(dark > 0, "{name}: nothing in shadow, the comparison would prove nothing");
        assert_eq!(moved, 0, "{name}: per-face culling moved {moved} pixels");
        assert!(drawn < all, "{name}: {drawn} vs {all}");
    }
}

/// GL_TIME_ELAPSED values in the report can be true: finite, not negative and no longer than
/// the CPU time of the whole frame (llvmpipe's first result was once the machine's uptime).
#[test]
fn every_gpu_timer_value_is_finite_and_plausible() {
    let _lock = common::gl_lock();
    let mut r = render(small());
    for _ in 0..3 {
        r.render_frame();
    }
    let frame_max = r.timings.stats("frame").unwrap().max;
    let json = r.gpu_timer.to_json();
    let passes = json.as_object().unwrap();
    assert!(passes.contains_key("main"), "no GPU time for the main pass: {json}");
    for (pass, s) in passes {
        for field in ["median", "min", "max"] {
            let ms = s[field].as_f64().unwrap();
            assert!(
                ms.is_finite() && ms >= 0.0 && ms <= frame_max * 1.5 + 1.0,
                "{pass}.{field} = {ms} ms, frame at most {frame_max} ms"
            );
        }
    }
}

/// --hardware-pcf along the cube-face seams: seamless filtering blends texels of neighbouring
/// faces, which stored depth along their own axes with their own near/far, and drew the −Y
/// face's outline on the ground and lines across the stairs and box tops: 1,675 pixels below
/// 0.78 at 1280x720 with 256² faces where the nearest-sampled render is lit 3 px all round
/// (1,616 measured here with per-face depths; 3,295 below 0.95).
/// With distances stored, 22 such pixels remain (measured; bound 50), and 547 below 0.95:
/// not seams but the 2x2 kernel reaching self-shadowed texels at the sphere's and torus's
/// terminators and at the risers' feet, a texel (~10 px here) from the nearest-sampled edge.
#[test]
fn hardware_pcf_draws_no_lines_along_the_face_seams() {
    let _lock = common::gl_lock();
    let (w, h) = (1280usize, 720usize);
    let render_at = |params: PointShadowParams| {
        let r = common::render::<PointShadows>((w as u32, h as u32), params);
        (r.main_pass.visibility(), r.main_pass.depth())
    };
    let faces = PointShadowParams { shadow_size: 256, ..default_params() };
    let (nearest, depth) = render_at(faces.clone());
    let (filtered, _) = render_at(PointShadowParams { hardware_pcf: true, ..faces });
    let (mut judged, mut dark, mut grey) = (0, 0, 0);
    for y in 3..h - 3 {
        for x in 3..w - 3 {
            let lit_around = (y - 3..=y + 3)
                .all(|yy| (x - 3..=x + 3).all(|xx| nearest[yy * w + xx] > 0.99 && depth[yy * w + xx] < 1.0));
            if lit_around {
                judged += 1;
                let v = filtered[y * w + x];
                dark += (v < 0.78) as usize;
                grey += (v < 0.95) as usize;
            }
        }
    }
    eprintln!(
        "{judged} pixels lit 3 px around with nearest sampling; with hardware PCF {dark} below 0.78, {grey} below 0.95"
    );
    assert!(judged > 100_000, "{judged}");
    assert!(dark <= 50, "{dark} pixels below 0.78 where nearest sampling is lit 3 px around: seams?");
}
