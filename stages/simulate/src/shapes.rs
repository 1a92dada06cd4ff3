//! The objects of a `shapes` artifact as the simulator needs them: mass properties and the closed
//! surface mesh in the centre-of-mass frame.

use std::collections::BTreeMap;
use std::path::Path;

use stage_api::schema;
use stage_api::{MassProperties, Table};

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
    /// Reads `objects.parquet`, `mesh_vertices.parquet` and `mesh_triangles.parquet` of a shapes
    /// (or dataset) artifact.
    pub fn read(dir: &Path) -> Result<ShapeSet, SimError> {
        let objects = Table::read_parquet(&dir.join(schema::OBJECTS))?;
        let ids = objects.get_str("object_id")?;
        let family = objects.get_str("family")?;
        let split = objects.get_str("split")?;
        let volume = objects.get_f64("volume")?;
        let m = |name: &str| objects.get_f64(name);
        let (sxx, syy, szz, sxy, sxz, syz) = (m("sxx")?, m("syy")?, m("szz")?, m("sxy")?, m("sxz")?, m("syz")?);

        let mut index = BTreeMap::new();
        let mut out = Vec::with_capacity(ids.len());
        for i in 0..ids.len() {
            if index.insert(ids[i].clone(), i).is_some() {
                return Err(SimError::Shapes(format!("object `{}` appears twice in {}", ids[i], schema::OBJECTS)));
            }
            out.push(ShapeRecord {
                id: ids[i].clone(),
                family: family[i].clone(),
                split: split[i].clone(),
                mass: MassProperties {
                    volume: volume[i],
                    second_moments: [[sxx[i], sxy[i], sxz[i]], [sxy[i], syy[i], syz[i]], [sxz[i], syz[i], szz[i]]],
                },
                vertices: Vec::new(),
                triangles: Vec::new(),
            });
        }

        let verts = Table::read_parquet(&dir.join(schema::MESH_VERTICES))?;
        let (vid, vnum) = (verts.get_str("object_id")?, verts.get_i64("vertex")?);
        let (x, y, z) = (verts.get_f64("x")?, verts.get_f64("y")?, verts.get_f64("z")?);
        for r in 0..vid.len() {
            let o = lookup(&index, &vid[r], schema::MESH_VERTICES)?;
            let obj = &mut out[o];
            if vnum[r] != obj.vertices.len() as i64 {
                return Err(SimError::Shapes(format!(
                    "{}: vertices of `{}` are not numbered 0, 1, 2, ... in order",
                    schema::MESH_VERTICES,
                    obj.id
                )));
            }
            obj.vertices.push([x[r], y[r], z[r]]);
        }

        let tris = Table::read_parquet(&dir.join(schema::MESH_TRIANGLES))?;
        let tid = tris.get_str("object_id")?;
        let (a, b, c) = (tris.get_i64("a")?, tris.get_i64("b")?, tris.get_i64("c")?);
        for r in 0..tid.len() {
            let o = lookup(&index, &tid[r], schema::MESH_TRIANGLES)?;
            let obj = &mut out[o];
            let n = obj.vertices.len() as i64;
            let t = [a[r], b[r], c[r]];
            if t.iter().any(|&v| v < 0 || v >= n) {
                return Err(SimError::Shapes(format!(
                    "{}: a triangle of `{}` refers to a vertex outside 0..{n}",
                    schema::MESH_TRIANGLES,
                    obj.id
                )));
            }
            obj.triangles.push([t[0] as u32, t[1] as u32, t[2] as u32]);
        }

        for obj in &out {
            if obj.triangles.is_empty() {
                return Err(SimError::Shapes(format!("object `{}` has no mesh triangles", obj.id)));
            }
            if !(obj.mass.volume > 0.0) {
                return Err(SimError::Shapes(format!("object `{}` has volume {}", obj.id, obj.mass.volume)));
            }
        }
        Ok(ShapeSet { objects: out })
    }

    /// Writes the three mesh-related tables and an `objects.parquet` for these objects, plus a
    /// `points.parquet` with the given points per object (used by tests and benchmarks that build
    /// shapes in memory).
    pub fn write(&self, dir: &Path, points: &[Vec<[f64; 3]>]) -> Result<(), SimError> {
        let n = self.objects.len();
        let col = |f: &dyn Fn(&ShapeRecord) -> f64| self.objects.iter().map(f).collect::<Vec<f64>>();
        let bbox = |axis: usize, max: bool| {
            col(&|o: &ShapeRecord| {
                let it = o.vertices.iter().map(|v| v[axis]);
                if max {
                    it.fold(f64::MIN, f64::max)
                } else {
                    it.fold(f64::MAX, f64::min)
                }
            })
        };
        let s = |i: usize, j: usize| col(&|o: &ShapeRecord| o.mass.second_moments[i][j]);
        Table::new()
            .str("object_id", self.objects.iter().map(|o| o.id.clone()).collect())
            .str("family", self.objects.iter().map(|o| o.family.clone()).collect())
            .str("split", self.objects.iter().map(|o| o.split.clone()).collect())
            .f64("volume", col(&|o: &ShapeRecord| o.mass.volume))
            .f64("sxx", s(0, 0))
            .f64("syy", s(1, 1))
            .f64("szz", s(2, 2))
            .f64("sxy", s(0, 1))
            .f64("sxz", s(0, 2))
            .f64("syz", s(1, 2))
            .f64("min_x", bbox(0, false))
            .f64("min_y", bbox(1, false))
            .f64("min_z", bbox(2, false))
            .f64("max_x", bbox(0, true))
            .f64("max_y", bbox(1, true))
            .f64("max_z", bbox(2, true))
            .str("method", vec!["exact".to_string(); n])
            .i64("triangles", self.objects.iter().map(|o| o.triangles.len() as i64).collect())
            .str("source", vec!["generated".to_string(); n])
            .write_parquet(&dir.join(schema::OBJECTS))?;

        let mut t = (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for (o, pts) in self.objects.iter().zip(points) {
            for (i, p) in pts.iter().enumerate() {
                t.0.push(o.id.clone());
                t.1.push(i as i64);
                t.2.push(p[0]);
                t.3.push(p[1]);
                t.4.push(p[2]);
            }
        }
        Table::new()
            .str("object_id", t.0)
            .i64("point", t.1)
            .f64("x", t.2)
            .f64("y", t.3)
            .f64("z", t.4)
            .write_parquet(&dir.join(schema::POINTS))?;

        let mut v = (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for o in &self.objects {
            for (i, p) in o.vertices.iter().enumerate() {
                v.0.push(o.id.clone());
                v.1.push(i as i64);
                v.2.push(p[0]);
                v.3.push(p[1]);
                v.4.push(p[2]);
            }
        }
        Table::new()
            .str("object_id", v.0)
            .i64("vertex", v.1)
            .f64("x", v.2)
            .f64("y", v.3)
            .f64("z", v.4)
            .write_parquet(&dir.join(schema::MESH_VERTICES))?;

        let mut f = (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for o in &self.objects {
            for (i, tri) in o.triangles.iter().enumerate() {
                f.0.push(o.id.clone());
                f.1.push(i as i64);
                f.2.push(tri[0] as i64);
                f.3.push(tri[1] as i64);
                f.4.push(tri[2] as i64);
            }
        }
        Table::new()
            .str("object_id", f.0)
            .i64("triangle", f.1)
            .i64("a", f.2)
            .i64("b", f.3)
            .i64("c", f.4)
            .write_parquet(&dir.join(schema::MESH_TRIANGLES))?;
        Ok(())
    }
}

fn lookup(index: &BTreeMap<String, usize>, id: &str, table: &str) -> Result<usize, SimError> {
    index
        .get(id)
        .copied()
        .ok_or_else(|| SimError::Shapes(format!("{table} names object `{id}`, which is not in {}", schema::OBJECTS)))
}
