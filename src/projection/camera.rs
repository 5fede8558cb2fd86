//! The main camera's own depth range. Depth precision, and every cascade split and PSM
//! warp built on [near, far], are spent between the two planes: a near plane centimetres from
//! the eye on a stage metres away wastes most of them. So near and far are fitted to what the
//! camera sees: each triangle clipped to the view frustum's four sides and to the half-space
//! in front of the eye, and the nearest and farthest view depth of what is left.

use glam::Vec3;

use crate::scene::Camera;

/// Near is this far in front of the nearest visible depth (a fraction of it), far this far
/// behind the farthest: rounding never clips what the fit found.
pub const NEAR_MARGIN: f32 = 0.1;
pub const FAR_MARGIN: f32 = 0.05;
/// The widest far/near ratio the fit gives: geometry touching the eye would otherwise push
/// near to nothing and leave 24 bits of depth with no precision for the rest of the scene.
pub const MAX_FAR_OVER_NEAR: f32 = 2000.0;

/// The view depths (along the camera's axis) at which `camera` sees any of `triangles`, or
/// None when it sees none.
pub fn visible_range(camera: &Camera, aspect: f32, triangles: impl Iterator<Item = [Vec3; 3]>) -> Option<(f32, f32)> {
    let view = camera.view();
    let ty = (camera.fov_y_deg.to_radians() * 0.5).tan();
    let tx = ty * aspect;
    // The frustum's side planes and the eye plane as functions ≥ 0 inside, of a view-space
    // point (x, y, z) whose depth is d = -z.
    let planes: [fn(Vec3, f32, f32) -> f32; 5] = [
        |v, tx, _| -v.z * tx - v.x,
        |v, tx, _| -v.z * tx + v.x,
        |v, _, ty| -v.z * ty - v.y,
        |v, _, ty| -v.z * ty + v.y,
        |v, _, _| -v.z,
    ];
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    let mut polygon: Vec<Vec3> = Vec::with_capacity(12);
    let mut next: Vec<Vec3> = Vec::with_capacity(12);
    for t in triangles {
        polygon.clear();
        polygon.extend(t.iter().map(|p| view.transform_point3(*p)));
        // Sutherland–Hodgman against each plane in turn.
        for plane in &planes {
            next.clear();
            for i in 0..polygon.len() {
                let (a, b) = (polygon[i], polygon[(i + 1) % polygon.len()]);
                let (fa, fb) = (plane(a, tx, ty), plane(b, tx, ty));
                if fa >= 0.0 {
                    next.push(a);
                }
                if (fa >= 0.0) != (fb >= 0.0) {
                    next.push(a + (b - a) * (fa / (fa - fb)));
                }
            }
            std::mem::swap(&mut polygon, &mut next);
            if polygon.is_empty() {
                break;
            }
        }
        for v in &polygon {
            lo = lo.min(-v.z);
            hi = hi.max(-v.z);
        }
    }
    (lo.is_finite() && hi.is_finite() && hi > 0.0).then_some((lo.max(0.0), hi))
}

/// Near and far planes holding the visible range `(lo, hi)` with the margins, near no closer
/// than far / [`MAX_FAR_OVER_NEAR`].
pub fn near_far(lo: f32, hi: f32) -> (f32, f32) {
    let far = hi * (1.0 + FAR_MARGIN);
    ((lo * (1.0 - NEAR_MARGIN)).max(far / MAX_FAR_OVER_NEAR), far)
}

/// Whether the planes `near`, `far` still suit the visible range `(lo, hi)`: they hold it,
/// and are not more than twice as loose as a fresh fit. A moving camera keeps its planes
/// while this holds, so shadow maps fitted to its range (directional fits, cascade splits)
/// do not move with every step.
pub fn still_fits(near: f32, far: f32, lo: f32, hi: f32) -> bool {
    let (fit_near, fit_far) = near_far(lo, hi);
    near <= lo && far >= hi && near >= 0.5 * fit_near && far <= 2.0 * fit_far
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> Camera {
        Camera::looking_at(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, 90.0, 100.0)
    }

    #[test]
    fn a_wall_in_front_is_seen_at_its_distance() {
        // A wall at z = -2 filling the view: every visible point is 5 in front.
        let wall = [[Vec3::new(-50.0, -50.0, -2.0), Vec3::new(50.0, -50.0, -2.0), Vec3::new(0.0, 50.0, -2.0)]];
        let (lo, hi) = visible_range(&camera(), 1.0, wall.into_iter()).unwrap();
        assert!((lo - 5.0).abs() < 1e-4 && (hi - 5.0).abs() < 1e-4, "{lo} {hi}");
    }

    #[test]
    fn only_the_part_inside_the_frustum_counts() {
        // A floor at y = -1 running from behind the eye to 100 away: with a 90° view the
        // floor enters the view at depth 1 (where y = -d), not at the eye.
        let floor = [
            [Vec3::new(-100.0, -1.0, 10.0), Vec3::new(100.0, -1.0, 10.0), Vec3::new(100.0, -1.0, -97.0)],
            [Vec3::new(-100.0, -1.0, 10.0), Vec3::new(100.0, -1.0, -97.0), Vec3::new(-100.0, -1.0, -97.0)],
        ];
        let (lo, hi) = visible_range(&camera(), 1.0, floor.into_iter()).unwrap();
        assert!((lo - 1.0).abs() < 1e-4, "nearest {lo}");
        assert!((hi - 100.0).abs() < 1e-3, "farthest {hi}");
    }

    #[test]
    fn what_is_behind_or_beside_the_camera_is_not_seen() {
        let behind = [[Vec3::new(-1.0, 0.0, 5.0), Vec3::new(1.0, 0.0, 5.0), Vec3::new(0.0, 1.0, 6.0)]];
        assert_eq!(visible_range(&camera(), 1.0, behind.into_iter()), None);
        // 45° off to the side of a 90° frustum of aspect 1 at depth 2: x = 3 > 2.
        let beside = [[Vec3::new(3.0, 0.0, 1.0), Vec3::new(4.0, 0.0, 1.0), Vec3::new(3.0, 0.5, 1.0)]];
        assert_eq!(visible_range(&camera(), 1.0, beside.into_iter()), None);
        // The same triangle is seen with a wider aspect (tan = 2.5 > 1.5).
        assert!(visible_range(&camera(), 2.5, beside.into_iter()).is_some());
    }

    #[test]
    fn planes_are_kept_while_they_hold_the_range_and_are_not_too_loose() {
        assert!(still_fits(4.5, 10.5, 5.0, 10.0));
        assert!(still_fits(3.0, 12.0, 5.0, 10.0));
        assert!(!still_fits(4.5, 10.5, 4.0, 10.0), "the nearest point is clipped");
        assert!(!still_fits(4.5, 10.5, 5.0, 11.0), "the farthest point is clipped");
        assert!(!still_fits(1.0, 10.5, 5.0, 10.0), "near is over twice looser than a fit");
    }

    #[test]
    fn near_and_far_hold_the_range_with_margins_and_a_bounded_ratio() {
        assert_eq!(near_far(5.0, 10.0), (4.5, 10.5));
        let (near, far) = near_far(0.0, 10.0);
        assert!((far / near - MAX_FAR_OVER_NEAR).abs() < 1e-2);
    }
}
