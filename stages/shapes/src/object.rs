//! From a raw mesh to an object: clean-up, the choice between exact and voxel mass properties,
//! recentring on the centre of mass, and the surface point cloud.

use crate::error::MeshProblem;
use crate::mass::{solid_of, Solid};
use crate::mesh::{Aabb, TriMesh};
use crate::rest_pose::{posed, rotate_moments, RestPose, IDENTITY};
use crate::sample::sample_surface;
use crate::topology::edge_report;
use crate::vec3::{self, Vec3};
use crate::winding::voxel_solid;

/// How an object's mass properties were computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Signed tetrahedra over a closed, consistently oriented surface.
    Exact,
    /// Voxel grid filled by winding number, for surfaces with holes or bad edges.
    Voxel,
}

impl Method {
    pub fn name(&self) -> &'static str {
        match self {
            Method::Exact => "exact",
            Method::Voxel => "voxel",
        }
    }
}

/// A finished object, in its centre-of-mass frame.
#[derive(Debug, Clone)]
pub struct ShapeObject {
    pub id: String,
    pub family: String,
    pub source: String,
    /// The mesh, translated so the centre of mass is the origin.
    pub mesh: TriMesh,
    /// Mass properties at density 1; `centre_of_mass` is the origin (up to rounding).
    pub solid: Solid,
    pub bounds: Aabb,
    pub method: Method,
    pub points: Vec<Vec3>,
    /// Repairs made on the way, for the log.
    pub repairs: Repairs,
}

/// What was changed about a mesh before its mass properties were computed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Repairs {
    pub degenerate_dropped: usize,
    /// The surface was closed but inside out, and was turned right side out.
    pub turned_outside_in: bool,
    /// Times an imported mesh tipped over on its way from the file's pose to its resting pose.
    pub tipped: usize,
}

/// The solid a mesh bounds and how it was found; may reorient the mesh (see [`Repairs`]).
pub fn solid_for(mesh: &mut TriMesh, voxel_size: f64, repairs: &mut Repairs) -> Result<(Solid, Method), MeshProblem> {
    let size = mesh.aabb().diagonal();
    // Below this a "volume" is rounding noise: e.g. a flat sheet of back-to-back triangles.
    let negligible = 1e-9 * size * size * size;
    if edge_report(mesh).is_closed() {
        let mut s = solid_of(mesh);
        if s.volume < 0.0 {
            mesh.flip();
            repairs.turned_outside_in = true;
            s = solid_of(mesh);
        }
        if s.volume <= negligible {
            return Err(MeshProblem::NoVolume { voxel_size });
        }
        Ok((s, Method::Exact))
    } else {
        let s = voxel_solid(mesh, voxel_size)?;
        if s.volume <= negligible {
            return Err(MeshProblem::NoVolume { voxel_size });
        }
        Ok((s, Method::Voxel))
    }
}

/// Everything after the mesh exists: checks, clean-up, mass properties, recentring, sampling.
/// `points_rng` is the object's own stream, so point clouds do not depend on other objects.
pub fn build_object<R: rand::Rng>(
    id: String,
    family: String,
    source: String,
    mut mesh: TriMesh,
    voxel_size: f64,
    points: usize,
    points_rng: &mut R,
) -> Result<ShapeObject, MeshProblem> {
    mesh.check()?;
    let mut repairs = Repairs { degenerate_dropped: mesh.drop_degenerate(), ..Repairs::default() };
    mesh.check()?;
    let (mut solid, method) = solid_for(&mut mesh, voxel_size, &mut repairs)?;
    mesh.translate(vec3::scale(solid.centre_of_mass, -1.0));
    solid.centre_of_mass = [0.0; 3];
    let bounds = mesh.aabb();
    let points = sample_surface(&mesh, points, points_rng);
    Ok(ShapeObject { id, family, source, mesh, solid, bounds, method, points, repairs })
}

impl ShapeObject {
    /// The object turned about its centre of mass into a resting pose (see
    /// [`rest_pose`](crate::rest_pose)): mesh, points and second moments together.
    pub fn in_pose(&self, id: String, pose: &RestPose) -> ShapeObject {
        let mut o = self.clone();
        o.id = id;
        if pose.rotation == IDENTITY {
            // The file's own pose, standing as it is: its coordinates are kept exactly.
            return o;
        }
        // The same product the pose was checked on (`rest_pose::posed`), to the bit.
        o.mesh.vertices = posed(&o.mesh.vertices, &pose.rotation);
        for p in &mut o.points {
            *p = vec3::mat_vec(&pose.rotation, *p);
        }
        o.solid.second_moments = rotate_moments(&pose.rotation, &o.solid.second_moments);
        o.bounds = o.mesh.aabb();
        o.repairs.tipped = pose.tips;
        o
    }
}
