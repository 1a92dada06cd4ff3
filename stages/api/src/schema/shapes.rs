//! The four tables of a `shapes` artifact (carried over into every dataset): objects, their point
//! clouds and their surface meshes, with the readers that group them by object.

use std::collections::BTreeMap;
use std::path::Path;

use crate::columns;
use crate::mass::MassProperties;
use crate::table::TableError;

columns! {
    /// `objects.parquet`: one row per object, in object order.
    pub struct Objects / ObjectRow in "objects.parquet" {
        /// `family/NNN` or `family/file-stem` (`@k` appended for a mesh's k-th resting pose).
        object_id: String,
        family: String,
        /// `train`, `val`, `test`, or `any` (a family of one object, split by simulation).
        split: String,
        /// m³.
        volume: f64,
        /// Second moments about the centre of mass at density 1 (m⁵), see `MassProperties`.
        sxx: f64, syy: f64, szz: f64, sxy: f64, sxz: f64, syz: f64,
        /// Bounding box in the centre-of-mass frame (m).
        min_x: f64, min_y: f64, min_z: f64, max_x: f64, max_y: f64, max_z: f64,
        /// How the mass properties were computed: `exact` or `voxel`.
        method: String,
        /// Triangles of the mesh.
        triangles: i64,
        source: String,
    }
}

columns! {
    /// `points.parquet`: each object's surface cloud, centre-of-mass frame, unscaled (m).
    pub struct Points / PointRow in "points.parquet" {
        object_id: String,
        /// 0, 1, 2, … within the object.
        point: i64,
        x: f64, y: f64, z: f64,
    }
}

columns! {
    /// `mesh_vertices.parquet`: each object's mesh vertices, centre-of-mass frame (m).
    pub struct MeshVertices / VertexRow in "mesh_vertices.parquet" {
        object_id: String,
        /// 0, 1, 2, … within the object, in order.
        vertex: i64,
        x: f64, y: f64, z: f64,
    }
}

columns! {
    /// `mesh_triangles.parquet`: each object's triangles as vertex indices within the object,
    /// counter-clockwise seen from outside.
    pub struct MeshTriangles / TriangleRow in "mesh_triangles.parquet" {
        object_id: String,
        triangle: i64,
        a: i64, b: i64, c: i64,
    }
}

/// A closed surface mesh (m, centre-of-mass frame, y up).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    pub vertices: Vec<[f64; 3]>,
    /// Counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

fn invalid(dir: &Path, file: &str, reason: String) -> TableError {
    TableError::Invalid { path: dir.join(file), reason }
}

impl ObjectRow {
    /// A row of an object with these mass properties and bounding box (centre-of-mass frame);
    /// its identity, split, method, triangle count and source are set by the caller.
    pub fn measured(mass: &MassProperties, min: [f64; 3], max: [f64; 3]) -> ObjectRow {
        let m = mass.second_moments;
        ObjectRow {
            volume: mass.volume,
            sxx: m[0][0],
            syy: m[1][1],
            szz: m[2][2],
            sxy: m[0][1],
            sxz: m[0][2],
            syz: m[1][2],
            min_x: min[0],
            min_y: min[1],
            min_z: min[2],
            max_x: max[0],
            max_y: max[1],
            max_z: max[2],
            ..ObjectRow::default()
        }
    }

    /// The symmetric second-moment matrix.
    pub fn second_moments(&self) -> [[f64; 3]; 3] {
        [[self.sxx, self.sxy, self.sxz], [self.sxy, self.syy, self.syz], [self.sxz, self.syz, self.szz]]
    }
}

impl Points {
    /// Appends an object's cloud, its points numbered in order.
    pub fn push_cloud(&mut self, object_id: &str, cloud: &[[f64; 3]]) {
        for (i, p) in cloud.iter().enumerate() {
            self.push(PointRow { object_id: object_id.into(), point: i as i64, x: p[0], y: p[1], z: p[2] });
        }
    }
}

impl MeshVertices {
    pub fn push_mesh(&mut self, object_id: &str, vertices: &[[f64; 3]]) {
        for (i, p) in vertices.iter().enumerate() {
            self.push(VertexRow { object_id: object_id.into(), vertex: i as i64, x: p[0], y: p[1], z: p[2] });
        }
    }
}

impl MeshTriangles {
    pub fn push_mesh(&mut self, object_id: &str, triangles: &[[u32; 3]]) {
        for (i, t) in triangles.iter().enumerate() {
            let [a, b, c] = t.map(i64::from);
            self.push(TriangleRow { object_id: object_id.into(), triangle: i as i64, a, b, c });
        }
    }
}

/// Every object's cloud in `points.parquet` of `dir`, its points in `point` order, which must
/// number them 0, 1, 2, … (the file may list them in any order).
pub fn read_clouds(dir: &Path) -> Result<BTreeMap<String, Vec<[f64; 3]>>, TableError> {
    let p = Points::read(dir)?;
    let mut by_object: BTreeMap<String, Vec<(i64, [f64; 3])>> = BTreeMap::new();
    for i in 0..p.rows() {
        by_object.entry(p.object_id[i].clone()).or_default().push((p.point[i], [p.x[i], p.y[i], p.z[i]]));
    }
    by_object
        .into_iter()
        .map(|(id, mut pts)| {
            pts.sort_by_key(|q| q.0);
            if pts.iter().enumerate().any(|(k, q)| q.0 != k as i64) {
                return Err(invalid(dir, Points::FILE, format!("the points of `{id}` are not numbered 0, 1, 2, ...")));
            }
            Ok((id, pts.into_iter().map(|q| q.1).collect()))
        })
        .collect()
}

/// Every object's mesh in `dir`: vertices numbered 0, 1, 2, … in file order, triangles that name
/// only those vertices, and at least one triangle.
pub fn read_meshes(dir: &Path) -> Result<BTreeMap<String, Mesh>, TableError> {
    let (v, t) = (MeshVertices::read(dir)?, MeshTriangles::read(dir)?);
    let mut meshes: BTreeMap<String, Mesh> = BTreeMap::new();
    for r in 0..v.rows() {
        let m = meshes.entry(v.object_id[r].clone()).or_default();
        if v.vertex[r] != m.vertices.len() as i64 {
            let reason = format!("vertices of `{}` are not numbered 0, 1, 2, ... in order", v.object_id[r]);
            return Err(invalid(dir, MeshVertices::FILE, reason));
        }
        m.vertices.push([v.x[r], v.y[r], v.z[r]]);
    }
    for r in 0..t.rows() {
        let id = &t.object_id[r];
        let m = meshes
            .get_mut(id)
            .ok_or_else(|| invalid(dir, MeshTriangles::FILE, format!("a triangle names object `{id}`, which has no vertices")))?;
        let n = m.vertices.len() as i64;
        let tri = [t.a[r], t.b[r], t.c[r]];
        if tri.iter().any(|&k| k < 0 || k >= n) {
            return Err(invalid(dir, MeshTriangles::FILE, format!("a triangle of `{id}` refers to a vertex outside 0..{n}")));
        }
        m.triangles.push(tri.map(|k| k as u32));
    }
    if let Some((id, _)) = meshes.iter().find(|(_, m)| m.triangles.is_empty()) {
        return Err(invalid(dir, MeshTriangles::FILE, format!("object `{id}` has no mesh triangles")));
    }
    Ok(meshes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn folder(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("schema-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn clouds_are_put_in_point_order_and_must_be_numbered_without_gaps() {
        let dir = folder("clouds");
        let row = |object_id: &str, point: i64| PointRow { object_id: object_id.into(), point, x: point as f64, y: 0.0, z: 0.0 };
        [row("b", 1), row("a", 0), row("b", 0)].into_iter().collect::<Points>().write(&dir).unwrap();
        let clouds = read_clouds(&dir).unwrap();
        assert_eq!(clouds.keys().collect::<Vec<_>>(), ["a", "b"]);
        assert_eq!(clouds["b"], [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]);
        [row("a", 0), row("a", 2)].into_iter().collect::<Points>().write(&dir).unwrap();
        let e = read_clouds(&dir).unwrap_err().to_string();
        assert!(e.contains("points.parquet") && e.contains("`a`"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn meshes_must_number_their_vertices_and_name_only_those() {
        let dir = folder("meshes");
        let tetra = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let (mut v, mut t) = (MeshVertices::default(), MeshTriangles::default());
        v.push_mesh("t", &tetra);
        t.push_mesh("t", &[[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]);
        v.write(&dir).unwrap();
        t.write(&dir).unwrap();
        let m = read_meshes(&dir).unwrap();
        assert_eq!(m["t"].vertices, tetra);
        assert_eq!(m["t"].triangles[3], [1, 2, 3]);
        // A triangle naming vertex 4 of a 4-vertex mesh.
        let mut bad = t.clone();
        bad.c[0] = 4;
        bad.write(&dir).unwrap();
        let e = read_meshes(&dir).unwrap_err().to_string();
        assert!(e.contains("mesh_triangles.parquet") && e.contains("outside 0..4"), "{e}");
        // Vertices listed out of order.
        v.select(&[1, 0, 2, 3]).write(&dir).unwrap();
        t.write(&dir).unwrap();
        let e = read_meshes(&dir).unwrap_err().to_string();
        assert!(e.contains("mesh_vertices.parquet") && e.contains("in order"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
