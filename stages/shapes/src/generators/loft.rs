//! Closed surfaces from a stack of outline rings capped by poles (surfaces of revolution and
//! their rounded-rectangle relatives).

use crate::mesh::TriMesh;
use crate::vec3::Vec3;

/// One station of a loft: a ring of points, or a single point (a pole) that closes the surface.
#[derive(Debug, Clone, PartialEq)]
pub enum Station {
    Pole(Vec3),
    Ring(Vec<Vec3>),
}

/// Joins consecutive stations with quads (two triangles) and pole fans. All rings must have the
/// same number of points, and the first and last stations should be poles for a closed surface.
/// The triangles face outward when the rings run counter-clockwise seen from +y and the stations
/// run counter-clockwise in the (radius, height) half-plane (bottom pole, out, up, top pole).
pub fn loft(stations: &[Station]) -> TriMesh {
    let ring_len = stations
        .iter()
        .find_map(|s| match s {
            Station::Ring(r) => Some(r.len()),
            Station::Pole(_) => None,
        })
        .expect("a loft needs at least one ring");
    let mut mesh = TriMesh::default();
    // First vertex index of each station.
    let mut base = Vec::with_capacity(stations.len());
    for s in stations {
        base.push(mesh.vertices.len() as u32);
        match s {
            Station::Pole(p) => mesh.vertices.push(*p),
            Station::Ring(r) => {
                assert_eq!(r.len(), ring_len, "all rings of a loft have the same length");
                mesh.vertices.extend_from_slice(r);
            }
        }
    }
    let index = |i: usize, j: usize| match stations[i] {
        Station::Pole(_) => base[i],
        Station::Ring(_) => base[i] + (j % ring_len) as u32,
    };
    for i in 0..stations.len() - 1 {
        for j in 0..ring_len {
            let (a, b, c, d) = (index(i, j), index(i + 1, j), index(i + 1, j + 1), index(i, j + 1));
            for t in [[a, b, c], [a, c, d]] {
                // Next to a pole one triangle of each quad collapses; it is simply left out.
                if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                    mesh.triangles.push(t);
                }
            }
        }
    }
    mesh
}
