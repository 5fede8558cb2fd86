//! P4 on real GL: render each cube face through the same face cameras the shadow pass uses,
//! each fragment writing its own world direction, then sample the cube map with samplerCube
//! in many directions: the direction read must be the direction asked. A face camera with the
//! wrong rotation stores its directions turned by 90° or 180° and fails by tens of degrees.
//! The experiment is `claims::point_light::p4_face_rotation`, the lecture page's P4.

mod common;

use shadowlab::app::claims::{self, Lab};
use shadowlab::context::Backend;

#[test]
fn cube_faces_store_the_directions_gl_samples() {
    let _lock = common::gl_lock();
    let lab = Lab::new(Backend::Egl).unwrap();
    let worst = claims::point_light::cube_directions_worst_error(&lab.gpu).unwrap();
    eprintln!("1024 directions, worst error {worst:.3}° (a texel is about 1.8°)");
    assert!(worst < 2.0, "a direction read back {worst:.1}° off");
    let p4 = claims::run(&lab, claims::point_light::p4_face_rotation).unwrap();
    eprintln!("P4: {}", p4.judged_by);
    assert!(p4.holds(), "{}", p4.judged_by);
    assert_eq!(p4.gl_errors, 0);
}
