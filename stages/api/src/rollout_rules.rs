//! How a step model's rollout turns its predictions into states: the pose summed from the
//! predicted changes or integrated from the predicted velocities, and the rest rule that stops a
//! rollout once its predicted motion is below what friction stops within a frame.

use std::fmt;

use serde::de::{self, Deserializer, Visitor};
use serde::{Deserialize, Serialize, Serializer};

/// Where a rollout's pose comes from. Written `false` (summed, the report), `true` (position and
/// yaw integrated) or `position` (position integrated, yaw summed).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PoseIntegration {
    /// Position and yaw summed from the predicted pose changes (the report).
    #[default]
    Summed,
    /// Position and yaw integrated from the predicted velocities (trapezoid over the frame).
    Pose,
    /// Position integrated from the predicted velocities; yaw summed from the predicted changes.
    /// The yaw change the network predicts beats the integral of its yaw rate, whose errors
    /// accumulate twice.
    Position,
}

impl PoseIntegration {
    /// Whether any part of the pose needs the interval between frames.
    pub fn integrates(self) -> bool {
        self != PoseIntegration::Summed
    }
    /// The (pose, velocity) dimension pairs integrated: x from vx, z from vz, yaw from ω.
    pub fn pairs(self) -> &'static [(usize, usize)] {
        match self {
            PoseIntegration::Summed => &[],
            PoseIntegration::Pose => &[(3, 0), (4, 1), (5, 2)],
            PoseIntegration::Position => &[(3, 0), (4, 1)],
        }
    }
}

impl Serialize for PoseIntegration {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            PoseIntegration::Summed => s.serialize_bool(false),
            PoseIntegration::Pose => s.serialize_bool(true),
            PoseIntegration::Position => s.serialize_str("position"),
        }
    }
}

impl<'de> Deserialize<'de> for PoseIntegration {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = PoseIntegration;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("false (summed), true (position and yaw integrated) or `position`")
            }
            fn visit_bool<E: de::Error>(self, v: bool) -> Result<Self::Value, E> {
                Ok(if v { PoseIntegration::Pose } else { PoseIntegration::Summed })
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
                match v {
                    "position" => Ok(PoseIntegration::Position),
                    "pose" => Ok(PoseIntegration::Pose),
                    "summed" => Ok(PoseIntegration::Summed),
                    _ => Err(E::invalid_value(de::Unexpected::Str(v), &self)),
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// A rollout comes to rest, velocities zero and pose held, at the first predicted state whose
/// speed is below `speed` (m/s) and yaw rate below `omega` (rad/s) in magnitude. Sliding on
/// Coulomb friction loses μ·g per second (0.07 · 9.81 · 1/6 s = 11 cm/s per frame at the
/// datasets' friction), so an object predicted slower than a few cm/s stops within the next
/// frame anyway; the rule keeps the model's slow creep from adding up over the steps after.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RestRule {
    pub speed: f64,
    pub omega: f64,
}

impl RestRule {
    /// Whether an SI state `[vx, vz, ω, …]` counts as at rest. Thresholds of 0 never stop.
    pub fn at_rest(&self, si: &[f64; 6]) -> bool {
        si[0].hypot(si[1]) < self.speed && si[2].abs() < self.omega
    }
    /// The thresholds are finite and not negative.
    pub fn is_valid(&self) -> bool {
        self.speed.is_finite() && self.omega.is_finite() && self.speed >= 0.0 && self.omega >= 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pose_integration_reads_the_old_booleans_and_the_new_name() {
        let read = |s: &str| serde_json::from_str::<PoseIntegration>(s).unwrap();
        assert_eq!(read("false"), PoseIntegration::Summed);
        assert_eq!(read("true"), PoseIntegration::Pose);
        assert_eq!(read("\"position\""), PoseIntegration::Position);
        assert!(serde_json::from_str::<PoseIntegration>("\"yaw\"").is_err());
        for p in [PoseIntegration::Summed, PoseIntegration::Pose, PoseIntegration::Position] {
            assert_eq!(read(&serde_json::to_string(&p).unwrap()), p);
        }
    }

    #[test]
    fn the_rest_rule_needs_both_speed_and_yaw_rate_below_their_thresholds() {
        let r = RestRule { speed: 0.05, omega: 0.2 };
        assert!(r.at_rest(&[0.03, 0.03, -0.1, 1.0, 2.0, 3.0]));
        assert!(!r.at_rest(&[0.04, 0.04, 0.0, 0.0, 0.0, 0.0]), "speed 5.7 cm/s is above 5");
        assert!(!r.at_rest(&[0.0, 0.0, 0.25, 0.0, 0.0, 0.0]));
        let off = RestRule { speed: 0.0, omega: 0.0 };
        assert!(!off.at_rest(&[0.0; 6]), "zero thresholds never stop a rollout");
    }
}
