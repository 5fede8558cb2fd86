//! evsm (BEYOND.md B1) on real GL: less light bleeding than VSM under the stacked occluders,
//! EVSM2's memory equal to VSM's and EVSM4's twice it, and the float32 limit of the exponent
//! counted (overflow above it, none below).

mod common;

use shadowlab::app::claims;

use shadowlab::report::Timings;
use shadowlab::techniques::evsm::{Evsm, EvsmParams, C_FLOAT32_LIMIT, OVERFLOWING_C};
use shadowlab::techniques::{default_params, Technique, TechniqueBuild};

claim_test!(
    /// B1's claim, measured at 1280x720 with the same map size, blur and bleeding reduction for
    /// both, with and without VSM's reduction A = 0.3.
    evsm4_bleeds_less_than_vsm_under_the_stacked_occluders,
    "B1",
    claims::beyond::b1_evsm_bleeds_less
);

claim_test!(
    /// B1's other claim: at the same blur (2 texels) EVSM4 leaks less light into contact shadows
    /// (receivers whose shadow ray meets its occluder within 15 cm: the boxes' feet, the floating
    /// plate) than ESM at its default C = 80, measured against the ray-traced truth at 1280x720.
    evsm4_leaks_less_at_contacts_than_esm_at_the_same_blur,
    "B1",
    claims::beyond::b1_evsm_leaks_less_at_contacts
);

claim_test!(
    /// EVSM2 stores VSM's two floats per texel; EVSM4 four.
    evsm2_takes_vsm_memory_and_evsm4_twice,
    "B1",
    claims::beyond::b1_evsm_memory
);

/// The exponent's float32 limit: at the limit no texel of the blurred map overflows; past it
/// the far texels do. Counted on the default stage's 1024² map.
#[test]
fn overflow_is_counted_above_the_float32_limit_and_none_below() {
    let _lock = common::gl_lock();
    let stage = common::Stage::new(320, 180);
    let frame = stage.frame();
    let non_finite = |c_pos: f32| {
        let light = Evsm::default_light(&stage.scene);
        let mut e =
            Evsm::overflowing(&stage.gpu, &stage.scene, light, EvsmParams { c_pos, ..default_params() }).unwrap();
        e.render_shadows(&frame, &mut Timings::default());
        e.non_finite_texels()
    };
    let (below, at, above) = (non_finite(40.0), non_finite(C_FLOAT32_LIMIT), non_finite(OVERFLOWING_C));
    eprintln!("non-finite texels: c+ = 40: {below}, {C_FLOAT32_LIMIT}: {at}, {OVERFLOWING_C}: {above}");
    assert_eq!((below, at), (0, 0));
    assert!(above > 10_000, "past the limit only {above} texels overflow");
    common::assert_no_gl_errors(&stage.gpu);
}
