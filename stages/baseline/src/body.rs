//! What the physics needs of an object, read off its point cloud (centre-of-mass frame, y up):
//! the support points of its footprint — the convex hull of its lowest points, sampled evenly
//! along the hull's outline — and its radius of gyration about the vertical axis.

use stage_api::geometry::convex_hull;

/// Points within this fraction of the object's height above its lowest point are its footprint.
const FOOTPRINT_BAND: f64 = 0.02;

/// An object as the baseline models it.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Support points (x, z) relative to the centre of mass, m; each carries an equal share of
    /// the weight.
    pub support: Vec<[f64; 2]>,
    /// Mean of x² + z² over the cloud, m²: the cloud's squared radius of gyration about y.
    pub rho2: f64,
}

impl Body {
    /// The body of a cloud as the datasets store it (f32 points, m, at the object's scale, in its
    /// own frame) with `k` support points.
    pub fn from_stored_cloud(cloud: &[[f32; 3]], k: usize) -> Body {
        let pts: Vec<[f64; 3]> = cloud.iter().map(|p| p.map(f64::from)).collect();
        Body::from_cloud(&pts, k)
    }

    /// The body of `cloud` (points, m) with `k` support points.
    pub fn from_cloud(cloud: &[[f64; 3]], k: usize) -> Body {
        assert!(!cloud.is_empty() && k > 0, "a cloud and at least one support point");
        let (lo, hi) = cloud.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p[1]), hi.max(p[1])));
        let band = lo + FOOTPRINT_BAND * (hi - lo).max(1e-6);
        let low: Vec<[f64; 2]> = cloud.iter().filter(|p| p[1] <= band).map(|p| [p[0], p[2]]).collect();
        let rho2 = cloud.iter().map(|p| p[0] * p[0] + p[2] * p[2]).sum::<f64>() / cloud.len() as f64;
        Body { support: along_outline(&convex_hull(low, 0.0), k), rho2 }
    }
}

/// `k` points evenly spaced along the closed outline `poly` (by arc length, from its first vertex).
pub fn along_outline(poly: &[[f64; 2]], k: usize) -> Vec<[f64; 2]> {
    match poly.len() {
        0 => return vec![[0.0, 0.0]; k],
        1 => return vec![poly[0]; k],
        _ => {}
    }
    let edges: Vec<([f64; 2], [f64; 2], f64)> = (0..poly.len())
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            (a, b, (b[0] - a[0]).hypot(b[1] - a[1]))
        })
        .collect();
    let total: f64 = edges.iter().map(|e| e.2).sum();
    let mut out = Vec::with_capacity(k);
    let (mut edge, mut before) = (0, 0.0);
    for j in 0..k {
        let s = total * j as f64 / k as f64;
        while edge + 1 < edges.len() && before + edges[edge].2 < s {
            before += edges[edge].2;
            edge += 1;
        }
        let (a, b, len) = edges[edge];
        let f = if len > 0.0 { ((s - before) / len).clamp(0.0, 1.0) } else { 0.0 };
        out.push([a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outline_points_are_evenly_spaced() {
        let sq = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert_eq!(
            along_outline(&sq, 8),
            vec![[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 0.5], [1.0, 1.0], [0.5, 1.0], [0.0, 1.0], [0.0, 0.5]]
        );
    }

    #[test]
    fn a_cylinder_cloud_stands_on_its_rim() {
        // A cylinder of radius 0.2, height 0.4: bottom and top disks and the side.
        let mut cloud = Vec::new();
        for i in 0..64 {
            let a = i as f64 / 64.0 * std::f64::consts::TAU;
            for r in [0.05, 0.1, 0.15, 0.2] {
                cloud.push([r * a.cos(), -0.2, r * a.sin()]);
                cloud.push([r * a.cos(), 0.2, r * a.sin()]);
            }
            for y in [-0.1, 0.0, 0.1] {
                cloud.push([0.2 * a.cos(), y, 0.2 * a.sin()]);
            }
        }
        let b = Body::from_cloud(&cloud, 12);
        assert_eq!(b.support.len(), 12);
        for p in &b.support {
            let r = p[0].hypot(p[1]);
            assert!(r > 0.195 && r <= 0.2 + 1e-12, "support point at radius {r}");
        }
    }
}
