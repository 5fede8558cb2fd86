//! Directional light: one orthographic projection, given by a centre C and axes X, Y, Z
//! (D1), Z pointing towards the light (D2). What differs between the fits is which points
//! C and the extents |X|, |Y|, |Z| are taken over:
//!
//! - [`fit_ortho_to_bounds`] (D4): the 8 corners of the scene's bounding box.
//! - [`fit_ortho_to_visible`] (D5, D6): the receivers the camera can see (the part of the
//!   scene bounds inside the camera's frustum, [`visible_receivers`]) and the casters between
//!   them and the light (the light-facing side of Z is pushed out to the scene bounds, so no
//!   caster is clipped). Casters whose footprint misses the receivers are not culled on the
//!   CPU: the projection's X/Y box clips them, which is the same result for free.
//! - [`tight_axes`] (D3, D7): X and Y along the minimum-area rectangle around the fitted
//!   points' projection onto the light plane (the OBB reduction of D3).
//! - [`fit_ortho_snapped`] (F2): an extent that depends only on the camera's lens (a sphere
//!   around the view region, computed in camera space so rotation cannot change it) and a
//!   centre moved only by whole texels in light space, so a static shadow does not crawl as
//!   the camera moves. It cannot help when the light moves: the axes themselves turn, every
//!   texel lands somewhere else, and the shadow's edge is re-sampled (F2).
//!
//! GL conventions: right-handed light view looking along -Z (the light's travel direction),
//! clip depth -1..1.

use glam::{Mat4, Vec2, Vec3};

use crate::scene::{Aabb, Camera};

use super::rect::{bounding_rect, min_area_rect};

/// Light-space axes: Z towards the light, X and Y perpendicular to it and to each other,
/// right-handed (X × Y = Z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightAxes {
    pub x: Vec3,
    pub y: Vec3,
    pub z: Vec3,
}

impl LightAxes {
    /// D2's "any such pair", fixed and documented: Y is world up projected onto the light
    /// plane (world +Z instead when the light is within about 8° of vertical), X = Y × Z.
    /// It depends on the light alone, so it stays put while the camera moves.
    pub fn any(light_dir: Vec3) -> LightAxes {
        let z = -light_dir.normalize();
        let w = if z.dot(Vec3::Y).abs() < 0.99 { Vec3::Y } else { Vec3::Z };
        let y = (w - z * w.dot(z)).normalize();
        LightAxes { x: y.cross(z), y, z }
    }

    /// The same Z with X turned to `u` (coordinates in this frame's X, Y).
    pub fn rotated(&self, u: Vec2) -> LightAxes {
        let x = (self.x * u.x + self.y * u.y).normalize();
        LightAxes { x, y: self.z.cross(x), z: self.z }
    }

    /// World point to light-space coordinates (p·X, p·Y, p·Z).
    pub fn to_light(&self, p: Vec3) -> Vec3 {
        Vec3::new(p.dot(self.x), p.dot(self.y), p.dot(self.z))
    }

    pub fn to_world(&self, q: Vec3) -> Vec3 {
        self.x * q.x + self.y * q.y + self.z * q.z
    }
}

/// An orthographic shadow projection: centre C, axes, half extents (|X|, |Y|, |Z|).
#[derive(Clone, Copy, Debug)]
pub struct OrthoFit {
    pub center: Vec3,
    pub axes: LightAxes,
    pub half: Vec3,
}

impl OrthoFit {
    pub fn view(&self) -> Mat4 {
        glam::camera::rh::view::look_to_mat4(self.center, -self.axes.z, self.axes.y)
    }
    pub fn projection(&self) -> Mat4 {
        let h = self.half;
        glam::camera::rh::proj::opengl::orthographic(-h.x, h.x, -h.y, h.y, -h.z, h.z)
    }
    pub fn view_projection(&self) -> Mat4 {
        self.projection() * self.view()
    }
    /// Whether `p` lies inside the projection's box (with a relative tolerance).
    pub fn contains(&self, p: Vec3) -> bool {
        let q = self.axes.to_light(p - self.center).abs();
        q.cmple(self.half * (1.0 + 1e-4) + 1e-4).all()
    }
    /// World size of one texel of an `size`×`size` map.
    pub fn texel(&self, size: u32) -> Vec2 {
        2.0 * self.half.truncate() / size as f32
    }
    /// The light-plane area one texel covers (D3: smaller is better).
    pub fn texel_area(&self, size: u32) -> f32 {
        let t = self.texel(size);
        t.x * t.y
    }
}

/// Light-space box of `points`.
fn light_box(points: &[Vec3], axes: &LightAxes) -> (Vec3, Vec3) {
    points.iter().fold((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)), |(lo, hi), p| {
        let q = axes.to_light(*p);
        (lo.min(q), hi.max(q))
    })
}

fn fit_light_box(lo: Vec3, hi: Vec3, axes: LightAxes) -> OrthoFit {
    OrthoFit {
        center: axes.to_world((lo + hi) * 0.5),
        axes,
        half: some_depth(((hi - lo) * 0.5).max(Vec3::splat(1e-4))),
    }
}

/// Half extents with a box that is never flat: a flat scene lit along its normal (one
/// polygon, no ground) had |Z| = 0, and the orthographic matrix divided by it ("the light's
/// matrices are not finite numbers"). Each half extent is at least 1e-3 of the largest.
fn some_depth(half: Vec3) -> Vec3 {
    half.max(Vec3::splat(1e-3 * half.max_element().max(f32::MIN_POSITIVE)))
}

/// D4: C = the centre of the scene bounds, |X| = max over the 8 corners of |(V - C)·X̂|,
/// the same for Y and Z.
pub fn fit_ortho_to_bounds(bounds: &Aabb, axes: LightAxes) -> OrthoFit {
    let c = bounds.center();
    let half = bounds.corners().iter().fold(Vec3::ZERO, |h, v| h.max(axes.to_light(*v - c).abs()));
    OrthoFit { center: c, axes, half: some_depth(half) }
}

/// The 8 corners of the camera frustum from its near plane to `distance`: near
/// (-x-y, +x-y, +x+y, -x+y), then far in the same order.
pub fn frustum_corners(camera: &Camera, aspect: f32, distance: f32) -> [Vec3; 8] {
    let inv_view = camera.view().inverse();
    let t = (camera.fov_y_deg.to_radians() * 0.5).tan();
    std::array::from_fn(|i| {
        let d = if i < 4 { camera.near } else { distance };
        let (sx, sy) = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)][i % 4];
        inv_view.transform_point3(Vec3::new(sx * t * aspect * d, sy * t * d, -d))
    })
}

/// D5/D6 receivers: the vertices of (camera frustum up to `distance`) ∩ (scene bounds), two
/// convex polyhedra. A vertex of their intersection is a corner of one inside the other,
/// or where an edge of one crosses a face of the other. Empty when the camera sees none of
/// the bounds.
pub fn visible_receivers(camera: &Camera, aspect: f32, distance: f32, bounds: &Aabb) -> Vec<Vec3> {
    let f = frustum_corners(camera, aspect, distance);
    let centroid = f.iter().copied().sum::<Vec3>() / 8.0;
    // Frustum faces as (point, inward normal): near, far, left, right, bottom, top.
    let faces = [[0, 1, 2], [4, 6, 5], [0, 3, 7], [1, 5, 6], [0, 4, 5], [3, 2, 6]];
    let planes: Vec<(Vec3, Vec3)> = faces
        .iter()
        .map(|&[a, b, c]| {
            let n = (f[b] - f[a]).cross(f[c] - f[a]).normalize();
            let n = if n.dot(centroid - f[a]) < 0.0 { -n } else { n };
            (f[a], n)
        })
        .collect();
    let scale = bounds.size().max_element().max(1.0);
    let eps = 1e-4 * scale;
    let in_frustum = |p: Vec3| planes.iter().all(|(o, n)| (p - o).dot(*n) >= -eps);
    let in_bounds = |p: Vec3| p.cmpge(bounds.min - eps).all() && p.cmple(bounds.max + eps).all();
    let frustum_edges =
        [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4), (0, 4), (1, 5), (2, 6), (3, 7)];
    let b = bounds.corners();
    // Corner index bits: 1 = x max, 2 = y max, 4 = z max (see Aabb::corners).
    let box_edges = [(0, 1), (2, 3), (4, 5), (6, 7), (0, 2), (1, 3), (4, 6), (5, 7), (0, 4), (1, 5), (2, 6), (3, 7)];

    let mut out: Vec<Vec3> = f.iter().copied().filter(|p| in_bounds(*p)).collect();
    out.extend(b.iter().copied().filter(|p| in_frustum(*p)));
    // Frustum edges through the box's faces (axis-aligned planes).
    for (i, j) in frustum_edges {
        let (p, q) = (f[i], f[j]);
        for axis in 0..3 {
            for plane in [bounds.min[axis], bounds.max[axis]] {
                let (a, c) = (p[axis], q[axis]);
                if (a - plane) * (c - plane) < 0.0 {
                    let x = p + (q - p) * ((plane - a) / (c - a));
                    if in_bounds(x) {
                        out.push(x);
                    }
                }
            }
        }
    }
    // Box edges through the frustum's faces.
    for (i, j) in box_edges {
        let (p, q) = (b[i], b[j]);
        for (o, n) in &planes {
            let (a, c) = ((p - *o).dot(*n), (q - *o).dot(*n));
            if a * c < 0.0 {
                let x = p + (q - p) * (a / (a - c));
                if in_frustum(x) {
                    out.push(x);
                }
            }
        }
    }
    out
}

/// D5/D6: X, Y and the far side of Z fitted to `receivers`; the light-facing side of Z
/// pushed out to the scene bounds, so that every caster between the receivers and the
/// light is inside.
pub fn fit_ortho_to_visible(receivers: &[Vec3], bounds: &Aabb, axes: LightAxes) -> OrthoFit {
    let (lo, mut hi) = light_box(receivers, &axes);
    let (_, scene_hi) = light_box(&bounds.corners(), &axes);
    hi.z = hi.z.max(scene_hi.z);
    fit_light_box(lo, hi, axes)
}

/// D3/D7: X and Y along the sides of the minimum-area rectangle around the light-plane
/// projection of `points` (Z unchanged).
pub fn tight_axes(points: &[Vec3], any: LightAxes) -> LightAxes {
    let plane: Vec<Vec2> = points.iter().map(|p| any.to_light(*p).truncate()).collect();
    let rect = min_area_rect(&plane);
    // Of the rectangle's two orientations take the one closer to `any`, so a tiny change in
    // the points does not swap X and Y.
    let u = if rect.u.x.abs() >= rect.u.y.abs() { rect.u * rect.u.x.signum() } else { rect.v() * rect.v().x.signum() };
    any.rotated(u)
}

/// The area of `points`' light-plane rectangle along `axes` (what D3 minimises).
pub fn light_plane_area(points: &[Vec3], axes: &LightAxes) -> f32 {
    let plane: Vec<Vec2> = points.iter().map(|p| axes.to_light(*p).truncate()).collect();
    bounding_rect(&plane, Vec2::X).area()
}

/// The smallest sphere around the camera's frustum slice [near, distance] whose centre is on
/// the view axis, in camera space (centre z, radius): it depends on the lens only.
pub fn view_sphere(camera: &Camera, aspect: f32, distance: f32) -> (f32, f32) {
    let t = (camera.fov_y_deg.to_radians() * 0.5).tan();
    let diag = t * (1.0 + aspect * aspect).sqrt(); // half-diagonal per unit depth
    let (n, d) = (camera.near, distance);
    let (rn2, rf2) = ((diag * n).powi(2), (diag * d).powi(2));
    // Equal distance to the near and far corner rings, clamped into the slice.
    let z = ((rf2 - rn2 + d * d - n * n) / (2.0 * (d - n))).clamp(n, d);
    let r = (rn2 + (z - n).powi(2)).sqrt().max((rf2 + (d - z).powi(2)).sqrt());
    (z, r)
}

/// F2: a stable fit. |X| = |Y| = the view sphere's radius (unchanged by camera rotation);
/// the centre is the sphere's centre moved to whole multiples of a texel in light space; Z
/// spans the scene bounds (fixed while the light is). `axes` must not depend on the camera.
pub fn fit_ortho_snapped(
    camera: &Camera,
    aspect: f32,
    distance: f32,
    bounds: &Aabb,
    axes: LightAxes,
    size: u32,
) -> OrthoFit {
    let (z, r) = view_sphere(camera, aspect, distance);
    let center = camera.view().inverse().transform_point3(Vec3::new(0.0, 0.0, -z));
    let texel = 2.0 * r / size as f32;
    let c = axes.to_light(center);
    let snapped = (c.truncate() / texel).round() * texel;
    let (lo, hi) = light_box(&bounds.corners(), &axes);
    let zc = 0.5 * (lo.z + hi.z);
    OrthoFit { center: axes.to_world(snapped.extend(zc)), axes, half: Vec3::new(r, r, (0.5 * (hi.z - lo.z)).max(1e-4)) }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A flat scene lit along its normal gets a box with some depth, so finite matrices.
    #[test]
    fn a_flat_scene_along_the_light_has_a_finite_box() {
        let flat = Aabb { min: Vec3::ZERO, max: Vec3::new(1.0, 1.0, 0.0) };
        let fit = fit_ortho_to_bounds(&flat, LightAxes::any(Vec3::NEG_Z));
        assert!(fit.view_projection().is_finite(), "{fit:?}");
        assert!(fit.half.z > 0.0 && fit.contains(Vec3::new(0.5, 0.5, 0.0)));
    }
    use glam::Vec4Swizzles;

    fn scene_bounds() -> Aabb {
        Aabb { min: Vec3::new(-7.0, 0.0, -7.0), max: Vec3::new(7.0, 4.0, 7.0) }
    }

    fn camera() -> Camera {
        Camera {
            eye: Vec3::new(6.5, 5.5, 8.5),
            target: Vec3::new(-0.2, 0.6, 0.0),
            up: Vec3::Y,
            fov_y_deg: 50.0,
            near: 0.05,
            far: 22.0,
        }
    }

    const DIR: Vec3 = Vec3::new(-0.45, -1.0, -0.35);

    #[test]
    fn any_axes_are_orthonormal_right_handed_with_z_towards_the_light() {
        for dir in [DIR, Vec3::NEG_Y, Vec3::new(0.0, -1.0, 0.01), Vec3::X, Vec3::new(1.0, 1.0, 1.0)] {
            let a = LightAxes::any(dir);
            assert!((a.z + dir.normalize()).length() < 1e-6);
            assert!(a.x.dot(a.y).abs() < 1e-6 && a.x.dot(a.z).abs() < 1e-6 && a.y.dot(a.z).abs() < 1e-6);
            assert!((a.x.cross(a.y) - a.z).length() < 1e-5);
        }
    }

    /// D4: every corner of the scene bounds lies inside the scene fit, and the view
    /// matrix maps the box onto clip space.
    #[test]
    fn scene_fit_contains_every_bounds_corner() {
        let b = scene_bounds();
        let fit = fit_ortho_to_bounds(&b, LightAxes::any(DIR));
        for c in b.corners() {
            assert!(fit.contains(c));
            let clip = fit.view_projection() * c.extend(1.0);
            assert!(clip.xyz().abs().max_element() <= 1.0 + 1e-4, "{c} -> {clip}");
        }
    }

    /// D4 is tight, not only containing: each of the box's six faces touches a corner of the
    /// scene bounds (a larger box would contain them too).
    #[test]
    fn scene_fit_touches_each_of_its_faces() {
        let b = scene_bounds();
        let fit = fit_ortho_to_bounds(&b, LightAxes::any(DIR));
        let q: Vec<Vec3> = b.corners().iter().map(|c| fit.axes.to_light(*c - fit.center)).collect();
        for axis in 0..3 {
            for side in [-1.0, 1.0] {
                let touches =
                    q.iter().any(|p| (p[axis] * side - fit.half[axis]).abs() <= 1e-4 * fit.half[axis].max(1.0));
                assert!(touches, "no corner on the box face {side}·axis {axis} (half {})", fit.half);
            }
        }
    }

    /// D3/D7: on a scene turned 30° about the light's axis, the minimum-area axes give a
    /// strictly smaller light-plane rectangle than the fixed ones.
    #[test]
    fn tight_axes_beat_fixed_ones_on_a_rotated_scene() {
        let any = LightAxes::any(Vec3::NEG_Y);
        let turn = glam::Quat::from_rotation_y(30f32.to_radians());
        let points: Vec<Vec3> = Aabb { min: Vec3::new(-8.0, 0.0, -1.0), max: Vec3::new(8.0, 2.0, 1.0) }
            .corners()
            .iter()
            .map(|c| turn * *c)
            .collect();
        let (fixed, tight) = (light_plane_area(&points, &any), light_plane_area(&points, &tight_axes(&points, any)));
        assert!(tight < fixed * 0.8, "tight {tight} against fixed {fixed}");
        assert!((tight - 16.0 * 2.0).abs() < 1e-2, "the rotated 16 x 2 rectangle itself: {tight}");
    }

    /// D5/D6: every receiver and every caster (a scene point between a receiver and the
    /// light) lies inside the visible fit, for both kinds of axes.
    #[test]
    fn visible_fit_contains_receivers_and_casters() {
        let b = scene_bounds();
        let cam = camera();
        let receivers = visible_receivers(&cam, 16.0 / 9.0, cam.far, &b);
        assert!(receivers.len() >= 4);
        let any = LightAxes::any(DIR);
        for axes in [any, tight_axes(&receivers, any)] {
            let fit = fit_ortho_to_visible(&receivers, &b, axes);
            for r in &receivers {
                assert!(fit.contains(*r), "receiver {r}");
                // Casters: walk from the receiver towards the light until leaving the bounds.
                let mut p = *r;
                while b.contains(p) {
                    let clip = fit.view_projection() * p.extend(1.0);
                    assert!(clip.xyz().abs().max_element() <= 1.0 + 1e-3, "caster {p} above receiver {r} is clipped");
                    p -= DIR.normalize() * 0.1;
                }
            }
        }
    }

    /// Receivers really are the intersection: inside the bounds and inside the frustum.
    #[test]
    fn receivers_lie_in_frustum_and_bounds() {
        let b = scene_bounds();
        let cam = camera();
        let vp = cam.projection(16.0 / 9.0) * cam.view();
        for r in visible_receivers(&cam, 16.0 / 9.0, cam.far, &b) {
            assert!(b.contains(r) || (r.clamp(b.min, b.max) - r).length() < 1e-2, "{r}");
            let clip = vp * r.extend(1.0);
            assert!(clip.xyz().abs().max_element() <= clip.w * 1.001 + 1e-3, "{r} -> {clip}");
        }
        // A camera looking away from the scene sees no receivers.
        let away = Camera { eye: Vec3::new(0.0, 2.0, 30.0), target: Vec3::new(0.0, 2.0, 60.0), ..cam };
        assert!(visible_receivers(&away, 1.0, 20.0, &b).is_empty());
    }

    /// D5: the visible fit is smaller than the scene fit for the default view, and tight
    /// axes (D7) never lose to the fixed ones.
    #[test]
    fn visible_beats_scene_and_tight_does_not_lose() {
        let b = scene_bounds();
        let cam = Camera { eye: Vec3::new(3.0, 2.0, 4.0), target: Vec3::new(0.0, 0.5, 0.0), far: 8.0, ..camera() };
        let receivers = visible_receivers(&cam, 16.0 / 9.0, cam.far, &b);
        let any = LightAxes::any(DIR);
        let scene = fit_ortho_to_bounds(&b, any);
        let visible = fit_ortho_to_visible(&receivers, &b, any);
        let tight = fit_ortho_to_visible(&receivers, &b, tight_axes(&receivers, any));
        assert!(visible.texel_area(1024) < scene.texel_area(1024));
        assert!(tight.texel_area(1024) <= visible.texel_area(1024) * (1.0 + 1e-4));
    }

    /// F2: moving the camera by a fraction of a texel moves the snapped centre by a whole
    /// number of texels; rotating the camera leaves the extent exactly as it was.
    #[test]
    fn snapped_centre_moves_by_whole_texels_and_extent_ignores_rotation() {
        let b = scene_bounds();
        let axes = LightAxes::any(DIR);
        let size = 1024;
        let cam = camera();
        let first = fit_ortho_snapped(&cam, 1.6, 12.0, &b, axes, size);
        let texel = first.texel(size);
        for k in 1..40 {
            let shift = Vec3::new(0.37, 0.11, -0.23) * texel.x * k as f32;
            let moved = Camera { eye: cam.eye + shift, target: cam.target + shift, ..cam };
            let fit = fit_ortho_snapped(&moved, 1.6, 12.0, &b, axes, size);
            assert_eq!(fit.half, first.half);
            let delta = axes.to_light(fit.center - first.center).truncate() / texel;
            assert!((delta - delta.round()).abs().max_element() < 1e-2, "moved by {delta} texels");
        }
        for deg in [5.0f32, 30.0, 90.0, 170.0] {
            let rot = glam::Quat::from_rotation_y(deg.to_radians());
            let turned = Camera { target: cam.eye + rot * (cam.target - cam.eye), ..cam };
            assert_eq!(fit_ortho_snapped(&turned, 1.6, 12.0, &b, axes, size).half, first.half, "{deg}°");
        }
    }

    #[test]
    fn view_sphere_holds_the_frustum_slice() {
        let cam = camera();
        let (z, r) = view_sphere(&cam, 1.6, 12.0);
        let center = cam.view().inverse().transform_point3(Vec3::new(0.0, 0.0, -z));
        for c in frustum_corners(&cam, 1.6, 12.0) {
            assert!(c.distance(center) <= r * (1.0 + 1e-5));
        }
    }
}
