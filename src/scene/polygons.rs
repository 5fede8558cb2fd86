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
    if is_concave(&flat) {
        repairs.concave += 1;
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

fn cross2(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// A polygon (counter-clockwise, as projected) is concave if any corner turns clockwise.
fn is_concave(flat: &[[f64; 2]]) -> bool {
    let n = flat.len();
    (0..n).any(|i| cross2(flat[i], flat[(i + 1) % n], flat[(i + 2) % n]) < -1e-12)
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

    #[test]
    fn a_polygon_with_no_area_is_kept_and_counted() {
        let line = [Vec3::ZERO, Vec3::X, Vec3::X * 2.0, Vec3::X * 3.0];
        let mut r = PolygonRepairs::default();
        assert_eq!(triangulate(&line, &mut r).len(), 2);
        assert_eq!(r.degenerate, 1);
    }
}
