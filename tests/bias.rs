//! bias (B6) on real GL, against the ray-traced truth: an unbiased map's acne under a grazing
//! light, which every method removes; the normal offset along the normal; the trade of acne
//! for peter-panning a bigger bias makes; the sweep the lecture page's B6 judges
//! (`claims::bias`).

mod common;

use shadowlab::app::claims::bias::{errors, light_at, parameter, sweep, Contacts, ACNE_FREE, ELEVATIONS};
use shadowlab::app::renderer::Renderer;
use shadowlab::scene::{Light, Scene};
use shadowlab::techniques::bias::Method;
use shadowlab::techniques::default_params;

const SIZE: (u32, u32) = (640, 360);

/// Registry entry `name` with `extra` on `scene` under its light turned to `elevation`.
fn at(name: &str, scene: Scene, elevation: f32, extra: &[&str]) -> Renderer {
    let light = Light::Directional { direction: light_at(scene.light_dir, elevation) };
    common::render_entry(name, scene, Some(light), SIZE, extra)
}

/// (acne, peter-panning) of a frame, printed; peter-panning against the same map unbiased.
fn measured(what: &str, r: &Renderer) -> (f64, f64) {
    let (acne, pp, contacts) = measured_on(what, r);
    assert!(contacts > 200, "{what}: too few contacts measured");
    (acne, pp)
}

/// (acne, peter-panning, contact pixels) of a frame, printed; a scene may have no contacts.
fn measured_on(what: &str, r: &Renderer) -> (f64, f64, usize) {
    let light = r.technique.light();
    let contacts = Contacts::new(&r.gpu, &r.scene, light, SIZE, &default_params()).unwrap();
    let (acne, checked, pp, contacts) = errors(r, &contacts).unwrap();
    eprintln!("{what}: acne {:.3}% of {checked}, detached {:.1}% of {contacts} contact px", 100.0 * acne, 100.0 * pp);
    assert!(checked > 10_000, "{what}: too few receivers measured");
    (acne, pp, contacts)
}

/// Under a 15° light an unbiased map's acne covers much of the lit ground (measured 44.6% of
/// the receivers checked); every method at its registry entry's defaults brings it to at most
/// ACNE_FREE (measured 0.000% each).
#[test]
fn every_method_removes_the_acne_of_an_unbiased_map() {
    let _lock = common::gl_lock();
    let (none, _) = measured("no bias", &at("bias:constant", common::default_scene(), 15.0, &["--bias-constant", "0"]));
    assert!(none > 0.2, "an unbiased map shows acne under a grazing light: {:.2}%", 100.0 * none);
    for method in Method::ALL {
        let name = format!("bias:{}", shadowlab::params::flag_value(&method));
        let (acne, _) = measured(&name, &at(&name, common::default_scene(), 15.0, &[]));
        assert!(acne <= ACNE_FREE, "{name}: acne {:.3}%", 100.0 * acne);
    }
}

/// The normal offset moves the lookup point along the receiver's normal: at 5°, where the
/// light grazes the ground, one texel of it is acne-free (measured 0.000%); the same length
/// along the light (towards it) leaves the grazing acne (measured 17.7% on a scratch copy).
#[test]
fn the_normal_offset_moves_along_the_normal() {
    let _lock = common::gl_lock();
    let r = at("bias:normal-offset", common::default_scene(), 5.0, &["--normal-offset", "1", "--offset-scale", "none"]);
    let (acne, _) = measured("normal offset 1 texel at 5°", &r);
    assert!(acne <= ACNE_FREE, "acne {:.3}%", 100.0 * acne);
}

/// A bigger constant trades acne for peter-panning: from 16 to 262144 units at 30° the acne
/// falls and the detached contacts rise (measured 49.8% -> 0.000%, 0.0% -> 42.0%).
#[test]
fn a_bigger_bias_trades_acne_for_peter_panning() {
    let _lock = common::gl_lock();
    let (acne_small, pp_small) =
        measured("constant 16", &at("bias:constant", common::default_scene(), 30.0, &["--bias-constant", "16"]));
    let (acne_big, pp_big) = measured(
        "constant 262144",
        &at("bias:constant", common::default_scene(), 30.0, &["--bias-constant", "262144"]),
    );
    assert!(acne_big < acne_small && pp_big > pp_small + 0.05);
}

/// The sweep (quick: every third value, two elevations) on the bunny: one row per method,
/// value and elevation, each measured on enough receivers.
#[test]
fn the_sweep_measures_every_method_value_and_elevation() {
    let _lock = common::gl_lock();
    let gpu = std::rc::Rc::new(common::egl());
    let scene = shadowlab::app::claims::bias::bunny().unwrap();
    let elevations = [ELEVATIONS[0], ELEVATIONS[4]];
    let rows = sweep(&gpu, &scene, (320, 180), &default_params(), &elevations, true).unwrap();
    let expected: usize = Method::ALL.iter().map(|m| parameter(*m, true).1.len()).sum::<usize>() * elevations.len();
    assert_eq!(rows.len(), expected);
    for r in &rows {
        assert!(r.acne_checked > 1000 && r.contact_pixels > 50, "{r:?}");
    }
    common::assert_no_gl_errors(&gpu);
}

/// The adaptive bias takes the triangle's own plane (from the derivatives of the world
/// position) for the receiver's tangent plane: on the bunny's curved, smooth-shaded surface
/// under a 30° light it is acne-free (measured 0.042%); with the interpolated normal instead
/// (on a scratch copy) the facets' tilt from it shows as acne (measured 0.73%).
#[test]
fn the_adaptive_bias_takes_the_triangles_plane() {
    let _lock = common::gl_lock();
    let bunny = shadowlab::app::claims::bias::bunny().unwrap();
    let (acne, _) = measured("adaptive on the bunny at 30°", &at("bias:adaptive", bunny, 30.0, &[]));
    assert!(acne <= ACNE_FREE, "acne {:.3}%", 100.0 * acne);
}

/// The elevations a plain scene is lit from: grazing, middle and steep (issue 40, item 3).
const PLAIN_ELEVATIONS: [f32; 3] = [20.0, 45.0, 70.0];

/// Each method at the bias example's defaults (`bias --method M` and nothing else) on the
/// plainest stage, a sphere floating over a plane, at three elevations: acne at most ACNE_FREE
/// wherever the method claims to hold. The constant method fails somewhere by design: its
/// default holds over B6's widest band (5-45°), not under a steep light.
#[test]
fn every_method_s_defaults_hold_on_a_sphere_over_a_plane() {
    let _lock = common::gl_lock();
    let mut failures = Vec::new();
    for method in Method::ALL {
        let name = format!("bias:{}", shadowlab::params::flag_value(&method));
        for e in PLAIN_ELEVATIONS {
            if method == Method::Constant && e > 45.0 {
                continue;
            }
            let sphere = shadowlab::scene::Scene::load("sphere", Default::default()).unwrap();
            let (acne, _, _) = measured_on(&format!("{name} at {e}° on the sphere"), &at(&name, sphere, e, &[]));
            if acne > ACNE_FREE {
                failures.push(format!("{name} at {e}°: acne {:.3}%", 100.0 * acne));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// A kilometre of slabs floating over a ground plane, seen along its length from one end at
/// eye height: pixels near the camera are far smaller than a texel of the map that spans the
/// kilometre, and the receiver's plane must come from more than the rounding of float32
/// differences between neighbouring pixels.
fn slabs() -> shadowlab::scene::Scene {
    use glam::Vec3;
    use shadowlab::scene::{Camera, MeshBuilder};
    let mut slabs = MeshBuilder::new("slabs", Vec3::new(0.6, 0.6, 0.7));
    for i in 0..50 {
        slabs = slabs.cuboid(Vec3::new(-3.0, 1.2, -10.0 - 20.0 * i as f32), Vec3::new(2.0, 0.1, 4.0));
    }
    let ground = MeshBuilder::new("ground", Vec3::ONE)
        .quad(Vec3::new(-30.0, 0.0, 10.0), Vec3::X * 60.0, -Vec3::Z * 1030.0, 8)
        .finish();
    let camera = Camera::looking_at(Vec3::new(0.0, 1.7, 5.0), Vec3::new(-2.0, 0.8, -60.0), 60.0, 1100.0);
    shadowlab::scene::Scene::new(
        "slabs",
        vec![ground, slabs.finish()],
        camera,
        Vec3::Y * 50.0,
        Vec3::new(0.6, -1.0, -0.3),
    )
}

/// On the slabs every receiver-side method at its defaults gets the ground about as right as
/// the slope bias does: whole-view mismatch within a point of slope's (measured 0.187% slope,
/// 0.407% normal offset, 0.209% receiver plane, 0.187% adaptive; at the old --epsilon 4 the
/// receiver plane had 15.8%).
#[test]
fn receiver_side_defaults_hold_on_a_kilometre_of_slabs() {
    let _lock = common::gl_lock();
    let score = |name: &str| {
        let r = common::render_entry(name, slabs(), None, SIZE, &[]);
        let m = r.reference(shadowlab::reference::LightModel::Hard).unwrap().metrics.mismatch_pct;
        eprintln!("{name} on the slabs: {m:.3}% wrong");
        m
    };
    let slope = score("bias:slope");
    let mut failures = Vec::new();
    for name in ["bias:normal-offset", "bias:receiver-plane", "bias:adaptive"] {
        let m = score(name);
        if m > slope + 1.0 {
            failures.push(format!("{name}: {m:.3}% wrong against slope's {slope:.3}%"));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
