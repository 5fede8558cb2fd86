//! Polygons from model files, cut into triangles in their own plane. A fan from the first
//! corner is only right for convex polygons: an L-shaped face gets a wedge across its notch.
//! So each polygon is projected onto its plane (the Newell normal, robust for non-planar and
//! concave outlines) and ear-clipped by `earcut`. What could not be clipped cleanly is still
//! kept (as a fan), and counted.

use glam::{Vec2, Vec3};

/// What triangulation had to repair, counted over a whole file (`report.scene.import`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct PolygonRepairs {
    /// Faces with more than three corners.
    pub polygons: usize,
    /// Of those, the concave ones (a fan would have been wrong).
    pub concave: usize,
    /// Corners further from the polygon's plane than 0.1% of its size: clipped in the best-fit plane.
    pub non_planar: usize,
    /// No area, or an outline earcut could not clip completely (self-intersecting): kept as a fan.
    pub degenerate: usize,
    /// Corners dropped: repeats of the corner before, and in a large outline that comes back
    /// to positions it has visited (`f 1 2 3 1 2 3 …`), the returns.
    pub dropped_corners: usize,
}

/// Past this many corners an outline that revisits its positions keeps each position once
/// (first visit), and a concave one is ear-clipped only up to [`EARCUT_LIMIT`].
const REVISIT_LIMIT: usize = 64;
/// Ear clipping is O(n²) at worst (and worse on degenerate outlines); past this many corners
/// a concave polygon is fanned and counted as degenerate (earcut took 1.4 s on a concave
/// 100,000-corner star here).
pub const EARCUT_LIMIT: usize = 200_000;

/// The corners of an outline worth triangulating, as indices into `corners`: a corner at the
/// same position as the one before it is dropped, and an outline of more than 64 corners
/// that returns to positions it visited keeps each position at its first visit. Linear in
/// the corners; the drops are counted in `repairs`.
pub fn clean_outline(corners: &[Vec3], repairs: &mut PolygonRepairs) -> Vec<usize> {
    let key = |p: Vec3| p.to_array().map(f32::to_bits);
    let mut kept: Vec<usize> = Vec::with_capacity(corners.len());
    for (i, p) in corners.iter().enumerate() {
        if kept.last().is_none_or(|&j| key(corners[j]) != key(*p)) {
            kept.push(i);
        }
    }
    while kept.len() > 1 && key(corners[kept[0]]) == key(corners[kept[kept.len() - 1]]) {
        kept.pop();
    }
    if kept.len() > REVISIT_LIMIT {
        let mut seen = std::collections::HashSet::with_capacity(kept.len());
        let first: Vec<usize> = kept.iter().copied().filter(|&i| seen.insert(key(corners[i]))).collect();
        if first.len() < kept.len() {
            kept = first;
        }
    }
    repairs.dropped_corners += corners.len() - kept.len();
    kept
}

/// Newell's normal of a closed outline: the sum of its edges' cross terms. Its length is twice
/// the polygon's area, and unlike one corner's cross product it is right for concave and
/// slightly non-planar polygons.
pub fn newell_normal(corners: &[Vec3]) -> Vec3 {
    let mut n = Vec3::ZERO;
    for (i, a) in corners.iter().enumerate() {
        let b = corners[(i + 1) % corners.len()];
        n += Vec3::new((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
    }
    n
}

/// Triangles (as indices into `corners`, counter-clockwise about the Newell normal like the
/// outline) covering the polygon exactly; `repairs` counts what was not a clean polygon.
pub fn triangulate(corners: &[Vec3], repairs: &mut PolygonRepairs) -> Vec<[usize; 3]> {
    let n = corners.len();
    let fan = || (1..n.saturating_sub(1)).map(|i| [0, i, i + 1]).collect::<Vec<_>>();
    if n <= 3 {
        return fan();
    }
    repairs.polygons += 1;
    let normal = newell_normal(corners);
    let Some(axis) = normal.try_normalize() else {
        repairs.degenerate += 1;
        return fan();
    };
    // An orthonormal basis of the plane with (u, v, axis) right-handed, so a counter-clockwise
    // outline about the normal stays counter-clockwise in (u, v).
    let u = axis.any_orthonormal_vector();
    let v = axis.cross(u);
    let origin = corners[0];
    let flat: Vec<[f64; 2]> =
        corners.iter().map(|p| [(*p - origin).dot(u) as f64, (*p - origin).dot(v) as f64]).collect();
    let size = corners.iter().map(|p| p.distance(origin)).fold(0.0, f32::max);
    let offset = |p: &Vec3| (*p - origin).dot(axis).abs();
    if corners.iter().map(offset).fold(0.0, f32::max) > 1e-3 * size {
        repairs.non_planar += 1;
    }
    if !is_concave(&flat, size as f64) {
        // Convex: any diagonal is inside, so halving is exact, and linear in the corners.
        return convex_halves(n);
    }
    repairs.concave += 1;
    if n > EARCUT_LIMIT {
        repairs.degenerate += 1;
        return fan();
    }
    let mut indices: Vec<u32> = Vec::new();
    earcut::Earcut::new().earcut(flat.iter().copied(), &[] as &[u32], &mut indices);
    if indices.len() != 3 * (n - 2) {
        repairs.degenerate += 1;
        return fan();
    }
    indices
        .chunks_exact(3)
        .map(|t| {
            let [a, b, c] = [t[0] as usize, t[1] as usize, t[2] as usize];
            // earcut's winding follows its own convention; keep the outline's.
            let area = cross2(flat[a], flat[b], flat[c]);
            if area < 0.0 {
                [a, c, b]
            } else {
                [a, b, c]
            }
        })
        .collect()
}

/// A convex polygon of `n` corners cut into `n - 2` triangles by halving: the triangle of
/// three corners a third of the way round from each other, then on each side the triangle
/// of its two ends and the corner midway between them, and so on. A fan from one corner
/// cuts a 10,000-corner disk into 9,998 slivers as long as the disk and 1/3,000 as wide;
/// their depth planes, from nearly collinear corners, are off by more than the shadow bias,
/// and the disk shadowed itself in speckles (2.1 % of it wrong against 0.03 % for the same
/// plate as a quad). Here every triangle but the small ones along the rim is well shaped.
fn convex_halves(n: usize) -> Vec<[usize; 3]> {
    let mut tris = Vec::with_capacity(n - 2);
    let (a, b) = (n / 3, 2 * n / 3);
    tris.push([0, a, b]);
    // The arcs (from, to) still to cut: the corners strictly between them are not yet used.
    let mut arcs = vec![(0, a), (a, b), (b, n)];
    while let Some((from, to)) = arcs.pop() {
        if to - from < 2 {
            continue;
        }
        let mid = (from + to) / 2;
        tris.push([from, mid, to % n]);
        arcs.push((from, mid));
        arcs.push((mid, to));
    }
    tris
}

fn cross2(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// A polygon (counter-clockwise, as projected) is concave if a corner turns clockwise and
/// lies further than 1e-5 of the polygon's `size` inside the line through its neighbours: a
/// notch, not the wobble of rounded coordinates (a 10,000-corner disk written with 6 decimals
/// bulges 5e-8 of its radius a corner, and its coordinates are 1e-6 off), whatever the angle
/// (the spikes of a many-pointed star turn by a hair and are deep).
fn is_concave(flat: &[[f64; 2]], size: f64) -> bool {
    let n = flat.len();
    (0..n).any(|i| {
        let (a, b, c) = (flat[i], flat[(i + 1) % n], flat[(i + 2) % n]);
        let ac = ((c[0] - a[0]).powi(2) + (c[1] - a[1]).powi(2)).sqrt();
        cross2(a, b, c) < -1e-5 * size * ac.max(1e-12 * size)
    })
}

/// Signed area of a 2D outline (shoelace), counter-clockwise positive.
pub fn outline_area(points: &[Vec2]) -> f32 {
    let n = points.len();
    0.5 * (0..n).map(|i| points[i].perp_dot(points[(i + 1) % n])).sum::<f32>()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lift(points: &[Vec2]) -> Vec<Vec3> {
        points.iter().map(|p| Vec3::new(p.x, p.y, 0.0)).collect()
    }

    #[test]
    fn a_square_is_two_triangles_facing_its_normal() {
        let square = lift(&[Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y]);
        let mut r = PolygonRepairs::default();
        let tris = triangulate(&square, &mut r);
        assert_eq!(tris.len(), 2);
        for [a, b, c] in tris {
            assert!((square[b] - square[a]).cross(square[c] - square[a]).z > 0.0);
        }
        assert_eq!(r, PolygonRepairs { polygons: 1, ..Default::default() });
        assert!((newell_normal(&square) - Vec3::Z * 2.0).length() < 1e-6);
    }

    /// A many-sided disk written with 6 decimals is convex (it was counted concave and ear
    /// clipped into slivers); a many-pointed star is concave however thin its spikes (broke:
    /// the angle tolerance of 1e-3 rad first tried called the 100k star convex).
    #[test]
    fn disks_are_convex_and_stars_concave_at_any_corner_count() {
        let round = |v: f32| (v * 1e6).round() / 1e6;
        for n in [8usize, 1000, 10_000, 100_000] {
            let ring = |r: &dyn Fn(usize) -> f32| -> Vec<Vec3> {
                (0..n)
                    .map(|i| {
                        let t = std::f32::consts::TAU * i as f32 / n as f32;
                        Vec3::new(round(r(i) * t.cos()), round(r(i) * t.sin()), 0.0)
                    })
                    .collect()
            };
            let mut r = PolygonRepairs::default();
            assert_eq!(triangulate(&ring(&|_| 1.0), &mut r).len(), n - 2);
            assert_eq!(r.concave, 0, "the {n}-corner disk");
            let mut r = PolygonRepairs::default();
            triangulate(&ring(&|i| if i % 2 == 0 { 0.6 } else { 1.0 }), &mut r);
            assert_eq!(r.concave, 1, "the {n}-corner star");
        }
    }

    /// `f 1 2 3 1 2 3 …` keeps one triangle's corners, in linear time (it took 235 s for
    /// 10,000 corners in ear clipping); a repeated corner is dropped from any outline.
    #[test]
    fn revisited_and_repeated_corners_are_dropped() {
        let tri = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let revisit: Vec<Vec3> = tri.iter().cycle().take(600_000).copied().collect();
        let mut r = PolygonRepairs::default();
        let start = std::time::Instant::now();
        assert_eq!(clean_outline(&revisit, &mut r), vec![0, 1, 2]);
        assert_eq!(r.dropped_corners, 599_997);
        // A hang guard, not a timing: linear work is milliseconds.
        assert!(start.elapsed().as_secs() < 10);
        let square = [Vec3::ZERO, Vec3::X, Vec3::X, Vec3::ONE, Vec3::Y, Vec3::ZERO];
        let mut r = PolygonRepairs::default();
        assert_eq!(clean_outline(&square, &mut r), vec![0, 1, 3, 4]);
        assert_eq!(r.dropped_corners, 2);
    }

    /// Halving covers a convex polygon exactly (areas add up, every triangle turns the
    /// outline's way) with triangles far from slivers: of a 10,000-corner disk's, the one at
    /// the middle of the disk is its largest, a third of it (a fan's largest is 1/1,600).
    #[test]
    fn convex_polygons_are_halved_into_well_shaped_triangles() {
        for n in [4usize, 5, 7, 100, 10_000] {
            let disk: Vec<Vec3> = (0..n)
                .map(|i| {
                    let t = std::f32::consts::TAU * i as f32 / n as f32;
                    Vec3::new(t.cos(), t.sin(), 0.0)
                })
                .collect();
            let mut r = PolygonRepairs::default();
            let tris = triangulate(&disk, &mut r);
            assert_eq!(tris.len(), n - 2, "{n} corners");
            let area = |[a, b, c]: [usize; 3]| 0.5 * (disk[b] - disk[a]).cross(disk[c] - disk[a]).z as f64;
            assert!(tris.iter().all(|&t| area(t) > 0.0), "{n} corners: a triangle turns the wrong way");
            let total: f64 = tris.iter().map(|&t| area(t)).sum();
            let exact = 0.5 * n as f64 * (std::f64::consts::TAU / n as f64).sin();
            assert!((total - exact).abs() < 1e-4 * exact, "{n} corners: area {total} of {exact}");
            if n == 10_000 {
                let largest = tris.iter().map(|&t| area(t)).fold(0.0, f64::max);
                assert!(largest > 0.3 * exact, "the largest triangle is {:.2e} of the disk", largest / exact);
            }
        }
    }

    #[test]
    fn a_polygon_with_no_area_is_kept_and_counted() {
        let line = [Vec3::ZERO, Vec3::X, Vec3::X * 2.0, Vec3::X * 3.0];
        let mut r = PolygonRepairs::default();
        assert_eq!(triangulate(&line, &mut r).len(), 2);
        assert_eq!(r.degenerate, 1);
    }
}
