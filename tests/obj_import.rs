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
    assert!(((Vec3::new(-3.0, 0.0, -2.0) * t.scale as f32 + t.translation) - b.min).length() < 1e-3);
    assert_eq!(s.meshes.last().unwrap().name, "ground");
    assert_eq!(s.triangle_count(), 6320 + 16 * 16 * 2);
}

#[test]
fn bunny_with_normals_and_a_missing_texture() {
    let s = load("stanford-bunny-5k.obj", LoadOptions { no_ground: true, ..Default::default() });
    assert_eq!(s.triangle_count(), 4968);
    assert_eq!(s.meshes.len(), 1, "--no-ground adds no plane");
}

// ---- Polygons and normals from files that lack them (issue 13, points 1 and 2) -------------

use glam::Vec2;
use shadowlab::scene::polygons::outline_area;

/// Writes `text` as NAME.obj in a scratch folder and loads it in the file's own coordinates.
fn load_text(name: &str, text: &str, crease_deg: f32) -> Scene {
    let dir = std::env::temp_dir().join(format!("shadowlab-obj-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.obj"));
    std::fs::write(&path, text).unwrap();
    Scene::load(path.to_str().unwrap(), LoadOptions { raw: true, crease_deg, ..Default::default() })
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// One face in the z = 0 plane with the given outline.
fn polygon_obj(outline: &[Vec2]) -> String {
    let mut s: String = outline.iter().map(|p| format!("v {} {} 0\n", p.x, p.y)).collect();
    s += "f";
    for i in 1..=outline.len() {
        s += &format!(" {i}");
    }
    s + "\n"
}

fn inside(outline: &[Vec2], p: Vec2) -> bool {
    let n = outline.len();
    let mut crossings = 0;
    for i in 0..n {
        let (a, b) = (outline[i], outline[(i + 1) % n]);
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
            crossings += 1;
        }
    }
    crossings % 2 == 1
}

/// The triangles cover exactly the polygon's area, each lies inside it, and each faces the
/// outline's normal (+z, the outline being counter-clockwise).
fn assert_triangulates(name: &str, outline: &[Vec2]) {
    let scene = load_text(name, &polygon_obj(outline), 40.0);
    let expected = outline_area(outline);
    let mut total = 0.0;
    for [a, b, c] in scene.triangles() {
        let cross = (b - a).cross(c - a);
        assert!(cross.z > 0.0, "{name}: a triangle faces away from the polygon's normal");
        total += cross.length() * 0.5;
        let centroid = (a + b + c) / 3.0;
        assert!(inside(outline, centroid.truncate()), "{name}: triangle {a} {b} {c} lies outside the polygon");
    }
    assert_eq!(scene.triangle_count(), outline.len() - 2, "{name}");
    assert!((total - expected).abs() < 1e-4 * expected, "{name}: triangles cover {total}, the polygon {expected}");
    let import = scene.import.as_ref().unwrap();
    assert_eq!(
        (import.polygons.polygons, import.polygons.concave, import.polygons.degenerate),
        (1, 1, 0),
        "{name}: {import:?}"
    );
}

#[test]
fn concave_polygons_are_triangulated_in_their_plane() {
    let v = Vec2::new;
    // Starting at (1, 2), a fan from the first corner would cut across the notch.
    assert_triangulates("l_hexagon", &[v(1.0, 2.0), v(0.0, 2.0), v(0.0, 0.0), v(2.0, 0.0), v(2.0, 1.0), v(1.0, 1.0)]);
    assert_triangulates(
        "u_outline",
        &[v(0.0, 0.0), v(3.0, 0.0), v(3.0, 3.0), v(2.0, 3.0), v(2.0, 1.0), v(1.0, 1.0), v(1.0, 3.0), v(0.0, 3.0)],
    );
    let star: Vec<Vec2> = (0..10)
        .map(|i| {
            let a = std::f32::consts::TAU * i as f32 / 10.0;
            Vec2::new(a.cos(), a.sin()) * if i % 2 == 0 { 1.0 } else { 0.4 }
        })
        .collect();
    assert_triangulates("star", &star);
}

#[test]
fn degenerate_and_non_planar_polygons_are_kept_and_counted() {
    let text = "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nv 0 0 1\nv 1 0 1\nv 1 0.2 2\nv 0 0 2\nf 1 2 3 4\nf 5 6 7 8\n";
    let scene = load_text("odd", text, 40.0);
    let r = scene.import.as_ref().unwrap().polygons;
    assert_eq!((r.polygons, r.degenerate, r.non_planar), (2, 1, 1), "{r:?}");
    assert_eq!(scene.triangle_count(), 4, "no face is dropped");
}

const CUBE: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

/// Every corner's normal against its triangle's own normal: the smallest dot product.
fn flatness(scene: &Scene) -> f32 {
    let mut worst = 1.0f32;
    for m in &scene.meshes {
        for t in m.indices.chunks_exact(3) {
            let [a, b, c] = [0, 1, 2].map(|k| m.positions[t[k] as usize]);
            let face = (b - a).cross(c - a).normalize();
            for &i in t {
                worst = worst.min(m.normals[i as usize].dot(face));
            }
        }
    }
    worst
}

#[test]
fn a_cube_without_normals_gets_six_flat_faces() {
    let cube = load_text("cube", CUBE, 40.0);
    assert!(flatness(&cube) > 0.9999, "corner normals bend away from their face: {}", flatness(&cube));
    assert_eq!(cube.import.as_ref().unwrap().normals, "computed");
    // Past the crease angle the same cube shades like a pillow, which is what the old
    // importer did whatever the angle.
    let pillow = load_text("cube_smooth", CUBE, 180.0);
    assert!(flatness(&pillow) < 0.6, "{}", flatness(&pillow));
    // Smoothing groups: `s off` keeps it flat even at 180°; `s 1` lets the crease decide.
    assert!(flatness(&load_text("cube_s_off", &format!("s off\n{CUBE}"), 180.0)) > 0.9999);
    assert!(flatness(&load_text("cube_s_1", &format!("s 1\n{CUBE}"), 180.0)) < 0.6);
    assert_eq!(load_text("cube_s_1b", &format!("s 1\n{CUBE}"), 40.0).import.unwrap().smoothing_groups, "used");
}

fn uv_sphere(segments: usize, rings: usize) -> String {
    let mut s = String::new();
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for k in 0..segments {
            let phi = std::f32::consts::TAU * k as f32 / segments as f32;
            s += &format!("v {} {} {}\n", theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin());
        }
    }
    let at = |r: usize, k: usize| r * segments + k % segments + 1;
    for r in 0..rings {
        for k in 0..segments {
            s += &format!("f {} {} {} {}\n", at(r, k), at(r, k + 1), at(r + 1, k + 1), at(r + 1, k));
        }
    }
    s
}

#[test]
fn a_uv_sphere_without_normals_stays_smooth() {
    let sphere = load_text("sphere", &uv_sphere(32, 16), 40.0);
    let worst = sphere.meshes[0]
        .positions
        .iter()
        .zip(&sphere.meshes[0].normals)
        .filter(|(p, _)| p.y.abs() < 0.99)
        .map(|(p, n)| p.normalize().dot(*n))
        .fold(1.0, f32::min);
    // Measured 0.99998 (32 x 16 segments, 40° crease, angle weights); the same sphere with
    // flat faces (--crease 0) gives 0.9904.
    assert!(worst > 0.9995, "normals are not the sphere's: worst dot {worst}");
}

#[test]
fn a_files_own_normals_are_kept() {
    let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0.6 0.8\nf 1//1 2//1 3//1 4//1\n";
    let scene = load_text("own_normals", text, 40.0);
    assert!(scene.meshes[0].normals.iter().all(|n| (*n - Vec3::new(0.0, 0.6, 0.8)).length() < 1e-6));
    assert_eq!(scene.import.as_ref().unwrap().normals, "file");
}

// ---- More of what real files do (issue 14, point 14) ---------------------------------------

fn load_err(name: &str, text: &str) -> String {
    let dir = std::env::temp_dir().join(format!("shadowlab-obj-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.obj"));
    std::fs::write(&path, text).unwrap();
    match Scene::load(path.to_str().unwrap(), LoadOptions { raw: true, ..Default::default() }) {
        Ok(_) => panic!("{name} loaded"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn files_that_cannot_be_drawn_say_why() {
    assert!(load_err("empty", "").contains("has no triangles"));
    assert!(load_err("inf", "v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n").contains("non-finite"));
    assert!(load_err("zero_size", "v 2 2 2\nv 2 2 2\nv 2 2 2\nf 1 2 3\n").contains("lie at one point"));
}

#[test]
fn groups_missing_materials_degenerate_triangles_and_mixed_index_forms_load() {
    let text = "mtllib nowhere.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nvt 0 0\nvn 0 0 1\n\
o first\nusemtl missing\nf 1/1/1 2//1 3\nf 1 3 4\no second\nf 2 5 5\nf 2 5 3\n";
    let scene = load_text("mixed", text, 40.0);
    assert_eq!(scene.meshes.len(), 2, "two groups");
    // The degenerate triangle (2 5 5) is kept, not dropped.
    assert_eq!(scene.triangle_count(), 4);
    // A face whose corners do not all name a normal gets computed normals, facing its winding.
    for m in &scene.meshes {
        for n in &m.normals {
            assert!((n.length() - 1.0).abs() < 1e-4, "{n}");
        }
    }
    let import = scene.import.unwrap();
    assert_eq!(import.normals, "computed", "{import:?}");
}

/// Computed normals face the way the triangles wind: vertex normal · face normal > 0 on at
/// least 99% of the triangles of the real models (measured: all of them).
#[test]
fn computed_normals_face_their_triangles_on_real_models() {
    for (name, options) in [
        ("teapot.obj", LoadOptions::default()),
        ("CornellBox-Original.obj", LoadOptions { raw: true, ..Default::default() }),
    ] {
        let s = load(name, options);
        let (mut facing, mut total) = (0usize, 0usize);
        for m in &s.meshes {
            for t in m.indices.chunks_exact(3) {
                let [a, b, c] = [0, 1, 2].map(|k| m.positions[t[k] as usize]);
                let face = (b - a).cross(c - a);
                if face.length_squared() == 0.0 {
                    continue;
                }
                total += 1;
                if t.iter().all(|&i| m.normals[i as usize].dot(face) > 0.0) {
                    facing += 1;
                }
            }
        }
        eprintln!("{name}: {facing} of {total} triangles' corner normals face them");
        assert!(facing as f64 >= 0.99 * total as f64, "{name}: {facing} of {total}");
    }
}

/// Writes `text` as NAME.obj in a scratch folder and loads it with `options`.
fn load_with(name: &str, text: &str, options: LoadOptions) -> Result<Scene, String> {
    let dir = std::env::temp_dir().join(format!("shadowlab-obj-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.obj"));
    std::fs::write(&path, text).unwrap();
    Scene::load(path.to_str().unwrap(), options).map_err(|e| e.to_string())
}

/// Issue 28, items 13 and 14: what the file says is what is drawn. Polylines and points are
/// skipped and counted (they were drawn as polygons); a file with CR alone for line ends
/// has its 7 faces (it had "no triangles"); Latin-1 text is read (it was "read error"); a
/// flat model is stood a hair above its ground (they depth-fought in streaks); models 2e-12
/// to 1e-40 across have area (the float32 cross product underflowed).
#[test]
fn lines_points_line_ends_encodings_flat_and_tiny_models_import_as_written() {
    let quad = "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\n";
    let s = load_with("lines", &format!("{quad}v 0 1 0\nf 1 4 3 2\nl 1 2 3 4 5\nl 2 5\np 5\n"), LoadOptions::default())
        .unwrap();
    let import = s.import.as_ref().unwrap();
    assert_eq!((import.skipped_lines, import.skipped_points), (2, 1), "{import:?}");
    let model = s.meshes.iter().find(|m| m.name != "ground").unwrap();
    assert_eq!(model.triangle_count(), 2, "the polylines were drawn as faces");

    let seven: String = (0..7).map(|i| format!("v {i} 0 0\rv {i} 1 0\rv {i} 0 1\rf -3 -2 -1\r")).collect();
    let s = load_with("cr", &seven, LoadOptions { raw: true, ..Default::default() }).unwrap();
    assert_eq!(s.meshes.iter().map(|m| m.triangle_count()).sum::<usize>(), 7);

    let latin1: Vec<u8> = [b"o caf\xe9\n".as_slice(), b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"].concat();
    let s = load_with("latin1", &String::from_utf8_lossy(&latin1), LoadOptions { raw: true, ..Default::default() });
    assert!(s.is_ok(), "{s:?}");
    let dir = std::env::temp_dir().join(format!("shadowlab-obj-{}", std::process::id()));
    std::fs::write(dir.join("latin1-bytes.obj"), &latin1).unwrap();
    let s =
        Scene::load(dir.join("latin1-bytes.obj").to_str().unwrap(), LoadOptions { raw: true, ..Default::default() })
            .unwrap_or_else(|e| panic!("Latin-1: {e}"));
    assert_eq!(s.meshes[0].name, "café");

    let s = load_with("flat", &format!("{quad}f 1 4 3 2\n"), LoadOptions::default()).unwrap();
    let ground = s.meshes.iter().find(|m| m.name == "ground").unwrap();
    let plate = s.meshes.iter().find(|m| m.name != "ground").unwrap();
    assert!(ground.bounds().max.y < plate.bounds().min.y, "the ground is in the plate's plane");

    for size in ["2e-12", "1e-30", "1e-40"] {
        let tiny = format!("v 0 0 0\nv {size} 0 0\nv 0 {size} 0\nf 1 2 3\n");
        let s = load_with("tiny", &tiny, LoadOptions::default()).unwrap_or_else(|e| panic!("{size} across: {e}"));
        let extent = s.meshes[0].bounds().size().max_element();
        assert!(extent > 1.0, "{size} across was scaled to {extent}");
    }
}

/// Issue 42, M4 and M5: what the formats allow is read. `Kd r` is a grey (the MTL format's g
/// and b default to r; it was refused), `Kd xyz` is converted, a spectral colour keeps the
/// default with a warning; an OBJ with a UTF-8 byte-order mark keeps its first vertex (it lost
/// it: "a face refers to a vertex the file does not have"), and UTF-16 of either byte order,
/// with or without its mark, reads as the same triangle ("no triangles to draw").
#[test]
fn the_formats_colours_and_encodings_are_read() {
    let dir = std::env::temp_dir().join(format!("shadowlab-encodings-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let albedo = |mtl: &str| {
        std::fs::write(dir.join("m.mtl"), mtl).unwrap();
        let obj = dir.join("grey.obj");
        std::fs::write(&obj, "mtllib m.mtl\nusemtl a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        let s = Scene::load(obj.to_str().unwrap(), LoadOptions { raw: true, ..Default::default() }).unwrap();
        s.meshes[0].albedo
    };
    assert_eq!(albedo("newmtl a\nKd 0.25\n"), Vec3::splat(0.25));
    assert_eq!(albedo("newmtl a\nKd 0.1 0.2 0.3\n"), Vec3::new(0.1, 0.2, 0.3));
    let white = albedo("newmtl a\nKd xyz 0.9505 1.0 1.089\n");
    assert!((white - Vec3::ONE).abs().max_element() < 2e-3, "{white}");
    let triangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    let utf16 = |little: bool, bom: bool| -> Vec<u8> {
        let units = std::iter::once(0xFEFFu16).filter(|_| bom).chain(triangle.encode_utf16());
        units.flat_map(|u| if little { u.to_le_bytes() } else { u.to_be_bytes() }).collect()
    };
    for (name, bytes) in [
        ("bom", [b"\xEF\xBB\xBF".as_slice(), triangle.as_bytes()].concat()),
        ("utf16le-bom", utf16(true, true)),
        ("utf16be-bom", utf16(false, true)),
        ("utf16le", utf16(true, false)),
        ("utf16be", utf16(false, false)),
    ] {
        let path = dir.join(format!("{name}.obj"));
        std::fs::write(&path, bytes).unwrap();
        let s = Scene::load(path.to_str().unwrap(), LoadOptions { raw: true, ..Default::default() })
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(s.triangle_count(), 1, "{name}");
        assert_eq!(s.bounds.max, Vec3::new(1.0, 1.0, 0.0), "{name}");
    }
}
