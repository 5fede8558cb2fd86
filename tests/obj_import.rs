//! OBJ import on the real files the project ships: CRLF line endings, negative indices,
//! quads, a .mtl with a missing texture, a file without normals. CPU only.

use glam::Vec3;
use shadowlab::scene::{LoadOptions, Scene};

fn model(name: &str) -> String {
    format!("{}/assets/models/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn load(name: &str, options: LoadOptions) -> Scene {
    Scene::load(&model(name), options).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn cornell_box_crlf_negative_indices_and_quads() {
    let s = load("CornellBox-Original.obj", LoadOptions { raw: true, ..Default::default() });
    // 18 quads fan-triangulated; --raw adds no ground.
    assert_eq!(s.triangle_count(), 36);
    // --raw keeps the file's coordinates.
    assert!((s.bounds.min - Vec3::new(-1.02, 0.0, -1.04)).length() < 1e-4, "{:?}", s.bounds);
    assert!((s.bounds.max - Vec3::new(1.0, 1.99, 0.99)).length() < 1e-4, "{:?}", s.bounds);
    assert_eq!(s.transform.scale, 1.0);
    // Materials from the .mtl: the left wall is red.
    assert!(s.meshes.iter().any(|m| m.albedo.x > 0.5 && m.albedo.y < 0.2), "no red wall");
}

#[test]
fn teapot_gets_computed_normals_and_stands_on_a_ground_plane() {
    let s = load("teapot.obj", LoadOptions::default());
    let teapot = &s.meshes[0];
    assert_eq!(teapot.triangle_count(), 6320);
    assert!(teapot.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-3));
    // Scaled uniformly so the largest extent is the 4 m stage, centred, standing on y = 0.
    let b = shadowlab::scene::Aabb::from_points(teapot.positions.iter().copied());
    assert!((b.size().max_element() - 4.0).abs() < 1e-3);
    assert!(b.min.y.abs() < 1e-4 && b.center().x.abs() < 1e-3 && b.center().z.abs() < 1e-3);
    // Scale and translation map the file's bounds onto the world's.
    let t = s.transform;
    assert!(((Vec3::new(-3.0, 0.0, -2.0) * t.scale + t.translation) - b.min).length() < 1e-3);
    assert_eq!(s.meshes.last().unwrap().name, "ground");
    assert_eq!(s.triangle_count(), 6320 + 16 * 16 * 2);
}

#[test]
fn bunny_with_normals_and_a_missing_texture() {
    let s = load("stanford-bunny-5k.obj", LoadOptions { no_ground: true, ..Default::default() });
    assert_eq!(s.triangle_count(), 4968);
    assert_eq!(s.meshes.len(), 1, "--no-ground adds no plane");
}
