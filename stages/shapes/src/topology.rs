//! Edge manifoldness: whether a triangle mesh is a closed, consistently oriented surface, the
//! condition under which the exact (signed tetrahedra) mass properties are valid.

use crate::mesh::TriMesh;

/// How the triangles of a mesh fit together along their edges.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EdgeReport {
    /// Directed edges with no opposite edge: holes, or neighbours with flipped winding.
    pub unmatched: usize,
    /// Directed edges used more than once: duplicated faces, or more than two faces at an edge.
    pub repeated: usize,
}

impl EdgeReport {
    /// Every directed edge appears once and its reverse appears once: the surface is closed and
    /// all neighbouring triangles agree on orientation.
    pub fn is_closed(&self) -> bool {
        self.unmatched == 0 && self.repeated == 0
    }
}

/// Counts unmatched and repeated directed edges. Sorting instead of hashing keeps it
/// deterministic and allocation-light.
pub fn edge_report(mesh: &TriMesh) -> EdgeReport {
    let mut edges: Vec<(u32, u32)> = Vec::with_capacity(mesh.triangles.len() * 3);
    for t in &mesh.triangles {
        edges.push((t[0], t[1]));
        edges.push((t[1], t[2]));
        edges.push((t[2], t[0]));
    }
    edges.sort_unstable();
    let mut repeated = 0;
    let mut unmatched = 0;
    for (i, &(a, b)) in edges.iter().enumerate() {
        if i > 0 && edges[i - 1] == (a, b) {
            repeated += 1;
            continue;
        }
        if edges.binary_search(&(b, a)).is_err() {
            unmatched += 1;
        }
    }
    EdgeReport { unmatched, repeated }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generators::cuboid::cuboid;

    #[test]
    fn a_box_is_closed_and_damage_is_seen() {
        let m = cuboid([1.0, 2.0, 3.0]);
        assert!(edge_report(&m).is_closed());

        let mut holed = m.clone();
        holed.triangles.pop();
        let r = edge_report(&holed);
        assert_eq!(r.unmatched, 3);
        assert!(!r.is_closed());

        let mut flipped = m.clone();
        flipped.triangles[0].swap(1, 2);
        let r = edge_report(&flipped);
        assert!(r.repeated > 0 && r.unmatched > 0, "{r:?}");

        let mut doubled = m.clone();
        doubled.triangles.push(m.triangles[3]);
        assert_eq!(edge_report(&doubled).repeated, 3);
    }
}
