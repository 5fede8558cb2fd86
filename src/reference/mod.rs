//! The ground truth every technique is measured against: CPU rays through one BVH over the
//! scene's triangles (`obvhs`, built once per scene), cast in parallel with `rayon`.
//!
//! - Receivers are the main camera's own pixels: its depth buffer read back and unprojected
//!   to world positions, with the normals of the same pass ([`Receivers::from_depth`]), so a
//!   technique is judged on exactly the pixels it shaded.
//! - Hard shadows: one ray per pixel towards the point light, or against the directional
//!   light's direction ([`visibility`] with [`LightModel::Hard`]).
//! - Soft shadows (`--reference-soft R`), the reference for the filtered techniques: an area
//!   light, stratified rays: a disk of radius R (scene units) facing the receiver for a point
//!   light, a cone of angular radius R degrees for a directional one.
//! - Ambient occlusion: cosine-weighted hemisphere rays limited to a radius, the fraction that
//!   escapes (XeGTAO's ground-truth method, [`ambient_occlusion`]); cached on disk.
//! - AO baking ([`bake`]): the same rays from every texel of a per-mesh atlas.
//!
//! Every ray starts a little off its surface, along the normal, by [`ray_offset`]: enough to
//! clear the error of a position unprojected from a 32-bit float depth buffer.

pub mod bake;
pub mod metrics;

use std::hash::{Hash, Hasher};
use std::path::PathBuf;
use std::time::Duration;

use glam::{Mat4, Vec2, Vec3, Vec3A, Vec4};
use obvhs::bvh2::builder::build_bvh2_from_tris;
use obvhs::bvh2::Bvh2;
use obvhs::ray::Ray;
use obvhs::triangle::Triangle;
use obvhs::BvhBuildParams;
use rayon::prelude::*;

use crate::scene::{Light, Scene};

pub use metrics::{compare_visibility, AoMetrics, VisibilityMetrics};

/// A BVH over every triangle of a scene.
pub struct Tracer {
    bvh: Bvh2,
    triangles: Vec<Triangle>,
    /// The scene's bounding-box diagonal, the scale of the ray offset.
    pub scale: f32,
}

impl Tracer {
    pub fn new(scene: &Scene) -> Tracer {
        let triangles: Vec<Triangle> = scene
            .triangles()
            .map(|[a, b, c]| Triangle { v0: Vec3A::from(a), v1: Vec3A::from(b), v2: Vec3A::from(c) })
            .collect();
        let bvh = build_bvh2_from_tris(&triangles, BvhBuildParams::medium_build(), &mut Duration::default());
        Tracer { bvh, triangles, scale: scene.bounds.size().length().max(1e-3) }
    }

    /// Whether anything lies on the segment from `origin` along `dir` (unit) up to `t_max`.
    pub fn occluded(&self, origin: Vec3, dir: Vec3, t_max: f32) -> bool {
        let ray = Ray::new(origin.into(), dir.into(), 0.0, t_max);
        !self
            .bvh
            .ray_traverse_miss(ray, |ray, id| self.triangles[self.bvh.primitive_indices[id] as usize].intersect(ray))
    }
}

/// The pixels a main pass shaded: world position and normal, `None` where it drew nothing.
pub struct Receivers {
    pub width: usize,
    pub height: usize,
    pub points: Vec<Option<(Vec3, Vec3)>>,
    /// Distance from the camera and the camera's near plane, for the ray offset.
    distances: Vec<f32>,
    near: f32,
}

impl Receivers {
    /// Every `step`-th pixel of these, the others as if nothing was drawn there: a sparse
    /// sample for a quick trace (the lost-shadow check).
    pub fn every(&self, step: usize) -> Receivers {
        let step = step.max(1);
        let points = self.points.iter().enumerate().map(|(i, p)| if i % step == 0 { *p } else { None }).collect();
        Receivers { width: self.width, height: self.height, points, distances: self.distances.clone(), near: self.near }
    }

    /// Feeds everything a trace from these receivers depends on to `hasher`: the pixels'
    /// points, normals and camera distances, the grid and the near plane.
    pub fn fingerprint(&self, hasher: &mut impl std::hash::Hasher) {
        hasher.write_usize(self.width);
        hasher.write_usize(self.height);
        hasher.write_u32(self.near.to_bits());
        for (p, d) in self.points.iter().zip(&self.distances) {
            match p {
                Some((p, n)) => [p.x, p.y, p.z, n.x, n.y, n.z, *d].iter().for_each(|v| hasher.write_u32(v.to_bits())),
                None => hasher.write_u8(0),
            }
        }
    }

    /// Unprojects a depth buffer (window depth, top row first) through the inverse of the
    /// camera's view-projection; `normals` from the same pass.
    pub fn from_depth(
        depth: &[f32],
        normals: &[Vec3],
        width: usize,
        height: usize,
        view_projection: Mat4,
        eye: Vec3,
        near: f32,
    ) -> Receivers {
        let inverse = view_projection.inverse();
        let mut distances = vec![0.0; depth.len()];
        let points = (0..depth.len())
            .map(|i| {
                let d = depth[i];
                if d >= 1.0 || normals[i] == Vec3::ZERO {
                    return None;
                }
                let (x, y) = (i % width, i / width);
                // Pixel centre to NDC; row 0 of the readback is the top of the image.
                let ndc = Vec4::new(
                    2.0 * (x as f32 + 0.5) / width as f32 - 1.0,
                    1.0 - 2.0 * (y as f32 + 0.5) / height as f32,
                    2.0 * d - 1.0,
                    1.0,
                );
                let p = inverse * ndc;
                let p = p.truncate() / p.w;
                distances[i] = p.distance(eye);
                Some((p, normals[i].normalize_or_zero()))
            })
            .collect();
        Receivers { width, height, points, distances, near }
    }

    /// Receivers given directly (tests, analytic scenes): rays start 1e-4 of the scene's
    /// size off the surface.
    pub fn from_points(points: Vec<Option<(Vec3, Vec3)>>, width: usize, height: usize) -> Receivers {
        let n = points.len();
        Receivers { width, height, points, distances: vec![0.0; n], near: 1.0 }
    }

    pub fn mask(&self) -> Vec<bool> {
        self.points.iter().map(Option::is_some).collect()
    }
}

/// How far along its normal a ray from receiver `i` starts: 1e-4 of the scene's size, plus
/// four steps of the float depth buffer at that distance (a window-depth step of 2^-24
/// moves the unprojected point by about 2^-24 · z² / near).
pub fn ray_offset(tracer: &Tracer, receivers: &Receivers, i: usize) -> f32 {
    let z = receivers.distances[i];
    1e-4 * tracer.scale + 4.0 * (z * z / receivers.near.max(1e-6)) / (1u32 << 24) as f32
}

/// Which light the reference sees.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "lowercase", tag = "kind")]
pub enum LightModel {
    /// One ray per pixel: the hard shadow every shadow map approximates.
    Hard,
    /// An area light of radius `radius` (scene units for a point light, degrees for a
    /// directional one), `samples` stratified rays per pixel (rounded up to a square).
    Soft { radius: f32, samples: u32 },
}

/// Stratified points in the unit square: a k×k grid, each jittered by a hash of the pixel so
/// neighbouring pixels do not band.
pub(crate) fn stratified(k: u32, pixel: usize, sample: u32) -> Vec2 {
    let (i, j) = (sample % k, sample / k);
    let h = hash(pixel as u32 * 7919 + sample);
    let jitter = Vec2::new((h & 0xffff) as f32 / 65536.0, (h >> 16) as f32 / 65536.0);
    (Vec2::new(i as f32, j as f32) + jitter) / k as f32
}

pub(crate) fn hash(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846ca68b);
    x ^ (x >> 16)
}

/// Shirley–Chiu concentric map from the unit square to the unit disk (area-preserving).
pub(crate) fn concentric_disk(u: Vec2) -> Vec2 {
    let p = 2.0 * u - Vec2::ONE;
    if p == Vec2::ZERO {
        return p;
    }
    let (r, phi) = if p.x.abs() > p.y.abs() {
        (p.x, std::f32::consts::FRAC_PI_4 * (p.y / p.x))
    } else {
        (p.y, std::f32::consts::FRAC_PI_2 - std::f32::consts::FRAC_PI_4 * (p.x / p.y))
    };
    Vec2::new(phi.cos(), phi.sin()) * r
}

/// Two unit vectors perpendicular to `n` and each other.
pub(crate) fn basis(n: Vec3) -> (Vec3, Vec3) {
    let t = if n.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    let u = n.cross(t).normalize();
    (u, n.cross(u))
}

/// Runs `per_pixel` over every receiver in parallel, a row at a time, with a progress bar
/// named `what`; background pixels get `background`.
fn per_receiver(
    receivers: &Receivers,
    what: &str,
    background: f32,
    per_pixel: impl Fn(usize, Vec3, Vec3) -> f32 + Sync,
) -> Vec<f32> {
    let bar = crate::report::progress(receivers.height as u64, what, "{msg} [{bar:40}] {pos}/{len} rows {elapsed}");
    let mut out = vec![background; receivers.points.len()];
    out.par_chunks_mut(receivers.width).enumerate().for_each(|(y, row)| {
        for (x, v) in row.iter_mut().enumerate() {
            let i = y * receivers.width + x;
            if let Some((p, n)) = receivers.points[i] {
                *v = per_pixel(i, p, n);
            }
        }
        bar.inc(1);
    });
    bar.finish_and_clear();
    out
}

/// Ground-truth visibility of `light` per receiver (1 = lit, background counts as lit).
pub fn visibility(tracer: &Tracer, receivers: &Receivers, light: Light, model: LightModel) -> Vec<f32> {
    let far = tracer.scale * 4.0;
    per_receiver(receivers, "reference visibility", 1.0, |i, p, n| {
        let origin = p + n * ray_offset(tracer, receivers, i);
        // (direction, distance) of a ray towards a point `target` on the light.
        let towards = |target: Vec3| {
            let d = target - origin;
            let len = d.length();
            (d / len, len)
        };
        match model {
            LightModel::Hard => {
                let (dir, t) = match light {
                    Light::Point { position } => towards(position),
                    Light::Directional { direction } => (-direction.normalize(), far),
                };
                if tracer.occluded(origin, dir, t) {
                    0.0
                } else {
                    1.0
                }
            }
            LightModel::Soft { radius, samples } => {
                let k = (samples as f32).sqrt().ceil().max(1.0) as u32;
                let mut lit = 0;
                for s in 0..k * k {
                    let disk = concentric_disk(stratified(k, i, s));
                    let (dir, t) = match light {
                        Light::Point { position } => {
                            let axis = (position - origin).normalize();
                            let (u, v) = basis(axis);
                            towards(position + (u * disk.x + v * disk.y) * radius)
                        }
                        Light::Directional { direction } => {
                            let axis = -direction.normalize();
                            let (u, v) = basis(axis);
                            let spread = radius.to_radians().tan();
                            ((axis + (u * disk.x + v * disk.y) * spread).normalize(), far)
                        }
                    };
                    if !tracer.occluded(origin, dir, t) {
                        lit += 1;
                    }
                }
                lit as f32 / (k * k) as f32
            }
        }
    })
}

/// Ground-truth ambient occlusion per receiver: the fraction of `samples` cosine-weighted
/// hemisphere rays (stratified, rounded up to a square) that travel `radius` without a hit.
/// 1 = open, background = 1. With a `cache` key, results are kept under the system's
/// temporary directory, keyed by scene, view and parameters, and a second run reads them.
pub fn ambient_occlusion(
    tracer: &Tracer,
    receivers: &Receivers,
    radius: f32,
    samples: u32,
    cache: Option<&CacheKey>,
) -> Vec<f32> {
    let path = cache.map(|key| key.path("ao", &(radius.to_bits(), samples)));
    if let Some(cached) = path.as_deref().and_then(|p| read_cache(p, receivers.points.len())) {
        return cached;
    }
    let k = (samples as f32).sqrt().ceil().max(1.0) as u32;
    let ao = per_receiver(receivers, "reference AO", 1.0, |i, p, n| {
        let origin = p + n * ray_offset(tracer, receivers, i);
        let (u, v) = basis(n);
        let mut open = 0;
        for s in 0..k * k {
            // Malley's method: a uniform disk point lifted to the hemisphere is cosine-weighted.
            let d = concentric_disk(stratified(k, i, s));
            let h = (1.0 - d.length_squared()).max(0.0).sqrt();
            let dir = (u * d.x + v * d.y + n * h).normalize();
            if !tracer.occluded(origin, dir, radius) {
                open += 1;
            }
        }
        open as f32 / (k * k) as f32
    });
    if let Some(path) = &path {
        write_cache(path, &ao);
    }
    ao
}

/// What a cached reference depends on: the crate's version (a changed tracer must not read
/// old results), every vertex and index of the scene, the view and the image size.
pub struct CacheKey {
    hash: u64,
}

/// Environment variable naming the folder for cached references and bakes (default: the
/// system's temp folder, `shadowlab-cache`).
pub const CACHE_DIR_ENV: &str = "SHADOWLAB_CACHE_DIR";

impl CacheKey {
    pub fn new(scene: &Scene, view_projection: Mat4, width: usize, height: usize) -> CacheKey {
        let mut h = std::collections::hash_map::DefaultHasher::new();
        (env!("CARGO_PKG_VERSION"), &scene.name, width, height, geometry_hash(scene.meshes.iter())).hash(&mut h);
        view_projection.to_cols_array().map(f32::to_bits).hash(&mut h);
        CacheKey { hash: h.finish() }
    }

    fn path(&self, kind: &str, params: &impl Hash) -> PathBuf {
        let mut h = std::collections::hash_map::DefaultHasher::new();
        (self.hash, kind, params).hash(&mut h);
        cache_dir().join(format!("{kind}-{:016x}.f32", h.finish()))
    }
}

/// Every name, vertex (position and normal) and index of `meshes`.
pub(crate) fn geometry_hash<'a>(meshes: impl Iterator<Item = &'a crate::scene::Mesh>) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    for m in meshes {
        (&m.name, &m.indices).hash(&mut h);
        m.positions.iter().chain(&m.normals).for_each(|p| p.to_array().map(f32::to_bits).hash(&mut h));
    }
    h.finish()
}

/// The cache folder: `SHADOWLAB_CACHE_DIR` when set and not empty (an empty value means
/// unset, not the current folder), else `shadowlab-cache` in the system's temp folder.
pub(crate) fn cache_dir() -> PathBuf {
    std::env::var_os(CACHE_DIR_ENV)
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("shadowlab-cache"))
}

/// A cache file: this magic, the key (the hash in the file's name), the number of values and
/// a checksum of them, then the values (little-endian f32).
const CACHE_MAGIC: &[u8; 8] = b"SLCACHE1";
const CACHE_HEADER: usize = 8 + 8 + 8 + 8;

/// The key a cache file's header must carry: a hash of its file name (which is itself the
/// hash of what was computed).
fn cache_file_key(path: &std::path::Path) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    path.file_name().map(|n| n.to_string_lossy().into_owned()).hash(&mut h);
    h.finish()
}

fn checksum(payload: &[u8]) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    payload.hash(&mut h);
    h.finish()
}

/// A cached array of `len` fractions (visibility, AO), or None when the file is missing, not
/// a regular file (a pipe would block, a link to a device never end), of another size, or
/// when its header's key, count or checksum do not match, or it holds anything but numbers
/// in 0..1: a forged, poisoned or corrupt cache is recomputed, never trusted. The size is
/// checked before anything is read.
pub(crate) fn read_cache(path: &std::path::Path, len: usize) -> Option<Vec<f32>> {
    use std::io::Read;
    let meta = std::fs::metadata(path).ok()?;
    let size = CACHE_HEADER + len * 4;
    let ignore = |why: &str| {
        eprintln!("warning: ignoring the cache file {}: {why}; recomputing", path.display());
        None
    };
    if !meta.is_file() {
        return ignore("it is not a regular file");
    }
    if meta.len() != size as u64 {
        return ignore("it has the wrong size");
    }
    let mut bytes = Vec::with_capacity(size);
    std::fs::File::open(path).and_then(|f| f.take(size as u64).read_to_end(&mut bytes)).ok()?;
    let word = |i: usize| u64::from_le_bytes(bytes[8 + 8 * i..16 + 8 * i].try_into().unwrap_or_default());
    if bytes.len() != size || &bytes[..8] != CACHE_MAGIC {
        return ignore("it is not a shadowlab cache file");
    }
    let payload = &bytes[CACHE_HEADER..];
    if word(0) != cache_file_key(path) || word(1) != len as u64 || word(2) != checksum(payload) {
        return ignore("its header does not match its name or its contents");
    }
    let values: Vec<f32> = payload.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
    if values.iter().all(|v| (0.0..=1.0).contains(v)) {
        Some(values)
    } else {
        ignore("it holds values outside 0..1")
    }
}

/// Writes `values` as the cache file `path` (header, then the values): what a later run
/// reads back with `read_cache`.
pub fn write_cache(path: &std::path::Path, values: &[f32]) {
    // A cache that cannot be written only costs time next run.
    if let Some(dir) = path.parent() {
        let _ = std::fs::create_dir_all(dir);
    }
    let payload: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    let mut bytes = Vec::with_capacity(CACHE_HEADER + payload.len());
    bytes.extend_from_slice(CACHE_MAGIC);
    for word in [cache_file_key(path), values.len() as u64, checksum(&payload)] {
        bytes.extend_from_slice(&word.to_le_bytes());
    }
    bytes.extend_from_slice(&payload);
    let _ = crate::report::write_atomic(path, &bytes);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cache file is used only when its header matches its name and its contents: in-range
    /// values forged over a real file, a file copied under another name, a pipe and a link to
    /// a device are all recomputed, not trusted or read forever (broke: the checksum left out
    /// of the comparison -> the forged values are returned).
    #[test]
    fn forged_copied_and_special_cache_files_are_not_trusted() {
        let dir = std::env::temp_dir().join(format!("shadowlab-cache-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let real = dir.join("ao-0000000000000001.f32");
        let values: Vec<f32> = (0..64).map(|i| i as f32 / 64.0).collect();
        write_cache(&real, &values);
        assert_eq!(read_cache(&real, 64), Some(values.clone()));
        assert_eq!(read_cache(&real, 63), None, "another length");
        // The values forged in range, the header left as it was.
        let mut bytes = std::fs::read(&real).unwrap();
        for b in &mut bytes[CACHE_HEADER..] {
            *b = 0;
        }
        std::fs::write(&real, &bytes).unwrap();
        assert_eq!(read_cache(&real, 64), None, "forged values");
        // A good file under another key's name.
        write_cache(&real, &values);
        let copy = dir.join("ao-0000000000000002.f32");
        std::fs::copy(&real, &copy).unwrap();
        assert_eq!(read_cache(&copy, 64), None, "a copy under another name");
        // The old headerless format (bare floats) is not read as values.
        std::fs::write(&copy, values.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>()).unwrap();
        assert_eq!(read_cache(&copy, 64), None);
        let fifo = dir.join("ao-0000000000000003.f32");
        assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
        assert_eq!(read_cache(&fifo, 64), None, "a named pipe (read, it blocks forever)");
        let link = dir.join("ao-0000000000000004.f32");
        std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
        assert_eq!(read_cache(&link, 64), None, "a link to /dev/zero");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn concentric_map_stays_in_the_disk_and_fills_it() {
        let mut max: f32 = 0.0;
        for s in 0..256 {
            let d = concentric_disk(stratified(16, 3, s));
            assert!(d.length() <= 1.0 + 1e-5);
            max = max.max(d.length());
        }
        assert!(max > 0.9);
    }
}
