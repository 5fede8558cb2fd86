//! esm (F7, F8, E1–E4) on real GL: the blurred map stays finite up to C = 80, no acne on lit
//! surfaces facing the light, log space holds at C = 200 where float32 exp(C·z0) does not,
//! and the stored map is exp(C·z0).

mod common;

use shadowlab::app::claims;
use shadowlab::techniques::esm::Esm;
use shadowlab::techniques::{default_params, TechniqueBuild};

/// E4: the blurred map stays finite up to C = 80 and overflows float32 at C = 200, where log
/// space holds (`claims::esm::e4_precision_limit`, the page's E4; measured 957,925 non-finite
/// texels of the esm example's 1024² map at C = 200, 640x360). The number the page's table
/// gives is the one its picture prints: the same map, counted once (it was 240,088 of a 512²
/// map in the table against 957,925 in the picture).
#[test]
fn the_blurred_map_stays_finite_up_to_c_80_and_log_space_holds_at_200() {
    let _lock = common::gl_lock();
    let lab = common::lab();
    let f = common::claim_holds(&lab, "E4", claims::esm::e4_precision_limit);
    let number = |name: &str| f.numbers.iter().find(|(n, _)| n == name).map(|(_, v)| *v as usize).unwrap();
    let r = lab.entry("esm", claims::stage("default").unwrap(), None, (640, 360), &[]).unwrap();
    let frame = r.frame();
    let esm = Esm::new(frame.gpu, frame.scene, r.technique.light(), default_params()).unwrap();
    let (_, [plain, log]) = esm.precision_image(&frame).unwrap();
    assert_eq!(number("non-finite texels, C = 200"), plain, "the table and precision.png count different maps");
    assert_eq!(number("non-finite texels, C = 200, log space"), log);
}

/// E1: where the reference is lit, away from shadow edges, on surfaces facing the light, the
/// shadow factor is 1 (to 1%): ESM needs no bias and has no acne there.
#[test]
fn no_acne_on_lit_surfaces_facing_the_light() {
    let _lock = common::gl_lock();
    let r = common::render::<Esm>((640, 360), default_params());
    let (checked, acne) = claims::vsm::acne_pixels(&r, 0.3).unwrap();
    eprintln!("{checked} lit, light-facing pixels; {acne} below 0.99");
    assert!(checked > 50_000);
    assert_eq!(acne, 0, "{acne} lit pixels darkened");
    common::assert_no_gl_errors(&r.gpu);
}

claim_test!(
    /// E2, read back: without blur or mipmaps each texel holds exp(C·z0), z0 the depth the same
    /// pass wrote into its depth buffer (to the depth buffer's 24-bit step: C·2⁻²⁴ relative), and
    /// empty texels the clear value exp(C). Measured: worst 3.5e-6 relative at C = 40
    /// (`claims::esm::e2_stored_exponential`, the page's E2).
    the_stored_map_is_exp_c_times_depth,
    "E2",
    claims::esm::e2_stored_exponential
);
