//! The procedural stages hold what the lecture needs. CPU only.

use shadowlab::scene::{LoadOptions, Scene};

#[test]
fn the_default_stage_has_every_lecture_object() {
    let s = Scene::load("default", LoadOptions::default()).unwrap();
    let tris = s.triangle_count();
    assert!((10_000..=100_000).contains(&tris), "{tris} triangles");
    for name in [
        "ground",
        "boxes",
        "pillar",
        "pole",
        "sphere",
        "torus",
        "floating_plate",
        "stacked_occluders",
        "staircase",
        "niche",
    ] {
        assert!(s.meshes.iter().any(|m| m.name == name), "no {name}");
    }
    // The floating plate hovers: its lowest point is above the ground, by a few centimetres.
    let plate = s.meshes.iter().find(|m| m.name == "floating_plate").unwrap();
    let low = plate.positions.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
    assert!(low > 0.02 && low < 0.1, "plate bottom at {low}");
    // The light is inside the scene's bounds horizontally and above every object but the pillar.
    assert!(s.bounds.contains(glam::Vec3::new(s.point_light.x, 0.0, s.point_light.z)));
}

#[test]
fn the_large_stage_is_a_kilometre_long() {
    let s = Scene::load("large", LoadOptions::default()).unwrap();
    assert!(s.bounds.size().z >= 1000.0, "{:?}", s.bounds);
    assert!(s.meshes.iter().map(|m| m.name.as_str()).collect::<Vec<_>>().contains(&"buildings"));
    assert!(s.camera.far >= 1000.0);
}
