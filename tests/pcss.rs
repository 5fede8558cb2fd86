//! pcss (BEYOND.md B3) on real GL: contact hardening for both light kinds on the `gaps`
//! stage, with widths near the soft reference's; and a lower MAE against the soft reference
//! than the fixed-width PCF grid at its best width.

mod common;

use glam::Vec3;
use shadowlab::app::claims;
use shadowlab::scene::{Light, LoadOptions, Scene};

claim_test!(
    the_penumbra_widens_with_the_gap_and_stays_near_the_soft_references,
    "B3",
    claims::beyond::b3_contact_hardening
);

claim_test!(
    /// B3's other claim, on the default stage under a 2° sun: PCSS against the soft reference
    /// beats every fixed grid PCF kernel from 1x1 to 15x15 (the best fixed width tuned after the
    /// fact).
    pcss_beats_the_best_fixed_pcf_width_against_the_soft_reference,
    "B3",
    claims::beyond::b3_pcss_beats_fixed_pcf
);

/// `--blocker-search hierarchical` (issue 29, item 5): the chain of planes only takes away
/// taps that would have found no blocker, so every shadow factor is the linear search's to
/// the bit — on the default stage, under a sun almost straight above, on the 1.2 km street,
/// on the `gaps` stage, on the bunny seen from low down, with a map side that is no power of
/// two and with a wide light — and on
/// the default stage it clears a good share of the pixels (measured 0.49 at 1280x720 and
/// 0.487 here at 480x270; bound 0.4), so the equality is not that of a chain that never clears.
#[test]
fn the_hierarchical_blocker_search_draws_the_linear_image() {
    let _lock = common::gl_lock();
    let sun_overhead = Some(Light::Directional { direction: Vec3::new(0.05, -1.0, 0.1) });
    let large = || Scene::load("large", LoadOptions::default()).unwrap();
    let gaps = || Scene::load("gaps", LoadOptions::default()).unwrap();
    // The bunny (a real scan, not built for this) seen from low down.
    let mut bunny = Scene::load(
        concat!(env!("CARGO_MANIFEST_DIR"), "/assets/models/stanford-bunny-5k.obj"),
        LoadOptions::default(),
    )
    .unwrap();
    let c = &mut bunny.camera;
    c.eye = c.target + (c.eye - c.target) * Vec3::new(1.0, 0.15, 1.0);
    #[allow(clippy::type_complexity)]
    let cases: [(&str, Scene, Option<Light>, &[&str], Option<f64>); 7] = [
        ("default stage", common::default_scene(), None, &[], Some(0.4)),
        ("sun overhead", common::default_scene(), sun_overhead, &[], None),
        ("large street", large(), None, &[], None),
        ("gaps stage", gaps(), None, &[], None),
        ("bunny seen low", bunny, None, &[], None),
        ("a 1000² map", common::default_scene(), None, &["--shadow-size", "1000"], None),
        ("a 10° light", common::default_scene(), None, &["--light-angle", "10"], None),
    ];
    for (what, scene, light, extra, least_cleared) in cases {
        // One context at a time.
        let a = common::render_entry("pcss", scene.clone(), light, (480, 270), extra).main_pass.visibility();
        let flags: Vec<&str> = extra.iter().copied().chain(["--blocker-search", "hierarchical"]).collect();
        let hierarchical = common::render_entry("pcss", scene, light, (480, 270), &flags);
        let b = hierarchical.main_pass.visibility();
        let differ = a.iter().zip(&b).filter(|(x, y)| x != y).count();
        let m = hierarchical.technique.measurements(&hierarchical.frame(), &hierarchical.main_pass).unwrap();
        let cleared = m["cleared_fraction"].as_f64().unwrap();
        println!("{what}: {differ} pixels differ, {:.3} of the scene's pixels cleared", cleared);
        assert_eq!(differ, 0, "{what}: the hierarchical search changed {differ} shadow factors");
        if let Some(least) = least_cleared {
            assert!(cleared >= least, "{what}: the chain cleared {cleared:.3} of the pixels (at least {least})");
        }
    }
}
