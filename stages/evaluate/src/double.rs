//! A stand-in model for tests: it knows the true trajectories and answers with them shifted by a
//! fixed pose offset, so every error it causes can be computed by hand.

use std::cell::Cell;

use stage_api::dynamics::{Cloud, Dynamics, DynamicsError, DynamicsKind, TeacherForced};

use crate::metrics::speed;
use crate::state::{padded, State, OMEGA, X, YAW, Z};

pub struct OffsetModel {
    pub kind: DynamicsKind,
    /// The true trajectories; a trajectory is recognised by its initial state.
    pub truths: Vec<Vec<State>>,
    /// Added to x (m), z (m) and yaw (rad) of every predicted state after the initial one.
    pub offset: [f64; 3],
    /// Largest batch seen, to check that batching is respected.
    pub largest_batch: Cell<usize>,
}

impl OffsetModel {
    pub fn new(kind: DynamicsKind, truths: Vec<Vec<State>>, offset: [f64; 3]) -> Self {
        OffsetModel { kind, truths, offset, largest_batch: Cell::new(0) }
    }

    fn truth(&self, initial: &State) -> Result<&Vec<State>, DynamicsError> {
        self.truths.iter().find(|t| t[0] == *initial).ok_or_else(|| DynamicsError("unknown initial state".into()))
    }

    /// The true trajectory from `initial` on: a rollout may start at any frame of a trajectory.
    fn truth_from(&self, initial: &State) -> Result<&[State], DynamicsError> {
        self.truths
            .iter()
            .find_map(|t| t.iter().position(|s| s == initial).map(|k| &t[k..]))
            .ok_or_else(|| DynamicsError("unknown initial state".into()))
    }

    fn shifted(&self, s: &State, extra_x: f64) -> State {
        let mut s = *s;
        s[X] += self.offset[0] + extra_x;
        s[Z] += self.offset[1];
        s[YAW] += self.offset[2];
        s
    }

    fn rollout(&self, initial: &State, steps: usize, extra_x: f64) -> Result<Vec<State>, DynamicsError> {
        let truth = padded(self.truth_from(initial)?, steps + 1);
        Ok(truth.iter().enumerate().map(|(i, s)| if i == 0 { *s } else { self.shifted(s, extra_x) }).collect())
    }

    fn saw(&self, n: usize) {
        self.largest_batch.set(self.largest_batch.get().max(n));
    }
}

impl Dynamics for OffsetModel {
    fn kind(&self) -> DynamicsKind {
        self.kind
    }

    fn prepare_cloud(&self, canonical: &[[f32; 3]], scale: [f64; 3]) -> Cloud {
        canonical.iter().map(|p| [p[0] * scale[0] as f32, p[1] * scale[1] as f32, p[2] * scale[2] as f32]).collect()
    }

    fn rollout_mean(&self, clouds: &[Cloud], initial: &[State], steps: usize) -> Result<Vec<Vec<State>>, DynamicsError> {
        assert_eq!(clouds.len(), initial.len());
        self.saw(initial.len());
        initial.iter().map(|s| self.rollout(s, steps, 0.0)).collect()
    }

    /// Sample k lies a further (k + 1) cm along x.
    fn rollout_sample(
        &self,
        clouds: &[Cloud],
        initial: &[State],
        steps: usize,
        samples: usize,
        _seed: u64,
    ) -> Result<Vec<Vec<Vec<State>>>, DynamicsError> {
        assert_eq!(clouds.len(), initial.len());
        initial.iter().map(|s| (0..samples).map(|k| self.rollout(s, steps, 0.01 * (k + 1) as f64)).collect()).collect()
    }

    /// Means: the next true state, shifted. Log-likelihood: minus every increase of speed or spin,
    /// which a freely sliding object never shows and a perturbed one does.
    fn teacher_forced(&self, clouds: &[Cloud], trajectories: &[Vec<State>]) -> Result<TeacherForced, DynamicsError> {
        assert_eq!(clouds.len(), trajectories.len());
        self.saw(trajectories.len());
        let means = trajectories.iter().map(|t| t[1..].iter().map(|s| self.shifted(s, 0.0)).collect()).collect();
        let log_likelihood = trajectories
            .iter()
            .map(|t| -t.windows(2).map(|w| (speed(&w[1]) - speed(&w[0])).max(0.0) + (w[1][OMEGA] - w[0][OMEGA]).max(0.0)).sum::<f64>())
            .collect();
        Ok(TeacherForced { means, log_likelihood })
    }

    fn predict_final(&self, clouds: &[Cloud], initial: &[State]) -> Result<Vec<[f64; 3]>, DynamicsError> {
        assert_eq!(clouds.len(), initial.len());
        initial
            .iter()
            .map(|s| {
                let rest = self.shifted(self.truth(s)?.last().expect("non-empty"), 0.0);
                Ok([rest[X], rest[Z], rest[YAW]])
            })
            .collect()
    }
}
