//! PLY (ASCII or binary) via ply-rs: `vertex` x/y/z and `face` index lists, polygons fanned
//! into triangles.

use ply_rs::parser::Parser;
use ply_rs::ply::{DefaultElement, Property};

use crate::error::MeshProblem;
use crate::mesh::TriMesh;

pub fn parse(bytes: &[u8]) -> Result<TriMesh, MeshProblem> {
    check_counts(bytes)?;
    let parser = Parser::<DefaultElement>::new();
    let mut reader = std::io::BufReader::new(bytes);
    let ply = parser.read_ply(&mut reader).map_err(|e| MeshProblem::Parse(e.to_string()))?;
    let vertices = ply.payload.get("vertex").map(Vec::as_slice).unwrap_or(&[]);
    let mut mesh = TriMesh::default();
    for (i, v) in vertices.iter().enumerate() {
        let coord =
            |name: &str| v.get(name).and_then(scalar).ok_or_else(|| MeshProblem::Parse(format!("vertex {i} has no numeric `{name}`")));
        mesh.vertices.push([coord("x")?, coord("y")?, coord("z")?]);
    }
    let faces = ply.payload.get("face").map(Vec::as_slice).unwrap_or(&[]);
    for (i, f) in faces.iter().enumerate() {
        let list = f
            .get("vertex_indices")
            .or_else(|| f.get("vertex_index"))
            .and_then(index_list)
            .ok_or_else(|| MeshProblem::Parse(format!("face {i} has no `vertex_indices` list")))?;
        if list.iter().any(|&k| k < 0 || k > u32::MAX as i64) {
            return Err(MeshProblem::Parse(format!("face {i} has an index out of range")));
        }
        for k in 1..list.len().saturating_sub(1) {
            mesh.triangles.push([list[0] as u32, list[k] as u32, list[k + 1] as u32]);
        }
    }
    Ok(mesh)
}

/// Refuses a header whose element counts the file cannot hold (every element takes at least a
/// byte in any PLY encoding), before the parser reserves room for them.
fn check_counts(bytes: &[u8]) -> Result<(), MeshProblem> {
    let end = bytes.windows(10).position(|w| w == b"end_header").unwrap_or(bytes.len());
    let header = String::from_utf8_lossy(&bytes[..end]);
    let mut total: u64 = 0;
    for line in header.lines() {
        let mut words = line.split_whitespace();
        if words.next() != Some("element") {
            continue;
        }
        let name = words.next().unwrap_or("");
        let count: u64 = words
            .next()
            .and_then(|c| c.parse().ok())
            .ok_or_else(|| MeshProblem::Parse(format!("header line `{line}` gives no element count")))?;
        total = total.saturating_add(count);
        if total > bytes.len() as u64 {
            return Err(MeshProblem::Parse(format!(
                "the header declares {count} `{name}` elements, more than the file's {} bytes can hold",
                bytes.len()
            )));
        }
    }
    Ok(())
}

fn scalar(p: &Property) -> Option<f64> {
    Some(match *p {
        Property::Float(x) => x as f64,
        Property::Double(x) => x,
        Property::Char(x) => x as f64,
        Property::UChar(x) => x as f64,
        Property::Short(x) => x as f64,
        Property::UShort(x) => x as f64,
        Property::Int(x) => x as f64,
        Property::UInt(x) => x as f64,
        _ => return None,
    })
}

fn index_list(p: &Property) -> Option<Vec<i64>> {
    Some(match p {
        Property::ListChar(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListUChar(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListShort(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListUShort(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListInt(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListUInt(v) => v.iter().map(|&x| x as i64).collect(),
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_header_claiming_more_elements_than_the_file_holds_is_refused_before_parsing() {
        let text = "ply\nformat ascii 1.0\nelement junk 2000000000\nproperty float x\nend_header\n1\n";
        let e = parse(text.as_bytes()).unwrap_err().to_string();
        assert!(e.contains("2000000000 `junk` elements"), "{e}");
    }

    #[test]
    fn a_small_ascii_ply_still_reads() {
        let text = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
                    element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
        let m = parse(text.as_bytes()).unwrap();
        assert_eq!((m.vertices.len(), m.triangles.len()), (3, 1));
    }
}
