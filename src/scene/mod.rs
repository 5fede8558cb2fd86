//! Scenes on the CPU: triangle meshes in world space, their bounds (the box of P7 and D4),
//! the default camera and lights, and the two procedural stages plus OBJ import.
//! One scene goes to the GPU as one interleaved vertex buffer (position, normal, albedo),
//! drawn with one call by every pass.

mod mtl;
mod obj;
pub mod polygons;
mod shapes;
pub mod stages;
mod text;

use glam::{Mat4, Vec3};

use crate::gl::{Gl, MeshBuffers};

pub use obj::ImportReport;
pub use shapes::MeshBuilder;
pub use stages::Lcg32;

/// One object: an indexed triangle list in world space with per-vertex normals.
#[derive(Clone, Debug)]
pub struct Mesh {
    pub name: String,
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub indices: Vec<u32>,
    pub albedo: Vec3,
}

impl Mesh {
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(self.positions.iter().copied())
    }
    pub fn triangles(&self) -> impl Iterator<Item = [Vec3; 3]> + '_ {
        self.indices
            .chunks_exact(3)
            .map(|t| [self.positions[t[0] as usize], self.positions[t[1] as usize], self.positions[t[2] as usize]])
    }
}

/// Axis-aligned bounds.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    pub const EMPTY: Aabb = Aabb { min: Vec3::splat(f32::INFINITY), max: Vec3::splat(f32::NEG_INFINITY) };

    pub fn from_points(points: impl IntoIterator<Item = Vec3>) -> Aabb {
        points.into_iter().fold(Aabb::EMPTY, |b, p| Aabb { min: b.min.min(p), max: b.max.max(p) })
    }
    pub fn union(&self, o: &Aabb) -> Aabb {
        Aabb { min: self.min.min(o.min), max: self.max.max(o.max) }
    }
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }
    pub fn size(&self) -> Vec3 {
        self.max - self.min
    }
    /// The 8 corners (P7: the maximum over the scene can be taken over these instead of
    /// over every vertex).
    pub fn corners(&self) -> [Vec3; 8] {
        let (a, b) = (self.min, self.max);
        [
            Vec3::new(a.x, a.y, a.z),
            Vec3::new(b.x, a.y, a.z),
            Vec3::new(a.x, b.y, a.z),
            Vec3::new(b.x, b.y, a.z),
            Vec3::new(a.x, a.y, b.z),
            Vec3::new(b.x, a.y, b.z),
            Vec3::new(a.x, b.y, b.z),
            Vec3::new(b.x, b.y, b.z),
        ]
    }
    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }
}

/// The main camera: a right-handed look-at with a GL perspective projection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    pub fov_y_deg: f32,
    pub near: f32,
    pub far: f32,
}

impl Camera {
    /// A camera at `eye` looking at `target`, the world's Y up, its near plane 0.1 m away.
    pub fn looking_at(eye: Vec3, target: Vec3, fov_y_deg: f32, far: f32) -> Camera {
        Camera { eye, target, up: Vec3::Y, fov_y_deg, near: 0.1, far }
    }
    pub fn view(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.eye, self.target, self.up)
    }
    pub fn projection(&self, aspect: f32) -> Mat4 {
        glam::camera::rh::proj::opengl::perspective(self.fov_y_deg.to_radians(), aspect, self.near, self.far)
    }
    /// Picks near/far that hold the whole of `bounds` in front of the eye.
    pub fn fit_depth_range(&mut self, bounds: &Aabb) {
        let far = bounds.corners().iter().map(|c| c.distance(self.eye)).fold(0.0, f32::max) * 1.05;
        self.far = far.max(1.0);
        self.near = (self.far / 500.0).clamp(0.02, 0.1);
    }
}

/// The camera of one frame and its matrices.
#[derive(Clone, Copy, Debug)]
pub struct View {
    pub camera: Camera,
    pub width: i32,
    pub height: i32,
    pub view: Mat4,
    pub projection: Mat4,
}

impl View {
    pub fn new(camera: Camera, width: i32, height: i32) -> View {
        View { camera, width, height, view: camera.view(), projection: camera.projection(width as f32 / height as f32) }
    }
    pub fn view_projection(&self) -> Mat4 {
        self.projection * self.view
    }
    pub fn eye(&self) -> Vec3 {
        self.camera.eye
    }

    /// The view depth (distance along the view axis) of a window depth in 0..1: perspective
    /// depth depends on view depth alone, so the centre pixel's ray gives it.
    pub fn view_depth(&self, window_depth: f32) -> f32 {
        let p = self.view_projection().inverse().project_point3(Vec3::new(0.0, 0.0, window_depth * 2.0 - 1.0));
        (p - self.camera.eye).dot((self.camera.target - self.camera.eye).normalize())
    }

    /// A close-up from the same eye onto `target`, with a field of view `zoom` times narrower.
    pub fn looking_at(&self, target: Vec3, zoom: f32) -> View {
        View::new(Camera { target, fov_y_deg: self.camera.fov_y_deg / zoom, ..self.camera }, self.width, self.height)
    }
}

/// The uniform scale and translation applied to a loaded model (world = scale·file + translation).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct SceneTransform {
    pub scale: f64,
    pub translation: Vec3,
}

impl SceneTransform {
    pub const IDENTITY: SceneTransform = SceneTransform { scale: 1.0, translation: Vec3::ZERO };
}

/// A scene with its defaults. `point_light` and `light_dir` are the defaults for the two
/// light kinds; `light_dir` is the direction light travels (from the light into the scene).
#[derive(Clone, Debug)]
pub struct Scene {
    pub name: String,
    pub meshes: Vec<Mesh>,
    pub bounds: Aabb,
    pub camera: Camera,
    pub point_light: Vec3,
    pub light_dir: Vec3,
    pub transform: SceneTransform,
    /// For a loaded model: what the importer repaired and where its normals came from.
    pub import: Option<ImportReport>,
    /// Where the camera's near and far came from.
    pub camera_range: CameraRange,
}

/// Where the camera's near and far planes come from (report.json's `camera.range`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CameraRange {
    /// Fitted each frame to the triangles the camera sees (projection::camera::fit).
    Visible,
    /// From the scene's bounds ([`Camera::fit_depth_range`]), where the camera sees nothing.
    SceneBounds,
    /// As given (--camera-near, --camera-far).
    Pinned,
}

/// How to read `--scene PATH.obj`.
#[derive(Clone, Copy, Debug)]
pub struct LoadOptions {
    /// Leave out the added ground plane.
    pub no_ground: bool,
    /// Keep the file's own coordinates (no scaling, no ground).
    pub raw: bool,
    /// Where the file has no normals: faces meeting at more than this angle (degrees) keep a
    /// hard edge between them; 180 smooths everything, 0 gives flat faces.
    pub crease_deg: f32,
}

impl LoadOptions {
    /// The crease angle when none is given: a box's 90° edges stay hard, a sphere of 16 or more
    /// segments (22.5° steps) stays smooth.
    pub const DEFAULT_CREASE_DEG: f32 = 40.0;
}

impl Default for LoadOptions {
    fn default() -> LoadOptions {
        LoadOptions { no_ground: false, raw: false, crease_deg: Self::DEFAULT_CREASE_DEG }
    }
}

/// A scene that cannot be loaded; one sentence each.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("cannot read {0}: {1}")]
    Io(String, String),
    #[error("{0} is not a valid OBJ file: {1}")]
    Parse(String, String),
    #[error("{0} is not a valid material library (.mtl): {1}")]
    Material(String, String),
    #[error("{0} has no triangles to draw")]
    Empty(String),
    #[error("{0} has a vertex with a non-finite coordinate ({1})")]
    NonFinite(String, String),
    #[error("{0} cannot be drawn: {1}")]
    Degenerate(String, String),
    #[error("{0} has a face that refers to vertex {1}, but the file has only {2} vertices")]
    IndexOutOfRange(String, usize, usize),
    #[error("unknown scene '{0}': use default, large, gaps, sphere, peer-directional, peer-point, peer-cascades or a path to an .obj file")]
    Unknown(String),
}

impl Scene {
    /// `default`, `large`, `gaps`, `sphere`, `peer-directional`, `peer-point`, `peer-cascades` or a path to an OBJ file.
    pub fn load(spec: &str, options: LoadOptions) -> Result<Scene, SceneError> {
        match spec {
            "default" => Ok(stages::default_stage()),
            "large" => Ok(stages::large_town()),
            "gaps" => Ok(stages::gaps()),
            "sphere" => Ok(stages::sphere_over_plane()),
            "peer-directional" => Ok(stages::peer_directional()),
            "peer-point" => Ok(stages::peer_point()),
            "peer-cascades" => Ok(stages::peer_cascades()),
            p if p.to_ascii_lowercase().ends_with(".obj") => obj::load(p, options),
            other => Err(SceneError::Unknown(other.to_string())),
        }
    }

    /// Builds a scene from meshes and fills in bounds and the camera's depth range.
    pub fn new(name: &str, meshes: Vec<Mesh>, mut camera: Camera, point_light: Vec3, light_dir: Vec3) -> Scene {
        let bounds = meshes.iter().fold(Aabb::EMPTY, |b, m| b.union(&m.bounds()));
        camera.fit_depth_range(&bounds);
        Scene {
            name: name.to_string(),
            meshes,
            bounds,
            camera,
            point_light,
            light_dir: light_dir.normalize(),
            transform: SceneTransform::IDENTITY,
            import: None,
            camera_range: CameraRange::Visible,
        }
    }

    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(Mesh::triangle_count).sum()
    }

    pub fn vertices(&self) -> impl Iterator<Item = Vec3> + '_ {
        self.meshes.iter().flat_map(|m| m.positions.iter().copied())
    }

    pub fn triangles(&self) -> impl Iterator<Item = [Vec3; 3]> + '_ {
        self.meshes.iter().flat_map(|m| m.triangles())
    }

    /// One interleaved buffer for the whole scene: position, normal, albedo (9 floats).
    pub fn upload(&self, gl: &Gl) -> MeshBuffers {
        let mut vertices = Vec::new();
        let mut indices = Vec::new();
        let mut ranges = Vec::new();
        for m in &self.meshes {
            let base = (vertices.len() / 9) as u32;
            ranges.push((indices.len() as i32, m.indices.len() as i32));
            for (p, n) in m.positions.iter().zip(&m.normals) {
                vertices.extend_from_slice(&[p.x, p.y, p.z, n.x, n.y, n.z, m.albedo.x, m.albedo.y, m.albedo.z]);
            }
            indices.extend(m.indices.iter().map(|i| i + base));
        }
        let mut mesh = MeshBuffers::new(gl, &vertices, &indices, &[3, 3, 3]);
        mesh.ranges = ranges;
        mesh
    }
}

/// The light a technique shadows. Directions are the way light travels (into the scene).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    Point { position: Vec3 },
    Directional { direction: Vec3 },
}

impl Light {
    /// The unit vector from `p` towards the light.
    pub fn to_light(&self, p: Vec3) -> Vec3 {
        match self {
            Light::Point { position } => (*position - p).normalize_or_zero(),
            Light::Directional { direction } => -direction.normalize_or_zero(),
        }
    }

    pub fn to_json(&self) -> serde_json::Value {
        match self {
            Light::Point { position } => serde_json::json!({"kind": "point", "position": position.to_array()}),
            Light::Directional { direction } => {
                serde_json::json!({"kind": "directional", "direction": direction.to_array()})
            }
        }
    }
}

/// A fixed, deterministic camera path over the frames (`--path`), for the shimmer of F1/F2.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CameraPath {
    /// The camera stays where it is.
    None,
    /// The eye circles the target about the vertical axis, 0.5° per frame.
    Orbit,
    /// The eye moves straight towards the target, 0.5% of the starting distance per frame.
    Dolly,
}

impl CameraPath {
    pub const ORBIT_DEG_PER_FRAME: f32 = 0.5;
    pub const DOLLY_PER_FRAME: f32 = 0.005;

    /// The camera at frame `i` (frame 0 is `start`).
    pub fn at(&self, start: &Camera, i: u32) -> Camera {
        let offset = start.eye - start.target;
        let eye = match self {
            CameraPath::None => start.eye,
            CameraPath::Orbit => {
                start.target + glam::Quat::from_rotation_y((Self::ORBIT_DEG_PER_FRAME * i as f32).to_radians()) * offset
            }
            CameraPath::Dolly => start.target + offset * (1.0 - Self::DOLLY_PER_FRAME * i as f32).max(0.05),
        };
        Camera { eye, ..*start }
    }
}
