//! directional_shadows (D1–D7, F1–F2) on real GL (golden frames: tests/golden.rs): zero GL
//! errors, the effective-resolution ordering of D3/D5/D7 (D5 where the camera sees a patch), the visible fit
//! keeping its casters (D6), and the shimmer of a moving camera seen by a fixed observer, with
//! and without texel snapping (F2). The experiments are `claims::directional_light::{d5, d6, d7}_*` and `claims::filtering::f2_*`, the
//! lecture page's.

mod common;

use common::claim_holds as holds;
use shadowlab::app::claims::{self, Lab};
use shadowlab::context::Backend;

/// D5, D6 where the camera sees a patch of the stage with the pillar's shadow, the pillar out
/// of frame, and D7 on the default view (640x360, 1024²): fitting to what the camera sees gives
/// each texel fewer screen pixels than fitting to the whole scene (measured 0.43 against 9.62
/// median pixels per texel), misses no more shadow (0.02% against 0.23%), and tight axes beat
/// the fixed pair.
#[test]
fn visible_beats_scene_and_tight_beats_any() {
    let _lock = common::gl_lock();
    let lab = Lab::new(Backend::Egl).unwrap();
    holds(&lab, "D5", claims::directional_light::d5_scene_fit_is_conservative);
    holds(&lab, "D6", claims::directional_light::d6_visible_fit_keeps_the_casters);
    holds(&lab, "D7", claims::directional_light::d7_tight_axes);
}

/// F1/F2: the camera orbits while a fixed observer watches. Without snapping the box
/// follows the camera by fractions of a texel and shadow edges crawl; with snapping, every
/// receiver covered in both frames keeps its shadow value exactly.
#[test]
fn snapping_stops_the_shimmer_of_an_orbiting_camera() {
    let _lock = common::gl_lock();
    let lab = Lab::new(Backend::Egl).unwrap();
    holds(&lab, "F2", claims::filtering::f2_snapping);
}
