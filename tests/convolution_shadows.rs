//! convolution_shadows (C1–C2) on real GL: the stored coefficients are sin/cos(c_k·z0) of one
//! depth, the GPU reconstruction at a texel equals the CPU series, and the bare series rings
//! across a rendered shadow where damping does not (C2).

mod common;

use glam::Vec3;
use shadowlab::gl::{read_rgba_f32, read_texture_channels, Framebuffer, FullscreenTriangle, RenderState, Texture};
use shadowlab::report::Timings;
use shadowlab::scene::{Camera, MeshBuilder, Scene};
use shadowlab::shader;
use shadowlab::techniques::convolution_shadows::{
    coefficients, frequency, shadow_factor, ConvolutionParams, ConvolutionShadows,
};
use shadowlab::techniques::{default_params, Technique, TechniqueBuild};

#[test]
fn the_gpu_series_at_a_texel_is_the_cpu_series() {
    let _lock = common::gl_lock();
    let stage = common::Stage::new(320, 180);
    let (gpu, gl, scene, frame) = (&stage.gpu, &stage.gpu.gl, &stage.scene, stage.frame());
    for terms in [3u32, 8] {
        let p = ConvolutionParams { terms, blur: 0, shadow_size: 128, ..default_params() };
        let shape = p.shape();
        let mut csm = ConvolutionShadows::new(gpu, scene, ConvolutionShadows::default_light(scene), p.clone()).unwrap();
        csm.render_shadows(&frame, &mut Timings::default());
        let n = 128usize;
        let targets: Vec<Vec<f32>> =
            csm.targets().iter().map(|t| read_texture_channels(gl, t, glow::RGBA, 4)).collect();
        let texel = |i: usize, j: usize| -> Vec<f32> {
            (0..2 * terms as usize).map(|c| targets[c / 4][(j * n + i) * 4 + c % 4]).collect()
        };

        let program = shader::program(
            gl,
            "common/fullscreen.vert",
            "test/convolution_texel.frag",
            &[("TERMS", terms.to_string()), ("TARGETS", p.targets().to_string())],
        )
        .unwrap();
        let out = Texture::new_2d(gl, glow::RGBA32F, 64, 1);
        let fb = Framebuffer::builder(gl, 64, 1).color(&out).build().unwrap();
        let triangle = FullscreenTriangle::new(gl);
        let mut checked = 0;
        for (i, j) in [(64, 64), (40, 80), (90, 30), (20, 20), (100, 100)] {
            let v = texel(i, j);
            // C1: one occluder depth z0 behind every coefficient pair.
            let z0 = v[0].atan2(v[1]) / frequency(1);
            let z0 = if z0 < 0.0 { z0 + 2.0 } else { z0 };
            let expect = coefficients(z0, terms as usize);
            for (a, b) in v.iter().zip(&expect) {
                assert!(
                    (a - b).abs() < 2e-4,
                    "texel ({i},{j}), M = {terms}: stored {v:?}, sin/cos of z0 = {z0}: {expect:?}"
                );
            }
            let depths: Vec<f32> = (0..64).map(|k| k as f32 / 63.0).collect();
            fb.begin(RenderState::FULLSCREEN);
            program.bind();
            csm.bind_coefficients(&program);
            program.set_vec2("uTexelCentre", glam::Vec2::new((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32));
            program.set_f32_array("uDepths[0]", &depths);
            triangle.draw();
            let got = read_rgba_f32(gl, &fb, 0);
            for (k, z) in depths.iter().enumerate() {
                let cpu = shadow_factor(&v, *z, shape);
                assert!(
                    (got[k * 4] - cpu).abs() < 1e-3,
                    "M = {terms}, texel ({i},{j}), z = {z}: GPU {}, CPU {cpu}",
                    got[k * 4]
                );
                checked += 1;
            }
        }
        assert_eq!(checked, 5 * 64);
    }
    common::assert_no_gl_errors(gpu);
}

/// A wall 3 m high and 6 m long on a ground plane, a light 26.6° over the horizon shining
/// across it, and a camera looking straight down: along the image's middle row the ground
/// behind the wall lies ever deeper behind it (z − z0 grows linearly with the distance from
/// the foot), so the series' rings in depth become bands across the shadow.
fn wall_scene() -> Scene {
    let meshes = vec![
        MeshBuilder::new("ground", Vec3::splat(0.7))
            .quad(Vec3::new(-10.0, 0.0, 10.0), Vec3::X * 20.0, -Vec3::Z * 20.0, 8)
            .finish(),
        MeshBuilder::new("wall", Vec3::splat(0.6)).cuboid(Vec3::new(0.0, 1.5, 0.0), Vec3::new(0.05, 1.5, 3.0)).finish(),
    ];
    let camera = Camera {
        eye: Vec3::new(3.0, 9.0, 0.0),
        target: Vec3::new(3.0, 0.0, 0.0),
        up: -Vec3::Z,
        fov_y_deg: 50.0,
        near: 0.1,
        far: 30.0,
    };
    Scene::new("wall", meshes, camera, Vec3::Y * 10.0, Vec3::new(1.0, -0.5, 0.0))
}

/// C2 in a rendered image. Across the wall's shadow (the middle row, inside the ray-traced
/// umbra, 4 px in from its ends) the exact shadow factor is 0 throughout; a filter that only
/// blurs would change it monotonically. The bare truncated series (no damping, no rescaling,
/// no offset, no blur) rings instead: its total variation along the row exceeds its net
/// change, faint bands across the shadow. Damping the higher terms (exp(−A·(k/M)²), A = 2)
/// removes that excess, at the price of a softer step (more light in the umbra). Measured at
/// 960x540, M = 4: excess variation 0.1083 bare (bound: half), 0.0000 damped (bound 0.01);
/// mean shadow factor 0.131 bare, 0.200 damped.
#[test]
fn the_bare_series_rings_across_a_shadow_and_damping_removes_it() {
    let _lock = common::gl_lock();
    let (w, h) = (960usize, 540usize);
    let excess = |attenuation: &str| {
        let r = common::render_entry(
            "convolution_shadows",
            wall_scene(),
            None,
            (w as u32, h as u32),
            &["--attenuation", attenuation, "--scale", "1", "--offset", "0", "--blur", "0"],
        );
        let truth = r.reference(shadowlab::reference::LightModel::Hard).unwrap();
        let vis = r.main_pass.visibility();
        let row = h / 2 * w;
        let umbra: Vec<usize> = (0..w).filter(|&x| truth.mask[row + x] && truth.reference[row + x] == 0.0).collect();
        let profile: Vec<f32> = umbra[4..umbra.len() - 4].iter().map(|&x| vis[row + x]).collect();
        let variation: f32 = profile.windows(2).map(|p| (p[1] - p[0]).abs()).sum();
        let mean = profile.iter().sum::<f32>() / profile.len() as f32;
        (variation - (profile[profile.len() - 1] - profile[0]).abs(), mean, profile.len())
    };
    let (bare, bare_mean, n) = excess("0");
    let (damped, damped_mean, _) = excess("2");
    eprintln!("across the wall's umbra ({n} px): excess variation {bare:.4} bare, {damped:.4} damped; mean shadow factor {bare_mean:.4} bare, {damped_mean:.4} damped");
    assert!(n > 200, "{n} umbra pixels on the row");
    assert!(bare > 0.054, "the bare series should ring: excess variation {bare}");
    assert!(damped < 0.01, "damping should remove the rings: excess variation {damped}");
    assert!(damped_mean > bare_mean, "damping softens the step: mean {damped_mean} against {bare_mean}");
}
