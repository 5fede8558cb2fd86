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
    let light = r.technique.light();
    let contacts = Contacts::new(&r.gpu, &r.scene, light, SIZE, &default_params()).unwrap();
    let (acne, checked, pp, contacts) = errors(r, &contacts).unwrap();
    eprintln!("{what}: acne {:.3}% of {checked}, detached {:.1}% of {contacts} contact px", 100.0 * acne, 100.0 * pp);
    assert!(checked > 10_000 && contacts > 200, "{what}: too few receivers measured");
    (acne, pp)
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
