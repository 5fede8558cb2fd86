//! Cascaded shadow maps (L5, L6): where the view frustum is split, and each split's box.
//!
//! Splits divide a range of view depth (`SplitRange`): by default the depths the camera can
//! see the scene at (camera frustum ∩ scene bounds), not [near, far], whose first metres are
//! often empty air; or (SDSM, B4) the nearest and farthest depth in the camera's own depth
//! buffer. Within the range `uniform` spaces them
//! evenly (too coarse near the eye), `log` geometrically, n·(f/n)^(i/K), which keeps the
//! texel-to-pixel ratio the same in every cascade but gives the first one almost nothing,
//! and `practical` (PSSM, Zhang et al. 2006) blends them: λ·log + (1 − λ)·uniform.

use glam::{DMat4, DVec3, Mat4, Vec3};

use crate::scene::{Aabb, Camera};

use super::ortho::{fit_ortho_snapped, fit_ortho_to_visible, frustum_corners, visible_receivers, LightAxes, OrthoFit};

/// The range of view depth the splits divide.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SplitRange {
    /// The camera's near plane to the shadow distance (L5 as usually written): on a stage
    /// metres away the first cascades cover empty air.
    Planes,
    /// The view depths of (camera frustum ∩ each object's bounds), computed on the CPU.
    Bounds,
    /// SDSM (B4): the nearest and farthest depth in the camera's depth buffer, reduced on the GPU.
    Depth,
}

/// What each cascade's box is fitted to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Partition {
    /// Its view-depth slice of the camera frustum, by `--fit` (L5).
    Slice,
    /// SDSM's tight partition (B4): the light-space bounds of the depth samples in it.
    Tight,
}

/// Steps of a measured range's ends for stable cascades, in octaves: the stable fit keeps each
/// cascade's sphere fixed while the camera moves only if its slice stays put, and a range that
/// follows the camera every frame moves every slice; snapped outwards to 1/8-octave steps it
/// changes only when an end crosses a step.
pub const RANGE_STEPS_PER_OCTAVE: f32 = 8.0;

/// `range` widened to the enclosing 1/8-octave steps (see [`RANGE_STEPS_PER_OCTAVE`]),
/// clamped to [near, distance].
pub fn snap_range(range: (f32, f32), near: f32, distance: f32) -> (f32, f32) {
    let step =
        |d: f32, round: fn(f32) -> f32| 2f32.powf(round(d.log2() * RANGE_STEPS_PER_OCTAVE) / RANGE_STEPS_PER_OCTAVE);
    (step(range.0, f32::floor).max(near), step(range.1, f32::ceil).min(distance))
}

/// Splits end a little past the farthest depth measured, so the farthest pixel is covered.
pub const RANGE_MARGIN: f32 = 1e-3;

/// The view depths at which the camera can see any of `objects` (each object's bounds, up to
/// `distance`): the depth range of the vertices of (frustum ∩ box) over every box, clamped to
/// [near, distance]. Per object, not the whole scene's box: the scene's box holds the air
/// above the ground, which the camera sees from its feet on. None when it sees none.
pub fn visible_depth_range(camera: &Camera, aspect: f32, distance: f32, objects: &[Aabb]) -> Option<(f32, f32)> {
    let forward = (camera.target - camera.eye).normalize();
    let points = objects.iter().flat_map(|b| visible_receivers(camera, aspect, distance, b));
    let (lo, hi) = points
        .map(|p| (p - camera.eye).dot(forward))
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), d| (a.min(d), b.max(d)));
    clamp_range(lo, hi, camera.near, distance)
}

/// Which cascades a frame must draw: those whose view depths meet the depths at which the
/// camera sees any of the scene (`seen`, from [`visible_depth_range`]), each widened at its
/// near end by the band over which the cascade before it fades into it (L6: `band` of that
/// cascade's depth range). No pixel reads the others. Fixed splits can reach far past a
/// scene: the cascades tutorial's last two (50–250 and 250–500 m) see nothing of its 50 m
/// stage, and drawing them is two depth clears of a whole map for nothing.
pub fn cascades_in_view(splits: &[f32], band: f32, seen: Option<(f32, f32)>) -> Vec<bool> {
    let cascades = splits.len().saturating_sub(1);
    let Some((lo, hi)) = seen else { return vec![false; cascades] };
    (0..cascades)
        .map(|i| {
            let widen = if i > 0 { band * (splits[i] - splits[i - 1]) } else { 0.0 };
            splits[i] - widen <= hi && splits[i + 1] >= lo
        })
        .collect()
}

/// A measured depth range [lo, hi], clamped to [near, distance] and widened by
/// [`RANGE_MARGIN`] at the far end; None if it is empty.
pub fn clamp_range(lo: f32, hi: f32, near: f32, distance: f32) -> Option<(f32, f32)> {
    let (lo, hi) = (lo.max(near), (hi * (1.0 + RANGE_MARGIN)).min(distance));
    (lo.is_finite() && hi.is_finite() && hi > lo).then_some((lo, hi))
}

/// SDSM's tight partition (B4): the box of one cascade fitted to the light-space bounds of the
/// depth samples that fall into it (`samples`, world positions), casters up to the scene
/// bounds; None when no sample falls into it. The outermost samples lie on the box's faces:
/// the main pass reads a pixel within half a texel outside its map as on its edge.
pub fn fit_to_samples(samples: &[Vec3], bounds: &Aabb, axes: LightAxes) -> Option<OrthoFit> {
    if samples.is_empty() {
        return None;
    }
    let (lo, hi) = samples.iter().fold((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)), |(a, b), p| {
        let q = axes.to_light(*p);
        (a.min(q), b.max(q))
    });
    let corners = Aabb { min: lo, max: hi }.corners().map(|q| axes.to_world(q));
    Some(fit_ortho_to_visible(&corners, bounds, axes))
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SplitScheme {
    Uniform,
    Log,
    Practical,
}

/// The K + 1 split distances from `near` to `far` (view depth along the camera's axis).
pub fn split_distances(near: f32, far: f32, cascades: usize, scheme: SplitScheme, lambda: f32) -> Vec<f32> {
    let k = cascades.max(1);
    (0..=k)
        .map(|i| {
            let t = i as f32 / k as f32;
            let uniform = near + (far - near) * t;
            let log = near * (far / near).powf(t);
            let d = match scheme {
                SplitScheme::Uniform => uniform,
                SplitScheme::Log => log,
                SplitScheme::Practical => lambda * log + (1.0 - lambda) * uniform,
            };
            // The ends exactly, whatever the rounding of powf.
            if i == 0 {
                near
            } else if i == k {
                far
            } else {
                d
            }
        })
        .collect()
}

/// Every cascade's map coordinates from a reference cascade's, per axis: the boxes share the
/// light's axes and differ only in centre and half extents, so with `q` the reference's
/// [0, 1] map coordinates of a point, cascade c's are `q * scale + offset`. The main pass then
/// takes `q` from the vertex shader and multiplies no matrix (not one per cascade read, picked
/// by a per-pixel index that llvmpipe gathers lane by lane). `reference` and `vp` are the two
/// cascades' light view-projections; None if their boxes do not share axes (the map
/// coordinates of one are then no per-axis scaling of the other's). In f64, so the scale and
/// offset carry no rounding of an f32 inverse.
pub fn scale_offset_from(reference: &Mat4, vp: &Mat4) -> Option<(Vec3, Vec3)> {
    let to_map = DMat4::from_translation(DVec3::splat(0.5)) * DMat4::from_scale(DVec3::splat(0.5));
    let m = (to_map * vp.as_dmat4()) * (to_map * reference.as_dmat4()).inverse();
    let scale = DVec3::new(m.x_axis.x, m.y_axis.y, m.z_axis.z);
    let off_diagonal = [m.x_axis.y, m.x_axis.z, m.y_axis.x, m.y_axis.z, m.z_axis.x, m.z_axis.y];
    let tolerance = 1e-4 * scale.abs().max_element();
    (off_diagonal.iter().all(|v| v.abs() <= tolerance) && m.w_axis.w.is_finite())
        .then(|| (scale.as_vec3(), m.w_axis.truncate().as_vec3()))
}

/// `--split-at`: the far end of each cascade, in view depth, as the user fixed them.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(transparent)]
pub struct SplitEnds(pub Vec<f32>);

/// Parses `--split-at`'s list: positive view depths, comma-separated, each past the one before.
pub fn parse_split_ends(s: &str) -> Result<SplitEnds, String> {
    let ends = s
        .split(',')
        .map(|v| match v.trim().parse::<f32>() {
            Ok(d) if d.is_finite() && d > 0.0 => Ok(d),
            _ => Err(format!("'{}' is not a positive view depth", v.trim())),
        })
        .collect::<Result<Vec<f32>, String>>()?;
    if let Some(w) = ends.windows(2).find(|w| w[1] <= w[0]) {
        return Err(format!("each cascade must end past the one before, and {} follows {}", w[1], w[0]));
    }
    Ok(SplitEnds(ends))
}

/// The K + 1 split distances of fixed ends: the first cascade starts at the near plane (or
/// at half its end, should the fitted near plane lie past it), the rest as given, even past
/// the far plane (the tutorials' cascades do not follow the camera's fitted range).
pub fn fixed_splits(near: f32, ends: &SplitEnds) -> Vec<f32> {
    let first = ends.0.first().map_or(near, |e| near.min(e * 0.5));
    std::iter::once(first).chain(ends.0.iter().copied()).collect()
}

/// How each cascade's box is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CascadeFit {
    /// The split's sub-frustum (its 8 corners), casters up to the scene bounds: the most
    /// texels for this frame, but the box changes size as the camera turns and shimmers.
    Tight,
    /// A sphere around the sub-frustum and the centre snapped to whole texels (F2): the box
    /// neither resizes nor crawls while the camera moves.
    Stable,
}

/// The box of the cascade between view depths `d0` and `d1`.
pub fn fit_cascade(
    camera: &Camera,
    aspect: f32,
    (d0, d1): (f32, f32),
    bounds: &Aabb,
    axes: LightAxes,
    fit: CascadeFit,
    size: u32,
) -> OrthoFit {
    let slice = Camera { near: d0, ..*camera };
    match fit {
        CascadeFit::Tight => fit_ortho_to_visible(&frustum_corners(&slice, aspect, d1), bounds, axes),
        CascadeFit::Stable => fit_ortho_snapped(&slice, aspect, d1, bounds, axes, size),
    }
}

/// The sub-frustum's corners, for tests and debug views.
pub fn sub_frustum(camera: &Camera, aspect: f32, d0: f32, d1: f32) -> [Vec3; 8] {
    frustum_corners(&Camera { near: d0, ..*camera }, aspect, d1)
}

/// How far the cascades reach this frame: the distance asked for (else the far plane),
/// within the camera's far plane and past its near plane (the planes are fitted to the scene
/// per frame, so a distance valid for the scene's camera can fall inside the fitted near).
pub fn shadow_distance(asked: Option<f32>, near: f32, far: f32) -> f32 {
    asked.unwrap_or(far).min(far).max(near * 1.01)
}

#[cfg(test)]
mod tests {

    /// The reach stays between the planes: a distance inside the near plane (which panicked
    /// "min > max" in the fit) is moved just past it, one past the far plane down to it.
    /// Map coordinates through the first box, scaled and offset per axis, land where the
    /// cascade's own matrix puts them; boxes turned against each other have no such relation.
    #[test]
    fn a_cascade_is_the_first_scaled_and_offset() {
        let axes = LightAxes::any(Vec3::new(-0.4, -1.0, -0.3));
        let first = OrthoFit { center: Vec3::new(1.0, 0.5, -2.0), axes, half: Vec3::new(2.0, 3.0, 10.0) };
        let other = OrthoFit { center: Vec3::new(-4.0, 2.0, 7.0), axes, half: Vec3::new(9.0, 7.0, 25.0) };
        let (a, b) = (first.view_projection(), other.view_projection());
        let (scale, offset) = scale_offset_from(&a, &b).unwrap();
        let map = |m: &Mat4, p: Vec3| m.project_point3(p) * 0.5 + 0.5;
        for p in [Vec3::ZERO, Vec3::new(3.0, -1.0, 2.0), Vec3::new(-6.0, 4.0, 11.0)] {
            let want = map(&b, p);
            let got = map(&a, p) * scale + offset;
            assert!((want - got).abs().max_element() < 1e-4, "{want} {got}");
        }
        let turned = OrthoFit { axes: LightAxes::any(Vec3::new(1.0, -1.0, 0.2)), ..other };
        assert!(scale_offset_from(&a, &turned.view_projection()).is_none());
    }

    /// A cascade is drawn when its depths, or the band before it, meet the seen depths: the
    /// tutorial's splits over a stage seen from 1 to 28 m draw three of five; a band that
    /// reaches back into the seen depths brings the next cascade back; nothing seen, none.
    #[test]
    fn only_cascades_that_see_the_scene_are_drawn() {
        let splits = [0.1, 10.0, 20.0, 50.0, 250.0, 500.0];
        assert_eq!(cascades_in_view(&splits, 0.0, Some((1.0, 28.0))), [true, true, true, false, false]);
        assert_eq!(cascades_in_view(&splits, 0.0, Some((60.0, 70.0))), [false, false, false, true, false]);
        // The band of cascade 2 (20–50 m) starts at 50 − 0.1·30 = 47 m: seen depths to 48 m
        // reach it, so cascade 3 is read there.
        assert_eq!(cascades_in_view(&splits, 0.1, Some((1.0, 48.0))), [true, true, true, true, false]);
        assert_eq!(cascades_in_view(&splits, 0.1, Some((1.0, 46.0))), [true, true, true, false, false]);
        assert_eq!(cascades_in_view(&splits, 0.1, None), [false; 5]);
    }

    /// Fixed ends are taken as given, the first cascade from the near plane; lists that are
    /// not increasing positive depths are refused with the pair or value at fault.
    #[test]
    fn fixed_splits_start_at_the_near_plane() {
        let ends = parse_split_ends("10, 20,50,250,500").unwrap();
        assert_eq!(fixed_splits(0.1, &ends), vec![0.1, 10.0, 20.0, 50.0, 250.0, 500.0]);
        assert_eq!(fixed_splits(30.0, &parse_split_ends("10,20").unwrap()), vec![5.0, 10.0, 20.0]);
        assert!(parse_split_ends("10,10").unwrap_err().contains("10 follows 10"));
        assert!(parse_split_ends("10,-5").unwrap_err().contains("'-5'"));
        assert!(parse_split_ends("10,,20").is_err());
    }

    #[test]
    fn the_shadow_distance_stays_between_the_planes() {
        assert_eq!(shadow_distance(Some(3.0), 5.9, 100.0), 5.9 * 1.01);
        assert_eq!(shadow_distance(Some(30.0), 5.9, 100.0), 30.0);
        assert_eq!(shadow_distance(Some(300.0), 5.9, 100.0), 100.0);
        assert_eq!(shadow_distance(None, 5.9, 100.0), 100.0);
    }
    use super::*;
    use crate::projection::psm::tests::{large_bounds, street_camera};

    #[test]
    fn splits_are_monotonic_and_span_near_to_far() {
        for scheme in [SplitScheme::Uniform, SplitScheme::Log, SplitScheme::Practical] {
            for k in 1..=8 {
                for lambda in [0.0, 0.3, 0.75, 1.0] {
                    let s = split_distances(0.1, 300.0, k, scheme, lambda);
                    assert_eq!(s.len(), k + 1);
                    assert_eq!((s[0], s[k]), (0.1, 300.0));
                    assert!(s.windows(2).all(|w| w[1] > w[0]), "{scheme:?} K={k} λ={lambda}: {s:?}");
                }
            }
        }
    }

    /// B4 on the CPU: a camera 5 m from a stage sees it from about 4 m on, so the range starts
    /// there, not at the near plane; a camera looking away sees nothing.
    #[test]
    fn the_visible_range_starts_at_the_stage_not_at_the_near_plane() {
        let bounds = Aabb { min: Vec3::new(-1.0, 0.0, -1.0), max: Vec3::new(1.0, 1.0, 1.0) };
        let camera = Camera {
            eye: Vec3::new(0.0, 0.5, 5.0),
            target: Vec3::new(0.0, 0.5, 0.0),
            up: Vec3::Y,
            fov_y_deg: 45.0,
            near: 0.05,
            far: 100.0,
        };
        let (lo, hi) = visible_depth_range(&camera, 1.0, 100.0, &[bounds]).unwrap();
        assert!((lo - 4.0).abs() < 1e-3 && (hi - 6.0 * (1.0 + RANGE_MARGIN)).abs() < 1e-3, "{lo}..{hi}");
        let away = Camera { target: Vec3::new(0.0, 0.5, 10.0), ..camera };
        assert_eq!(visible_depth_range(&away, 1.0, 100.0, &[bounds]), None);
        // A flat ground's box is seen only where the frustum's lower plane meets it; the
        // scene's box (ground and the air above it) from much nearer.
        let eye = Camera { eye: Vec3::new(0.0, 1.5, 20.0), target: Vec3::new(0.0, 1.0, 0.0), ..camera };
        let ground = Aabb { min: Vec3::new(-20.0, 0.0, -20.0), max: Vec3::new(20.0, 0.0, 20.0) };
        let scene = Aabb { max: Vec3::new(20.0, 5.0, 20.0), ..ground };
        let (g, _) = visible_depth_range(&eye, 1.0, 100.0, &[ground]).unwrap();
        let (s, _) = visible_depth_range(&eye, 1.0, 100.0, &[scene]).unwrap();
        assert!(g > 3.0 * s, "ground from {g} m, scene box from {s} m");
        assert_eq!(clamp_range(3.0, 2.0, 0.1, 10.0), None);
    }

    /// Snapped ranges enclose the measured one, and a range that moves a little keeps the
    /// same snapped ends.
    #[test]
    fn snapped_ranges_enclose_and_hold_still() {
        let (lo, hi) = snap_range((6.57, 20.9), 0.05, 22.0);
        assert!(lo <= 6.57 && lo > 6.57 / 2f32.powf(1.0 / 8.0) && (20.9..=22.0).contains(&hi), "{lo}..{hi}");
        assert_eq!(snap_range((6.6, 20.8), 0.05, 22.0), (lo, hi));
    }

    #[test]
    fn practical_is_uniform_at_lambda_0_and_log_at_lambda_1() {
        for k in 1..=8 {
            let (u, l) = (
                split_distances(0.5, 800.0, k, SplitScheme::Uniform, 0.0),
                split_distances(0.5, 800.0, k, SplitScheme::Log, 0.0),
            );
            let (p0, p1) = (
                split_distances(0.5, 800.0, k, SplitScheme::Practical, 0.0),
                split_distances(0.5, 800.0, k, SplitScheme::Practical, 1.0),
            );
            for i in 0..=k {
                assert!((p0[i] - u[i]).abs() < 1e-3 && (p1[i] - l[i]).abs() < 1e-3 * l[i]);
            }
        }
    }

    /// Every point of a split's sub-frustum lies inside its cascade's box, for both fits.
    #[test]
    fn every_sub_frustum_point_is_inside_its_cascade() {
        let (bounds, camera) = (large_bounds(), street_camera());
        let axes = LightAxes::any(Vec3::new(-0.6, -0.7, -0.25));
        let s = split_distances(0.1, 400.0, 4, SplitScheme::Practical, 0.75);
        for fit in [CascadeFit::Tight, CascadeFit::Stable] {
            for i in 0..4 {
                let f = fit_cascade(&camera, 16.0 / 9.0, (s[i], s[i + 1]), &bounds, axes, fit, 1024);
                let c = sub_frustum(&camera, 16.0 / 9.0, s[i], s[i + 1]);
                // Corners and points inside the sub-frustum (convex: their mixes).
                for a in 0..8 {
                    for b in 0..8 {
                        let p = c[a].lerp(c[b], 0.37);
                        let q = f.axes.to_light(p - f.center).abs();
                        assert!(
                            q.x <= f.half.x * 1.0001 + 1e-3 && q.y <= f.half.y * 1.0001 + 1e-3,
                            "{fit:?} cascade {i}: {p} outside"
                        );
                        assert!(
                            q.z <= f.half.z * 1.0001 + 1e-3 || !bounds.contains(p),
                            "{fit:?} cascade {i}: {p} clipped in depth"
                        );
                    }
                }
            }
        }
    }
}
