//! Whether an object stands on the plane by itself: the rule the simulator refuses objects by, and
//! the one the shapes stage settles imported meshes with, so a settled mesh is always accepted.

use crate::geometry::{convex_hull, inside_convex, polygon_area_centroid, P2};

/// Vertices this close to the lowest one (relative to the object's height, with a floor in metres)
/// belong to the footprint: meshes of real objects are rarely perfectly flat underneath.
pub const FOOT_TOL_REL: f64 = 0.005;
pub const FOOT_TOL_MIN: f64 = 1e-4;
/// A footprint smaller than this fraction of the object's plan area is a point or an edge.
pub const MIN_AREA_FRACTION: f64 = 1e-4;
/// The vertical through the centre of mass must be this fraction of the square root of the
/// footprint's area inside it, or the object tips over by itself.
pub const MARGIN_FRACTION: f64 = 0.02;
/// The hulls drop points that rounding leaves within this of an edge.
const COLLINEAR: f64 = 1e-15;

/// Why an object cannot stand.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum CannotStand {
    #[error("the mesh is flat")]
    Flat,
    #[error("it has no flat bottom: the vertices near its lowest point span no area")]
    NoFlatBottom,
    #[error("its centre of mass is not above its footprint")]
    NotAboveFootprint,
}

/// The part of a standing object that rests on the plane.
#[derive(Debug, Clone, PartialEq)]
pub struct Footing {
    /// Convex hull of the vertices within `tol` of the lowest, counter-clockwise in (x, z).
    pub hull: Vec<P2>,
    pub area: f64,
    /// Lowest and highest vertex height (m).
    pub min_y: f64,
    pub max_y: f64,
    /// How far above the lowest vertex a vertex still belongs to the footprint (m).
    pub tol: f64,
    /// Every vertex seen from above, (x, z).
    pub plan: Vec<P2>,
}

/// The footing of an object whose vertices are given in its centre-of-mass frame (y up), or why it
/// cannot stand.
pub fn footing(vertices: &[[f64; 3]]) -> Result<Footing, CannotStand> {
    let min_y = vertices.iter().map(|v| v[1]).fold(f64::MAX, f64::min);
    let max_y = vertices.iter().map(|v| v[1]).fold(f64::MIN, f64::max);
    let height = max_y - min_y;
    if !(height > 0.0) {
        return Err(CannotStand::Flat);
    }
    let tol = (FOOT_TOL_REL * height).max(FOOT_TOL_MIN);
    let foot: Vec<P2> = vertices.iter().filter(|v| v[1] <= min_y + tol).map(|v| [v[0], v[2]]).collect();
    let hull = convex_hull(foot, COLLINEAR);
    let (area, _) = if hull.len() >= 3 { polygon_area_centroid(&hull) } else { (0.0, [0.0, 0.0]) };
    let plan: Vec<P2> = vertices.iter().map(|v| [v[0], v[2]]).collect();
    let (plan_area, _) = polygon_area_centroid(&convex_hull(plan.clone(), COLLINEAR));
    if hull.len() < 3 || area < MIN_AREA_FRACTION * plan_area.max(1e-12) {
        return Err(CannotStand::NoFlatBottom);
    }
    if !inside_convex(&hull, [0.0, 0.0], MARGIN_FRACTION * area.sqrt()) {
        return Err(CannotStand::NotAboveFootprint);
    }
    Ok(Footing { hull, area, min_y, max_y, tol, plan })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A box of half extents `h` with its centre of mass at `com`, as its eight corners about it.
    fn box_about(h: [f64; 3], com: [f64; 3]) -> Vec<[f64; 3]> {
        (0..8).map(|k| std::array::from_fn(|d| if (k >> d) & 1 == 1 { h[d] } else { -h[d] } - com[d])).collect()
    }

    #[test]
    fn a_box_stands_unless_its_centre_of_mass_is_near_or_past_an_edge() {
        let f = footing(&box_about([0.5, 0.2, 0.3], [0.0; 3])).unwrap();
        assert!((f.area - 0.6).abs() < 1e-12 && f.hull.len() == 4);
        assert!((f.min_y + 0.2).abs() < 1e-15 && (f.max_y - 0.2).abs() < 1e-15);
        // Margin: 2 % of √0.6 ≈ 1.55 cm inside the edge at x = 0.5.
        assert!(footing(&box_about([0.5, 0.2, 0.3], [0.48, 0.0, 0.0])).is_ok());
        assert_eq!(footing(&box_about([0.5, 0.2, 0.3], [0.49, 0.0, 0.0])), Err(CannotStand::NotAboveFootprint));
        assert_eq!(footing(&box_about([0.5, 0.2, 0.3], [0.7, 0.0, 0.0])), Err(CannotStand::NotAboveFootprint));
    }

    #[test]
    fn a_point_or_an_edge_is_no_footprint_and_a_sheet_is_flat() {
        // A tetrahedron on its tip.
        let tip = [[0.0, -0.3, 0.0], [0.3, 0.1, 0.0], [-0.15, 0.1, 0.26], [-0.15, 0.1, -0.26]];
        assert_eq!(footing(&tip), Err(CannotStand::NoFlatBottom));
        let sheet = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
        assert_eq!(footing(&sheet), Err(CannotStand::Flat));
    }
}
