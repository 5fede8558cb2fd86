//! Procedural primitives with exact normals: flat-shaded boxes, smooth spheres, tori and
//! cylinders, subdivided planes.

use std::f32::consts::TAU;

use glam::Vec3;

use super::Mesh;

/// Accumulates triangles for one object.
pub struct MeshBuilder {
    mesh: Mesh,
}

impl MeshBuilder {
    pub fn new(name: &str, albedo: Vec3) -> MeshBuilder {
        MeshBuilder { mesh: Mesh { name: name.into(), positions: vec![], normals: vec![], indices: vec![], albedo } }
    }

    pub fn finish(self) -> Mesh {
        self.mesh
    }

    fn vertex(&mut self, p: Vec3, n: Vec3) -> u32 {
        self.mesh.positions.push(p);
        self.mesh.normals.push(n);
        self.mesh.positions.len() as u32 - 1
    }

    /// A quad subdivided `n`×`n`, spanned by `u` and `v` from corner `origin`, facing u×v.
    pub fn quad(mut self, origin: Vec3, u: Vec3, v: Vec3, n: u32) -> Self {
        let normal = u.cross(v).normalize();
        let base = self.mesh.positions.len() as u32;
        for j in 0..=n {
            for i in 0..=n {
                self.vertex(origin + u * (i as f32 / n as f32) + v * (j as f32 / n as f32), normal);
            }
        }
        for j in 0..n {
            for i in 0..n {
                let a = base + j * (n + 1) + i;
                let (b, c, d) = (a + 1, a + n + 1, a + n + 2);
                self.mesh.indices.extend_from_slice(&[a, b, d, a, d, c]);
            }
        }
        self
    }

    /// An axis-aligned box with centre `c` and half extents `h`, flat normals.
    pub fn cuboid(self, c: Vec3, h: Vec3) -> Self {
        let (x, y, z) = (Vec3::X * h.x * 2.0, Vec3::Y * h.y * 2.0, Vec3::Z * h.z * 2.0);
        let lo = c - h;
        let hi = c + h;
        self.quad(lo, x, z, 1) // bottom (-Y)
            .quad(Vec3::new(lo.x, hi.y, lo.z), z, x, 1) // top (+Y)
            .quad(lo, y, x, 1) // -Z
            .quad(Vec3::new(lo.x, lo.y, hi.z), x, y, 1) // +Z
            .quad(lo, z, y, 1) // -X
            .quad(Vec3::new(hi.x, lo.y, lo.z), y, z, 1) // +X
    }

    /// A box with centre `c` and half extents `h`, turned by `rotation` about its centre.
    pub fn turned_cuboid(mut self, c: Vec3, h: Vec3, rotation: glam::Quat) -> Self {
        let part = MeshBuilder::new("", self.mesh.albedo).cuboid(Vec3::ZERO, h).finish();
        let base = self.mesh.positions.len() as u32;
        for (p, n) in part.positions.iter().zip(&part.normals) {
            self.vertex(c + rotation * *p, rotation * *n);
        }
        self.mesh.indices.extend(part.indices.iter().map(|i| base + i));
        self
    }

    /// A box resting on y = `floor` with footprint centre (x, z).
    pub fn block(self, x: f32, z: f32, floor: f32, size: Vec3) -> Self {
        self.cuboid(Vec3::new(x, floor + size.y * 0.5, z), size * 0.5)
    }

    pub fn sphere(mut self, c: Vec3, r: f32, segments: u32, rings: u32) -> Self {
        let base = self.mesh.positions.len() as u32;
        for j in 0..=rings {
            let theta = std::f32::consts::PI * j as f32 / rings as f32;
            for i in 0..=segments {
                let phi = TAU * i as f32 / segments as f32;
                let n = Vec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin());
                self.vertex(c + n * r, n);
            }
        }
        self.grid_indices(base, segments, rings, true);
        self
    }

    /// A torus around the Y axis: ring radius `big`, tube radius `small`.
    pub fn torus(mut self, c: Vec3, big: f32, small: f32, segments: u32, sides: u32) -> Self {
        let base = self.mesh.positions.len() as u32;
        for j in 0..=sides {
            let a = TAU * j as f32 / sides as f32;
            for i in 0..=segments {
                let b = TAU * i as f32 / segments as f32;
                let ring = Vec3::new(b.cos(), 0.0, b.sin());
                let n = ring * a.cos() + Vec3::Y * a.sin();
                self.vertex(c + ring * big + n * small, n);
            }
        }
        self.grid_indices(base, segments, sides, false);
        self
    }

    /// A closed cylinder standing on `base_centre`, smooth sides, flat caps.
    pub fn cylinder(mut self, base_centre: Vec3, r: f32, height: f32, segments: u32) -> Self {
        let base = self.mesh.positions.len() as u32;
        for j in 0..=1 {
            for i in 0..=segments {
                let a = TAU * i as f32 / segments as f32;
                let n = Vec3::new(a.cos(), 0.0, -a.sin());
                self.vertex(base_centre + n * r + Vec3::Y * height * j as f32, n);
            }
        }
        self.grid_indices(base, segments, 1, true);
        for (y, n) in [(0.0, -Vec3::Y), (height, Vec3::Y)] {
            let centre = self.vertex(base_centre + Vec3::Y * y, n);
            let first = self.mesh.positions.len() as u32;
            for i in 0..=segments {
                let a = TAU * i as f32 / segments as f32;
                self.vertex(base_centre + Vec3::new(a.cos() * r, y, -a.sin() * r), n);
            }
            for i in 0..segments {
                let (p, q) = (first + i, first + i + 1);
                if n.y > 0.0 {
                    self.mesh.indices.extend_from_slice(&[centre, p, q]);
                } else {
                    self.mesh.indices.extend_from_slice(&[centre, q, p]);
                }
            }
        }
        self
    }

    /// Triangles over a (segments+1)×(rows+1) vertex grid; winding chosen so faces point
    /// along the stored normals (counter-clockwise seen from outside).
    fn grid_indices(&mut self, base: u32, segments: u32, rows: u32, flip: bool) {
        let w = segments + 1;
        for j in 0..rows {
            for i in 0..segments {
                let a = base + j * w + i;
                let (b, c, d) = (a + 1, a + w, a + w + 1);
                if flip {
                    self.mesh.indices.extend_from_slice(&[a, b, d, a, d, c]);
                } else {
                    self.mesh.indices.extend_from_slice(&[a, d, b, a, c, d]);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Counter-clockwise winding seen from outside: the geometric normal agrees with the
    /// stored vertex normal (back-face culling and the reference's normal offset rely on it).
    fn winding_matches_normals(m: &Mesh) -> bool {
        m.indices.chunks_exact(3).all(|t| {
            let [a, b, c] = [0, 1, 2].map(|k| m.positions[t[k] as usize]);
            let g = (b - a).cross(c - a);
            let n = m.normals[t[0] as usize] + m.normals[t[1] as usize] + m.normals[t[2] as usize];
            g.length() < 1e-6 || g.dot(n) > 0.0
        })
    }

    #[test]
    fn primitives_wind_counter_clockwise_from_outside() {
        let b = || MeshBuilder::new("t", Vec3::ONE);
        assert!(winding_matches_normals(&b().cuboid(Vec3::ZERO, Vec3::new(1.0, 2.0, 3.0)).finish()), "cuboid");
        assert!(winding_matches_normals(&b().sphere(Vec3::X * 5.0, 1.0, 16, 8).finish()), "sphere");
        assert!(winding_matches_normals(&b().torus(Vec3::Z * 5.0, 1.0, 0.3, 16, 8).finish()), "torus");
        assert!(winding_matches_normals(&b().cylinder(Vec3::ZERO, 0.5, 2.0, 12).finish()), "cylinder");
        assert!(winding_matches_normals(&b().quad(Vec3::ZERO, Vec3::X, -Vec3::Z, 4).finish()), "quad");
    }
}
