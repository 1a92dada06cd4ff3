//! Exact volume, centre of mass and second moments of the solid a closed, consistently oriented
//! triangle mesh bounds, by summing signed tetrahedra (valid for non-convex shapes and cavities).

use stage_api::MassProperties;

use crate::mesh::TriMesh;
use crate::vec3::{self, Vec3};

/// Mass properties of a solid at density 1, with its centre of mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solid {
    /// m³
    pub volume: f64,
    /// m, in the mesh's frame
    pub centre_of_mass: Vec3,
    /// `∫ (x−c)_i (x−c)_j dV` about the centre of mass, m⁵
    pub second_moments: [[f64; 3]; 3],
}

impl Solid {
    pub fn mass_properties(&self) -> MassProperties {
        MassProperties { volume: self.volume, second_moments: self.second_moments }
    }
}

/// Accumulates ∫1, ∫x and ∫x xᵀ over a set of volume elements, then moves the second moments to
/// the centre of mass. Shared by the exact and the voxel method.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Moments {
    pub volume: f64,
    pub first: Vec3,
    pub second: [[f64; 3]; 3],
}

impl Moments {
    /// The solid, with `origin` (the point the moments were taken about) added back.
    pub fn solid(&self, origin: Vec3) -> Solid {
        let v = self.volume;
        let c = if v != 0.0 { vec3::scale(self.first, 1.0 / v) } else { [0.0; 3] };
        let mut s = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                // Parallel-axis shift: ∫(x−c)(x−c)ᵀ = ∫x xᵀ − V c cᵀ.
                s[i][j] = self.second[i][j] - v * c[i] * c[j];
            }
        }
        Solid { volume: v, centre_of_mass: vec3::add(c, origin), second_moments: s }
    }
}

/// Exact mass properties of the solid bounded by `mesh`, which must be closed and consistently
/// oriented (counter-clockwise from outside gives a positive volume; an inside-out surface gives
/// the negated volume).
pub fn solid_of(mesh: &TriMesh) -> Solid {
    // Integrating about a point near the mesh keeps the tetrahedra small and the sums accurate
    // for meshes far from the origin.
    let origin = mesh.aabb().centre();
    let mut m = Moments::default();
    for &t in &mesh.triangles {
        let [a, b, c] = mesh.corners(t).map(|p| vec3::sub(p, origin));
        // Tetrahedron (0, a, b, c): 6V = det[a b c].
        let det = vec3::dot(a, vec3::cross(b, c));
        m.volume += det / 6.0;
        let sum = vec3::add(vec3::add(a, b), c);
        for k in 0..3 {
            m.first[k] += det / 24.0 * sum[k];
        }
        // ∫ x_i x_j over the tetrahedron = det/120 · (Σ_corners p_i p_j + S_i S_j), S = a+b+c.
        for i in 0..3 {
            for j in i..3 {
                let v = det / 120.0 * (a[i] * a[j] + b[i] * b[j] + c[i] * c[j] + sum[i] * sum[j]);
                m.second[i][j] += v;
            }
        }
    }
    for i in 0..3 {
        for j in 0..i {
            m.second[i][j] = m.second[j][i];
        }
    }
    m.solid(origin)
}

/// Volume and second moments about the centre of mass of the closed surface given by
/// `vertices` and counter-clockwise `triangles`.
pub fn mass_properties(vertices: &[Vec3], triangles: &[[u32; 3]]) -> MassProperties {
    solid_of(&TriMesh::new(vertices.to_vec(), triangles.to_vec())).mass_properties()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generators::cuboid::cuboid;

    #[test]
    fn unit_cube_exactly() {
        let s = solid_of(&cuboid([1.0, 1.0, 1.0]));
        assert!((s.volume - 1.0).abs() < 1e-12);
        assert!((s.centre_of_mass[1] - 0.5).abs() < 1e-12);
        for i in 0..3 {
            assert!((s.second_moments[i][i] - 1.0 / 12.0).abs() < 1e-12);
        }
        assert!(s.second_moments[0][1].abs() < 1e-12);
    }

    #[test]
    fn inside_out_negates_volume() {
        let mut m = cuboid([0.5, 0.2, 0.3]);
        m.flip();
        assert!((solid_of(&m).volume + 0.03).abs() < 1e-12);
    }
}
