//! convolution_shadows (C1–C2) on real GL: the stored coefficients are sin/cos(c_k·z0) of one
//! depth, the GPU reconstruction at a texel equals the CPU series, and the bare series rings
//! across a rendered shadow where damping does not (C2).

mod common;

use shadowlab::app::claims;

use shadowlab::gl::{read_rgba_f32, read_texture_channels, Framebuffer, FullscreenTriangle, RenderState, Texture};
use shadowlab::report::Timings;
use shadowlab::shader;
use shadowlab::techniques::convolution_shadows::{
    coefficients, frequency, shadow_factor, ConvolutionParams, ConvolutionShadows,
};
use shadowlab::techniques::moments::MomentParams;
use shadowlab::techniques::{default_params, Technique, TechniqueBuild};

#[test]
fn the_gpu_series_at_a_texel_is_the_cpu_series() {
    let _lock = common::gl_lock();
    let stage = common::Stage::new(320, 180);
    let (gpu, gl, scene, frame) = (&stage.gpu, &stage.gpu.gl, &stage.scene, stage.frame());
    for terms in [3u32, 8] {
        let p = ConvolutionParams {
            terms,
            map: MomentParams { blur: 0, shadow_size: 128, ..default_params() },
            ..default_params()
        };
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

claim_test!(
    /// C2 in a rendered image (`claims::convolution::c2_ringing`, the page's C2): a wall 3 m high lit across
    /// from 26.6° over the horizon and seen from straight above, so that along the image's middle
    /// row the ground lies ever deeper behind the wall and the series' rings in depth become bands
    /// across the shadow. Inside the ray-traced umbra the exact shadow factor is 0 throughout; a
    /// filter that only blurs would change it monotonically. The bare truncated series (no
    /// damping, rescaling, offset or blur) rings instead: its total variation along the row
    /// exceeds its net change (measured 0.108); damping takes that under 0.01 (measured 0).
    the_bare_series_rings_across_a_shadow_and_damping_removes_it,
    "C2",
    claims::convolution::c2_ringing
);
