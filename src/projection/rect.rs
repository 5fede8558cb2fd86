//! 2D geometry for the tight axes of D3/D7: the convex hull of the light-plane projection of
//! the fitted points, and the minimum-area rectangle around it.

use glam::Vec2;

/// Andrew's monotone chain; counter-clockwise, without repeated or collinear points.
pub fn convex_hull(points: &[Vec2]) -> Vec<Vec2> {
    let mut p: Vec<Vec2> = points.to_vec();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let turns_left = |o: Vec2, a: Vec2, b: Vec2| (a - o).perp_dot(b - o) > 0.0;
    let chain = |points: &mut dyn Iterator<Item = Vec2>| {
        let mut c: Vec<Vec2> = Vec::new();
        for q in points {
            while c.len() >= 2 && !turns_left(c[c.len() - 2], c[c.len() - 1], q) {
                c.pop();
            }
            c.push(q);
        }
        c.pop(); // each chain's last point is the other chain's first
        c
    };
    let mut hull = chain(&mut p.iter().copied());
    hull.extend(chain(&mut p.iter().rev().copied()));
    hull
}

/// A rectangle in the plane: unit axis `u` (the other axis is u's perpendicular), the
/// extents [min, max] of the points along each axis.
#[derive(Clone, Copy, Debug)]
pub struct Rect {
    pub u: Vec2,
    pub min: Vec2,
    pub max: Vec2,
}

impl Rect {
    pub fn area(&self) -> f32 {
        let s = self.max - self.min;
        s.x * s.y
    }
    pub fn v(&self) -> Vec2 {
        self.u.perp()
    }
}

/// The bounding rectangle of `points` with sides along `u` and u⊥.
pub fn bounding_rect(points: &[Vec2], u: Vec2) -> Rect {
    let v = u.perp();
    let (mut min, mut max) = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
    for p in points {
        let q = Vec2::new(p.dot(u), p.dot(v));
        min = min.min(q);
        max = max.max(q);
    }
    Rect { u, min, max }
}

/// The minimum-area enclosing rectangle (Freeman & Shapira 1975: one of its sides lies on
/// an edge of the convex hull, which is what rotating calipers exploit). The hull of a fit
/// has a few dozen points at most, so each hull edge is tried directly as the rectangle's
/// side, O(h²), instead of advancing four calipers.
pub fn min_area_rect(points: &[Vec2]) -> Rect {
    let hull = convex_hull(points);
    if hull.len() < 3 {
        return bounding_rect(points, Vec2::X);
    }
    (0..hull.len())
        .filter_map(|i| (hull[(i + 1) % hull.len()] - hull[i]).try_normalize())
        .map(|u| bounding_rect(&hull, u))
        .min_by(|a, b| a.area().total_cmp(&b.area()))
        .unwrap_or_else(|| bounding_rect(points, Vec2::X))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_a_square_with_inner_points() {
        let pts = [Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y, Vec2::splat(0.5), Vec2::new(0.5, 0.0)];
        assert_eq!(convex_hull(&pts).len(), 4);
    }

    /// D3: the tight rectangle of a rotated rectangle is that rectangle (area w·h), smaller
    /// than the axis-aligned one.
    #[test]
    fn tight_rect_of_a_rotated_rectangle_is_its_own_area() {
        let (w, h) = (3.0, 1.0);
        for deg in [0.0f32, 10.0, 30.0, 45.0, 77.0] {
            let (s, c) = deg.to_radians().sin_cos();
            let rot = |p: Vec2| Vec2::new(c * p.x - s * p.y, s * p.x + c * p.y) + Vec2::new(5.0, -2.0);
            let pts: Vec<Vec2> =
                [Vec2::ZERO, Vec2::new(w, 0.0), Vec2::new(w, h), Vec2::new(0.0, h), Vec2::new(1.0, 0.5)]
                    .map(rot)
                    .to_vec();
            let r = min_area_rect(&pts);
            assert!((r.area() - w * h).abs() < 1e-3, "{deg}°: area {}", r.area());
            assert!(r.area() <= bounding_rect(&pts, Vec2::X).area() + 1e-4);
        }
    }

    /// D7: for random point sets the tight rectangle never loses to the fixed axes, and
    /// contains every point.
    #[test]
    fn tight_rect_never_loses_to_fixed_axes() {
        let mut seed = crate::scene::Lcg32(7);
        for _ in 0..200 {
            let n = 3 + (seed.uniform() * 30.0) as usize;
            let stretch = Vec2::new(1.0 + seed.uniform() * 5.0, 1.0);
            let pts: Vec<Vec2> =
                (0..n).map(|_| Vec2::new(seed.uniform() - 0.5, seed.uniform() - 0.5) * stretch).collect();
            let tight = min_area_rect(&pts);
            let any = bounding_rect(&pts, Vec2::X);
            assert!(tight.area() <= any.area() * (1.0 + 1e-5), "{} > {}", tight.area(), any.area());
            for p in &pts {
                let q = Vec2::new(p.dot(tight.u), p.dot(tight.v()));
                assert!(q.cmpge(tight.min - 1e-5).all() && q.cmple(tight.max + 1e-5).all());
            }
        }
    }
}
