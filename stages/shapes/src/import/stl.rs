//! STL (ASCII or binary) via stl_io, with a fallback for binary files whose header happens to
//! start with "solid " (which stl_io then takes for ASCII).

use crate::error::MeshProblem;
use crate::mesh::TriMesh;

pub fn parse(bytes: &[u8]) -> Result<TriMesh, MeshProblem> {
    let mut cursor = std::io::Cursor::new(bytes);
    match stl_io::read_stl(&mut cursor) {
        Ok(m) => Ok(TriMesh::new(
            m.vertices.iter().map(|v| [v[0] as f64, v[1] as f64, v[2] as f64]).collect(),
            m.faces.iter().map(|f| f.vertices.map(|i| i as u32)).collect(),
        )),
        Err(e) => binary(bytes).ok_or_else(|| MeshProblem::Parse(e.to_string())),
    }
}

/// A binary STL: 80-byte header, triangle count, then 50 bytes per triangle (normal, three
/// corners, attribute). `None` unless the size matches the count exactly. Corners are not
/// merged here; the importer welds them.
fn binary(bytes: &[u8]) -> Option<TriMesh> {
    let count = u32::from_le_bytes(bytes.get(80..84)?.try_into().ok()?) as usize;
    if bytes.len() != 84 + 50 * count {
        return None;
    }
    let f = |o: usize| f32::from_le_bytes(bytes[o..o + 4].try_into().unwrap()) as f64;
    let mut mesh = TriMesh::default();
    for t in 0..count {
        let base = 84 + 50 * t + 12;
        let first = mesh.vertices.len() as u32;
        for c in 0..3 {
            let o = base + 12 * c;
            mesh.vertices.push([f(o), f(o + 4), f(o + 8)]);
        }
        mesh.triangles.push([first, first + 1, first + 2]);
    }
    Some(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binary_with_a_solid_header_is_read() {
        let mut bytes = b"solid but binary".to_vec();
        bytes.resize(80, b' ');
        bytes.extend_from_slice(&1u32.to_le_bytes());
        for v in [[0.0f32, 0.0, 1.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
            for c in v {
                bytes.extend_from_slice(&c.to_le_bytes());
            }
        }
        bytes.extend_from_slice(&[0, 0]);
        let m = parse(&bytes).unwrap();
        assert_eq!(m.triangles.len(), 1);
        assert_eq!(m.vertices[2], [0.0, 1.0, 0.0]);
        assert!(parse(b"solid x\nfacet normal 0 0\nendsolid\n").is_err());
    }
}
