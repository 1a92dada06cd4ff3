//! The Cylinders family: solid cylinders from squat discs to tall rods, all able to stand.

use rand::Rng;
use serde::{Deserialize, Serialize};
use stage_api::params::{check_interval, ParamError};

use crate::generators::draw::{log_uniform, uniform};
use crate::generators::loft::{loft, Station};
use crate::generators::section::{Outline, Section};
use crate::mesh::TriMesh;
use crate::stability::MAX_ASPECT;

/// Ranges the cylinders are drawn from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CylinderRanges {
    /// Radius, m. Default [0.05, 0.3].
    pub radius: [f64; 2],
    /// Height, m. Default [0.04, 0.6].
    pub height: [f64; 2],
    /// Aspect = height / diameter, drawn log-uniformly (so discs and rods are equally common).
    /// Default [0.1, 3.0]; at most 4, beyond which a cylinder tips at less than 14°.
    pub aspect: [f64; 2],
}

impl Default for CylinderRanges {
    fn default() -> Self {
        CylinderRanges { radius: [0.05, 0.3], height: [0.04, 0.6], aspect: [0.1, 3.0] }
    }
}

/// One drawn cylinder.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderSpec {
    pub radius: f64,
    pub height: f64,
}

impl CylinderRanges {
    pub fn validate(&self, key: &str) -> Result<(), ParamError> {
        check_interval(&format!("{key}.radius"), self.radius, 0.005, 2.0)?;
        check_interval(&format!("{key}.height"), self.height, 0.005, 4.0)?;
        check_interval(&format!("{key}.aspect"), self.aspect, 0.01, MAX_ASPECT)?;
        if self.feasible_aspect().is_none() {
            return Err(ParamError::Invalid {
                key: format!("{key}.aspect"),
                reason: format!(
                    "no cylinder with radius in {:?} m and height in {:?} m has an aspect (height/diameter) in {:?}",
                    self.radius, self.height, self.aspect
                ),
            });
        }
        Ok(())
    }

    /// The aspects reachable with the radius and height ranges, intersected with `aspect`.
    pub fn feasible_aspect(&self) -> Option<[f64; 2]> {
        let lo = self.aspect[0].max(self.height[0] / (2.0 * self.radius[1]));
        let hi = self.aspect[1].min(self.height[1] / (2.0 * self.radius[0]));
        (lo <= hi).then_some([lo, hi])
    }

    /// Draws the aspect first (log-uniform over the feasible range), then the radius among
    /// those whose height stays in range.
    pub fn draw<R: Rng>(&self, rng: &mut R) -> CylinderSpec {
        let [lo, hi] = self.feasible_aspect().expect("validated ranges are feasible");
        let aspect = log_uniform(rng, lo, hi);
        let r_lo = self.radius[0].max(self.height[0] / (2.0 * aspect));
        let r_hi = self.radius[1].min(self.height[1] / (2.0 * aspect));
        let radius = uniform(rng, r_lo, r_hi.max(r_lo));
        CylinderSpec { radius, height: 2.0 * radius * aspect }
    }
}

impl CylinderSpec {
    pub fn describe(&self) -> String {
        format!("cylinder radius={:.4} height={:.4}", self.radius, self.height)
    }
}

/// A solid cylinder standing on y = 0 with `segments` points around.
pub fn cylinder(radius: f64, height: f64, segments: usize) -> TriMesh {
    let outline = Outline::round(segments).points(&Section::circle(radius));
    let ring = |y: f64| Station::Ring(outline.iter().map(|p| [p[0], y, p[1]]).collect());
    loft(&[Station::Pole([0.0, 0.0, 0.0]), ring(0.0), ring(height), Station::Pole([0.0, height, 0.0])])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mass::solid_of;
    use crate::topology::edge_report;
    use std::f64::consts::PI;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn cylinder_matches_closed_forms_within_half_a_percent() {
        let (r, h) = (0.2, 0.45);
        let m = cylinder(r, h, 64);
        assert!(edge_report(&m).is_closed());
        let s = solid_of(&m);
        let v = PI * r * r * h;
        let errors = [
            rel(s.volume, v),
            rel(s.centre_of_mass[1], h / 2.0),
            rel(s.second_moments[0][0], v * r * r / 4.0),
            rel(s.second_moments[2][2], v * r * r / 4.0),
            rel(s.second_moments[1][1], v * h * h / 12.0),
            // I_yy = m r²/2 at unit density.
            rel(s.mass_properties().inertia_yy(1.0), v * r * r / 2.0),
        ];
        eprintln!("cylinder relative errors (64 segments): {errors:?}");
        assert!(errors.iter().all(|&e| e < 0.005), "{errors:?}");
        assert!(s.centre_of_mass[0].abs() < 1e-12 && s.centre_of_mass[2].abs() < 1e-12);
        assert!(s.second_moments[0][1].abs() < 1e-12 * v);
    }

    #[test]
    fn drawn_cylinders_respect_every_range() {
        use rand::SeedableRng;
        let ranges = CylinderRanges::default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let (mut squat, mut tall) = (false, false);
        for _ in 0..2000 {
            let c = ranges.draw(&mut rng);
            let aspect = c.height / (2.0 * c.radius);
            assert!(c.radius >= ranges.radius[0] - 1e-12 && c.radius <= ranges.radius[1] + 1e-12);
            assert!(c.height >= ranges.height[0] - 1e-12 && c.height <= ranges.height[1] + 1e-12);
            assert!(aspect >= ranges.aspect[0] - 1e-9 && aspect <= ranges.aspect[1] + 1e-9);
            squat |= aspect < 0.2;
            tall |= aspect > 2.0;
        }
        assert!(squat && tall, "the aspect range is covered from discs to rods");
    }
}
