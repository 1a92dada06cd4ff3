//! The four Parquet tables of a `shapes` artifact, built from the objects through the typed
//! tables of `stage_api::schema`.

use std::path::Path;

use stage_api::schema::{MeshTriangles, MeshVertices, ObjectRow, Objects, Points};
use stage_api::TableError;

use crate::object::ShapeObject;

/// `objects.parquet`: one row per object, in object order.
pub fn objects_table(objects: &[ShapeObject], splits: &[&str]) -> Objects {
    let mut t = Objects::default();
    for (o, split) in objects.iter().zip(splits) {
        t.push(ObjectRow {
            object_id: o.id.clone(),
            family: o.family.clone(),
            split: split.to_string(),
            method: o.method.name().to_string(),
            triangles: o.mesh.triangles.len() as i64,
            source: o.source.clone(),
            ..ObjectRow::measured(&o.solid.mass_properties(), o.bounds.min, o.bounds.max)
        });
    }
    t
}

/// Writes the four tables into `dir`.
pub fn write_all(dir: &Path, objects: &[ShapeObject], splits: &[&str]) -> Result<(), TableError> {
    objects_table(objects, splits).write(dir)?;
    let (mut points, mut vertices, mut triangles) = (Points::default(), MeshVertices::default(), MeshTriangles::default());
    for o in objects {
        points.push_cloud(&o.id, &o.points);
        vertices.push_mesh(&o.id, &o.mesh.vertices);
        triangles.push_mesh(&o.id, &o.mesh.triangles);
    }
    points.write(dir)?;
    vertices.write(dir)?;
    triangles.write(dir)
}
