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
        let m = o.solid.second_moments;
        let (lo, hi) = (o.bounds.min, o.bounds.max);
        t.push(ObjectRow {
            object_id: o.id.clone(),
            family: o.family.clone(),
            split: split.to_string(),
            volume: o.solid.volume,
            sxx: m[0][0],
            syy: m[1][1],
            szz: m[2][2],
            sxy: m[0][1],
            sxz: m[0][2],
            syz: m[1][2],
            min_x: lo[0],
            min_y: lo[1],
            min_z: lo[2],
            max_x: hi[0],
            max_y: hi[1],
            max_z: hi[2],
            method: o.method.name().to_string(),
            triangles: o.mesh.triangles.len() as i64,
            source: o.source.clone(),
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
