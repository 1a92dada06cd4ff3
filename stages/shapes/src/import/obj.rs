//! Wavefront OBJ via tobj: all models of a file merged into one mesh, polygons triangulated.

use crate::error::MeshProblem;
use crate::mesh::TriMesh;

pub fn parse(bytes: &[u8]) -> Result<TriMesh, MeshProblem> {
    let opts = tobj::LoadOptions { triangulate: true, single_index: false, ignore_points: true, ignore_lines: true };
    let mut reader = std::io::BufReader::new(bytes);
    // Materials are irrelevant to the shape; refusing to load them keeps the importer from
    // opening other files.
    let (models, _materials) =
        tobj::load_obj_buf(&mut reader, &opts, |_| Err(tobj::LoadError::OpenFileFailed)).map_err(|e| MeshProblem::Parse(e.to_string()))?;
    let mut mesh = TriMesh::default();
    for m in &models {
        let base = mesh.vertices.len() as u64;
        let p = &m.mesh.positions;
        mesh.vertices.extend(p.chunks_exact(3).map(|c| [c[0] as f64, c[1] as f64, c[2] as f64]));
        for t in m.mesh.indices.chunks_exact(3) {
            let idx = [t[0] as u64 + base, t[1] as u64 + base, t[2] as u64 + base];
            if idx.iter().any(|&i| i > u32::MAX as u64) {
                return Err(MeshProblem::Parse("more than 2³² vertices".into()));
            }
            mesh.triangles.push(idx.map(|i| i as u32));
        }
    }
    Ok(mesh)
}
