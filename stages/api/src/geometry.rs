//! Planar geometry every stage that needs an outline shares: the convex hull, polygon areas and
//! whether a point lies inside a convex outline.

/// A point in a plane (the ground's x–z, or a plot's axes).
pub type P2 = [f64; 2];

/// `(a − o) × (b − o)`: positive when o → a → b turns counter-clockwise.
pub fn turn(o: P2, a: P2, b: P2) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// The convex hull of `points`, counter-clockwise from the lowest-x point, by Andrew's monotone
/// chain. A point that turns by `collinear` or less is dropped, so 0 keeps no collinear points and
/// a small positive value also drops those that rounding leaves a hair off a line. Fewer than
/// three distinct points give themselves, sorted.
pub fn convex_hull(mut points: Vec<P2>, collinear: f64) -> Vec<P2> {
    points.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    points.dedup();
    if points.len() < 3 {
        return points;
    }
    let mut hull: Vec<P2> = Vec::with_capacity(2 * points.len());
    for pass in 0..2 {
        let start = hull.len();
        let chain: Box<dyn Iterator<Item = &P2>> = if pass == 0 { Box::new(points.iter()) } else { Box::new(points.iter().rev()) };
        for &q in chain {
            while hull.len() >= start + 2 && turn(hull[hull.len() - 2], hull[hull.len() - 1], q) <= collinear {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

/// Signed area (positive for counter-clockwise) and area centroid of a simple polygon.
pub fn polygon_area_centroid(poly: &[P2]) -> (f64, P2) {
    let (mut a, mut cx, mut cz) = (0.0, 0.0, 0.0);
    for i in 0..poly.len() {
        let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
        let c = p[0] * q[1] - q[0] * p[1];
        a += c;
        cx += (p[0] + q[0]) * c;
        cz += (p[1] + q[1]) * c;
    }
    a *= 0.5;
    if a.abs() < 1e-300 {
        return (0.0, poly.first().copied().unwrap_or([0.0, 0.0]));
    }
    (a, [cx / (6.0 * a), cz / (6.0 * a)])
}

/// Whether `p` lies inside a counter-clockwise convex polygon, at least `margin` from its edges.
pub fn inside_convex(poly: &[P2], p: P2, margin: f64) -> bool {
    poly.len() >= 3
        && (0..poly.len()).all(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
            turn(a, b, p) >= margin * len
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hull_of_a_square_with_inner_and_edge_points_is_its_corners_counter_clockwise() {
        let h = convex_hull(vec![[0.5, 0.5], [1.0, 1.0], [0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [0.0, 1.0], [0.2, 0.7]], 0.0);
        assert_eq!(h, vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        for i in 0..h.len() {
            assert!(turn(h[i], h[(i + 1) % 4], h[(i + 2) % 4]) > 0.0);
        }
    }

    #[test]
    fn a_tolerance_drops_points_a_hair_off_an_edge() {
        let pts = vec![[0.0, 0.0], [0.5, -1e-17], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert_eq!(convex_hull(pts.clone(), 0.0).len(), 5);
        assert_eq!(convex_hull(pts, 1e-15).len(), 4);
    }

    #[test]
    fn fewer_than_three_distinct_points_give_themselves() {
        assert_eq!(convex_hull(vec![[1.0, 2.0], [1.0, 2.0], [0.0, 0.0]], 0.0), vec![[0.0, 0.0], [1.0, 2.0]]);
        assert!(convex_hull(Vec::new(), 0.0).is_empty());
    }
}
