//! vsm (V1–V9) on real GL: the stored moments, V7's moment bias against acne, V9's bleeding
//! reduction.

mod common;

use shadowlab::app::Renderer;
use shadowlab::reference::{compare_visibility, LightModel};
use shadowlab::report::Timings;
use shadowlab::techniques::vsm::{region_error, stacked_region, Vsm, VsmParams};
use shadowlab::techniques::{default_params, Technique, TechniqueBuild};

fn params(moment_bias: bool, blur: u32, bleed_reduction: f32) -> VsmParams {
    VsmParams { moment_bias, blur, bleed_reduction, ..default_params() }
}

fn moments(mut p: VsmParams) -> (Vec<[f32; 2]>, usize) {
    // A coarse map: ¼|∇z|² per texel then stands far above float32's resolution of z²
    // (at 1024² on the ground it is ~2e-8, the size of one ulp of z² ≈ 0.25).
    p.shadow_size = 128;
    let stage = common::Stage::new(320, 180);
    let mut vsm = Vsm::new(&stage.gpu, &stage.scene, Vsm::default_light(&stage.scene), p).unwrap();
    vsm.render_shadows(&stage.frame(), &mut Timings::default());
    common::assert_no_gl_errors(&stage.gpu);
    (vsm.moments(), vsm.map_size() as usize)
}

/// V3 and V7, read back from the texture (no blur, no mipmaps): without the bias a texel
/// holds (z, z²); with it, on the sloped ground, E[z²] − z² is ¼((∂z/∂x)² + (∂z/∂y)²), the
/// gradient taken here from the neighbouring texels (a plane's gradient is the same in every
/// texel, which is what dFdx/dFdy see).
#[test]
fn stored_moments_are_z_and_z_squared_plus_the_gradient_term() {
    let _lock = common::gl_lock();
    let (m, _) = moments(params(false, 0, 0.0));
    let written: Vec<&[f32; 2]> = m.iter().filter(|t| t[0] < 1.0).collect();
    assert!(written.len() > 2_000);
    for t in &written {
        assert!((t[1] - t[0] * t[0]).abs() <= 2e-7, "moments {t:?}: E[z²] is not z²");
    }

    let (m, n) = moments(params(true, 0, 0.0));
    let z = |i: usize, j: usize| m[j * n + i][0];
    let (mut checked, mut worst) = (0, 0.0f32);
    for j in 4..n - 4 {
        for i in 4..n - 4 {
            // Planar, written neighbourhood: second differences vanish.
            let nb = [z(i - 1, j), z(i + 1, j), z(i, j - 1), z(i, j + 1), z(i, j)];
            if nb.iter().any(|v| *v >= 1.0)
                || (z(i + 1, j) - 2.0 * z(i, j) + z(i - 1, j)).abs() > 1e-7
                || (z(i, j + 1) - 2.0 * z(i, j) + z(i, j - 1)).abs() > 1e-7
            {
                continue;
            }
            let (dx, dy) = ((z(i + 1, j) - z(i - 1, j)) * 0.5, (z(i, j + 1) - z(i, j - 1)) * 0.5);
            let expected = 0.25 * (dx * dx + dy * dy);
            // Well above the rounding of z² (ulp ≈ 3e-8 near 0.25).
            if expected < 2e-6 {
                continue;
            }
            let t = m[j * n + i];
            let got = t[1] - t[0] * t[0];
            let err = (got - expected).abs() / expected;
            worst = worst.max(err);
            assert!(err < 0.05, "texel ({i},{j}): E[z²] - z² = {got:e}, ¼|∇z|² = {expected:e}");
            checked += 1;
        }
    }
    eprintln!("{checked} sloped texels: gradient term within {:.1}%", worst * 100.0);
    assert!(checked > 500, "{checked} texels checked");
}

fn render(p: VsmParams) -> Renderer {
    common::render::<Vsm>((1280, 720), p)
}

/// V7, measured: the moment bias lowers false shadow (acne) on the default scene, with the
/// default blur and without any blur.
#[test]
fn the_moment_bias_lowers_false_shadow() {
    let _lock = common::gl_lock();
    for blur in [2, 0] {
        let fs = |bias| render(params(bias, blur, 0.0)).reference(LightModel::Hard).unwrap().metrics.false_shadow_pct;
        let (off, on) = (fs(false), fs(true));
        eprintln!("blur {blur}: false shadow {off:.4}% with the bias off, {on:.4}% on");
        assert!(on < off, "blur {blur}: bias on {on}% is not below off {off}%");
    }
}

/// V9, measured: in the stacked occluders' shadow, the bleeding reduction lowers the error.
#[test]
fn bleeding_reduction_lowers_the_error_under_the_stacked_occluders() {
    let _lock = common::gl_lock();
    let error = |a| {
        let r = render(params(true, 2, a));
        let truth = r.reference(LightModel::Hard).unwrap();
        let receivers = r.main_pass.receivers(&r.view);
        let region = stacked_region(&r.scene, &receivers, r.scene.light_dir).unwrap();
        let e = region_error(&r.main_pass.visibility(), &truth.reference, &region);
        let whole = compare_visibility(&r.main_pass.visibility(), &truth.reference, &truth.mask);
        (e, whole)
    };
    let ((off, whole_off), (on, whole_on)) = (error(0.0), error(0.3));
    eprintln!("stacked region ({} px): MAE {:.4} -> {:.4}, excess light {:.4} -> {:.4}; whole image mismatch {:.3}% -> {:.3}%", off.pixels, off.mae, on.mae, off.excess_light, on.excess_light, whole_off.mismatch_pct, whole_on.mismatch_pct);
    assert!(off.pixels > 1000);
    assert!(off.excess_light > 0.005, "the default scene should show light bleeding: {}", off.excess_light);
    assert!(on.mae < off.mae && on.excess_light < off.excess_light);
}
