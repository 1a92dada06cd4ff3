//! The four Parquet tables of a `shapes` artifact, with the columns `stage_api::schema` fixes.

use std::path::Path;

use stage_api::schema::{MESH_TRIANGLES, MESH_VERTICES, OBJECTS, POINTS};
use stage_api::{Table, TableError};

use crate::object::ShapeObject;

/// `objects.parquet`: one row per object, in object order.
pub fn objects_table(objects: &[ShapeObject], splits: &[&str]) -> Table {
    let s = |f: &dyn Fn(&ShapeObject) -> String| objects.iter().map(f).collect::<Vec<_>>();
    let f = |f: &dyn Fn(&ShapeObject) -> f64| objects.iter().map(f).collect::<Vec<_>>();
    let m = |i: usize, j: usize| f(&|o| o.solid.second_moments[i][j]);
    Table::new()
        .str("object_id", s(&|o| o.id.clone()))
        .str("family", s(&|o| o.family.clone()))
        .str("split", splits.iter().map(|x| x.to_string()).collect())
        .f64("volume", f(&|o| o.solid.volume))
        .f64("sxx", m(0, 0))
        .f64("syy", m(1, 1))
        .f64("szz", m(2, 2))
        .f64("sxy", m(0, 1))
        .f64("sxz", m(0, 2))
        .f64("syz", m(1, 2))
        .f64("min_x", f(&|o| o.bounds.min[0]))
        .f64("min_y", f(&|o| o.bounds.min[1]))
        .f64("min_z", f(&|o| o.bounds.min[2]))
        .f64("max_x", f(&|o| o.bounds.max[0]))
        .f64("max_y", f(&|o| o.bounds.max[1]))
        .f64("max_z", f(&|o| o.bounds.max[2]))
        .str("method", s(&|o| o.method.name().to_string()))
        .i64("triangles", objects.iter().map(|o| o.mesh.triangles.len() as i64).collect())
        .str("source", s(&|o| o.source.clone()))
}

/// A long table with one row per (object, item): `object_id`, the item index column, then the
/// item's columns.
fn per_item<T>(
    objects: &[ShapeObject],
    items: impl Fn(&ShapeObject) -> &[T],
    index: &str,
    columns: &[&str],
    value: impl Fn(&T, usize) -> f64,
    as_int: bool,
) -> Table {
    let total: usize = objects.iter().map(|o| items(o).len()).sum();
    let mut ids = Vec::with_capacity(total);
    let mut idx = Vec::with_capacity(total);
    let mut cols: Vec<Vec<f64>> = vec![Vec::with_capacity(total); columns.len()];
    for o in objects {
        for (i, item) in items(o).iter().enumerate() {
            ids.push(o.id.clone());
            idx.push(i as i64);
            for (k, c) in cols.iter_mut().enumerate() {
                c.push(value(item, k));
            }
        }
    }
    let mut t = Table::new().str("object_id", ids).i64(index, idx);
    for (name, c) in columns.iter().zip(cols) {
        t = if as_int { t.i64(name, c.into_iter().map(|v| v as i64).collect()) } else { t.f64(name, c) };
    }
    t
}

/// Writes the four tables into `dir`.
pub fn write_all(dir: &Path, objects: &[ShapeObject], splits: &[&str]) -> Result<(), TableError> {
    objects_table(objects, splits).write_parquet(&dir.join(OBJECTS))?;
    per_item(objects, |o| o.points.as_slice(), "point", &["x", "y", "z"], |p, k| p[k], false).write_parquet(&dir.join(POINTS))?;
    per_item(objects, |o| o.mesh.vertices.as_slice(), "vertex", &["x", "y", "z"], |p, k| p[k], false)
        .write_parquet(&dir.join(MESH_VERTICES))?;
    per_item(objects, |o| o.mesh.triangles.as_slice(), "triangle", &["a", "b", "c"], |t, k| t[k] as f64, true)
        .write_parquet(&dir.join(MESH_TRIANGLES))?;
    Ok(())
}
