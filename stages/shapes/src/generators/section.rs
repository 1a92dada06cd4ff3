//! Horizontal cross-sections of the procedural shapes: rounded rectangles (a circle being the
//! special case), and how many outline points each part of one gets.

use std::f64::consts::FRAC_PI_2;

/// A rounded rectangle in the x–z plane centred on the y axis: half extents and corner radius
/// (m). A circle of radius r is `hx = hz = corner = r`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    pub hx: f64,
    pub hz: f64,
    pub corner: f64,
}

impl Section {
    pub fn circle(r: f64) -> Section {
        Section { hx: r, hz: r, corner: r }
    }

    pub fn rounded_rect(hx: f64, hz: f64, corner: f64) -> Section {
        Section { hx, hz, corner: corner.min(hx).min(hz) }
    }

    /// The section moved inward by `d` (outward if negative). Straight sides keep their length,
    /// which is what a wall of constant thickness needs; the corner radius is not allowed to fall
    /// below a quarter of the original so corners stay round and no outline point collapses.
    pub fn inset(&self, d: f64) -> Section {
        let (hx, hz) = (self.hx - d, self.hz - d);
        let corner = (self.corner - d).max(0.25 * self.corner).min(hx).min(hz);
        Section { hx, hz, corner }
    }

    /// Uniform scaling about the axis.
    pub fn scaled(&self, s: f64) -> Section {
        Section { hx: self.hx * s, hz: self.hz * s, corner: self.corner * s }
    }

    pub fn lerp(&self, other: &Section, t: f64) -> Section {
        let l = |a: f64, b: f64| a + (b - a) * t;
        Section { hx: l(self.hx, other.hx), hz: l(self.hz, other.hz), corner: l(self.corner, other.corner) }
    }

    /// The smaller half extent.
    pub fn half_min(&self) -> f64 {
        self.hx.min(self.hz)
    }
}

/// Outline point counts, fixed for all rings of one object so consecutive rings can be joined
/// point by point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Outline {
    pub per_corner: usize,
    /// Points on each of the two sides parallel to x (0 for a circle).
    pub per_side_x: usize,
    /// Points on each of the two sides parallel to z (0 for a circle).
    pub per_side_z: usize,
}

impl Outline {
    /// A circle of `segments` points.
    pub fn round(segments: usize) -> Outline {
        Outline { per_corner: (segments / 4).max(2), per_side_x: 0, per_side_z: 0 }
    }

    /// A rounded rectangle with about `segments` points in its corners and some on each side.
    pub fn rectangular(segments: usize) -> Outline {
        let per_side = (segments / 16).max(1);
        Outline { per_corner: (segments / 4).max(2), per_side_x: per_side, per_side_z: per_side }
    }

    pub fn len(&self) -> usize {
        4 * self.per_corner + 2 * self.per_side_x + 2 * self.per_side_z
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The outline of `s` as (x, z) points, going counter-clockwise from +x towards +z. With
    /// this direction and profiles that run counter-clockwise in the (radius, height) half-plane,
    /// lofted triangles face outward.
    pub fn points(&self, s: &Section) -> Vec<[f64; 2]> {
        let (cx, cz) = (s.hx - s.corner, s.hz - s.corner);
        let centres = [[cx, cz], [-cx, cz], [-cx, -cz], [cx, -cz]];
        let sides = [self.per_side_x, self.per_side_z, self.per_side_x, self.per_side_z];
        let mut out = Vec::with_capacity(self.len());
        for q in 0..4 {
            let c = centres[q];
            for m in 0..self.per_corner {
                let a = (q as f64 + m as f64 / self.per_corner as f64) * FRAC_PI_2;
                out.push([c[0] + s.corner * a.cos(), c[1] + s.corner * a.sin()]);
            }
            // Straight side from this corner's end to the next corner's start.
            let a = (q + 1) as f64 * FRAC_PI_2;
            let from = [c[0] + s.corner * a.cos(), c[1] + s.corner * a.sin()];
            let n = centres[(q + 1) % 4];
            let to = [n[0] + s.corner * a.cos(), n[1] + s.corner * a.sin()];
            for m in 0..sides[q] {
                let t = m as f64 / sides[q] as f64;
                out.push([from[0] + (to[0] - from[0]) * t, from[1] + (to[1] - from[1]) * t]);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn polygon_area(p: &[[f64; 2]]) -> f64 {
        // Shoelace in (x, z): positive for counter-clockwise from +x towards +z.
        (0..p.len())
            .map(|i| {
                let (a, b) = (p[i], p[(i + 1) % p.len()]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum::<f64>()
            / 2.0
    }

    #[test]
    fn outlines_are_counter_clockwise_with_the_right_area() {
        let o = Outline::rectangular(64);
        let s = Section::rounded_rect(0.3, 0.2, 0.05);
        let p = o.points(&s);
        assert_eq!(p.len(), o.len());
        let exact = 4.0 * 0.3 * 0.2 - (4.0 - std::f64::consts::PI) * 0.05 * 0.05;
        let a = polygon_area(&p);
        assert!(a > 0.0 && (a - exact).abs() / exact < 2e-3, "{a} vs {exact}");
        let c = Outline::round(64).points(&Section::circle(1.0));
        assert!((polygon_area(&c) - std::f64::consts::PI).abs() < 6e-3);
    }

    #[test]
    fn inset_keeps_side_lengths() {
        let s = Section::rounded_rect(0.3, 0.2, 0.05).inset(0.01);
        assert!((s.hx - s.corner - 0.25).abs() < 1e-12 && (s.hz - 0.19).abs() < 1e-12);
        let c = Section::circle(0.1).inset(0.02);
        assert!([c.hx, c.hz, c.corner].iter().all(|v| (v - 0.08).abs() < 1e-15));
    }
}
