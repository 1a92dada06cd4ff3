//! Whether an object can stand: its static tipping angle on its flat base.

use crate::mesh::TriMesh;
use crate::vec3::Vec3;

/// Largest height / base-width ratio the families allow; a uniform cylinder of this aspect tips
/// over at atan(1/4) ≈ 14°.
pub const MAX_ASPECT: f64 = 4.0;

/// Smallest tipping angle (radians) a generated object must have: 13°, a little below the
/// 14° of a cylinder of aspect [`MAX_ASPECT`], to allow for the polygonal footprint.
pub const MIN_TIPPING_ANGLE: f64 = 13.0 * std::f64::consts::PI / 180.0;

/// The smallest angle the object must be tilted by before its centre of mass passes over the
/// edge of its footprint (the convex hull of the vertices at the lowest height), in radians.
/// Zero if the footprint has no area or the centre of mass is outside it.
pub fn tipping_angle(mesh: &TriMesh, centre_of_mass: Vec3) -> f64 {
    let b = mesh.aabb();
    let tol = 1e-6 * b.diagonal();
    let base: Vec<[f64; 2]> = mesh.vertices.iter().filter(|v| v[1] <= b.min[1] + tol).map(|v| [v[0], v[2]]).collect();
    let hull = stage_api::geometry::convex_hull(base, 0.0);
    if hull.len() < 3 {
        return 0.0;
    }
    let (d, _) = distance_inside(&hull, [centre_of_mass[0], centre_of_mass[2]]);
    if d <= 0.0 {
        return 0.0;
    }
    d.atan2(centre_of_mass[1] - b.min[1])
}

/// How far `c` is inside a counter-clockwise convex outline of at least three points: the signed
/// distance to its nearest edge (negative outside), and that edge's index.
pub fn distance_inside(outline: &[[f64; 2]], c: [f64; 2]) -> (f64, usize) {
    let (mut d, mut nearest) = (f64::INFINITY, 0);
    for i in 0..outline.len() {
        let side = side_of_edge(outline, i, c);
        if side < d {
            (d, nearest) = (side, i);
        }
    }
    (d, nearest)
}

/// The signed distance of `c` from the line of edge `i` (from corner `i` to the next) of a
/// counter-clockwise outline: positive on the inner side.
pub fn side_of_edge(outline: &[[f64; 2]], i: usize, c: [f64; 2]) -> f64 {
    let (p, q) = (outline[i], outline[(i + 1) % outline.len()]);
    let e = [q[0] - p[0], q[1] - p[1]];
    let len = (e[0] * e[0] + e[1] * e[1]).sqrt();
    (e[0] * (c[1] - p[1]) - e[1] * (c[0] - p[0])) / len
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generators::cuboid::cuboid;

    #[test]
    fn a_cube_tips_at_45_degrees_and_a_tall_box_sooner() {
        let a = tipping_angle(&cuboid([1.0, 1.0, 1.0]), [0.0, 0.5, 0.0]);
        assert!((a - std::f64::consts::FRAC_PI_4).abs() < 1e-12, "{a}");
        let tall = tipping_angle(&cuboid([0.2, 1.0, 0.4]), [0.0, 0.5, 0.0]);
        assert!((tall - 0.1f64.atan2(0.5)).abs() < 1e-12);
        assert_eq!(tipping_angle(&cuboid([1.0, 1.0, 1.0]), [0.7, 0.5, 0.0]), 0.0);
    }
}
