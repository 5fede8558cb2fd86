//! Perspective shadow maps for a directional light (L3, L4): a perspective transform on top
//! of the light's projection, so that more texels go to what is near the camera.
//!
//! - [`fit_uniform`]: no warp, the `visible` fit of `ortho` (the baseline).
//! - [`fit_psm`]: Stamminger & Drettakis (2002). Work in the camera's post-perspective space
//!   (world → clip of a virtual camera pulled back by `pullback` along its view axis, which
//!   keeps the warp from collapsing onto the near plane and brings casters just behind the
//!   eye into the frustum). There the directional light, the homogeneous point (−L, 0),
//!   becomes M·(−L, 0): a point light at its xyz/w, or, when w ≈ 0 (light perpendicular to
//!   the view axis), still a directional light. A point light is seen by a perspective
//!   fitted around the receivers. When w < 0 the light is behind the camera: its rays
//!   converge on the post-perspective point instead of leaving it, so occluders lie *farther*
//!   from it than their receivers: the map is rendered with the depth order inverted (clear
//!   to 0, keep the greatest depth, compare ≥: [`WarpFit::inverted`]), the fix of Kozlov
//!   ("Perspective shadow maps: care and feeding", GPU Gems 2004). Neither case leaves the
//!   map mirrored (GL's clip space is left-handed, so the warp turns u back where needed;
//!   tested).
//! - [`fit_lispsm`]: Wimmer, Scherzer & Purgathofer (2004). The warp is a perspective whose
//!   axis lies in the light plane, along the view direction projected onto it, so light rays
//!   stay parallel (the light remains directional) and the warp's strength is one number:
//!   the distance n of its centre from the receivers, n_opt = (z_n + √(z_n·z_f)) / sin γ (γ the
//!   angle between view and light). n → ∞ is the uniform map. After the warp the axes are
//!   permuted so the warp's depth is the map's v and the light's direction is the depth.
//!
//! All three give one 4×4 matrix from world to clip space; its w is not 1 for the warped
//! ones, so shaders divide by w (as the directional shader already does) and depth stays
//! monotonic along every light ray, which is all the depth test needs.

use glam::{Mat4, Vec2, Vec3, Vec4, Vec4Swizzles};

use crate::scene::{Aabb, Camera};

use super::ortho::{fit_ortho_to_visible, visible_receivers, LightAxes, OrthoFit};

/// A warped shadow projection.
#[derive(Clone, Copy, Debug)]
pub struct WarpFit {
    /// World → clip (divide by w).
    pub matrix: Mat4,
    /// The depth order is reversed (PSM with the light behind the camera): clear to 0, keep
    /// the greatest depth, lit where the receiver's depth ≥ the stored one.
    pub inverted: bool,
    /// What the fit did, for the report.
    pub kind: &'static str,
    /// LiSPSM's n (or PSM's pull-back), for the report.
    pub parameter: f32,
    /// A world-space plane (a·x + b·y + c·z + d ≥ 0 is kept) the shadow pass clips to: PSM's
    /// w > 0, the half-space in front of the virtual camera. Geometry behind it would come
    /// out of the post-perspective divide on the wrong side. `Vec4::W` keeps everything.
    pub clip_plane: Vec4,
}

/// Maps `points` through `m` (with the divide by w).
fn project(m: &Mat4, points: &[Vec3]) -> Vec<Vec3> {
    points.iter().map(|p| m.project_point3(*p)).collect()
}

/// The affine map that takes the box of `points` onto [−1, 1]³.
fn crop_to(points: &[Vec3]) -> Mat4 {
    let (lo, hi) = points
        .iter()
        .fold((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)), |(a, b), p| (a.min(*p), b.max(*p)));
    let size = (hi - lo).max(Vec3::splat(1e-6));
    Mat4::from_scale(2.0 / size) * Mat4::from_translation(-(lo + hi) * 0.5)
}

/// The receivers of D5 and the casters above them (each receiver moved towards the light up
/// to the scene bounds' light-facing side): what the map must hold.
pub fn body(camera: &Camera, aspect: f32, distance: f32, bounds: &Aabb, light_dir: Vec3) -> (Vec<Vec3>, Vec<Vec3>) {
    let receivers = visible_receivers(camera, aspect, distance, bounds);
    let to_light = -light_dir.normalize();
    let top = bounds.corners().iter().map(|c| c.dot(to_light)).fold(f32::NEG_INFINITY, f32::max);
    let casters = receivers.iter().map(|r| *r + to_light * (top - r.dot(to_light)).max(0.0)).collect();
    (receivers, casters)
}

/// The baseline: the `visible` fit with fixed axes.
pub fn fit_uniform(receivers: &[Vec3], bounds: &Aabb, light_dir: Vec3) -> (WarpFit, OrthoFit) {
    let fit = fit_ortho_to_visible(receivers, bounds, LightAxes::any(light_dir));
    (
        WarpFit {
            matrix: fit.view_projection(),
            inverted: false,
            kind: "uniform",
            parameter: 0.0,
            clip_plane: Vec4::W,
        },
        fit,
    )
}

/// LiSPSM's n: (z_n + √(z_n·z_f)) / sin γ, the paper's optimum for a view from z_n to z_f.
pub fn lispsm_n_opt(z_near: f32, z_far: f32, sin_gamma: f32) -> f32 {
    (z_near + (z_near * z_far).sqrt()) / sin_gamma.max(1e-3)
}

/// LiSPSM (Wimmer et al. 2004) for the camera, the light and the body's points; `n` overrides
/// n_opt. Falls back to the uniform map when view and light are (nearly) parallel.
pub fn fit_lispsm(camera: &Camera, distance: f32, points: &[Vec3], light_dir: Vec3, n: Option<f32>) -> WarpFit {
    let l = light_dir.normalize();
    let view_dir = (camera.target - camera.eye).normalize();
    let sin_gamma = view_dir.cross(l).length();
    // The warp's axis: the view direction projected onto the light plane.
    let up = (view_dir - l * view_dir.dot(l)).normalize_or_zero();
    if sin_gamma < 0.05 || up == Vec3::ZERO {
        let any = LightAxes::any(l);
        let lo_hi = crop_to(&points.iter().map(|p| any.to_light(*p)).collect::<Vec<_>>());
        let view = Mat4::from_cols(any.x.extend(0.0), any.y.extend(0.0), any.z.extend(0.0), Vec4::W).transpose();
        return WarpFit {
            matrix: flip_depth() * lo_hi * view,
            inverted: false,
            kind: "lispsm (view along the light: uniform)",
            parameter: f32::INFINITY,
            clip_plane: Vec4::W,
        };
    }
    // Light space: x = side, y = warp axis (towards where the camera looks), z = towards the light.
    let z = -l;
    let x = up.cross(z).normalize();
    let light_view = Mat4::from_cols(x.extend(0.0), up.extend(0.0), z.extend(0.0), Vec4::W).transpose();
    let ls: Vec<Vec3> = points.iter().map(|p| light_view.transform_point3(*p)).collect();
    let (lo, hi) = ls
        .iter()
        .fold((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)), |(a, b), p| (a.min(*p), b.max(*p)));
    let depth = (hi.y - lo.y).max(1e-3);
    let n = n.unwrap_or_else(|| lispsm_n_opt(camera.near, distance.min(camera.far), sin_gamma)).max(1e-3);
    // The warp's centre: n before the body's near side along the warp axis, at the camera's x.
    let eye_ls = light_view.transform_point3(camera.eye);
    let centre = Vec3::new(eye_ls.x, lo.y - n, (lo.z + hi.z) * 0.5);
    // A GL frustum looking along +y (its −z) with +z (towards the light) as its up.
    let warp_view = glam::camera::rh::view::look_to_mat4(centre, Vec3::Y, Vec3::Z);
    let warp = glam::camera::rh::proj::opengl::perspective(std::f32::consts::FRAC_PI_2, 1.0, n, n + depth);
    // Permute clip y and z: the warp's depth becomes the map's v, the light axis the depth.
    let swap = Mat4::from_cols(Vec4::X, Vec4::Z, Vec4::Y, Vec4::W);
    let pre = swap * warp * warp_view * light_view;
    let crop = crop_to(&project(&pre, points));
    WarpFit { matrix: flip_depth() * crop * pre, inverted: false, kind: "lispsm", parameter: n, clip_plane: Vec4::W }
}

/// In the uniform fit z points towards the light and maps to clip −1 at the light's side
/// after the view's −z; the crops above work in +z-towards-the-light coordinates, so their
/// depth is turned around to keep "smaller depth = nearer the light".
fn flip_depth() -> Mat4 {
    Mat4::from_scale(Vec3::new(1.0, 1.0, -1.0))
}

/// PSM's pull-back: at least `min_pullback`, and far enough that every point of the body
/// (the visible receivers and every caster that can shadow them, which with the light behind
/// the camera lie behind the eye) is in front of the virtual eye, a margin of
/// `PULLBACK_MARGIN` of the body's depth range before it (Stamminger & Drettakis 2002, §4.1;
/// Kozlov 2004: "all potential occluders must be in front of the virtual camera"). Returns
/// the pull-back and the virtual near plane (the body's nearest point).
pub fn psm_pullback(camera: &Camera, distance: f32, points: &[Vec3], min_pullback: f32) -> (f32, f32) {
    let forward = (camera.target - camera.eye).normalize();
    let depths = points.iter().map(|p| (*p - camera.eye).dot(forward));
    let (nearest, farthest) = depths.fold((camera.near, distance.min(camera.far)), |(a, b), d| (a.min(d), b.max(d)));
    let margin = PULLBACK_MARGIN * (farthest - nearest).max(camera.near);
    let pullback = min_pullback.max(margin - nearest);
    (pullback, nearest + pullback)
}

/// How far in front of the virtual eye the body's nearest point must stay, as a fraction of
/// the body's depth range: a near plane close to the eye makes the warp collapse onto it.
pub const PULLBACK_MARGIN: f32 = 0.05;

/// PSM (Stamminger & Drettakis 2002) for the camera pulled back by at least `min_pullback`
/// ([`psm_pullback`]), clipped to w > 0 of the virtual camera.
pub fn fit_psm(
    camera: &Camera,
    aspect: f32,
    distance: f32,
    points: &[Vec3],
    light_dir: Vec3,
    min_pullback: f32,
) -> WarpFit {
    let forward = (camera.target - camera.eye).normalize();
    let (pullback, near) = psm_pullback(camera, distance, points, min_pullback);
    let virtual_camera = Camera {
        eye: camera.eye - forward * pullback,
        target: camera.target - forward * pullback,
        near,
        far: distance.min(camera.far) + pullback,
        ..*camera
    };
    let m = virtual_camera.projection(aspect) * virtual_camera.view();
    // w of the virtual camera's clip space is a linear function of the world point: its
    // fourth row is the plane of the virtual eye.
    let clip_plane = m.row(3);
    let pp = project(&m, &points.iter().copied().filter(|p| clip_plane.dot(p.extend(1.0)) > 0.0).collect::<Vec<_>>());
    // The light as a homogeneous point in post-perspective space (towards the light, w = 0).
    let lh = m * (-light_dir.normalize()).extend(0.0);
    let xyz_len = lh.xyz().length();
    if lh.w.abs() < 1e-3 * xyz_len {
        // Still directional after the perspective: an orthographic map along it.
        let axes = LightAxes::any(-lh.xyz() / xyz_len);
        let rot = Mat4::from_cols(axes.x.extend(0.0), axes.y.extend(0.0), axes.z.extend(0.0), Vec4::W).transpose();
        let crop = crop_to(&project(&rot, &pp));
        // As below: undo the mirror of GL's left-handed clip space.
        let mirror = Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
        return WarpFit {
            matrix: mirror * flip_depth() * crop * rot * m,
            inverted: false,
            kind: "psm (directional in post-perspective space)",
            parameter: pullback,
            clip_plane,
        };
    }
    let q = lh.xyz() / lh.w;
    let inverted = lh.w < 0.0;
    let centre = pp.iter().copied().sum::<Vec3>() / pp.len().max(1) as f32;
    let axis = (centre - q).normalize();
    let up = if axis.y.abs() < 0.9 { Vec3::Y } else { Vec3::Z };
    let view = glam::camera::rh::view::look_at_mat4(q, centre, up);
    // The narrowest square frustum around the points, near and far from their distances.
    let vs: Vec<Vec3> = pp.iter().map(|p| view.transform_point3(*p)).collect();
    let tan = vs.iter().map(|v| (v.x.abs().max(v.y.abs())) / (-v.z).max(1e-6)).fold(0.0f32, f32::max).max(1e-4);
    let (near, far) = vs.iter().fold((f32::INFINITY, 0.0f32), |(a, b), v| (a.min(-v.z), b.max(-v.z)));
    let near = (near * 0.99).max(far * 1e-4);
    let proj = glam::camera::rh::proj::opengl::perspective(2.0 * tan.atan() * 1.01, 1.0, near, far * 1.01);
    // GL's clip space is left-handed, so the post-perspective transform mirrors the scene
    // once: seen from the light's side that is a mirrored map, and u is turned back. Seen
    // from the far side (inverted) the view mirrors it again, so nothing is turned; there
    // the greatest depth is kept instead (occluders are the farther points).
    let mirror = if inverted { Mat4::IDENTITY } else { Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)) };
    WarpFit {
        matrix: mirror * proj * view * m,
        inverted,
        kind: if inverted { "psm (light behind the camera: inverted)" } else { "psm" },
        parameter: pullback,
        clip_plane,
    }
}

/// The map's (u, v) of `p` under `fit` (xy of clip / w, mapped to [0, 1]).
pub fn map_coordinates(fit: &WarpFit, p: Vec3) -> Vec2 {
    let c = fit.matrix * p.extend(1.0);
    (c.xy() / c.w) * 0.5 + Vec2::splat(0.5)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The `large` scene's street: its bounds and its camera looking down it (shared with the
    /// cascades' tests).
    pub(crate) fn large_bounds() -> Aabb {
        Aabb { min: Vec3::new(-60.0, 0.0, -620.0), max: Vec3::new(60.0, 40.0, 620.0) }
    }

    pub(crate) fn street_camera() -> Camera {
        Camera::looking_at(Vec3::new(-2.0, 1.7, 580.0), Vec3::new(0.0, 3.0, 0.0), 60.0, 1300.0)
    }

    /// The two views of L4: light from the side, and the camera looking towards the light.
    const GOOD: Vec3 = Vec3::new(-0.6, -0.7, -0.25);
    const WORST: Vec3 = Vec3::new(0.05, -0.45, 0.89);

    fn fits(light: Vec3) -> Vec<(WarpFit, Vec<Vec3>)> {
        let cam = street_camera();
        let (receivers, casters) = body(&cam, 16.0 / 9.0, 400.0, &large_bounds(), light);
        let all: Vec<Vec3> = receivers.iter().chain(&casters).copied().collect();
        vec![
            (fit_uniform(&receivers, &large_bounds(), light).0, receivers.clone()),
            (fit_psm(&cam, 16.0 / 9.0, 400.0, &all, light, 20.0), receivers.clone()),
            (fit_lispsm(&cam, 400.0, &all, light, None), receivers),
        ]
    }

    /// Every receiver point of the view maps inside the map's clip volume, for each variant
    /// and both views.
    #[test]
    fn every_receiver_maps_inside_the_clip_volume() {
        for light in [GOOD, WORST] {
            for (fit, receivers) in fits(light) {
                assert!(!receivers.is_empty());
                for r in &receivers {
                    let c = fit.matrix * r.extend(1.0);
                    assert!(c.w > 0.0, "{}: {r} behind the projection (w = {})", fit.kind, c.w);
                    let ndc = c.xyz() / c.w;
                    assert!(ndc.abs().max_element() <= 1.0 + 1e-3, "{} with light {light}: {r} -> {ndc}", fit.kind);
                }
            }
        }
    }

    /// The orientation of the map: a triangle of receivers turns the same way in the map as
    /// in the light's plane seen from the light, for every variant, whether the light is in
    /// front of the camera or behind it — the inverted PSM projection does not mirror it.
    #[test]
    fn no_variant_mirrors_the_map() {
        // ...and a light exactly perpendicular to the view axis: still directional after the
        // perspective.
        let cam = street_camera();
        let forward = (cam.target - cam.eye).normalize();
        let side = forward.cross(Vec3::Y).normalize();
        let perpendicular = (side * 0.6 - side.cross(forward) * 0.8).normalize();
        for light in [GOOD, WORST, Vec3::new(-0.3, -0.6, -0.74), perpendicular] {
            let any = LightAxes::any(light);
            for (fit, receivers) in fits(light) {
                let (mut same, mut opposite) = (0, 0);
                for i in 0..receivers.len() {
                    for j in i + 1..receivers.len() {
                        for k in j + 1..receivers.len() {
                            let (a, b, c) = (receivers[i], receivers[j], receivers[k]);
                            let plane = |p: Vec3| any.to_light(p).truncate();
                            let area = (plane(b) - plane(a)).perp_dot(plane(c) - plane(a));
                            let map = (map_coordinates(&fit, b) - map_coordinates(&fit, a))
                                .perp_dot(map_coordinates(&fit, c) - map_coordinates(&fit, a));
                            if area.abs() < 1e-2 || map.abs() < 1e-9 {
                                continue;
                            }
                            if (area > 0.0) == (map > 0.0) {
                                same += 1
                            } else {
                                opposite += 1
                            }
                        }
                    }
                }
                assert!(
                    same > 0 && opposite == 0,
                    "{} with light {light}: {same} triangles keep their orientation, {opposite} flip",
                    fit.kind
                );
            }
        }
    }

    /// What makes it a shadow projection at all: every light ray through a receiver maps to
    /// one point of the map, and along it the occluder (towards the light) is nearer in the
    /// map's depth order (greater depth when inverted).
    #[test]
    fn light_rays_map_to_one_texel_with_the_occluder_first() {
        for light in [GOOD, WORST] {
            let to_light = -light.normalize();
            for (fit, receivers) in fits(light) {
                for r in &receivers {
                    let o = *r + to_light * 3.0;
                    let (cr, co) = (fit.matrix * r.extend(1.0), fit.matrix * o.extend(1.0));
                    let (nr, no) = (cr.xyz() / cr.w, co.xyz() / co.w);
                    assert!(
                        (nr.truncate() - no.truncate()).length() < 1e-3,
                        "{}: ray through {r} spreads {} in the map",
                        fit.kind,
                        (nr.truncate() - no.truncate()).length()
                    );
                    if fit.inverted {
                        assert!(no.z > nr.z, "{}: occluder not farther", fit.kind);
                    } else {
                        assert!(no.z < nr.z, "{}: occluder not nearer ({} vs {})", fit.kind, no.z, nr.z);
                    }
                }
            }
        }
    }

    /// The worst case of L4 really is the light behind the camera for PSM, and the inverted
    /// projection is taken there.
    #[test]
    fn the_light_behind_the_camera_takes_the_inverted_projection() {
        let cam = street_camera();
        let (r, c) = body(&cam, 16.0 / 9.0, 400.0, &large_bounds(), GOOD);
        let all: Vec<Vec3> = r.iter().chain(&c).copied().collect();
        let good = fit_psm(&cam, 16.0 / 9.0, 400.0, &all, GOOD, 20.0);
        let (r, c) = body(&cam, 16.0 / 9.0, 400.0, &large_bounds(), WORST);
        let all: Vec<Vec3> = r.iter().chain(&c).copied().collect();
        let worst = fit_psm(&cam, 16.0 / 9.0, 400.0, &all, WORST, 20.0);
        // Light travelling towards +z comes from in front of a camera looking down −z.
        assert!(!worst.inverted, "{}", worst.kind);
        assert!(good.inverted, "{}", good.kind);
        // A light perpendicular to the view axis stays directional after the perspective.
        let forward = (cam.target - cam.eye).normalize();
        let side = forward.cross(Vec3::Y).normalize();
        let perpendicular = (side * 0.6 - side.cross(forward) * 0.8).normalize();
        let (r, c) = body(&cam, 16.0 / 9.0, 400.0, &large_bounds(), perpendicular);
        let all: Vec<Vec3> = r.iter().chain(&c).copied().collect();
        let across = fit_psm(&cam, 16.0 / 9.0, 400.0, &all, perpendicular, 20.0);
        assert!(across.kind.contains("directional"), "{}", across.kind);
    }

    /// With the light behind the camera the casters of visible receivers lie behind the eye:
    /// the pull-back puts every body point in front of the virtual eye (w > 0), whatever the
    /// minimum asked for.
    #[test]
    fn the_pullback_keeps_every_caster_in_front_of_the_virtual_eye() {
        let cam = Camera {
            eye: Vec3::new(0.0, 0.6, 6.5),
            target: Vec3::new(0.0, 0.6, 0.0),
            up: Vec3::Y,
            fov_y_deg: 45.0,
            near: 0.05,
            far: 22.0,
        };
        let bounds = Aabb { min: Vec3::new(-7.0, 0.0, -7.0), max: Vec3::new(7.0, 4.0, 7.0) };
        let light = Vec3::new(0.0, -0.5, -1.0).normalize();
        let (r, c) = body(&cam, 16.0 / 9.0, 22.0, &bounds, light);
        let all: Vec<Vec3> = r.iter().chain(&c).copied().collect();
        let behind = all.iter().filter(|p| (**p - cam.eye).dot(Vec3::NEG_Z) < 0.0).count();
        assert!(behind > 0, "the view is meant to have casters behind the eye");
        let fit = fit_psm(&cam, 16.0 / 9.0, 22.0, &all, light, 0.05);
        assert!(fit.parameter > 1.1, "pull-back {} is the old 5% of the distance", fit.parameter);
        for p in &all {
            assert!(
                fit.clip_plane.dot(p.extend(1.0)) > 0.0,
                "{p} is behind the virtual eye (pull-back {})",
                fit.parameter
            );
            let ndc = fit.matrix.project_point3(*p);
            assert!(ndc.truncate().abs().max_element() <= 1.0 + 1e-3, "{p} maps outside the map: {ndc}");
        }
        // Geometry behind the virtual eye is clipped in the shadow pass (w > 0).
        let behind_virtual_eye = cam.eye + Vec3::Z * (fit.parameter + 1.0);
        assert!(fit.clip_plane.dot(behind_virtual_eye.extend(1.0)) < 0.0, "the clip plane keeps {behind_virtual_eye}");
    }

    #[test]
    fn n_opt_follows_the_paper() {
        assert!((lispsm_n_opt(1.0, 100.0, 1.0) - 11.0).abs() < 1e-5);
        assert!(lispsm_n_opt(1.0, 100.0, 0.5) > lispsm_n_opt(1.0, 100.0, 1.0));
    }
}
