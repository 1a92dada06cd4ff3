//! Small exact geometry on meshes and planar point sets: area moments, bounding rectangles, ray
//! hits and mesh slicing (hulls and areas are `stage_api::geometry`'s).

pub use stage_api::geometry::{inside_convex, polygon_area_centroid, P2};
pub type P3 = [f64; 3];

/// Area second moments of a simple counter-clockwise polygon about its centroid:
/// (area, centroid, [∫x² dA, ∫x z dA, ∫z² dA]).
pub fn polygon_second_moments(poly: &[P2]) -> (f64, P2, [f64; 3]) {
    let (area, c) = polygon_area_centroid(poly);
    let mut m = [0.0; 3];
    for i in 0..poly.len() {
        let p = [poly[i][0] - c[0], poly[i][1] - c[1]];
        let q = [poly[(i + 1) % poly.len()][0] - c[0], poly[(i + 1) % poly.len()][1] - c[1]];
        let w = p[0] * q[1] - q[0] * p[1];
        m[0] += w * (p[0] * p[0] + p[0] * q[0] + q[0] * q[0]) / 12.0;
        m[1] += w * (2.0 * p[0] * p[1] + p[0] * q[1] + q[0] * p[1] + 2.0 * q[0] * q[1]) / 24.0;
        m[2] += w * (p[1] * p[1] + p[1] * q[1] + q[1] * q[1]) / 12.0;
    }
    (area, c, m)
}

/// A rectangle in the plane: centre, half extents along its own axes, and the angle of its first
/// axis from +x (radians, counter-clockwise in the (x, z) plane).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    pub center: P2,
    pub half: [f64; 2],
    pub angle: f64,
}

impl Rect {
    pub fn area(&self) -> f64 {
        4.0 * self.half[0] * self.half[1]
    }
}

/// The minimum-area rectangle enclosing a convex polygon (one side is flush with a hull edge).
/// Among near-equal areas the one closest to axis-aligned wins, so symmetric shapes keep their
/// axes.
pub fn min_area_rect(hull: &[P2]) -> Rect {
    let mut best: Option<(f64, f64, Rect)> = None;
    let mut consider = |angle: f64| {
        let (c, s) = (angle.cos(), angle.sin());
        let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
        for p in hull {
            let u = [p[0] * c + p[1] * s, -p[0] * s + p[1] * c];
            for k in 0..2 {
                lo[k] = lo[k].min(u[k]);
                hi[k] = hi[k].max(u[k]);
            }
        }
        let half = [(hi[0] - lo[0]) / 2.0, (hi[1] - lo[1]) / 2.0];
        let mid = [(hi[0] + lo[0]) / 2.0, (hi[1] + lo[1]) / 2.0];
        let rect = Rect { center: [mid[0] * c - mid[1] * s, mid[0] * s + mid[1] * c], half, angle };
        let area = rect.area();
        // Prefer orientations near the body axes when areas tie to 1e-9 relative.
        let tilt = (angle.rem_euclid(std::f64::consts::FRAC_PI_2))
            .min(std::f64::consts::FRAC_PI_2 - angle.rem_euclid(std::f64::consts::FRAC_PI_2));
        match &best {
            Some((a, t, _)) if area > a * (1.0 + 1e-9) || (area > a * (1.0 - 1e-9) && tilt >= *t) => {}
            _ => best = Some((area, tilt, rect)),
        }
    };
    consider(0.0);
    for i in 0..hull.len() {
        let (a, b) = (hull[i], hull[(i + 1) % hull.len()]);
        consider((b[1] - a[1]).atan2(b[0] - a[0]).rem_euclid(std::f64::consts::FRAC_PI_2));
    }
    best.expect("at least one orientation").2
}

/// Nearest hit of the ray `origin + t·dir` (t > 0) with a triangle mesh: (t, unit normal facing
/// the ray). Möller–Trumbore, double-sided.
pub fn ray_mesh(origin: P3, dir: P3, vertices: &[P3], triangles: &[[u32; 3]]) -> Option<(f64, P3)> {
    let mut best: Option<(f64, P3)> = None;
    for t in triangles {
        let (a, b, c) = (vertices[t[0] as usize], vertices[t[1] as usize], vertices[t[2] as usize]);
        let e1 = sub(b, a);
        let e2 = sub(c, a);
        let p = cross(dir, e2);
        let det = dot(e1, p);
        if det.abs() < 1e-14 {
            continue;
        }
        let inv = 1.0 / det;
        let s = sub(origin, a);
        let u = dot(s, p) * inv;
        if !(0.0..=1.0).contains(&u) {
            continue;
        }
        let q = cross(s, e1);
        let v = dot(dir, q) * inv;
        if v < 0.0 || u + v > 1.0 {
            continue;
        }
        let dist = dot(e2, q) * inv;
        if dist > 1e-12 && best.is_none_or(|(d, _)| dist < d) {
            let mut n = normalize(cross(e1, e2));
            if dot(n, dir) > 0.0 {
                n = [-n[0], -n[1], -n[2]];
            }
            best = Some((dist, n));
        }
    }
    best
}

/// The vertices of a mesh at or above height `y0`, plus the points where its edges cross that
/// height: the convex hull of these is the hull of the part of the solid above `y0`.
pub fn points_above(vertices: &[P3], triangles: &[[u32; 3]], y0: f64) -> Vec<P3> {
    let mut out: Vec<P3> = vertices.iter().copied().filter(|v| v[1] >= y0).collect();
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (vertices[t[k] as usize], vertices[t[(k + 1) % 3] as usize]);
            // Each undirected edge is visited from both of its triangles; keep one direction.
            if (a[1] < y0) != (b[1] < y0) && (a[1], a[0], a[2]) < (b[1], b[0], b[2]) {
                let f = (y0 - a[1]) / (b[1] - a[1]);
                out.push([a[0] + f * (b[0] - a[0]), y0, a[2] + f * (b[2] - a[2])]);
            }
        }
    }
    out
}

pub fn sub(a: P3, b: P3) -> P3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub fn dot(a: P3, b: P3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub fn cross(a: P3, b: P3) -> P3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
pub fn normalize(a: P3) -> P3 {
    let n = dot(a, a).sqrt();
    [a[0] / n, a[1] / n, a[2] / n]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_square_with_inner_points() {
        let pts = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5], [0.5, 0.0]];
        let h = stage_api::geometry::convex_hull(pts.to_vec(), 1e-15);
        assert_eq!(h.len(), 4);
        let (a, c) = polygon_area_centroid(&h);
        assert!((a - 1.0).abs() < 1e-12 && (c[0] - 0.5).abs() < 1e-12 && (c[1] - 0.5).abs() < 1e-12);
        assert!(inside_convex(&h, [0.5, 0.5], 0.4));
        assert!(!inside_convex(&h, [0.5, 0.5], 0.6));
    }

    #[test]
    fn min_rect_of_rotated_square() {
        let a = 0.3f64;
        let sq: Vec<P2> = [[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]]
            .iter()
            .map(|p| [p[0] * a.cos() - p[1] * a.sin() + 2.0, p[0] * a.sin() + p[1] * a.cos()])
            .collect();
        let r = min_area_rect(&stage_api::geometry::convex_hull(sq.to_vec(), 1e-15));
        assert!((r.area() - 4.0).abs() < 1e-9, "{r:?}");
        assert!((r.center[0] - 2.0).abs() < 1e-9 && r.center[1].abs() < 1e-9);
    }

    #[test]
    fn ray_hits_nearest_face_of_unit_cube() {
        let v: Vec<P3> = (0..8).map(|i| [(i & 1) as f64 - 0.5, ((i >> 1) & 1) as f64 - 0.5, ((i >> 2) & 1) as f64 - 0.5]).collect();
        // Two triangles of the +x face and two of the −x face.
        let t = [[1, 3, 7], [1, 7, 5], [0, 4, 6], [0, 6, 2]];
        let (d, n) = ray_mesh([5.0, 0.1, 0.1], [-1.0, 0.0, 0.0], &v, &t).unwrap();
        assert!((d - 4.5).abs() < 1e-12);
        assert_eq!(n, [1.0, 0.0, 0.0]);
    }
}
