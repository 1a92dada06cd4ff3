//! The triangle mesh every generator and importer produces, and the clean-ups applied to it.

use std::collections::BTreeMap;

use crate::error::MeshProblem;
use crate::vec3::{self, Vec3};

/// An indexed triangle mesh in metres, y up. Triangles are counter-clockwise seen from outside
/// when the mesh is a consistently oriented closed surface.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TriMesh {
    pub vertices: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
}

/// Axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    pub fn extent(&self) -> Vec3 {
        vec3::sub(self.max, self.min)
    }
    /// Length of the diagonal: the "size" tolerances are relative to.
    pub fn diagonal(&self) -> f64 {
        vec3::norm(self.extent())
    }
    pub fn centre(&self) -> Vec3 {
        vec3::scale(vec3::add(self.min, self.max), 0.5)
    }
}

impl TriMesh {
    pub fn new(vertices: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Self {
        TriMesh { vertices, triangles }
    }

    /// Appends another mesh as a separate component.
    pub fn append(&mut self, other: &TriMesh) {
        let base = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.triangles.extend(other.triangles.iter().map(|t| [t[0] + base, t[1] + base, t[2] + base]));
    }

    pub fn corners(&self, t: [u32; 3]) -> [Vec3; 3] {
        [self.vertices[t[0] as usize], self.vertices[t[1] as usize], self.vertices[t[2] as usize]]
    }

    /// Bounding box of the vertices that triangles use (all vertices if there are no triangles).
    pub fn aabb(&self) -> Aabb {
        let mut min = [f64::INFINITY; 3];
        let mut max = [f64::NEG_INFINITY; 3];
        for v in &self.vertices {
            for k in 0..3 {
                min[k] = min[k].min(v[k]);
                max[k] = max[k].max(v[k]);
            }
        }
        Aabb { min, max }
    }

    pub fn translate(&mut self, d: Vec3) {
        for v in &mut self.vertices {
            *v = vec3::add(*v, d);
        }
    }

    /// Applies `p → r·p + t` to every vertex (a rigid motion when `r` is a rotation).
    pub fn transform(&mut self, r: &[[f64; 3]; 3], t: Vec3) {
        for v in &mut self.vertices {
            *v = vec3::add(vec3::mat_vec(r, *v), t);
        }
    }

    pub fn scale(&mut self, s: f64) {
        for v in &mut self.vertices {
            *v = vec3::scale(*v, s);
        }
    }

    /// Reverses every triangle's winding (turns an inside-out surface right side out).
    pub fn flip(&mut self) {
        for t in &mut self.triangles {
            t.swap(1, 2);
        }
    }

    /// Rotates a z-up mesh to y up: (x, y, z) → (x, z, −y), a proper rotation, so windings keep
    /// their meaning.
    pub fn z_up_to_y_up(&mut self) {
        for v in &mut self.vertices {
            *v = [v[0], v[2], -v[1]];
        }
    }

    pub fn area(&self) -> f64 {
        self.triangles
            .iter()
            .map(|&t| {
                let [a, b, c] = self.corners(t);
                0.5 * vec3::norm(vec3::triangle_normal(a, b, c))
            })
            .sum()
    }

    /// Checks what every later step relies on: some triangles, valid indices, finite
    /// coordinates and a non-zero extent along each axis.
    pub fn check(&self) -> Result<(), MeshProblem> {
        if self.triangles.is_empty() {
            return Err(MeshProblem::NoTriangles);
        }
        let n = self.vertices.len();
        for (i, t) in self.triangles.iter().enumerate() {
            if let Some(&bad) = t.iter().find(|&&k| k as usize >= n) {
                return Err(MeshProblem::BadIndex { triangle: i, index: bad as u64, vertices: n });
            }
        }
        if let Some((i, v)) = self.vertices.iter().enumerate().find(|(_, v)| !v.iter().all(|c| c.is_finite())) {
            return Err(MeshProblem::NonFinite { vertex: i, value: *v });
        }
        let b = self.aabb();
        if b.extent().iter().any(|&e| e <= 0.0) {
            return Err(MeshProblem::ZeroExtent { min: b.min, max: b.max });
        }
        Ok(())
    }

    /// Merges vertices with bit-identical coordinates (files often repeat a corner once per
    /// face, which would make a closed surface look open) and drops vertices no triangle uses.
    /// Vertices keep their order of first use, so the result does not depend on hashing.
    pub fn weld(&mut self) {
        let mut index_of: BTreeMap<[u64; 3], u32> = BTreeMap::new();
        let mut vertices = Vec::new();
        let mut remap = vec![u32::MAX; self.vertices.len()];
        for t in &mut self.triangles {
            for k in t.iter_mut() {
                let old = *k as usize;
                if remap[old] == u32::MAX {
                    let v = self.vertices[old];
                    // +0.0 folds -0.0 so the two zeros weld together.
                    let key = [(v[0] + 0.0).to_bits(), (v[1] + 0.0).to_bits(), (v[2] + 0.0).to_bits()];
                    remap[old] = *index_of.entry(key).or_insert_with(|| {
                        vertices.push(v);
                        (vertices.len() - 1) as u32
                    });
                }
                *k = remap[old];
            }
        }
        self.vertices = vertices;
    }

    /// Drops triangles with a repeated vertex or (relative to the mesh size) zero area, which
    /// carry no surface and would only confuse the edge check. Returns how many were dropped.
    pub fn drop_degenerate(&mut self) -> usize {
        let d = self.aabb().diagonal();
        let min_double_area = 1e-14 * d * d;
        let before = self.triangles.len();
        let vertices = &self.vertices;
        self.triangles.retain(|t| {
            if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
                return false;
            }
            let n = vec3::triangle_normal(vertices[t[0] as usize], vertices[t[1] as usize], vertices[t[2] as usize]);
            vec3::norm(n) > min_double_area
        });
        before - self.triangles.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weld_merges_repeated_corners_in_first_use_order() {
        let mut m = TriMesh::new(
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [-0.0, 1.0, 0.0], [9.0, 9.0, 9.0]],
            vec![[0, 1, 2], [3, 4, 0]],
        );
        m.weld();
        assert_eq!(m.vertices.len(), 3);
        assert_eq!(m.triangles, vec![[0, 1, 2], [1, 2, 0]]);
    }

    #[test]
    fn degenerate_triangles_are_counted_and_dropped() {
        let mut m =
            TriMesh::new(vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [2.0, 0.0, 0.0]], vec![[0, 1, 2], [0, 0, 1], [0, 1, 3]]);
        assert_eq!(m.drop_degenerate(), 2);
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
    }

    #[test]
    fn check_names_the_problem() {
        let m = TriMesh::new(vec![[0.0, 0.0, 0.0], [1.0, f64::NAN, 0.0], [0.0, 1.0, 1.0]], vec![[0, 1, 2]]);
        assert!(matches!(m.check(), Err(MeshProblem::NonFinite { vertex: 1, .. })));
        let flat = TriMesh::new(vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], vec![[0, 1, 2]]);
        assert!(matches!(flat.check(), Err(MeshProblem::ZeroExtent { .. })));
        assert_eq!(TriMesh::default().check(), Err(MeshProblem::NoTriangles));
        let bad = TriMesh::new(vec![[0.0, 0.0, 0.0]], vec![[0, 1, 2]]);
        assert!(matches!(bad.check(), Err(MeshProblem::BadIndex { index: 1, .. })));
    }
}
