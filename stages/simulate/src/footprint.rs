//! The part of an object's surface that rests on the plane, found from the mesh vertices near its
//! lowest point, and classified as rectangular, round or a small polygon.

use stage_api::standing::{self, Footing};

use crate::geometry::{inside_convex, min_area_rect, polygon_second_moments, Rect, P2, P3};

/// Hull area / enclosing-rectangle area above which a footprint is a rectangle. An ellipse gives
/// π/4 ≈ 0.785, a rectangle 1.
const RECT_FILL: f64 = 0.9;
/// Semi-axes within this ratio make an ellipse a circle.
const CIRCLE_RATIO: f64 = 1.01;
/// A shape is a prism over its footprint when its volume is within this fraction of
/// footprint area × height.
const PRISM_TOL: f64 = 0.02;

/// What the footprint looks like, at the object's current scale (centre-of-mass frame, (x, z)).
#[derive(Debug, Clone, PartialEq)]
pub enum FootShape {
    /// Rectangle (box-like bottoms).
    Rect(Rect),
    /// Ellipse with semi-axes along its own axes (round bottoms, scaled per axis); a circle when
    /// the semi-axes are equal.
    Round { center: P2, semi: [f64; 2], angle: f64 },
    /// Convex polygon of at most 4 corners (e.g. a triangular base).
    Polygon(Vec<P2>),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FootKind {
    Rect,
    Round,
    Polygon,
}

/// The footprint of an object at unit scale, from which scaled footprints are derived.
#[derive(Debug, Clone, PartialEq)]
pub struct Footprint {
    pub kind: FootKind,
    /// Convex hull of the footprint vertices, counter-clockwise, (x, z).
    pub hull: Vec<P2>,
    /// Lowest and highest vertex height (m, centre-of-mass frame).
    pub min_y: f64,
    pub max_y: f64,
    /// The whole solid is the footprint extruded to full height (a box or a plain cylinder).
    pub prism: bool,
}

impl Footprint {
    /// Finds the footprint of a COM-centred mesh; the error says why the object cannot stand
    /// (`stage_api::standing`, the rule the shapes stage settles meshes by).
    pub fn detect(vertices: &[P3], volume: f64) -> Result<Footprint, String> {
        let Footing { hull, area, min_y, max_y, tol, plan: all } = standing::footing(vertices).map_err(|e| e.to_string())?;
        let height = max_y - min_y;
        let rect = min_area_rect(&hull);
        let kind = if area >= RECT_FILL * rect.area() {
            FootKind::Rect
        } else if hull.len() <= 4 {
            FootKind::Polygon
        } else {
            FootKind::Round
        };
        let within = all.iter().all(|p| inside_convex(&hull, *p, -tol));
        let prism = within && ((volume - area * height).abs() <= PRISM_TOL * volume);
        Ok(Footprint { kind, hull, min_y, max_y, prism })
    }

    /// The footprint shape after scaling the object by `s` per axis.
    pub fn scaled_shape(&self, s: [f64; 3]) -> FootShape {
        let hull: Vec<P2> = self.hull.iter().map(|p| [p[0] * s[0], p[1] * s[2]]).collect();
        match self.kind {
            FootKind::Rect => FootShape::Rect(min_area_rect(&hull)),
            FootKind::Polygon => FootShape::Polygon(hull),
            FootKind::Round => {
                // The ellipse with the polygon's area moments: ∫x² dA = A a²/4 for an ellipse.
                let (area, c, m) = polygon_second_moments(&hull);
                let (tr, det) = (m[0] + m[2], m[0] * m[2] - m[1] * m[1]);
                let disc = ((tr * tr / 4.0) - det).max(0.0).sqrt();
                let (l1, l2) = (tr / 2.0 + disc, tr / 2.0 - disc);
                let mut angle = if m[1].abs() < 1e-12 * tr {
                    if m[0] >= m[2] {
                        0.0
                    } else {
                        std::f64::consts::FRAC_PI_2
                    }
                } else {
                    (l1 - m[0]).atan2(m[1])
                };
                let mut semi = [2.0 * (l1 / area).sqrt(), 2.0 * (l2 / area).sqrt()];
                if semi[0] <= CIRCLE_RATIO * semi[1] {
                    let r = 0.5 * (semi[0] + semi[1]);
                    semi = [r, r];
                    angle = 0.0;
                }
                FootShape::Round { center: c, semi, angle }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::meshes;

    #[test]
    fn box_and_cylinder_are_prisms_cup_is_not() {
        let b = meshes::cuboid("b", [0.6, 0.6, 0.6]);
        let f = Footprint::detect(&b.vertices, b.mass.volume).unwrap();
        assert_eq!(f.kind, FootKind::Rect);
        assert!(f.prism);
        let c = meshes::cylinder("c", 0.3, 0.8, 48);
        let f = Footprint::detect(&c.vertices, c.mass.volume).unwrap();
        assert_eq!(f.kind, FootKind::Round);
        assert!(f.prism);
        match f.scaled_shape([1.0, 1.0, 1.0]) {
            FootShape::Round { semi, center, .. } => {
                assert!((semi[0] - 0.3).abs() < 0.002 && semi[0] == semi[1], "{semi:?}");
                assert!(center[0].abs() < 1e-9 && center[1].abs() < 1e-9);
            }
            other => panic!("{other:?}"),
        }
        match f.scaled_shape([1.5, 1.0, 0.5]) {
            FootShape::Round { semi, angle, .. } => {
                assert!((semi[0] - 0.45).abs() < 0.003 && (semi[1] - 0.15).abs() < 0.001, "{semi:?}");
                assert!(angle.abs() < 1e-9);
            }
            other => panic!("{other:?}"),
        }
        let cup = meshes::cup("m", 0.3, 0.7, 0.03, 0.05, 48);
        let f = Footprint::detect(&cup.vertices, cup.mass.volume).unwrap();
        assert_eq!(f.kind, FootKind::Round);
        assert!(!f.prism);
    }

    #[test]
    fn pointed_or_offset_objects_cannot_stand() {
        // A tetrahedron standing on one vertex.
        let v = vec![[0.0, -0.5, 0.0], [0.5, 0.5, 0.0], [-0.25, 0.5, 0.4], [-0.25, 0.5, -0.4]];
        assert!(Footprint::detect(&v, 0.1).unwrap_err().contains("no flat bottom"));
        // A bottom face that lies entirely to one side of the centre of mass.
        let v = vec![[0.2, -0.5, 0.1], [0.6, -0.5, 0.1], [0.6, -0.5, -0.1], [0.2, -0.5, -0.1], [0.0, 0.5, 0.0]];
        assert!(Footprint::detect(&v, 0.1).unwrap_err().contains("centre of mass"));
    }
}
