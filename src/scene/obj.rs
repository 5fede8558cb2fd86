//! OBJ import through tobj: polygons triangulated in their plane, normals computed (with
//! smoothing groups and a crease angle) where the file has none, scaled
//! uniformly to the stage and stood on an added ground plane. Real files have CRLF line
//! endings, negative (relative) indices, polygons and missing .mtl files; all of that loads.
//! Everything else that is wrong gets one sentence, never a panic.

use std::collections::HashMap;
use std::path::Path;

use glam::Vec3;

use super::polygons::{clean_outline, newell_normal, triangulate, PolygonRepairs};
use super::{Aabb, Camera, LoadOptions, Mesh, MeshBuilder, Scene, SceneError, SceneTransform};

/// The stage a model is scaled to: its largest extent becomes this many metres.
const STAGE_SIZE: f32 = 4.0;
const DEFAULT_ALBEDO: Vec3 = Vec3::new(0.78, 0.76, 0.72);

pub fn load(path: &str, options: LoadOptions) -> Result<Scene, SceneError> {
    let p = Path::new(path);
    let bytes = read_obj(p).map_err(|why| SceneError::Io(path.into(), why))?;
    let (text, encoding) = super::text::decode(&bytes).map_err(|why| SceneError::Parse(path.into(), why))?;
    if encoding == super::text::Encoding::Latin1 {
        eprintln!("warning: {path} is not UTF-8 text; it was read as Latin-1 (names may differ from the author's)");
    }
    super::text::overlong(&text, &["v", "vn", "vt", "vp"]).map_err(|why| SceneError::Parse(path.into(), why))?;
    let (bytes, read) = normalize(&text);
    let (faces, any_group) = prescan(&bytes);
    let mut reader = std::io::BufReader::new(&bytes[..]);
    let dir = p.parent().map(Path::to_path_buf).unwrap_or_default();
    // Polygons stay whole (triangulated in their plane below); positions and normals keep
    // their own indices, so corners can share a position but not a normal.
    let load_options =
        tobj::LoadOptions { triangulate: false, single_index: false, ignore_points: true, ignore_lines: true };
    // A missing .mtl only costs the colours, so it is not an error; a broken one is named.
    let broken_mtl = std::cell::RefCell::new(None);
    let loaded = tobj::load_obj_buf(&mut reader, &load_options, |mtl| {
        let path = dir.join(mtl);
        super::mtl::load(&path).unwrap_or_else(|e| {
            if let super::mtl::MtlError::Broken(why) = e {
                broken_mtl.borrow_mut().get_or_insert(SceneError::Material(path.display().to_string(), why));
            }
            Err(tobj::LoadError::OpenFileFailed)
        })
    });
    if let Some(e) = broken_mtl.into_inner() {
        return Err(e);
    }
    let (models, materials) = loaded.map_err(|e| match e {
        tobj::LoadError::FaceVertexOutOfBounds
        | tobj::LoadError::FaceNormalOutOfBounds
        | tobj::LoadError::FaceTexCoordOutOfBounds => SceneError::Parse(
            path.into(),
            "a face refers to a vertex, normal or texture coordinate the file does not have".into(),
        ),
        e => SceneError::Parse(path.into(), e.to_string()),
    })?;
    let materials = materials.unwrap_or_default();
    for mat in &materials {
        if let Some(kd) = mat.diffuse {
            if kd.iter().any(|c| !c.is_finite()) {
                return Err(SceneError::Parse(
                    path.into(),
                    format!("material '{}' has a diffuse colour (Kd) that is not three finite numbers", mat.name),
                ));
            }
        }
    }

    // Smoothing groups and per-face normals from the prescan apply only if its faces line up
    // one for one with tobj's (they do unless the file has faces tobj drops).
    let tobj_faces: usize = models.iter().map(|m| face_count(&m.mesh)).sum();
    let aligned = tobj_faces == faces.len();
    let uses_groups = aligned && any_group;
    let mut import = ImportReport {
        crease_deg: options.crease_deg,
        smoothing_groups: if uses_groups {
            "used"
        } else if aligned {
            "none in the file"
        } else {
            "ignored (the file's faces could not be matched to its s statements)"
        },
        skipped_lines: read.lines,
        skipped_points: read.points,
        ..Default::default()
    };
    let mut meshes = Vec::new();
    let mut first_face = 0;
    for m in models {
        let mesh = &m.mesh;
        let n = mesh.positions.len() / 3;
        if let Some(&bad) = mesh.indices.iter().find(|&&i| i as usize >= n) {
            return Err(SceneError::IndexOutOfRange(path.into(), bad as usize + 1, n));
        }
        if let Some(v) = mesh.positions.iter().find(|v| !v.is_finite()) {
            return Err(SceneError::NonFinite(path.into(), v.to_string()));
        }
        let count = face_count(mesh);
        let info = aligned.then(|| &faces[first_face..first_face + count]);
        first_face += count;
        if mesh.indices.len() < 3 {
            continue;
        }
        let albedo = mesh
            .material_id
            .and_then(|id| materials.get(id))
            .and_then(|mat| mat.diffuse)
            .map(Vec3::from_array)
            .unwrap_or(DEFAULT_ALBEDO);
        let clamped = albedo.clamp(Vec3::ZERO, Vec3::ONE);
        if clamped != albedo {
            import.clamped_colours += 1;
        }
        meshes.push(build_mesh(m.name, clamped, mesh, info, uses_groups, options.crease_deg, &mut import));
    }
    if meshes.iter().all(|m| m.indices.is_empty()) {
        return Err(SceneError::Empty(path.into()));
    }
    if import.clamped_colours > 0 {
        eprintln!("warning: {path}: {} material colour(s) outside 0..1 were clamped", import.clamped_colours);
    }
    import.normals = match (import.file_corners, import.computed_corners) {
        (_, 0) => "file",
        (0, _) => "computed",
        _ => "mixed",
    };

    let name = p.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_else(|| path.into());
    let file_bounds = meshes.iter().fold(Aabb::EMPTY, |b, m| b.union(&m.bounds()));
    check_extent(path, &file_bounds)?;
    if !options.raw {
        warn_of_an_outlier(path, &meshes, &file_bounds);
    }
    // In f64: a model 2e-12 across has float32 cross products that underflow to 0.
    let area = |[a, b, c]: [Vec3; 3]| (b - a).as_dvec3().cross((c - a).as_dvec3()).length_squared();
    if meshes.iter().flat_map(Mesh::triangles).all(|t| area(t) == 0.0) {
        return Err(SceneError::Degenerate(path.into(), "none of its faces has any area".into()));
    }
    let transform = if options.raw {
        SceneTransform::IDENTITY
    } else {
        // Uniform scale to the stage; centred over the origin in x and z, standing on y = 0.
        // In f64: the scale of a model 1e-40 across does not fit a float32.
        let scale = STAGE_SIZE as f64 / file_bounds.size().as_dvec3().max_element().max(1e-300);
        let c = file_bounds.center().as_dvec3();
        let translation = glam::DVec3::new(-c.x * scale, -file_bounds.min.y as f64 * scale, -c.z * scale);
        SceneTransform { scale, translation: translation.as_vec3() }
    };
    for m in &mut meshes {
        for p in &mut m.positions {
            *p = (p.as_dvec3() * transform.scale + transform.translation.as_dvec3()).as_vec3();
        }
    }
    let model_bounds = Aabb::from_points(meshes.iter().flat_map(|m| m.positions.iter().copied()));
    if !options.raw && !options.no_ground {
        let half = model_bounds.size().max_element() * 1.6;
        // A hair under the model: a flat model (a plate, a disk) lay in the ground's own plane
        // and the two depth-fought in streaks; 1e-4 of the model is under a pixel of any view.
        let ground_y = model_bounds.min.y - 1e-4 * model_bounds.size().max_element();
        let c = model_bounds.center();
        meshes.push(
            MeshBuilder::new("ground", Vec3::new(0.72, 0.72, 0.68))
                .quad(Vec3::new(c.x - half, ground_y, c.z + half), Vec3::X * 2.0 * half, -Vec3::Z * 2.0 * half, 16)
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
    let camera = Camera { eye: c + eye_dir * r * 2.0, target: c, up: Vec3::Y, fov_y_deg: 45.0, near: 0.05, far: 100.0 };
    let mut scene = Scene::new(&name, meshes, camera, light, Vec3::new(-0.45, -1.0, -0.35));
    scene.transform = transform;
    scene.import = Some(import);
    Ok(scene)
}

/// A model must have a shape float32 can hold: some extent, finite, and not so far from its
/// origin that its vertices collapse onto a few float steps (geographic coordinates, a
/// model of 20 m at 500 km, still pass).
/// Issue 42, S9: one stray vertex (`v 1e38 0 0` beside a 1 m box) sets the bounds the model
/// is scaled by, and the rest shrinks to nothing. Of the vertices at the bounds' six faces, the
/// one whose removal shrinks the model most is named when the model without it is over 100
/// times smaller.
fn warn_of_an_outlier(path: &str, meshes: &[Mesh], bounds: &Aabb) {
    let points = || meshes.iter().flat_map(|m| m.positions.iter().copied());
    let extent = bounds.size().max_element();
    let mut extremes: Vec<Vec3> = Vec::new();
    for axis in 0..3 {
        for better in [f32::lt, f32::gt] {
            let pick = points().reduce(|a, b| if better(&b[axis], &a[axis]) { b } else { a });
            extremes.extend(pick.filter(|p| !extremes.contains(p)));
        }
    }
    let without = |v: Vec3| Aabb::from_points(points().filter(|p| *p != v)).size().max_element();
    let Some((v, rest)) = extremes.into_iter().map(|v| (v, without(v))).min_by(|a, b| a.1.total_cmp(&b.1)) else {
        return;
    };
    if rest > 0.0 && rest * 100.0 < extent {
        let n =
            |x: f32| if x == 0.0 || (1e-3..1e4).contains(&x.abs()) { format!("{x:.3}") } else { format!("{x:.2e}") };
        eprintln!(
            "warning: {path}: one vertex, at ({}, {}, {}), sets the model's size: {} across with it, {} without; scaled to the {STAGE_SIZE} m stage with it, the rest shrinks to {} m (fix or remove that vertex, or give --raw)",
            n(v.x), n(v.y), n(v.z), n(extent), n(rest), n(rest * STAGE_SIZE / extent)
        );
    }
}

fn check_extent(path: &str, b: &Aabb) -> Result<(), SceneError> {
    let extent = b.size().max_element();
    let magnitude = b.min.abs().max(b.max.abs()).max_element();
    if !extent.is_finite() {
        return Err(SceneError::Degenerate(path.into(), "its coordinates span more than float32 can hold".into()));
    }
    if extent == 0.0 {
        return Err(SceneError::Degenerate(
            path.into(),
            format!("all of its vertices lie at one point ({:e}, {:e}, {:e})", b.min.x, b.min.y, b.min.z),
        ));
    }
    if extent < 1e-5 * magnitude {
        return Err(SceneError::Degenerate(
            path.into(),
            format!("it is {extent:e} across but {magnitude:e} from its origin: float32 cannot hold its shape there"),
        ));
    }
    Ok(())
}

/// What the importer did with a file, for `report.scene.import`.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct ImportReport {
    /// Polygons with more than three corners and what triangulating them repaired.
    pub polygons: PolygonRepairs,
    /// Where the normals came from: "file" (its `vn`), "computed" or "mixed".
    pub normals: &'static str,
    /// Triangle corners that kept the file's normal, and those whose normal was computed.
    pub file_corners: usize,
    pub computed_corners: usize,
    /// OBJ smoothing groups (`s 1`, `s off`): used, absent, or ignored.
    pub smoothing_groups: &'static str,
    /// Computed normals are shared only between faces meeting at less than this angle.
    pub crease_deg: f32,
    /// Material colours (Kd) outside 0..1, clamped.
    pub clamped_colours: usize,
    /// `l` polylines and `p` points: no surface to draw or to cast a shadow, so skipped.
    pub skipped_lines: usize,
    pub skipped_points: usize,
}

/// What [`normalize`] changed on the way in.
#[derive(Default)]
struct Read {
    lines: usize,
    points: usize,
}

/// The file as tobj can read it (issue 28, items 13 and 14; issue 42, M5): decoded by
/// [`super::text::decode`] (any line ending, a UTF-8 BOM dropped, UTF-16 and Latin-1 read),
/// and `l` and `p` statements blanked (counted: they have no area, and tobj's ignore flags
/// still drew polylines as polygons). Blank lines keep every line number of the file.
fn normalize(text: &str) -> (Vec<u8>, Read) {
    let mut read = Read::default();
    let mut out = String::with_capacity(text.len());
    for line in text.split_inclusive('\n') {
        match line.split_whitespace().next() {
            Some("l") => read.lines += 1,
            Some("p") => read.points += 1,
            _ => {
                out.push_str(line);
                continue;
            }
        }
        out.push('\n');
    }
    (out.into_bytes(), read)
}

/// The .obj file's size limit: 1 GiB of text is some 20 million triangles, more than the
/// stage is for, and a device or a sparse file must not be read whole.
const OBJ_LIMIT: u64 = 1 << 30;

/// The file's bytes, if it is a regular file of at most [`OBJ_LIMIT`] bytes (a named pipe
/// would block forever, `/dev/zero` never end), the sentence saying why not otherwise.
fn read_obj(p: &Path) -> Result<Vec<u8>, String> {
    use std::io::Read;
    let meta = std::fs::metadata(p).map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            "no such file".to_string()
        } else {
            e.to_string()
        }
    })?;
    if !meta.is_file() {
        return Err("it is not a regular file (a folder, a pipe or a device); give an .obj file".into());
    }
    if meta.len() > OBJ_LIMIT {
        return Err(format!("it is {} MiB, more than the 1024 MiB an .obj may be here", meta.len() >> 20));
    }
    let mut bytes = Vec::new();
    std::fs::File::open(p).and_then(|f| f.take(OBJ_LIMIT + 1).read_to_end(&mut bytes)).map_err(|e| e.to_string())?;
    if bytes.len() as u64 > OBJ_LIMIT {
        return Err("it grew past the 1024 MiB an .obj may be here while it was read".into());
    }
    Ok(bytes)
}

/// One face as the file wrote it: its smoothing group (0 = `s off`) and whether every corner
/// names a normal (`v/vt/vn` or `v//vn`).
#[derive(Clone, Copy, Debug)]
struct FaceInfo {
    group: u32,
    has_normals: bool,
}

/// tobj keeps neither smoothing groups nor which faces had normals, so one pass over the
/// lines records both, face by face in file order (the order tobj emits faces in). tobj reads
/// `l` lines into the same face list, and drops those with fewer than three corners.
fn prescan(bytes: &[u8]) -> (Vec<FaceInfo>, bool) {
    let mut faces = Vec::new();
    let mut group = 0;
    let mut any_group = false;
    for line in bytes.split(|&b| b == b'\n') {
        let line = String::from_utf8_lossy(line);
        let mut words = line.split_whitespace();
        match words.next() {
            Some("s") => {
                any_group = true;
                group = match words.next() {
                    Some("off") | None => 0,
                    Some(g) => g.parse().unwrap_or(1),
                }
            }
            Some("f") => {
                let corners: Vec<&str> = words.collect();
                if corners.len() >= 3 {
                    let has_normals = corners.iter().all(|c| c.split('/').nth(2).is_some_and(|n| !n.is_empty()));
                    faces.push(FaceInfo { group, has_normals });
                }
            }
            _ => {}
        }
    }
    (faces, any_group)
}

fn face_count(mesh: &tobj::Mesh) -> usize {
    if mesh.face_arities.is_empty() {
        mesh.indices.len() / 3
    } else {
        mesh.face_arities.len()
    }
}

/// One tobj model as a triangle mesh: each polygon triangulated in its plane; each corner
/// with the file's normal where the face has one, else a normal averaged (by corner angle) over the
/// faces at that position that share its smoothing group and meet it under the crease angle
/// (in a file with `s` statements, `s off` faces are flat).
fn build_mesh(
    name: String,
    albedo: Vec3,
    mesh: &tobj::Mesh,
    info: Option<&[FaceInfo]>,
    uses_groups: bool,
    crease_deg: f32,
    import: &mut ImportReport,
) -> Mesh {
    let positions: Vec<Vec3> = mesh.positions.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
    let file_normals: Vec<Vec3> = mesh.normals.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
    let has_file_normals = !file_normals.is_empty() && mesh.normal_indices.len() == mesh.indices.len();

    // The faces: their corners (indices into the mesh's corner list, repeats dropped) with
    // the Newell normal (length = twice the area).
    let mut faces: Vec<(Vec<usize>, Vec3)> = Vec::new();
    let mut start = 0;
    for f in 0..face_count(mesh) {
        let arity = mesh.face_arities.get(f).map_or(3, |&a| a as usize);
        let all: Vec<Vec3> = mesh.indices[start..start + arity].iter().map(|&i| positions[i as usize]).collect();
        // Triangles stay as written (a degenerate one is named below); polygons lose their
        // repeated corners.
        let kept: Vec<usize> = if arity > 3 {
            clean_outline(&all, &mut import.polygons).into_iter().map(|k| start + k).collect()
        } else {
            (start..start + arity).collect()
        };
        let corners: Vec<Vec3> = kept.iter().map(|&c| positions[mesh.indices[c] as usize]).collect();
        faces.push((kept, newell_normal(&corners)));
        start += arity;
    }
    let group = |f: usize| info.map_or(0, |i| i[f].group);
    let face_has_normals = |f: usize| has_file_normals && info.is_none_or(|i| i[f].has_normals);

    // Faces around each position, welded by value (exporters often repeat a position per
    // face), each weighted by its corner's angle there: angle weights (Thürmer and Wüthrich)
    // do not depend on how a face happens to be split, area weights do.
    let weld = |p: Vec3| p.to_array().map(f32::to_bits);
    let mut around: HashMap<[u32; 3], Vec<(usize, f32)>> = HashMap::new();
    for (f, (kept, _)) in faces.iter().enumerate() {
        let corners: Vec<u32> = kept.iter().map(|&c| mesh.indices[c]).collect();
        for k in 0..corners.len() {
            let at = |j: usize| positions[corners[j % corners.len()] as usize];
            let (prev, here, next) = (at(k + corners.len() - 1), at(k), at(k + 1));
            let angle = (prev - here).angle_between(next - here);
            around.entry(weld(here)).or_default().push((f, if angle.is_finite() { angle } else { 0.0 }));
        }
    }
    let cos_crease = crease_deg.to_radians().cos();
    let unit = |f: usize| faces[f].1.normalize_or_zero();
    let smooth_normal = |f: usize, p: Vec3| -> Vec3 {
        let n = unit(f);
        let shares = |g: usize| {
            g == f || ((!uses_groups || (group(f) != 0 && group(f) == group(g))) && unit(g).dot(n) >= cos_crease)
        };
        let faces_here = &around[&weld(p)];
        let sum: Vec3 = faces_here.iter().filter(|(g, _)| shares(*g)).map(|&(g, w)| unit(g) * w).sum();
        sum.try_normalize()
            .or_else(|| n.try_normalize())
            .or_else(|| faces_here.iter().map(|&(g, _)| faces[g].1).sum::<Vec3>().try_normalize())
            .unwrap_or(Vec3::Y)
    };

    // Triangles, with corners deduplicated by (position, normal).
    let mut out = Mesh { name, positions: Vec::new(), normals: Vec::new(), indices: Vec::new(), albedo };
    let mut vertex_of: HashMap<(u32, [u32; 3]), u32> = HashMap::new();
    for (f, (kept, _)) in faces.iter().enumerate() {
        let corner_positions: Vec<Vec3> = kept.iter().map(|&c| positions[mesh.indices[c] as usize]).collect();
        for tri in triangulate(&corner_positions, &mut import.polygons) {
            for k in tri {
                let corner = kept[k];
                let pi = mesh.indices[corner];
                let p = positions[pi as usize];
                let from_file = face_has_normals(f)
                    .then(|| file_normals.get(mesh.normal_indices[corner] as usize))
                    .flatten()
                    .and_then(|n| n.try_normalize());
                let normal = match from_file {
                    Some(n) => {
                        import.file_corners += 1;
                        n
                    }
                    None => {
                        import.computed_corners += 1;
                        smooth_normal(f, p)
                    }
                };
                let index = *vertex_of.entry((pi, weld(normal))).or_insert_with(|| {
                    out.positions.push(p);
                    out.normals.push(normal);
                    out.positions.len() as u32 - 1
                });
                out.indices.push(index);
            }
        }
    }
    out
}
