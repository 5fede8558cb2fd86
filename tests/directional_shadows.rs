//! directional_shadows (D1–D7, F1–F2) on real GL (golden frames: tests/golden.rs): zero GL
//! errors, the effective-resolution ordering of D3/D5/D7 on the default view, and the shimmer of a
//! moving camera seen by a fixed observer, with and without texel snapping (F2).

mod common;

use shadowlab::scene::CameraPath;
use shadowlab::techniques::default_params;
use shadowlab::techniques::directional_shadows::{Axes, DirectionalShadowParams, DirectionalShadows, Fit, FitParams};

fn params(fit: Fit, axes: Axes, snap: bool, shadow_size: u32) -> DirectionalShadowParams {
    let defaults: DirectionalShadowParams = default_params();
    DirectionalShadowParams { fit: FitParams { fit, axes, snap, ..defaults.fit.clone() }, shadow_size, ..defaults }
}

/// D3, D5, D7 on the default scene's default view: fitting to what the camera sees gives
/// each texel fewer screen pixels than fitting to the whole scene, and tight axes do not
/// lose to the fixed pair.
#[test]
fn visible_beats_scene_and_tight_does_not_lose_to_any() {
    let _lock = common::gl_lock();
    let median = |fit, axes| {
        let r = common::render::<DirectionalShadows>((1280, 720), params(fit, axes, false, 1024));
        r.main_pass.texel_density().expect("directional_shadows measures texel density").0
    };
    let scene = median(Fit::Scene, Axes::Any);
    let visible = median(Fit::Visible, Axes::Any);
    let tight = median(Fit::Visible, Axes::Tight);
    eprintln!("median screen pixels per texel: scene {scene:.3}, visible {visible:.3}, visible+tight {tight:.3}");
    assert!(visible < scene, "visible {visible} does not beat scene {scene}");
    assert!(tight <= visible, "tight {tight} loses to any {visible}");
}

/// F1/F2: the camera orbits while a fixed observer watches. Without snapping the box
/// follows the camera by fractions of a texel and shadow edges crawl; with snapping, every
/// receiver covered in both frames keeps its shadow value exactly.
#[test]
fn snapping_stops_the_shimmer_of_an_orbiting_camera() {
    let _lock = common::gl_lock();
    let shimmer = |snap| {
        let mut r = common::renderer::<DirectionalShadows>(
            common::default_scene(),
            None,
            (320, 180),
            params(Fit::Visible, Axes::Any, snap, 512),
        );
        r.set_path(CameraPath::Orbit, 8).unwrap();
        for _ in 0..8 {
            r.render_frame();
        }
        common::assert_no_gl_errors(&r.gpu);
        // A shimmer of 0 over no pixel would prove nothing: the observer compares 29,599 of
        // its 57,600 pixels each frame (measured; the receivers inside the map both frames).
        let compared = r.shimmer_pixels().unwrap();
        assert!(compared.iter().all(|&n| n > 20_000), "pixels compared per frame: {compared:?}");
        r.shimmer().unwrap().to_vec()
    };
    let snapped = shimmer(true);
    let free = shimmer(false);
    eprintln!("shimmer per frame, snapped: {snapped:?}\nshimmer per frame, free: {free:?}");
    assert_eq!(snapped.len(), 7);
    assert!(snapped.iter().all(|s| *s == 0.0), "snapped shadows changed: {snapped:?}");
    assert!(free.iter().any(|s| *s > 0.0), "free shadows never changed: {free:?}");
}
