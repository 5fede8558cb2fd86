//! psm (L1–L4) on real GL: in the good view of the large scene PSM and LiSPSM give each
//! texel fewer screen pixels than the uniform map; in the worst view (L4) PSM barely helps and
//! LiSPSM still does; the pull-back keeps casters behind the camera; zero GL errors.

mod common;

use shadowlab::app::claims;

use shadowlab::app::Renderer;
use shadowlab::scene::{Light, LoadOptions, Scene};
use shadowlab::techniques::default_params;
use shadowlab::techniques::psm::{Psm, PsmParams, Variant};

/// LiSPSM's least gain over the uniform map in L4's worst view with the street's camera near
/// plane at 0.1 m (measured 9.94x; PSM's is 1.27x).
const LISPSM_MIN_GAIN: f32 = 7.5;
/// The same with the camera's near and far fitted to what it sees (2.66 m to 1260 m here):
/// measured 4.33x (PSM 1.17x). LiSPSM's n_opt = near + sqrt(near·far) grows with near, so a
/// tighter camera range leaves it less warp to give.
const LISPSM_MIN_GAIN_FITTED: f32 = 3.3;

claim_test!(
    /// L3: on the large scene, with the light from the side of the view (its default light),
    /// both warps beat the uniform map's effective resolution (`claims::l3_*`, the page's L3;
    /// measured median px per texel 263 uniform, 9.1 PSM, 3.1 LiSPSM).
    warps_beat_the_uniform_map_in_the_good_view,
    "L3",
    claims::large_scenes::l3_psm_puts_texels_near_the_camera
);

fn render_view(variant: Variant, eye: glam::Vec3, target: glam::Vec3, light: glam::Vec3, size: (u32, u32)) -> Renderer {
    let mut scene = common::default_scene();
    (scene.camera.eye, scene.camera.target) = (eye, target);
    let bounds = scene.bounds;
    scene.camera.fit_depth_range(&bounds);
    common::render_in::<Psm>(
        scene,
        Some(Light::Directional { direction: light.normalize() }),
        size,
        PsmParams { variant, ..default_params() },
    )
}

/// With the light behind a low camera, the casters of the ground's shadows lie behind the eye.
/// The old fixed pull-back (5% of the shadow distance) left them behind the virtual camera:
/// 1.76% of the pixels missed their shadow (the sphere's, the plate's, the floating box's),
/// against 0.03% for the uniform map. The computed pull-back keeps them: 0.093% measured over
/// the receivers facing the light, 0.238% over all (the w > 0 clip alone gives 0.163%, the
/// pull-back alone 0.238%, neither 1.762%, all over all receivers).
#[test]
fn psm_keeps_the_casters_behind_the_camera() {
    let _lock = common::gl_lock();
    let (eye, target, light) =
        (glam::Vec3::new(0.0, 0.6, 6.5), glam::Vec3::new(0.0, 0.6, 0.0), glam::Vec3::new(0.0, -0.5, -1.0));
    let r = render_view(Variant::Psm, eye, target, light, (1280, 720));
    let m = r.reference(shadowlab::reference::LightModel::Hard).unwrap().metrics;
    let all = r.reference(shadowlab::reference::LightModel::Hard).unwrap().all_receivers;
    let warp = r.technique.report()["light"]["warp_parameter"].as_f64().unwrap();
    eprintln!(
        "psm: missing {:.3}% (all receivers {:.3}%), false {:.3}%, pull-back {warp:.2} m",
        m.missing_shadow_pct, all.missing_shadow_pct, m.false_shadow_pct
    );
    assert!(all.missing_shadow_pct < 0.5, "psm misses {:.3}% of the shadow", all.missing_shadow_pct);
}

/// The score counts what a viewer sees. On the same view the uniform map's "false shadow"
/// was 2.268% of all receivers, every one on a box face parallel to the light (N·L = 0),
/// where the shadow factor changes nothing; over the receivers facing the light it is
/// 0.009% (measured), and those receivers are fewer (495,562 of 514,903).
#[test]
fn receivers_edge_on_to_the_light_are_not_scored() {
    let _lock = common::gl_lock();
    let (eye, target, light) =
        (glam::Vec3::new(0.0, 0.6, 6.5), glam::Vec3::new(0.0, 0.6, 0.0), glam::Vec3::new(0.0, -0.5, -1.0));
    let r = render_view(Variant::Uniform, eye, target, light, (1280, 720));
    let truth = r.reference(shadowlab::reference::LightModel::Hard).unwrap();
    let (m, all) = (truth.metrics, truth.all_receivers);
    eprintln!(
        "uniform: false shadow {:.3}% of {} facing receivers, {:.3}% of all {}",
        m.false_shadow_pct, m.receivers, all.false_shadow_pct, all.receivers
    );
    assert!(all.false_shadow_pct > 2.0, "the edge-on faces are in the view: {:.3}%", all.false_shadow_pct);
    assert!(
        m.false_shadow_pct < 0.05 && m.receivers < all.receivers,
        "{:.3}% of {} receivers",
        m.false_shadow_pct,
        m.receivers
    );
}

/// L4's worst case stays visible: with the camera looking towards the light, PSM's map gives
/// the view barely more texels than the uniform one (the post-perspective light sits in the
/// middle of the view), while LiSPSM, whose warp does not depend on where the light lands
/// after the perspective, still does. Measured on the large scene at 640x360, 1024²: 387 px per
/// texel uniform, 304 PSM (1.27x), 39 LiSPSM (9.9x), against 264 and 9.6 (27x) in the good view above.
#[test]
fn psm_barely_helps_when_the_camera_looks_at_the_light_and_lispsm_does() {
    let _lock = common::gl_lock();
    let fitted = Scene::load("large", LoadOptions::default()).unwrap();
    // The stage's own near plane, 0.1 m, as a game on a street would have it.
    let mut pinned = fitted.clone();
    pinned.camera_range = shadowlab::scene::CameraRange::Pinned;
    for (scene, min_gain) in [(pinned, LISPSM_MIN_GAIN), (fitted, LISPSM_MIN_GAIN_FITTED)] {
        worst_view_gains(scene, min_gain);
    }
}

fn worst_view_gains(scene: Scene, min_gain: f32) {
    let lab = common::lab();
    let camera_range = scene.camera_range;
    let (_, d) = claims::large_scenes::worst_view_density(&lab, scene).unwrap();
    let [uniform, psm, lispsm] = d.map(|d| d.median);
    let (psm, lispsm) = (uniform / psm, uniform / lispsm);
    eprintln!("worst view ({camera_range:?}): gains {psm:.2}x (PSM) and {lispsm:.2}x (LiSPSM)");
    assert!(psm < 2.0, "PSM gains {psm:.2}x in L4's worst case: the lecture says it barely helps there");
    assert!(lispsm > min_gain, "LiSPSM gains only {lispsm:.2}x in L4's worst case ({camera_range:?})");
    assert_eq!(lab.errors(), 0);
}
