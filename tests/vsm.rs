//! vsm (V1–V9) on real GL: the stored moments, V7's moment bias against acne, V8's memory,
//! V9's bleeding reduction. The experiments are `claims::vsm::{v3, v7, v8, v9}_*`, the lecture
//! page's.

mod common;

use shadowlab::app::claims;

/// V3 and V7, read back from the texture (no blur, no mipmaps): without the bias a texel
/// holds (z, z²); with it, on the sloped ground, E[z²] − z² is ¼((∂z/∂x)² + (∂z/∂y)²), the
/// gradient taken here from the neighbouring texels (a plane's gradient is the same in every
/// texel, which is what dFdx/dFdy see). Measured: within 0.1% on 8706 texels.
#[test]
fn stored_moments_are_z_and_z_squared_plus_the_gradient_term() {
    let _lock = common::gl_lock();
    let lab = common::lab();
    common::claim_holds(&lab, "V3", claims::vsm::v3_one_texel_one_depth);
    let (checked, worst) = claims::vsm::v7_gradient_term(&lab).unwrap();
    eprintln!("{checked} sloped texels: gradient term within {:.1}%", worst * 100.0);
    assert!(checked > 500, "{checked} texels checked");
    assert!(worst < 0.05, "E[z²] - z² differs from ¼|∇z|² by {:.1}%", worst * 100.0);
}

/// V7, measured on the default view (1280x720): the moment bias lowers false shadow, with
/// the default blur and without any blur (measured 0.0205% -> 0.0174% and 0.0686% -> 0.0250%).
#[test]
fn the_moment_bias_lowers_false_shadow() {
    let _lock = common::gl_lock();
    let lab = common::lab();
    let [(off2, on2), (off0, on0)] = claims::vsm::moment_bias_scores(&lab).unwrap();
    eprintln!("false shadow, bias off -> on: blur 2 {off2:.4}% -> {on2:.4}%, no blur {off0:.4}% -> {on0:.4}%");
    assert!(on2 < off2 && on0 < off0);
    assert_eq!(lab.errors(), 0);
}

/// V7 under a grazing light, as the page judges it. It does not hold here ("almost all
/// acne"): with no variance floor the bias removes 56% of the acne pixels (285 -> 126 of
/// 77,346 lit receivers away from every edge), and the default floor 1e-7 alone removes them
/// all. The test holds the measurement to what the page says.
#[test]
fn the_moment_bias_removes_some_acne_and_the_variance_floor_the_rest() {
    let _lock = common::gl_lock();
    let lab = common::lab();
    let v7 = claims::run(&lab, claims::vsm::v7_moment_bias).unwrap();
    eprintln!("V7: {}", v7.judged_by);
    assert_eq!(v7.gl_errors, 0);
    let (off, on) = (v7.value("acne pixels, bias off, floor 1e-12"), v7.value("acne pixels, bias on, floor 1e-12"));
    assert!(off > 100.0 && on < off, "the bias should lower the acne: {off} -> {on}");
    assert_eq!(v7.value("acne pixels, bias off, floor 1e-7"), 0.0, "the default floor leaves acne");
}

/// V8 and V9, measured: VSM takes more memory than a depth map and bleeds under the stacked
/// occluders (excess light 0.0121 over 3345 px); the reduction A = 0.3 lowers it (0.0023).
#[test]
fn more_memory_bleeding_and_its_reduction_under_the_stacked_occluders() {
    let _lock = common::gl_lock();
    let lab = common::lab();
    common::claim_holds(&lab, "V8", claims::vsm::v8_memory_and_bleeding);
    common::claim_holds(&lab, "V9", claims::vsm::v9_bleeding_reduction);
}
