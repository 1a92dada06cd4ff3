//! The Cuboids family: one box, by default the original's 0.6 m cube.

use crate::mesh::TriMesh;

/// A box of `size` = (x, y, z) metres standing on y = 0, centred on the y axis: 8 corners and
/// 12 triangles, counter-clockwise seen from outside.
pub fn cuboid(size: [f64; 3]) -> TriMesh {
    let (hx, hz) = (size[0] / 2.0, size[2] / 2.0);
    // Corner k has x, y, z bits (k & 1, k >> 1 & 1, k >> 2 & 1).
    let vertices = (0..8)
        .map(|k| [if k & 1 == 1 { hx } else { -hx }, if k & 2 == 2 { size[1] } else { 0.0 }, if k & 4 == 4 { hz } else { -hz }])
        .collect();
    // Faces as corner quads, counter-clockwise seen from outside: +x, −x, +y, −y, +z, −z.
    let quads: [[u32; 4]; 6] = [[1, 3, 7, 5], [0, 4, 6, 2], [2, 6, 7, 3], [0, 1, 5, 4], [4, 5, 7, 6], [0, 2, 3, 1]];
    let triangles = quads.iter().flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect();
    TriMesh::new(vertices, triangles)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vec3;

    #[test]
    fn every_face_points_away_from_the_centre() {
        let m = cuboid([0.6, 0.6, 0.6]);
        let centre = [0.0, 0.3, 0.0];
        for &t in &m.triangles {
            let [a, b, c] = m.corners(t);
            let n = vec3::triangle_normal(a, b, c);
            assert!(vec3::dot(n, vec3::sub(a, centre)) > 0.0, "{t:?}");
        }
    }
}
