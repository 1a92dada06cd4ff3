//! The solid a closed, consistently oriented triangle mesh bounds: its volume, centre of mass and
//! second moments (integrated by `stage_api::mass::Moments`).

use stage_api::mass::Moments;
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

impl Solid {
    /// The solid whose moments about `origin` are `m`.
    pub fn from_moments(m: &Moments, origin: Vec3) -> Solid {
        let (mp, c) = m.about_centre();
        Solid { volume: mp.volume, centre_of_mass: vec3::add(c, origin), second_moments: mp.second_moments }
    }
}

/// Exact mass properties of the solid bounded by `mesh`, which must be closed and consistently
/// oriented (counter-clockwise from outside gives a positive volume; an inside-out surface gives
/// the negated volume).
pub fn solid_of(mesh: &TriMesh) -> Solid {
    // Integrating about a point near the mesh keeps the tetrahedra small and the sums accurate
    // for meshes far from the origin.
    let origin = mesh.aabb().centre();
    Solid::from_moments(&Moments::of_closed_mesh(&mesh.vertices, &mesh.triangles, origin), origin)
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
