//! CPU ray casting: the ground truth the techniques are measured against. For now a brute
//! force over every triangle, enough to check a handful of pixels; the BVH-backed tracer of
//! the ground-truth issue replaces the loop, not the interface.

use glam::Vec3;

/// Möller–Trumbore: the ray parameter t of the hit with triangle `tri`, if any, with t in
/// (t_min, t_max).
pub fn ray_triangle(origin: Vec3, dir: Vec3, [a, b, c]: [Vec3; 3], t_min: f32, t_max: f32) -> Option<f32> {
    let (e1, e2) = (b - a, c - a);
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return None;
    }
    let inv = 1.0 / det;
    let s = origin - a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = dir.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t > t_min && t < t_max).then_some(t)
}

/// Hard-shadow visibility of a point light from receiver `p` with normal `n`: true when
/// nothing lies between them. The ray starts `epsilon` along the normal, so the receiver's
/// own surface does not shadow it.
pub fn point_light_visible(p: Vec3, n: Vec3, light: Vec3, epsilon: f32, triangles: &[[Vec3; 3]]) -> bool {
    let origin = p + n * epsilon;
    let to_light = light - origin;
    let dist = to_light.length();
    let dir = to_light / dist;
    !triangles.iter().any(|t| ray_triangle(origin, dir, *t, 0.0, dist).is_some())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ray_hits_and_misses() {
        let t = [Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, -1.0, 0.0), Vec3::new(0.0, 1.0, 0.0)];
        assert_eq!(ray_triangle(Vec3::new(0.0, 0.0, 2.0), -Vec3::Z, t, 0.0, 10.0), Some(2.0));
        assert_eq!(ray_triangle(Vec3::new(3.0, 0.0, 2.0), -Vec3::Z, t, 0.0, 10.0), None);
        assert_eq!(ray_triangle(Vec3::new(0.0, 0.0, 2.0), -Vec3::Z, t, 0.0, 1.0), None);
    }

    #[test]
    fn occluder_between_receiver_and_light_shadows() {
        let plate = [[Vec3::new(-1.0, 1.0, -1.0), Vec3::new(1.0, 1.0, -1.0), Vec3::new(0.0, 1.0, 1.0)]];
        assert!(!point_light_visible(Vec3::ZERO, Vec3::Y, Vec3::Y * 3.0, 1e-3, &plate));
        assert!(point_light_visible(Vec3::X * 5.0, Vec3::Y, Vec3::Y * 3.0, 1e-3, &plate));
    }
}
