//! pcf (F3–F6) on real GL: hardware PCF is the bilinear blend of four 0/1 compares (F5),
//! nearest gives only 0 or 1, grid N = 1 is the single tap, wider grids widen the penumbra,
//! filtering the depth itself (F4) is worse than PCF.

mod common;

use glam::Vec3;
use shadowlab::gl::{read_rgba_f32, read_texture_depth, Framebuffer, FullscreenTriangle, RenderState, Texture};
use shadowlab::reference::LightModel;
use shadowlab::report::Timings;
use shadowlab::shader;
use shadowlab::techniques::pcf::{Filter, Pcf, PcfParams, Taps};
use shadowlab::techniques::{default_params, Technique, TechniqueBuild};

fn params(filter: Filter, kernel: u32, taps: Taps) -> PcfParams {
    PcfParams { filter, kernel, taps, shadow_size: 256, ..default_params() }
}

/// F5: with GL_LINEAR and GL_COMPARE_REF_TO_TEXTURE the sampler returns the bilinear blend of
/// the four neighbouring texels' 0/1 comparisons (GL 4.5 §8.22.1), computed here on the CPU
/// from the read-back depth map; with GL_NEAREST it returns only 0 or 1.
#[test]
fn hardware_pcf_is_the_bilinear_blend_of_four_compares() {
    let _lock = common::gl_lock();
    let stage = common::Stage::new(320, 180);
    let (gpu, gl) = (&stage.gpu, &stage.gpu.gl);
    let mut pcf =
        Pcf::new(gpu, &stage.scene, Pcf::default_light(&stage.scene), params(Filter::Hardware, 1, Taps::Hardware))
            .unwrap();
    pcf.render_shadows(&stage.frame(), &mut Timings::default());
    let (map, _) = pcf.shadow_map();
    let n = map.width as usize;
    let depth = read_texture_depth(gl, map, glow::TEXTURE_2D);
    let d = |i: i64, j: i64| depth[(j.clamp(0, n as i64 - 1) as usize) * n + i.clamp(0, n as i64 - 1) as usize];

    // Edges: horizontally adjacent texels whose depths differ a lot (an occluder's outline).
    let edges: Vec<(i64, i64)> = (2..n as i64 - 3)
        .flat_map(|j| (2..n as i64 - 3).map(move |i| (i, j)))
        .filter(|&(i, j)| (d(i, j) - d(i + 1, j)).abs() > 0.02)
        .step_by(97)
        .take(8)
        .collect();
    assert!(edges.len() >= 4, "too few edges in the shadow map: {edges:?}");

    let program = shader::program(gl, "common/fullscreen.vert", "test/sample_shadow.frag", &[]).unwrap();
    let target = Texture::new_2d(gl, glow::RGBA32F, 64, 1);
    let fb = Framebuffer::builder(gl, 64, 1).color(&target).build().unwrap();
    let triangle = FullscreenTriangle::new(gl);
    for (filter, name) in [(glow::LINEAR, "linear"), (glow::NEAREST, "nearest")] {
        map.set_filter(filter, filter);
        let (mut checked, mut fractional) = (0, 0);
        for &(i, j) in &edges {
            let reference = 0.5 * (d(i, j) + d(i + 1, j));
            // 64 points from one texel left of the edge to two texels right, across rows.
            let points: Vec<Vec3> = (0..64)
                .map(|k| {
                    let u = (i as f32 - 0.5 + 3.0 * k as f32 / 64.0) / n as f32;
                    let v = (j as f32 + 0.5 + [0.0, 0.3, 0.55, 0.8][k % 4]) / n as f32;
                    Vec3::new(u, v, reference)
                })
                .collect();
            fb.begin(RenderState::FULLSCREEN);
            program.bind();
            program.set_texture("uMap", map);
            program.set_vec3_array("uPoints[0]", &points);
            triangle.draw();
            let got = read_rgba_f32(gl, &fb, 0);
            for (k, p) in points.iter().enumerate() {
                let value = got[k * 4];
                let cmp = |ti: i64, tj: i64| if p.z <= d(ti, tj) { 1.0 } else { 0.0 };
                let (x, y) = (p.x * n as f32 - 0.5, p.y * n as f32 - 0.5);
                let (i0, j0) = (x.floor() as i64, y.floor() as i64);
                let expected = if filter == glow::LINEAR {
                    let (a, b) = (x - x.floor(), y - y.floor());
                    (1.0 - a) * (1.0 - b) * cmp(i0, j0)
                        + a * (1.0 - b) * cmp(i0 + 1, j0)
                        + (1.0 - a) * b * cmp(i0, j0 + 1)
                        + a * b * cmp(i0 + 1, j0 + 1)
                } else {
                    assert!(value == 0.0 || value == 1.0, "nearest returned {value}");
                    cmp((p.x * n as f32).floor() as i64, (p.y * n as f32).floor() as i64)
                };
                // 1/255 plus the 8-bit filter weights the spec allows an implementation.
                assert!((value - expected).abs() <= 2.0 / 255.0, "{name} at {p}: GL {value}, CPU {expected}");
                if value > 0.0 && value < 1.0 {
                    fractional += 1;
                }
                checked += 1;
            }
        }
        eprintln!("{name}: {checked} samples across {} edges agree, {fractional} fractional", edges.len());
        if filter == glow::LINEAR {
            assert!(fractional > checked / 4, "hardware PCF blended too few samples: {fractional} of {checked}");
        }
    }
    common::assert_no_gl_errors(gpu);
}

#[test]
fn grid_of_one_is_the_single_tap() {
    let _lock = common::gl_lock();
    for (taps, single) in [(Taps::Hardware, Filter::Hardware), (Taps::Nearest, Filter::Nearest)] {
        let a = common::render::<Pcf>((320, 180), params(Filter::Grid, 1, taps)).main_pass.visibility();
        let b = common::render::<Pcf>((320, 180), params(single, 1, taps)).main_pass.visibility();
        let max = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max);
        assert!(max <= 1.0 / 255.0, "grid 1x1 with {taps:?} taps differs from {single:?} by {max}");
    }
}

#[test]
fn wider_grids_widen_the_penumbra() {
    let _lock = common::gl_lock();
    let penumbra: Vec<usize> = [1, 3, 5, 7, 9]
        .iter()
        .map(|&n| {
            common::render::<Pcf>((320, 180), params(Filter::Grid, n, Taps::Hardware))
                .main_pass
                .visibility()
                .iter()
                .filter(|v| **v > 0.02 && **v < 0.98)
                .count()
        })
        .collect();
    eprintln!("penumbra pixels for N = 1, 3, 5, 7, 9: {penumbra:?}");
    assert!(penumbra.windows(2).all(|w| w[1] > w[0]), "penumbra does not widen: {penumbra:?}");
}

/// F4: comparing against the filtered depth does not help: it has more pixels on the wrong
/// side of the edge than hardware PCF, most of them false shadow.
#[test]
fn filtering_the_depth_is_worse_than_filtering_the_compare() {
    let _lock = common::gl_lock();
    let score = |name: &str| {
        common::render_entry(name, common::default_scene(), None, (1280, 720), &[])
            .reference(LightModel::Hard)
            .unwrap()
            .metrics
    };
    let (linear, hardware) = (score("pcf:linear-depth"), score("pcf:hardware"));
    eprintln!("linear-depth {linear:?}\nhardware {hardware:?}");
    assert!(linear.mismatch_pct > hardware.mismatch_pct);
    assert!(linear.false_shadow_pct > hardware.false_shadow_pct);
}
