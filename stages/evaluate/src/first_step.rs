//! Where a rollout's first step goes wrong: one step predicted from the model's fresh state (the
//! zero state of a recurrent model, as every training window and every rollout starts) at several
//! frames of each test trajectory, beside the same step predicted with the state the model built
//! over the frames before it (teacher forced from frame 0). A model whose error is in its fresh
//! state is wrong at every frame it starts from, and right once it has seen one input.

use serde::Serialize;
use stage_api::dynamics::{Cloud, Dynamics, DynamicsError};

use crate::dataset::Trajectory;
use crate::metrics::state_errors;
use crate::state::State;

/// The frames one step is predicted from.
pub const FRAMES: [usize; 4] = [0, 1, 2, 4];

/// One trajectory's step from `frame`: the true and predicted changes, from the fresh state and
/// from the carried one.
#[derive(Debug, Clone, PartialEq)]
pub struct FirstStepRow {
    pub sim_id: i64,
    pub frame: usize,
    pub truth: Change,
    pub fresh: Change,
    pub carried: Change,
    /// Position error of the predicted next state (cm), fresh and carried.
    pub fresh_pos_cm: f64,
    pub carried_pos_cm: f64,
}

/// The magnitude of a step's change of position (m) and of yaw (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Change {
    pub motion_m: f64,
    pub turn_rad: f64,
}

impl Change {
    fn between(a: &State, b: &State) -> Self {
        Change { motion_m: (b[3] - a[3]).hypot(b[4] - a[4]), turn_rad: (b[5] - a[5]).abs() }
    }
}

/// Means over the test trajectories that move on from `frame` (a real step, not padding).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FirstStepMeans {
    pub frame: usize,
    pub trajectories: usize,
    /// Position error of the next state predicted from the fresh state (cm).
    pub fresh_pos_cm: f64,
    /// Σ predicted |Δ position| over Σ true |Δ position| from the fresh state (1 = the right
    /// distance), and the same for |Δ yaw|.
    pub fresh_motion_ratio: f64,
    pub fresh_turn_ratio: f64,
    /// The same for the step predicted with the state carried from frame 0.
    pub carried_pos_cm: f64,
    pub carried_motion_ratio: f64,
    pub carried_turn_ratio: f64,
}

/// The rows of one batch. `forced[i][k]` is trajectory i's teacher-forced prediction of state
/// k + 1 from frames 0..=k (the model's `teacher_forced` means).
pub fn rows(
    model: &dyn Dynamics,
    clouds: &[Cloud],
    chunk: &[Trajectory],
    forced: &[Vec<State>],
) -> Result<Vec<FirstStepRow>, DynamicsError> {
    let mut out = Vec::new();
    for frame in FRAMES {
        // Trajectories with a recorded frame after `frame`.
        let moving: Vec<usize> = (0..chunk.len()).filter(|&i| chunk[i].states.len() > frame + 1 && forced[i].len() > frame).collect();
        if moving.is_empty() {
            continue;
        }
        let cl: Vec<Cloud> = moving.iter().map(|&i| clouds[i].clone()).collect();
        let from: Vec<State> = moving.iter().map(|&i| chunk[i].states[frame]).collect();
        let fresh = model.rollout_mean(&cl, &from, 1)?;
        for (k, &i) in moving.iter().enumerate() {
            let (now, next) = (&chunk[i].states[frame], &chunk[i].states[frame + 1]);
            let predicted = fresh[k].get(1).ok_or_else(|| DynamicsError("a one-step rollout returned no step".into()))?;
            let carried = &forced[i][frame];
            out.push(FirstStepRow {
                sim_id: chunk[i].sim_id,
                frame,
                truth: Change::between(now, next),
                fresh: Change::between(now, predicted),
                carried: Change::between(now, carried),
                fresh_pos_cm: state_errors(predicted, next).0,
                carried_pos_cm: state_errors(carried, next).0,
            });
        }
    }
    Ok(out)
}

/// Per frame, the means over `rows`.
pub fn means(rows: &[FirstStepRow]) -> Vec<FirstStepMeans> {
    let ratio = |num: f64, den: f64| if den > 0.0 { num / den } else { f64::NAN };
    FRAMES
        .iter()
        .filter_map(|&frame| {
            let of: Vec<&FirstStepRow> = rows.iter().filter(|r| r.frame == frame).collect();
            if of.is_empty() {
                return None;
            }
            let n = of.len() as f64;
            let sum = |f: &dyn Fn(&FirstStepRow) -> f64| of.iter().map(|r| f(r)).sum::<f64>();
            let (motion, turn) = (sum(&|r| r.truth.motion_m), sum(&|r| r.truth.turn_rad));
            Some(FirstStepMeans {
                frame,
                trajectories: of.len(),
                fresh_pos_cm: sum(&|r| r.fresh_pos_cm) / n,
                fresh_motion_ratio: ratio(sum(&|r| r.fresh.motion_m), motion),
                fresh_turn_ratio: ratio(sum(&|r| r.fresh.turn_rad), turn),
                carried_pos_cm: sum(&|r| r.carried_pos_cm) / n,
                carried_motion_ratio: ratio(sum(&|r| r.carried.motion_m), motion),
                carried_turn_ratio: ratio(sum(&|r| r.carried.turn_rad), turn),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(frame: usize, truth: f64, fresh: f64, carried: f64) -> FirstStepRow {
        let c = |m: f64| Change { motion_m: m, turn_rad: m / 2.0 };
        FirstStepRow {
            sim_id: 0,
            frame,
            truth: c(truth),
            fresh: c(fresh),
            carried: c(carried),
            fresh_pos_cm: 100.0 * (truth - fresh).abs(),
            carried_pos_cm: 100.0 * (truth - carried).abs(),
        }
    }

    #[test]
    fn ratios_are_of_sums_per_frame() {
        let m = means(&[row(0, 0.2, 0.1, 0.2), row(0, 0.4, 0.1, 0.4), row(1, 0.3, 0.3, 0.3)]);
        assert_eq!(m.len(), 2);
        assert_eq!((m[0].frame, m[0].trajectories), (0, 2));
        assert!((m[0].fresh_motion_ratio - 0.2 / 0.6).abs() < 1e-12);
        assert!((m[0].fresh_turn_ratio - 0.2 / 0.6).abs() < 1e-12);
        assert!((m[0].carried_motion_ratio - 1.0).abs() < 1e-12);
        assert!((m[0].fresh_pos_cm - 20.0).abs() < 1e-9);
        assert_eq!(m[1].fresh_motion_ratio, 1.0);
    }
}
