//! msm (BEYOND.md B2) on real GL: the GLSL reconstruction is the CPU twin's on read-back
//! texels, and MSM bleeds less than VSM under the stacked occluders.

mod common;

use shadowlab::gl::{read_rgba_f32, Framebuffer, FullscreenTriangle, RenderState, Texture};
use shadowlab::reference::LightModel;
use shadowlab::report::Timings;
use shadowlab::shader;
use shadowlab::techniques::msm::{hamburger, Msm, MsmParams};
use shadowlab::techniques::vsm::{region_error, stacked_region, Vsm, VsmParams};
use shadowlab::techniques::{default_params, Technique, TechniqueBuild};

/// The shader's reconstruction (glsl/msm/hamburger.glsl, through a test shader) against
/// techniques::msm::hamburger on texels of a rendered, blurred map: the ones with the widest
/// depth spread (shadow edges), at 64 receiver depths each.
#[test]
fn the_gpu_reconstruction_is_the_cpu_twin_on_read_back_texels() {
    let _lock = common::gl_lock();
    let stage = common::Stage::new(320, 180);
    let (gpu, gl, scene, frame) = (&stage.gpu, &stage.gpu.gl, &stage.scene, stage.frame());
    let p = MsmParams { shadow_size: 256, ..default_params() };
    let mut msm = Msm::new(gpu, scene, Msm::default_light(scene), p).unwrap();
    msm.render_shadows(&frame, &mut Timings::default());
    let mut texels = msm.moments();
    // The widest spreads first: where two depths share a texel the reconstruction works hardest.
    texels.sort_by(|a, b| (b[1] - b[0] * b[0]).total_cmp(&(a[1] - a[0] * a[0])));
    let program = shader::program(gl, "common/fullscreen.vert", "test/msm_texel.frag", &[]).unwrap();
    let out = Texture::new_2d(gl, glow::RGBA32F, 64, 1);
    let fb = Framebuffer::builder(gl, 64, 1).color(&out).build().unwrap();
    let triangle = FullscreenTriangle::new(gl);
    let depths: Vec<f32> = (0..64).map(|k| k as f32 / 63.0).collect();
    let (mut worst, mut checked) = (0.0f32, 0);
    for t in texels.iter().take(16) {
        fb.begin(RenderState::FULLSCREEN);
        program.bind();
        program.set_vec4("uMoments", glam::Vec4::from_array(*t));
        program.set_f32("uAlpha", msm.alpha());
        program.set_f32_array("uDepths[0]", &depths);
        triangle.draw();
        let got = read_rgba_f32(gl, &fb, 0);
        for (k, z) in depths.iter().enumerate() {
            worst = worst.max((got[k * 4] - hamburger(*t, *z, msm.alpha())).abs());
            checked += 1;
        }
    }
    eprintln!("GPU vs CPU over {checked} texel-depth pairs: largest difference {worst}");
    assert!(texels[0][1] - texels[0][0] * texels[0][0] > 1e-4, "no texel with a depth spread");
    // Measured: 0.009 at worst. The reconstruction subtracts nearly equal numbers (d3 of the
    // widest texels is ~1e-7), so float32 rounding that differs between llvmpipe and the CPU
    // moves it by that much; a wrong root or branch moves it by 0.1 and more.
    assert!(worst < 0.015, "the GLSL reconstruction differs from the CPU twin by {worst}");
    common::assert_no_gl_errors(gpu);
}

/// B2's claim, measured at 1280x720 (same map size and blur): under the stacked occluders MSM
/// lets through less light than VSM.
#[test]
fn msm_bleeds_less_than_vsm_under_the_stacked_occluders() {
    let _lock = common::gl_lock();
    let bleeding = |r: &shadowlab::app::Renderer| {
        let truth = r.reference(LightModel::Hard).unwrap();
        let receivers = r.main_pass.receivers(&r.view);
        let region = stacked_region(&r.scene, &receivers, r.scene.light_dir).unwrap();
        region_error(&r.main_pass.visibility(), &truth.reference, &region)
    };
    let vsm = bleeding(&common::render::<Vsm>((1280, 720), VsmParams { ..default_params() }));
    let msm = bleeding(&common::render::<Msm>((1280, 720), MsmParams { ..default_params() }));
    eprintln!(
        "stacked region ({} px): excess light VSM {:.4}, MSM {:.4}; MAE {:.4}, {:.4}",
        vsm.pixels, vsm.excess_light, msm.excess_light, vsm.mae, msm.mae
    );
    assert!(msm.excess_light < vsm.excess_light, "MSM bleeds {} against VSM's {}", msm.excess_light, vsm.excess_light);
}
