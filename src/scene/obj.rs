//! OBJ import through tobj: triangulated, normals computed when the file has none, scaled
//! uniformly to the stage and stood on an added ground plane. Real files have CRLF line
//! endings, negative (relative) indices, polygons and missing .mtl files; all of that loads.
//! Everything else that is wrong gets one sentence, never a panic.

use std::path::Path;

use glam::Vec3;

use super::{Aabb, Camera, LoadOptions, Mesh, MeshBuilder, Scene, SceneError, SceneTransform};

/// The stage a model is scaled to: its largest extent becomes this many metres.
const STAGE_SIZE: f32 = 4.0;
const DEFAULT_ALBEDO: Vec3 = Vec3::new(0.78, 0.76, 0.72);

pub fn load(path: &str, options: LoadOptions) -> Result<Scene, SceneError> {
    let p = Path::new(path);
    let bytes = std::fs::read(p).map_err(|e| {
        let why = if e.kind() == std::io::ErrorKind::NotFound { "no such file".to_string() } else { e.to_string() };
        SceneError::Io(path.into(), why)
    })?;
    let mut reader = std::io::BufReader::new(&bytes[..]);
    let dir = p.parent().map(Path::to_path_buf).unwrap_or_default();
    let load_options = tobj::LoadOptions { triangulate: true, single_index: true, ignore_points: true, ignore_lines: true };
    // A missing or broken .mtl only costs the colours, so it is not an error.
    let (models, materials) = tobj::load_obj_buf(&mut reader, &load_options, |mtl| {
        tobj::load_mtl(dir.join(mtl)).map_err(|_| tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| match e {
        tobj::LoadError::FaceVertexOutOfBounds | tobj::LoadError::FaceNormalOutOfBounds | tobj::LoadError::FaceTexCoordOutOfBounds => {
            SceneError::Parse(path.into(), "a face refers to a vertex, normal or texture coordinate the file does not have".into())
        }
        e => SceneError::Parse(path.into(), e.to_string()),
    })?;
    let materials = materials.unwrap_or_default();

    let mut meshes = Vec::new();
    for m in models {
        let mesh = m.mesh;
        let n = mesh.positions.len() / 3;
        if let Some(&bad) = mesh.indices.iter().find(|&&i| i as usize >= n) {
            return Err(SceneError::IndexOutOfRange(path.into(), bad as usize + 1, n));
        }
        if let Some(v) = mesh.positions.iter().find(|v| !v.is_finite()) {
            return Err(SceneError::NonFinite(path.into(), v.to_string()));
        }
        if mesh.indices.len() < 3 {
            continue;
        }
        let positions: Vec<Vec3> = mesh.positions.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
        let normals = if mesh.normals.len() == mesh.positions.len() {
            mesh.normals.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2]).normalize_or_zero()).collect()
        } else {
            Vec::new()
        };
        let albedo = mesh
            .material_id
            .and_then(|id| materials.get(id))
            .and_then(|mat| mat.diffuse)
            .map(Vec3::from_array)
            .unwrap_or(DEFAULT_ALBEDO);
        let mut out = Mesh { name: m.name, positions, normals, indices: mesh.indices, albedo };
        if out.normals.is_empty() || out.normals.iter().any(|n| *n == Vec3::ZERO) {
            out.normals = area_weighted_normals(&out);
        }
        meshes.push(out);
    }
    if meshes.iter().all(|m| m.indices.is_empty()) {
        return Err(SceneError::Empty(path.into()));
    }

    let name = p.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_else(|| path.into());
    let file_bounds = meshes.iter().fold(Aabb::EMPTY, |b, m| b.union(&Aabb::from_points(m.positions.iter().copied())));
    let transform = if options.raw {
        SceneTransform::IDENTITY
    } else {
        // Uniform scale to the stage; centred over the origin in x and z, standing on y = 0.
        let scale = STAGE_SIZE / file_bounds.size().max_element().max(1e-12);
        let c = file_bounds.center();
        SceneTransform { scale, translation: Vec3::new(-c.x * scale, -file_bounds.min.y * scale, -c.z * scale) }
    };
    for m in &mut meshes {
        for p in &mut m.positions {
            *p = *p * transform.scale + transform.translation;
        }
    }
    let model_bounds = Aabb::from_points(meshes.iter().flat_map(|m| m.positions.iter().copied()));
    if !options.raw && !options.no_ground {
        let half = model_bounds.size().max_element() * 1.6;
        let c = model_bounds.center();
        meshes.push(
            MeshBuilder::new("ground", Vec3::new(0.72, 0.72, 0.68))
                .quad(Vec3::new(c.x - half, model_bounds.min.y, c.z + half), Vec3::X * 2.0 * half, -Vec3::Z * 2.0 * half, 16)
                .finish(),
        );
    }
    let c = model_bounds.center();
    let r = model_bounds.size().length() * 0.5;
    // A room kept in its own coordinates (--raw, e.g. the Cornell box) is seen through its open
    // front (+z) and lit from just under its ceiling; a model on the stage from above, lit from
    // high up to one side.
    let (eye_dir, light) = if options.raw {
        (Vec3::Z * 1.15, c + Vec3::new(0.0, 0.4 * model_bounds.size().y, 0.1 * model_bounds.size().z))
    } else {
        (Vec3::new(0.9, 0.7, 1.6).normalize() * 1.3, c + Vec3::new(0.5, 2.2, 0.6) * r)
    };
    let camera = Camera {
        eye: c + eye_dir * r * 2.0,
        target: c,
        up: Vec3::Y,
        fov_y_deg: 45.0,
        near: 0.05,
        far: 100.0,
    };
    let mut scene = Scene::new(&name, meshes, camera, light, Vec3::new(-0.45, -1.0, -0.35));
    scene.transform = transform;
    Ok(scene)
}

/// Vertex normals as the area-weighted average of the faces around each vertex (the cross
/// product's length is twice the area, so summing unnormalised face normals weights by area).
fn area_weighted_normals(m: &Mesh) -> Vec<Vec3> {
    let mut normals = vec![Vec3::ZERO; m.positions.len()];
    for t in m.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| m.positions[t[k] as usize]);
        let n = (b - a).cross(c - a);
        for &i in t {
            normals[i as usize] += n;
        }
    }
    normals.iter().map(|n| n.try_normalize().unwrap_or(Vec3::Y)).collect()
}
