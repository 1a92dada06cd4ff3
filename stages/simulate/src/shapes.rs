//! The objects of a `shapes` artifact as the simulator needs them: mass properties and the closed
//! surface mesh in the centre-of-mass frame.

use std::collections::BTreeSet;
use std::path::Path;

use stage_api::schema::{self, MeshTriangles, MeshVertices, ObjectRow, Objects, Points};
use stage_api::MassProperties;

use crate::error::SimError;

/// One object: identity, split, mass properties at density 1 and the surface mesh (metres,
/// centre-of-mass frame, y up, unscaled).
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeRecord {
    pub id: String,
    pub family: String,
    /// `train`, `val`, `test` or `any` (split by simulation).
    pub split: String,
    pub mass: MassProperties,
    pub vertices: Vec<[f64; 3]>,
    /// Counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

/// The objects of a shapes artifact, in the order of `objects.parquet`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ShapeSet {
    pub objects: Vec<ShapeRecord>,
}

impl ShapeSet {
    /// Reads the objects and their meshes from a shapes (or dataset) artifact.
    pub fn read(dir: &Path) -> Result<ShapeSet, SimError> {
        let objects = Objects::read(dir)?;
        let mut meshes = schema::read_meshes(dir)?;
        let mut seen = BTreeSet::new();
        let mut out = Vec::with_capacity(objects.rows());
        for i in 0..objects.rows() {
            let o = objects.row(i);
            if !seen.insert(o.object_id.clone()) {
                return Err(SimError::Shapes(format!("object `{}` appears twice in {}", o.object_id, Objects::FILE)));
            }
            let mesh =
                meshes.remove(&o.object_id).ok_or_else(|| SimError::Shapes(format!("object `{}` has no mesh triangles", o.object_id)))?;
            if !(o.volume > 0.0) {
                return Err(SimError::Shapes(format!("object `{}` has volume {}", o.object_id, o.volume)));
            }
            out.push(ShapeRecord {
                mass: MassProperties { volume: o.volume, second_moments: o.second_moments() },
                id: o.object_id,
                family: o.family,
                split: o.split,
                vertices: mesh.vertices,
                triangles: mesh.triangles,
            });
        }
        if let Some(id) = meshes.keys().next() {
            return Err(SimError::Shapes(format!("the mesh tables name object `{id}`, which is not in {}", Objects::FILE)));
        }
        Ok(ShapeSet { objects: out })
    }

    /// Writes the three mesh-related tables and an `objects.parquet` for these objects, plus a
    /// `points.parquet` with the given points per object (used by tests and benchmarks that build
    /// shapes in memory).
    pub fn write(&self, dir: &Path, points: &[Vec<[f64; 3]>]) -> Result<(), SimError> {
        let mut objects = Objects::default();
        let (mut clouds, mut vertices, mut triangles) = (Points::default(), MeshVertices::default(), MeshTriangles::default());
        for (o, pts) in self.objects.iter().zip(points) {
            let bound = |axis: usize, pick: fn(f64, f64) -> f64, from: f64| o.vertices.iter().map(|v| v[axis]).fold(from, pick);
            let (min, max) = ([0, 1, 2].map(|k| bound(k, f64::min, f64::MAX)), [0, 1, 2].map(|k| bound(k, f64::max, f64::MIN)));
            objects.push(ObjectRow {
                object_id: o.id.clone(),
                family: o.family.clone(),
                split: o.split.clone(),
                method: "exact".into(),
                triangles: o.triangles.len() as i64,
                source: "generated".into(),
                ..ObjectRow::measured(&o.mass, min, max)
            });
            clouds.push_cloud(&o.id, pts);
            vertices.push_mesh(&o.id, &o.vertices);
            triangles.push_mesh(&o.id, &o.triangles);
        }
        objects.write(dir)?;
        clouds.write(dir)?;
        vertices.write(dir)?;
        triangles.write(dir)?;
        Ok(())
    }
}
