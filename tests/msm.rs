//! msm (BEYOND.md B2) on real GL: the GLSL reconstruction is the CPU twin's on read-back
//! texels, MSM bleeds less than VSM under the stacked occluders, and its 16-bit storage
//! (`--quantize`) holds up through the optimized basis.

mod common;

use shadowlab::app::claims;

use shadowlab::gl::{read_rgba_f32, Framebuffer, FullscreenTriangle, RenderState, Texture};
use shadowlab::reference::LightModel;
use shadowlab::report::Timings;
use shadowlab::shader;
use shadowlab::techniques::moments::MomentParams;
use shadowlab::techniques::msm::{hamburger, Msm, MsmParams};
use shadowlab::techniques::vsm::Vsm;
use shadowlab::techniques::{default_params, Technique, TechniqueBuild};

/// The shader's reconstruction (glsl/msm/hamburger.glsl, through a test shader) against
/// techniques::msm::hamburger on texels of a rendered, blurred map: the ones with the widest
/// depth spread (shadow edges), at 64 receiver depths each.
#[test]
fn the_gpu_reconstruction_is_the_cpu_twin_on_read_back_texels() {
    let _lock = common::gl_lock();
    let stage = common::Stage::new(320, 180);
    let (gpu, gl, scene, frame) = (&stage.gpu, &stage.gpu.gl, &stage.scene, stage.frame());
    let p = MsmParams { map: MomentParams { shadow_size: 256, ..default_params() }, ..default_params() };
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
    let lab = common::lab();
    common::claim_holds(&lab, "B2", claims::beyond::b2_msm_bleeds_less_than_vsm);
    // B2's "less than EVSM2" does not hold here (MSM 0.0112, EVSM2 0.0111): the page says so;
    // the measurement is held to it.
    let f = claims::run(&lab, claims::beyond::b2_msm_against_evsm2).unwrap();
    eprintln!("B2: {}", f.judged_by);
    assert_eq!(f.gl_errors, 0);
    let (msm, evsm2) = (f.value("excess light MSM"), f.value("excess light EVSM2"));
    assert!((msm - evsm2).abs() < 0.1 * evsm2, "MSM {msm} and EVSM2 {evsm2} no longer bleed alike");
}

/// `--quantize` (B2's 64-bit storage): through the paper's optimized basis, 16-bit moments
/// score against the ray-traced truth (default stage, 1280x720) about as the 32-bit ones do,
/// and better than plain 16-bit moments, whose near-collinear channels round together; and
/// they still bleed less than VSM (the same 64 bits per texel) under the stacked occluders.
#[test]
fn quantized_moments_through_the_optimized_basis_hold_up() {
    let _lock = common::gl_lock();
    use shadowlab::techniques::msm::Storage;
    let size = (1280, 720);
    let run = |storage: Storage| {
        let params = MsmParams { quantize: storage != Storage::Float32, ..default_params() };
        let mut r = shadowlab::app::Renderer::new(common::egl(), common::default_scene(), size, move |gpu, scene| {
            let light = Msm::default_light(scene);
            Ok(Box::new(Msm::stored(gpu, scene, light, params, storage)?) as Box<dyn Technique>)
        })
        .unwrap();
        r.render_frame();
        common::assert_no_gl_errors(&r.gpu);
        (r.reference(LightModel::Hard).unwrap().metrics, claims::stacked_bleeding(&r).unwrap())
    };
    let (f32_all, f32_stacked) = run(Storage::Float32);
    let (opt_all, opt_stacked) = run(Storage::Optimized16);
    let (plain_all, plain_stacked) = run(Storage::Plain16);
    for (name, all, stacked) in [
        ("RGBA32F", &f32_all, &f32_stacked),
        ("RGBA16 optimized", &opt_all, &opt_stacked),
        ("RGBA16 plain", &plain_all, &plain_stacked),
    ] {
        eprintln!(
            "{name}: MAE {:.5}, mismatch {:.3}%, stacked excess light {:.4}",
            all.mae, all.mismatch_pct, stacked.excess_light
        );
    }
    let vsm = claims::stacked_bleeding(&common::render::<Vsm>(size, default_params())).unwrap();
    // Measured: mismatch 0.045% (RGBA32F), 0.053% (optimized), 0.059% (plain); MAE 0.00260,
    // 0.00250, 0.00256; stacked excess light 0.0112, 0.0114, 0.0115, VSM 0.0121.
    assert!(
        opt_all.mismatch_pct < plain_all.mismatch_pct,
        "the optimized basis {} against plain 16-bit {}",
        opt_all.mismatch_pct,
        plain_all.mismatch_pct
    );
    assert!(
        opt_all.mismatch_pct < 1.3 * f32_all.mismatch_pct,
        "16-bit {} against 32-bit {}",
        opt_all.mismatch_pct,
        f32_all.mismatch_pct
    );
    assert!(
        opt_stacked.excess_light < vsm.excess_light,
        "16-bit MSM bleeds {} against VSM's {}",
        opt_stacked.excess_light,
        vsm.excess_light
    );
}
