//! Closed test objects built in code (box, cylinder, cup, mug, bin on a foot ring), centred on
//! their centre of mass with exact mass properties: for tests and benchmarks without a shapes stage.

use stage_api::mass::Moments;

use crate::geometry::{cross, dot, sub, P3};
use crate::shapes::ShapeRecord;

/// A mesh under construction: one or more closed shells.
#[derive(Default)]
struct Mesh {
    vertices: Vec<P3>,
    triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// Appends a shell and orients it outward (positive signed volume).
    fn add_shell(&mut self, vertices: Vec<P3>, mut triangles: Vec<[u32; 3]>) {
        let (mp, _) = Moments::of_closed_mesh(&vertices, &triangles, [0.0; 3]).about_centre();
        if mp.volume < 0.0 {
            for t in &mut triangles {
                t.swap(1, 2);
            }
        }
        let base = self.vertices.len() as u32;
        self.vertices.extend(vertices);
        self.triangles.extend(triangles.into_iter().map(|t| [t[0] + base, t[1] + base, t[2] + base]));
    }

    fn into_object(mut self, id: &str) -> ShapeRecord {
        let (mass, com) = Moments::of_closed_mesh(&self.vertices, &self.triangles, [0.0; 3]).about_centre();
        for v in &mut self.vertices {
            *v = sub(*v, com);
        }
        let family = id.split('/').next().unwrap_or(id).to_string();
        ShapeRecord { id: id.into(), family, split: "any".into(), mass, vertices: self.vertices, triangles: self.triangles }
    }
}

/// A surface of revolution about +y from a profile of (radius, height) points. An open profile
/// must start and end on the axis (r = 0); a closed one (a ring) joins its last point to its first.
fn lathe(profile: &[(f64, f64)], closed: bool, segments: usize) -> (Vec<P3>, Vec<[u32; 3]>) {
    let mut vertices = Vec::new();
    let mut rings: Vec<Vec<u32>> = Vec::new();
    for &(r, y) in profile {
        if r == 0.0 {
            rings.push(vec![vertices.len() as u32]);
            vertices.push([0.0, y, 0.0]);
        } else {
            let ring = (0..segments)
                .map(|j| {
                    let a = std::f64::consts::TAU * j as f64 / segments as f64;
                    vertices.push([r * a.cos(), y, r * a.sin()]);
                    (vertices.len() - 1) as u32
                })
                .collect();
            rings.push(ring);
        }
    }
    let mut triangles = Vec::new();
    let bands = if closed { rings.len() } else { rings.len() - 1 };
    for k in 0..bands {
        let (lo, hi) = (&rings[k], &rings[(k + 1) % rings.len()]);
        for j in 0..segments {
            let jn = (j + 1) % segments;
            let at = |ring: &Vec<u32>, j: usize| if ring.len() == 1 { ring[0] } else { ring[j] };
            let (a, b, c, d) = (at(lo, j), at(lo, jn), at(hi, jn), at(hi, j));
            if a != b {
                triangles.push([a, b, c]);
            }
            if c != d {
                triangles.push([a, c, d]);
            }
        }
    }
    (vertices, triangles)
}

/// An axis-aligned box shell with the given minimum corner and size.
fn box_shell(min: P3, size: P3) -> (Vec<P3>, Vec<[u32; 3]>) {
    let v: Vec<P3> = (0..8)
        .map(|i| [min[0] + size[0] * (i & 1) as f64, min[1] + size[1] * ((i >> 1) & 1) as f64, min[2] + size[2] * ((i >> 2) & 1) as f64])
        .collect();
    let centre = [min[0] + size[0] / 2.0, min[1] + size[1] / 2.0, min[2] + size[2] / 2.0];
    let quads = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]];
    let mut t = Vec::new();
    for q in quads {
        let (a, b, c) = (v[q[0]], v[q[1]], v[q[2]]);
        let n = cross(sub(b, a), sub(c, a));
        let fc = [(a[0] + c[0]) / 2.0, (a[1] + c[1]) / 2.0, (a[2] + c[2]) / 2.0];
        let q = if dot(n, sub(fc, centre)) > 0.0 { q } else { [q[0], q[3], q[2], q[1]] };
        t.push([q[0] as u32, q[1] as u32, q[2] as u32]);
        t.push([q[0] as u32, q[2] as u32, q[3] as u32]);
    }
    (v, t)
}

/// A solid box of the given edge lengths (x, y, z).
pub fn cuboid(id: &str, size: [f64; 3]) -> ShapeRecord {
    let mut m = Mesh::default();
    let (v, t) = box_shell([-size[0] / 2.0, -size[1] / 2.0, -size[2] / 2.0], size);
    m.add_shell(v, t);
    m.into_object(id)
}

/// A closed solid cylinder standing on one of its faces.
pub fn cylinder(id: &str, radius: f64, height: f64, segments: usize) -> ShapeRecord {
    let mut m = Mesh::default();
    let (v, t) = lathe(&[(0.0, 0.0), (radius, 0.0), (radius, height), (0.0, height)], false, segments);
    m.add_shell(v, t);
    m.into_object(id)
}

fn cup_profile(radius: f64, height: f64, wall: f64, base: f64, y0: f64) -> Vec<(f64, f64)> {
    vec![(0.0, y0), (radius, y0), (radius, y0 + height), (radius - wall, y0 + height), (radius - wall, y0 + base), (0.0, y0 + base)]
}

/// An open cup: a cylindrical wall of thickness `wall` on a closed base of thickness `base`.
pub fn cup(id: &str, radius: f64, height: f64, wall: f64, base: f64, segments: usize) -> ShapeRecord {
    let mut m = Mesh::default();
    let (v, t) = lathe(&cup_profile(radius, height, wall, base, 0.0), false, segments);
    m.add_shell(v, t);
    m.into_object(id)
}

/// A cup with a box handle on its +x side: the centre of mass is off the axis of the footprint
/// and the inertia tensor has products.
pub fn mug(id: &str, radius: f64, height: f64, wall: f64, base: f64, segments: usize) -> ShapeRecord {
    let mut m = Mesh::default();
    let (v, t) = lathe(&cup_profile(radius, height, wall, base, 0.0), false, segments);
    m.add_shell(v, t);
    let (v, t) = box_shell([radius, 0.3 * height, -0.1 * radius], [0.4 * radius, 0.5 * height, 0.2 * radius]);
    m.add_shell(v, t);
    m.into_object(id)
}

/// A bin (open cup) raised on a foot ring (m): only the ring, of radii
/// `foot_inner`..`foot_outer` and height `foot_height`, touches the plane.
#[derive(Debug, Clone, Copy)]
pub struct Bin {
    pub radius: f64,
    pub height: f64,
    pub wall: f64,
    pub base: f64,
    pub foot_outer: f64,
    pub foot_inner: f64,
    pub foot_height: f64,
}

impl Bin {
    /// The bin the tests and studies use: 0.3 m across, 0.8 m tall.
    pub const TALL: Bin = Bin { radius: 0.3, height: 0.8, wall: 0.02, base: 0.04, foot_outer: 0.27, foot_inner: 0.22, foot_height: 0.04 };
}

/// The mesh of a [`Bin`], lathed with `segments` sides.
pub fn bin_on_foot(id: &str, bin: Bin, segments: usize) -> ShapeRecord {
    let Bin { radius, height, wall, base, foot_outer, foot_inner, foot_height } = bin;
    let mut m = Mesh::default();
    let ring = [(foot_inner, 0.0), (foot_outer, 0.0), (foot_outer, foot_height), (foot_inner, foot_height)];
    let (v, t) = lathe(&ring, true, segments);
    m.add_shell(v, t);
    let (v, t) = lathe(&cup_profile(radius, height, wall, base, foot_height), false, segments);
    m.add_shell(v, t);
    m.into_object(id)
}

/// Points spread over the surface (the triangle centroids and vertices), for a `points` table in
/// tests; not an area-uniform sample.
pub fn surface_points(obj: &ShapeRecord, n: usize) -> Vec<[f64; 3]> {
    let mut pts: Vec<[f64; 3]> = obj
        .triangles
        .iter()
        .map(|t| {
            let (a, b, c) = (obj.vertices[t[0] as usize], obj.vertices[t[1] as usize], obj.vertices[t[2] as usize]);
            [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0, (a[2] + b[2] + c[2]) / 3.0]
        })
        .chain(obj.vertices.iter().copied())
        .collect();
    pts.truncate(n);
    pts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mass_properties_match_closed_forms() {
        let b = cuboid("box/0", [0.6, 0.4, 0.2]);
        let v = 0.6 * 0.4 * 0.2;
        assert!((b.mass.volume - v).abs() < 1e-12);
        assert!((b.mass.second_moments[0][0] - v * 0.36 / 12.0).abs() < 1e-12);
        assert!(b.mass.second_moments[0][1].abs() < 1e-12);

        let n = 256;
        let c = cylinder("cyl/0", 0.3, 0.8, n);
        // Polygon area n/2 r² sin(2π/n) instead of π r².
        let area = n as f64 / 2.0 * 0.09 * (std::f64::consts::TAU / n as f64).sin();
        assert!((c.mass.volume - area * 0.8).abs() < 1e-9);
        // ∫y² dV = V h²/12, ∫x² dV ≈ V r²/4.
        assert!((c.mass.second_moments[1][1] - c.mass.volume * 0.64 / 12.0).abs() < 1e-9);
        assert!((c.mass.second_moments[0][0] / (c.mass.volume * 0.09 / 4.0) - 1.0).abs() < 1e-3);
        let ymin = c.vertices.iter().map(|v| v[1]).fold(f64::MAX, f64::min);
        assert!((ymin + 0.4).abs() < 1e-12);

        let cu = cup("cup/0", 0.3, 0.7, 0.03, 0.05, 64);
        let solid = cylinder("x/0", 0.3, 0.7, 64).mass.volume;
        let hole = cylinder("x/1", 0.27, 0.65, 64).mass.volume;
        assert!((cu.mass.volume - (solid - hole)).abs() < 1e-9);

        let mg = mug("mug/0", 0.3, 0.7, 0.03, 0.05, 64);
        assert!(mg.mass.volume > cu.mass.volume);
        assert!(mg.mass.second_moments[0][1].abs() > 1e-6, "a handle makes a product of inertia");
    }
}
