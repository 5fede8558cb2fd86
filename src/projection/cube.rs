//! Point light: six perspective projections, one per cube-map face (P1-P7).
//!
//! GL defines which direction lands on which texel of which face in the cube-map table
//! (OpenGL 4.5 core, table 8.19). For a direction r the face is picked by the major axis and
//!
//! | face | target                        | sc  | tc  | ma  |
//! |------|-------------------------------|-----|-----|-----|
//! | +X   | GL_TEXTURE_CUBE_MAP_POSITIVE_X | -rz | -ry | rx  |
//! | -X   | GL_TEXTURE_CUBE_MAP_NEGATIVE_X | +rz | -ry | rx  |
//! | +Y   | GL_TEXTURE_CUBE_MAP_POSITIVE_Y | +rx | +rz | ry  |
//! | -Y   | GL_TEXTURE_CUBE_MAP_NEGATIVE_Y | +rx | -rz | ry  |
//! | +Z   | GL_TEXTURE_CUBE_MAP_POSITIVE_Z | +rx | -ry | rz  |
//! | -Z   | GL_TEXTURE_CUBE_MAP_NEGATIVE_Z | -rx | -ry | rz  |
//!
//! with s = (sc/|ma| + 1)/2, t = (tc/|ma| + 1)/2. A face rendered through a camera maps its
//! view-space x to s and y to t (framebuffer row 0 is t = 0), so each face's camera looks
//! along its axis (P2) and is rotated about it (P4) until its right vector is the table's sc
//! axis and its up vector the tc axis: +X looks along +X with up = -Y (then right = -Z), and
//! so on in [`FACES`]. The field of view is 90° with aspect 1 (P5), so the six frusta tile
//! the sphere of directions exactly.

use glam::{Mat4, Vec3};

/// One face's camera axes: the view direction D (P2) and the up vector that realises GL's
/// rotation for that face (P4). The right vector is forward × up.
#[derive(Clone, Copy, Debug)]
pub struct FaceAxes {
    pub name: &'static str,
    pub forward: Vec3,
    pub up: Vec3,
}

/// In the order of the GL targets GL_TEXTURE_CUBE_MAP_POSITIVE_X + i.
pub const FACES: [FaceAxes; 6] = [
    FaceAxes { name: "+X", forward: Vec3::X, up: Vec3::NEG_Y },
    FaceAxes { name: "-X", forward: Vec3::NEG_X, up: Vec3::NEG_Y },
    FaceAxes { name: "+Y", forward: Vec3::Y, up: Vec3::Z },
    FaceAxes { name: "-Y", forward: Vec3::NEG_Y, up: Vec3::NEG_Z },
    FaceAxes { name: "+Z", forward: Vec3::Z, up: Vec3::NEG_Y },
    FaceAxes { name: "-Z", forward: Vec3::NEG_Z, up: Vec3::NEG_Y },
];

/// One face's fitted projection.
#[derive(Clone, Copy, Debug)]
pub struct CubeFace {
    pub face: usize,
    pub view: Mat4,
    pub projection: Mat4,
    pub near: f32,
    pub far: f32,
}

impl CubeFace {
    pub fn view_projection(&self) -> Mat4 {
        self.projection * self.view
    }
}

/// The view of face `face` for a light at `light`.
pub fn face_view(light: Vec3, face: usize) -> Mat4 {
    let a = FACES[face];
    glam::camera::rh::view::look_to_mat4(light, a.forward, a.up)
}

/// 90° field of view, aspect 1 (P5).
pub fn face_projection(near: f32, far: f32) -> Mat4 {
    glam::camera::rh::proj::opengl::perspective(std::f32::consts::FRAC_PI_2, 1.0, near, far)
}

/// GL's own cube-map lookup, written from the table above: which face and (s, t) the
/// direction `r` reads. Used to check the face cameras, never to build them.
pub fn gl_cube_lookup(r: Vec3) -> (usize, f32, f32) {
    let a = r.abs();
    let (face, sc, tc, ma) = if a.x >= a.y && a.x >= a.z {
        if r.x > 0.0 {
            (0, -r.z, -r.y, a.x)
        } else {
            (1, r.z, -r.y, a.x)
        }
    } else if a.y >= a.z {
        if r.y > 0.0 {
            (2, r.x, r.z, a.y)
        } else {
            (3, r.x, -r.z, a.y)
        }
    } else if r.z > 0.0 {
        (4, r.x, -r.y, a.z)
    } else {
        (5, -r.x, -r.y, a.z)
    };
    (face, (sc / ma + 1.0) * 0.5, (tc / ma + 1.0) * 0.5)
}

/// Which points the far plane is fitted to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FitPoints {
    /// The 8 corners of the scene's bounding box (P7): cheap, slightly conservative.
    Bounds,
    /// Every vertex of the scene (P6): tight, costs a pass over the geometry.
    Vertices,
}

/// Headroom on far: the farthest receiver lies exactly on the fitted far plane (the ground
/// straight below the light, on the -Y face), and the polygon offset of the shadow pass pushes
/// it behind, so without a margin it would be clipped away.
pub const FAR_MARGIN: f32 = 0.01;

/// P6/P7: per face, `far = max_V |(V - C)·D|` over `points` (C the light, D the face's
/// axis), plus [`FAR_MARGIN`], and the given `near`. A face whose far would not exceed near
/// (nothing in front of it) gets far = 2·near so its projection stays valid.
pub fn fit_point_faces(light: Vec3, points: &[Vec3], near: f32) -> [CubeFace; 6] {
    std::array::from_fn(|face| {
        let d = FACES[face].forward;
        let far = points.iter().map(|v| (*v - light).dot(d).abs()).fold(0.0f32, f32::max);
        let far = (far * (1.0 + FAR_MARGIN)).max(2.0 * near);
        CubeFace { face, view: face_view(light, face), projection: face_projection(near, far), near, far }
    })
}

/// P6's `near` = the smallest distance from the light to the scene. Inside a 90° face a
/// point at distance d lies at depth at least d/√3 along the face's axis (the frustum's
/// corner ray), so near = d/√3 clips nothing; `floor` keeps the depth precision sane when the
/// light touches geometry.
pub fn near_from_distance(distance: f32, floor: f32) -> f32 {
    (distance / 3f32.sqrt()).max(floor)
}

/// The smallest distance from `p` to any of `triangles` (exact, point-to-triangle).
pub fn distance_to_triangles(p: Vec3, triangles: impl Iterator<Item = [Vec3; 3]>) -> f32 {
    triangles.map(|t| closest_point_on_triangle(p, t).distance(p)).fold(f32::INFINITY, f32::min)
}

/// Closest point on a triangle (Ericson, Real-Time Collision Detection, 5.1.5).
pub fn closest_point_on_triangle(p: Vec3, [a, b, c]: [Vec3; 3]) -> Vec3 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// The window-space depth (0..1) a point at distance `ma` along a face's axis gets from
/// that face's projection: the value the main pass compares against (glsl/point_shadows/
/// main.frag computes the same from the face's own near and far).
pub fn face_depth(near: f32, far: f32, ma: f32) -> f32 {
    let ndc = (far + near) / (far - near) - 2.0 * far * near / ((far - near) * ma);
    ndc * 0.5 + 0.5
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Aabb, MeshBuilder};

    /// P4: for every face, the direction through texel (s, t) of the face's camera is the
    /// direction GL's table sends to that same face and texel.
    #[test]
    fn face_cameras_match_the_gl_cube_map_table() {
        let light = Vec3::new(0.3, -1.2, 2.5);
        let faces = fit_point_faces(light, &[light + Vec3::splat(10.0)], 0.1);
        for f in &faces {
            let inv = f.view_projection().inverse();
            for j in 0..16 {
                for i in 0..16 {
                    let (s, t) = ((i as f32 + 0.5) / 16.0, (j as f32 + 0.5) / 16.0);
                    let world = inv.project_point3(Vec3::new(2.0 * s - 1.0, 2.0 * t - 1.0, 0.5));
                    let (face, s2, t2) = gl_cube_lookup(world - light);
                    assert_eq!(face, f.face, "texel ({s},{t}) of face {}", FACES[f.face].name);
                    assert!(
                        (s - s2).abs() < 1e-4 && (t - t2).abs() < 1e-4,
                        "face {} ({s},{t}) -> ({s2},{t2})",
                        FACES[f.face].name
                    );
                }
            }
        }
    }

    /// P5: 90° on both axes: the frustum edges are the cube's diagonals.
    #[test]
    fn faces_have_a_ninety_degree_square_frustum() {
        let f = fit_point_faces(Vec3::ZERO, &[Vec3::splat(5.0)], 0.1)[0];
        let inv = f.view_projection().inverse();
        let corner = inv.project_point3(Vec3::new(1.0, 1.0, 0.0)).normalize();
        // +X face: the corner direction has |x| = |y| = |z|.
        assert!((corner.x.abs() - corner.y.abs()).abs() < 1e-4 && (corner.x.abs() - corner.z.abs()).abs() < 1e-4);
    }

    /// P7 = P6 for a box: the corner fit and the vertex fit give the same near/far.
    #[test]
    fn bounds_fit_equals_vertex_fit_for_a_box() {
        let mesh =
            MeshBuilder::new("box", Vec3::ONE).cuboid(Vec3::new(1.0, 0.5, -2.0), Vec3::new(2.0, 0.5, 1.5)).finish();
        let bounds = Aabb::from_points(mesh.positions.iter().copied());
        for light in [Vec3::new(0.0, 4.0, 0.0), Vec3::new(1.0, 0.5, -2.0), Vec3::new(-6.0, 1.0, 3.0)] {
            let near = near_from_distance(distance_to_triangles(light, mesh.triangles()), 0.01);
            let by_corners = fit_point_faces(light, &bounds.corners(), near);
            let by_vertices = fit_point_faces(light, &mesh.positions, near);
            for (a, b) in by_corners.iter().zip(&by_vertices) {
                assert_eq!((a.near, a.far), (b.near, b.far), "face {}", FACES[a.face].name);
            }
        }
    }

    /// P6 is tight, not only containing: on a sphere mesh (whose vertices are not its box
    /// corners) each face's far is exactly max |(V − C)·D| · (1 + FAR_MARGIN) over the
    /// vertices. P7's corners give the very same far: D is a coordinate axis, and the box's
    /// extreme along an axis is some vertex's, so for cube faces P7 costs nothing.
    #[test]
    fn vertex_fit_is_exactly_the_farthest_vertex_and_the_corner_fit_the_same() {
        let mesh = MeshBuilder::new("sphere", Vec3::ONE).sphere(Vec3::new(2.0, 1.0, -1.0), 1.5, 48, 24).finish();
        let bounds = Aabb::from_points(mesh.positions.iter().copied());
        let light = Vec3::new(-3.0, 4.0, 2.0);
        let by_vertices = fit_point_faces(light, &mesh.positions, 0.05);
        let by_corners = fit_point_faces(light, &bounds.corners(), 0.05);
        for (v, c) in by_vertices.iter().zip(&by_corners) {
            let d = FACES[v.face].forward;
            let exact =
                mesh.positions.iter().map(|p| (*p - light).dot(d).abs()).fold(0.0f32, f32::max) * (1.0 + FAR_MARGIN);
            assert!(
                (v.far - exact).abs() <= 1e-5 * exact,
                "face {}: far {} against {exact}",
                FACES[v.face].name,
                v.far
            );
            assert!(
                (c.far - v.far).abs() <= 1e-5 * v.far,
                "face {}: corners {} against vertices {}",
                FACES[v.face].name,
                c.far,
                v.far
            );
        }
    }

    /// P6: far contains every corner: each corner's depth along each face axis is ≤ far,
    /// and for the corners that lie inside a face's frustum, their depth maps inside [0, 1].
    #[test]
    fn far_contains_every_corner() {
        let bounds = Aabb { min: Vec3::new(-7.0, 0.0, -7.0), max: Vec3::new(7.0, 4.0, 7.0) };
        let light = Vec3::new(1.0, 5.5, 1.2);
        let faces = fit_point_faces(light, &bounds.corners(), 0.05);
        for f in &faces {
            for c in bounds.corners() {
                let depth = (c - light).dot(FACES[f.face].forward);
                assert!(depth.abs() <= f.far + 1e-4);
                let clip = f.view_projection() * c.extend(1.0);
                if clip.w > 0.0 && clip.x.abs() <= clip.w && clip.y.abs() <= clip.w {
                    assert!(
                        clip.z <= clip.w * (1.0 + 1e-5),
                        "corner {c} clipped by far of face {}",
                        FACES[f.face].name
                    );
                }
            }
        }
    }

    #[test]
    fn near_from_distance_clips_nothing_inside_a_face() {
        // A point at distance d exactly on a frustum corner ray has depth d/√3.
        let d = 3.0;
        let p = Vec3::new(1.0, 1.0, 1.0).normalize() * d;
        let near = near_from_distance(d, 0.0);
        assert!((p.x - near).abs() < 1e-5);
    }

    #[test]
    fn face_depth_matches_the_projection_matrix() {
        let (n, f) = (0.3, 17.0);
        let proj = face_projection(n, f);
        for ma in [0.3, 1.0, 5.0, 16.9] {
            let clip = proj * glam::Vec4::new(0.0, 0.0, -ma, 1.0);
            let expect = clip.z / clip.w * 0.5 + 0.5;
            assert!((face_depth(n, f, ma) - expect).abs() < 1e-5);
        }
    }

    #[test]
    fn closest_point_regions() {
        let t = [Vec3::ZERO, Vec3::X, Vec3::Y];
        assert!((closest_point_on_triangle(Vec3::new(0.2, 0.2, 3.0), t) - Vec3::new(0.2, 0.2, 0.0)).length() < 1e-6);
        assert_eq!(closest_point_on_triangle(Vec3::new(-1.0, -1.0, 0.0), t), Vec3::ZERO);
        assert!((closest_point_on_triangle(Vec3::new(1.0, 1.0, 0.0), t) - Vec3::new(0.5, 0.5, 0.0)).length() < 1e-6);
    }
}
