//! The physics prior of a hybrid model (`physics_prior`): the fitted physics baseline's step of
//! one frame from the current state, which the network is fed and corrects, predicting the
//! residual between the true change and the physics' change.

use serde::{Deserialize, Serialize};
use stage_baseline::physics::step;
use stage_baseline::{Body, Coefficients, Physics};

use crate::heading::Heading;
use crate::normalise::Normaliser;
use crate::State;

/// Inputs the prior adds to each step: the physics' change of the six state dimensions.
pub const PRIOR_DIMS: usize = 6;

/// The fitted coefficients, kept in the model's configuration so that a trained model carries
/// its own physics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PhysicsPrior {
    pub coefficients: Coefficients,
    /// Points along the footprint's outline.
    pub support_points: usize,
    /// Whether the network's prediction is a residual added to the physics' change
    /// (`TrainParams::prior_residual`); left out of `model.json` when true, as before it existed.
    #[serde(default = "residual_by_default", skip_serializing_if = "is_residual")]
    pub residual: bool,
}

fn residual_by_default() -> bool {
    true
}

fn is_residual(residual: &bool) -> bool {
    *residual
}

impl PhysicsPrior {
    /// The prior of a `baseline` artifact folder.
    pub fn load(dir: &std::path::Path) -> Result<PhysicsPrior, String> {
        let p = Physics::load(dir)?;
        Ok(PhysicsPrior { coefficients: p.fitted.coefficients, support_points: p.fitted.support_points, residual: true })
    }

    /// The body of an object's cloud at its scale, in its own frame (as the model is given it).
    pub fn body(&self, cloud: &[[f32; 3]]) -> Body {
        Body::from_stored_cloud(cloud, self.support_points)
    }

    /// The physics' state one frame after `s` (SI, in the frame of `heading`): the step is taken
    /// in the world, where the body's yaw places its footprint.
    pub fn next(&self, body: &Body, heading: &Heading, s: &State) -> State {
        heading.to_canonical(&step(body, &self.coefficients, &heading.to_world(s)))
    }

    /// The physics' change of one frame from the normalised state `s`, normalised: what a hybrid
    /// is fed and adds to its prediction, in training and at inference alike.
    pub fn normalised_change(&self, body: &Body, heading: &Heading, norm: &Normaliser, s: &State) -> State {
        let next = norm.to_normalised(&self.next(body, heading, &norm.to_si(s)));
        std::array::from_fn(|d| next[d] - s[d])
    }

    /// What the network's predicted change is added to: the physics' change for a residual
    /// hybrid, nothing when the physics is only an input.
    pub fn base(&self, change: State) -> Option<State> {
        self.residual.then_some(change)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn prior() -> PhysicsPrior {
        PhysicsPrior { coefficients: Coefficients::default(), support_points: 8, residual: true }
    }

    fn cube() -> Vec<[f32; 3]> {
        let mut c = Vec::new();
        for i in 0..6 {
            for j in 0..6 {
                for y in [-0.3f32, 0.3] {
                    c.push([-0.3 + 0.12 * i as f32, y, -0.3 + 0.12 * j as f32]);
                }
            }
        }
        c
    }

    /// A right triangle with legs of 0.8 and 0.4 m about its centroid, two layers high: a
    /// footprint without a mirror symmetry, so that a mirrored frame is not the same physics.
    fn wedge() -> Vec<[f32; 3]> {
        let mut c = Vec::new();
        for i in 0..=8 {
            for j in 0..=(8 - i) {
                for y in [-0.2f32, 0.2] {
                    c.push([0.1 * i as f32 - 0.8 / 3.0, y, 0.05 * j as f32 - 0.4 / 3.0]);
                }
            }
        }
        c
    }

    fn largest_difference(a: &State, b: &State) -> f64 {
        (0..6).map(|d| (a[d] - b[d]).abs()).fold(0.0, f64::max)
    }

    #[test]
    fn the_step_is_the_same_in_every_heading_frame() {
        let (p, body) = (prior(), prior().body(&wedge()));
        let world: State = [1.2, -0.7, 1.5, 0.3, -0.2, 0.4];
        let plain = p.next(&body, &Heading::default(), &world);
        assert!(plain[0].hypot(plain[1]) < world[0].hypot(world[1]), "friction slows the slide");
        for initial in [[0.0, 1.0, 2.0, 0.0, 0.0, 0.0], [-1.0, 0.2, -1.0, 0.0, 0.0, 0.0]] {
            let h = Heading::of(&initial);
            let turned = h.to_world(&p.next(&body, &h, &h.to_canonical(&world)));
            assert!(largest_difference(&turned, &plain) < 1e-9, "{turned:?} against {plain:?}");
        }
    }

    #[test]
    fn a_turned_frame_is_the_same_physics_and_a_mirrored_one_is_not() {
        // The heading's turn follows the physics' yaw convention: stepping the turned state as if
        // it were the world gives the turned world step. The mirror does not hold for a footprint
        // without a mirror symmetry, which is why the prior steps in the world.
        let (p, body) = (prior(), prior().body(&wedge()));
        let world: State = [1.2, -0.7, 1.5, 0.3, -0.2, 0.4];
        let truth = step(&body, &p.coefficients, &world);
        let turn = Heading::of(&[0.3, 1.0, 2.0, 0.0, 0.0, 0.0]);
        let turned = turn.to_world(&step(&body, &p.coefficients, &turn.to_canonical(&world)));
        assert!(largest_difference(&turned, &truth) < 1e-9, "turned {turned:?} against {truth:?}");
        let mirror = Heading::of(&[0.3, 1.0, -2.0, 0.0, 0.0, 0.0]);
        let mirrored = mirror.to_world(&step(&body, &p.coefficients, &mirror.to_canonical(&world)));
        assert!(largest_difference(&mirrored, &truth) > 1e-4, "mirrored {mirrored:?} against {truth:?}");
        let prior_step = mirror.to_world(&p.next(&body, &mirror, &mirror.to_canonical(&world)));
        assert!(largest_difference(&prior_step, &truth) < 1e-9, "prior {prior_step:?} against {truth:?}");
    }

    #[test]
    fn a_body_at_rest_stays_there() {
        let (p, body) = (prior(), prior().body(&cube()));
        let rest: State = [0.0, 0.0, 0.0, 1.0, 2.0, 0.5];
        assert_eq!(p.next(&body, &Heading::default(), &rest), rest);
    }
}
