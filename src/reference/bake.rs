//! AO baking (A2): for every texel of a per-mesh AO texture, cosine-weighted hemisphere rays
//! up to a radius through the same BVH as the ground truth; the fraction that escapes.
//!
//! **The atlas.** The meshes here have no UV set, so each gets a generated one: one square
//! cell of `CELL`×`CELL` texels per triangle, the triangle filling the cell's lower-left half
//! with a one-texel margin. Texels outside the triangle are dilated from the nearest texel
//! inside it, so bilinear filtering along the triangle's edges reads only its own values (no
//! bleeding between charts). What remains is the usual seam of per-triangle charts: two
//! triangles sharing an edge bake it at slightly different points, a small step in AO.

use std::hash::{Hash, Hasher};

use glam::{Vec2, Vec3};
use indicatif::ProgressBar;
use rayon::prelude::*;

use crate::scene::{Mesh, Scene};

use super::{basis, concentric_disk, stratified, Tracer};

/// Texels per triangle cell, on a side.
pub const CELL: u32 = 8;

/// A mesh's generated atlas: `size`² texels, triangle i in cell (i % cells, i / cells).
#[derive(Clone, Copy, Debug)]
pub struct Atlas {
    pub cells: u32,
    pub size: u32,
}

impl Atlas {
    pub fn for_triangles(count: usize) -> Atlas {
        let cells = (count as f32).sqrt().ceil().max(1.0) as u32;
        Atlas { cells, size: cells * CELL }
    }

    fn cell_origin(&self, triangle: usize) -> (u32, u32) {
        ((triangle as u32 % self.cells) * CELL, (triangle as u32 / self.cells) * CELL)
    }

    /// Atlas coordinates (0..1) of a triangle's three corners.
    pub fn corners(&self, triangle: usize) -> [Vec2; 3] {
        let (x, y) = self.cell_origin(triangle);
        let (lo, hi) = (1.0, (CELL - 1) as f32);
        let s = self.size as f32;
        [
            Vec2::new(x as f32 + lo, y as f32 + lo) / s,
            Vec2::new(x as f32 + hi, y as f32 + lo) / s,
            Vec2::new(x as f32 + lo, y as f32 + hi) / s,
        ]
    }

    /// The barycentric (s, t) of texel (i, j) of a cell: the corners are at texel
    /// coordinates (1, 1), (CELL − 1, 1), (1, CELL − 1).
    fn barycentric(i: u32, j: u32) -> Vec2 {
        let span = (CELL - 2) as f32;
        Vec2::new((i as f32 + 0.5 - 1.0) / span, (j as f32 + 0.5 - 1.0) / span)
    }

    fn inside(b: Vec2) -> bool {
        b.x >= 0.0 && b.y >= 0.0 && b.x + b.y <= 1.0
    }
}

/// Baking parameters.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct BakeParams {
    pub radius: f32,
    pub samples: u32,
}

/// The point and normal that texel (i, j) of triangle `triangle`'s cell stands for, if the
/// texel lies inside the triangle.
pub fn texel_point(mesh: &Mesh, triangle: usize, i: u32, j: u32) -> Option<(Vec3, Vec3)> {
    let w = Atlas::barycentric(i, j);
    if !Atlas::inside(w) {
        return None;
    }
    let t = &mesh.indices[triangle * 3..triangle * 3 + 3];
    let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[t[k] as usize]);
    let [na, nb, nc] = [0, 1, 2].map(|k| mesh.normals[t[k] as usize]);
    let p = a + (b - a) * w.x + (c - a) * w.y;
    let n = (na * (1.0 - w.x - w.y) + nb * w.x + nc * w.y).normalize_or((b - a).cross(c - a).normalize_or(Vec3::Y));
    Some((p, n))
}

/// Every atlas texel's point (`None` for the dilated margin), row 0 first: what the texels of
/// [`bake_mesh`] stand for.
pub fn texel_points(mesh: &Mesh, atlas: Atlas) -> Vec<Option<Vec3>> {
    let mut out = vec![None; (atlas.size * atlas.size) as usize];
    for ti in 0..mesh.triangle_count() {
        let (x0, y0) = atlas.cell_origin(ti);
        for j in 0..CELL {
            for i in 0..CELL {
                out[((y0 + j) * atlas.size + x0 + i) as usize] = texel_point(mesh, ti, i, j).map(|(p, _)| p);
            }
        }
    }
    out
}

/// The baked AO of `mesh` against `tracer` (the whole scene, or the mesh alone), one f32 per
/// atlas texel, row 0 first; with the number of rays cast.
pub fn bake_mesh(mesh: &Mesh, tracer: &Tracer, atlas: Atlas, params: BakeParams, bar: &ProgressBar) -> (Vec<f32>, u64) {
    let k = (params.samples as f32).sqrt().ceil().max(1.0) as u32;
    let epsilon = 1e-4 * tracer.scale;
    let cells: Vec<(Vec<f32>, u64)> = (0..mesh.triangle_count())
        .into_par_iter()
        .map(|ti| {
            let mut cell = vec![f32::NAN; (CELL * CELL) as usize];
            let mut rays = 0u64;
            for j in 0..CELL {
                for i in 0..CELL {
                    let Some((p, n)) = texel_point(mesh, ti, i, j) else { continue };
                    let (u, v) = basis(n);
                    let origin = p + n * epsilon;
                    let pixel = ti * 64 + (j * CELL + i) as usize;
                    let mut open = 0;
                    for s in 0..k * k {
                        let d = concentric_disk(stratified(k, pixel, s));
                        let h = (1.0 - d.length_squared()).max(0.0).sqrt();
                        if !tracer.occluded(origin, (u * d.x + v * d.y + n * h).normalize(), params.radius) {
                            open += 1;
                        }
                    }
                    rays += (k * k) as u64;
                    cell[(j * CELL + i) as usize] = open as f32 / (k * k) as f32;
                }
            }
            dilate(&mut cell);
            // One step per triangle, counted in chunks of 256 (the last chunk as long as it is).
            if ti % 256 == 0 {
                bar.inc(256.min(mesh.triangle_count() - ti) as u64);
            }
            (cell, rays)
        })
        .collect();
    let mut out = vec![1.0f32; (atlas.size * atlas.size) as usize];
    let mut rays = 0;
    for (ti, (cell, r)) in cells.into_iter().enumerate() {
        rays += r;
        let (x0, y0) = atlas.cell_origin(ti);
        for j in 0..CELL {
            for i in 0..CELL {
                out[((y0 + j) * atlas.size + x0 + i) as usize] = cell[(j * CELL + i) as usize];
            }
        }
    }
    (out, rays)
}

/// Fills the texels outside the triangle with the nearest texel inside it.
fn dilate(cell: &mut [f32]) {
    let inside: Vec<(i32, i32, f32)> = (0..CELL * CELL)
        .filter(|&k| !cell[k as usize].is_nan())
        .map(|k| ((k % CELL) as i32, (k / CELL) as i32, cell[k as usize]))
        .collect();
    for (k, texel) in cell.iter_mut().enumerate() {
        if texel.is_nan() {
            let (x, y) = ((k as u32 % CELL) as i32, (k as u32 / CELL) as i32);
            *texel = inside.iter().min_by_key(|(i, j, _)| (i - x).pow(2) + (j - y).pow(2)).map(|t| t.2).unwrap_or(1.0);
        }
    }
}

/// Whether each mesh is baked with every other mesh as occluders or alone (A2's limitation).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BakeMode {
    /// Each object alone: no occlusion between objects.
    PerObject,
    /// All objects together.
    Scene,
}

/// Bakes every mesh of `scene` (cached on disk by geometry and parameters): per mesh its
/// atlas and texels; with the rays cast this time (0 when everything came from the cache).
pub fn bake_scene(scene: &Scene, mode: BakeMode, params: BakeParams) -> (Vec<(Atlas, Vec<f32>)>, u64) {
    let total: u64 = scene.meshes.iter().map(|m| m.triangle_count() as u64).sum();
    let bar = crate::report::progress(total, "baking AO", "{msg} [{bar:40}] {pos}/{len} triangles {elapsed}");
    let scene_tracer = (mode == BakeMode::Scene).then(|| Tracer::new(scene));
    let scene_hash = super::geometry_hash(scene.meshes.iter());
    let mut rays = 0;
    let out = scene
        .meshes
        .iter()
        .map(|mesh| {
            let atlas = Atlas::for_triangles(mesh.triangle_count());
            let key = {
                let mut h = std::collections::hash_map::DefaultHasher::new();
                (
                    env!("CARGO_PKG_VERSION"),
                    super::geometry_hash(std::iter::once(mesh)),
                    mode,
                    params.radius.to_bits(),
                    params.samples,
                    CELL,
                )
                    .hash(&mut h);
                if mode == BakeMode::Scene {
                    scene_hash.hash(&mut h);
                }
                h.finish()
            };
            let path = super::cache_dir().join(format!("bake-{key:016x}.f32"));
            if let Some(cached) = super::read_cache(&path, (atlas.size * atlas.size) as usize) {
                bar.inc(mesh.triangle_count() as u64);
                return (atlas, cached);
            }
            let alone;
            let tracer = match &scene_tracer {
                Some(t) => t,
                None => {
                    alone = Tracer::new(&Scene::new(
                        &mesh.name,
                        vec![mesh.clone()],
                        scene.camera,
                        scene.point_light,
                        scene.light_dir,
                    ));
                    &alone
                }
            };
            let (texels, r) = bake_mesh(mesh, tracer, atlas, params, &bar);
            rays += r;
            super::write_cache(&path, &texels);
            (atlas, texels)
        })
        .collect();
    bar.finish_and_clear();
    (out, rays)
}

/// The unoccluded cosine-weighted fraction at a floor point a distance `d` from an infinite
/// wall, rays limited to `radius`: a ray towards the wall with horizontal component a
/// (Malley: a uniform disk point) hits it within the radius when a > d / radius, so the
/// occluded part is a circular segment of the unit disk: (acos(q) − q·√(1 − q²)) / π.
pub fn wall_edge_fraction(d: f32, radius: f32) -> f32 {
    let q = (d / radius).clamp(0.0, 1.0);
    1.0 - (q.acos() - q * (1.0 - q * q).sqrt()) / std::f32::consts::PI
}
