//! A tube of elliptical cross-section swept along a path in the x–y plane and capped flat at
//! both ends (a mug handle).

use crate::generators::loft::{loft, Station};
use crate::mass::solid_of;
use crate::mesh::TriMesh;
use crate::vec3::{self, Vec3};

/// Sweeps an ellipse with half-axis `half_thickness` in the path's plane and `half_width` along
/// z along `path` (points in the x–y plane, z = 0). The cross-sections are perpendicular to the
/// path, so each end cap lies in the plane normal to the path's end direction.
pub fn planar_tube(path: &[[f64; 2]], half_thickness: f64, half_width: f64, segments: usize) -> TriMesh {
    assert!(path.len() >= 2, "a tube needs at least two path points");
    let n = path.len();
    let mut stations = Vec::with_capacity(n + 2);
    stations.push(Station::Pole([path[0][0], path[0][1], 0.0]));
    for i in 0..n {
        // Central differences inside, one-sided at the ends.
        let (p, q) = (path[i.saturating_sub(1)], path[(i + 1).min(n - 1)]);
        let t = vec3::normalize([q[0] - p[0], q[1] - p[1], 0.0]);
        let normal: Vec3 = [-t[1], t[0], 0.0];
        let c = [path[i][0], path[i][1], 0.0];
        let ring = (0..segments)
            .map(|k| {
                let a = 2.0 * std::f64::consts::PI * k as f64 / segments as f64;
                vec3::add(c, vec3::add(vec3::scale(normal, half_thickness * a.cos()), [0.0, 0.0, half_width * a.sin()]))
            })
            .collect();
        stations.push(Station::Ring(ring));
    }
    stations.push(Station::Pole([path[n - 1][0], path[n - 1][1], 0.0]));
    let mut mesh = loft(&stations);
    // Which way the rings wind depends on the path's direction; fix it by the volume's sign
    // rather than by case analysis.
    if solid_of(&mesh).volume < 0.0 {
        mesh.flip();
    }
    mesh
}
