//! Writes an evaluation as Parquet tables and a JSON summary of its means.

use std::path::Path;

use serde::Serialize;
use stage_api::dynamics::DynamicsKind;
use stage_api::schema::evaluation::{FinalState, HorizonErrorRow, PerStep, PerTrajectory, RolloutRow, Rollouts, StepErrorRow, Stopping};
use stage_api::StageError;

use crate::evaluation::{Evaluation, HorizonErrors, HorizonRow, Rollout, StepRow};
use crate::first_step::{self, FirstStepMeans};
use crate::metrics::frame_time_s;

pub use stage_api::schema::evaluation::{FINAL_STATE, PER_STEP, PER_TRAJECTORY, ROLLOUTS, STOPPING};
pub use stage_api::schema::SUMMARY;

/// Writes the five tables and `summary.json` into `dir`.
pub fn write(dir: &Path, ev: &Evaluation) -> Result<(), StageError> {
    horizon_table(&ev.horizons).write(dir)?;
    ev.finals.iter().cloned().collect::<FinalState>().write(dir)?;
    step_table(&ev.steps).write(dir)?;
    rollout_table(&ev.rollouts).write(dir)?;
    ev.stops.iter().cloned().collect::<Stopping>().write(dir)?;
    let path = dir.join(SUMMARY);
    let json = serde_json::to_string_pretty(&summary(ev)).expect("summary serialises");
    std::fs::write(&path, json + "\n").map_err(|e| StageError::io(path, e))
}

fn horizon_table(rows: &[HorizonRow]) -> PerTrajectory {
    let mut t = PerTrajectory::default();
    for r in rows {
        let e = &r.errors;
        t.push(HorizonErrorRow {
            sim_id: r.sim_id,
            object_id: r.object_id.clone(),
            frames: r.frames as i64,
            horizon: r.horizon as i64,
            single_pos_cm: e.single_pos_cm,
            single_coord_pos_cm: e.single_coord_pos_cm,
            single_rot_deg: e.single_rot_deg,
            multi_pos_cm: e.multi_pos_cm,
            multi_rot_deg: e.multi_rot_deg,
            multi_avg_pos_cm: e.multi_avg_pos_cm,
            multi_avg_rot_deg: e.multi_avg_rot_deg,
        });
    }
    t
}

fn step_table(rows: &[StepRow]) -> PerStep {
    let mut t = PerStep::default();
    for r in rows {
        t.push(StepErrorRow { sim_id: r.sim_id, step: r.step as i64, t_s: frame_time_s(r.step), pos_cm: r.pos_cm, rot_deg: r.rot_deg });
    }
    t
}

/// One row per stored state.
fn rollout_table(rollouts: &[Rollout]) -> Rollouts {
    let mut t = Rollouts::default();
    for r in rollouts {
        for (i, s) in r.states.iter().enumerate() {
            let frame = r.first_frame + i;
            let [vx, vz, omega, x, z, yaw] = *s;
            t.push(RolloutRow {
                sim_id: r.sim_id,
                object_id: r.object_id.clone(),
                source: r.source.label().to_string(),
                sample: r.sample as i64,
                frame: frame as i64,
                t_s: frame_time_s(frame),
                x,
                z,
                yaw,
                vx,
                vz,
                omega,
                scale_x: r.scale[0],
                scale_y: r.scale[1],
                scale_z: r.scale[2],
            });
        }
    }
    t
}

#[derive(Debug, Serialize)]
pub struct Summary {
    pub model_kind: DynamicsKind,
    pub test_trajectories: usize,
    pub horizons: Vec<HorizonMeans>,
    pub final_state: Option<FinalMeans>,
    pub per_step: Vec<StepMeans>,
    pub stopping: Option<StopMeans>,
    /// Step models: one step from the fresh and from the carried state, per start frame.
    pub first_step: Vec<FirstStepMeans>,
    pub qualitative_sim_ids: Vec<i64>,
    pub definitions: Definitions,
}

#[derive(Debug, Serialize, PartialEq)]
pub struct HorizonMeans {
    pub horizon: usize,
    pub trajectories: usize,
    /// Trajectories with fewer than `horizon + 1` frames, compared with their rest state beyond.
    pub padded: usize,
    #[serde(flatten)]
    pub errors: HorizonErrors,
}

#[derive(Debug, Serialize)]
pub struct FinalMeans {
    pub trajectories: usize,
    pub steps: usize,
    pub final_pos_cm: f64,
    pub final_rot_deg: f64,
}

#[derive(Debug, Serialize)]
pub struct StopMeans {
    pub trajectories: usize,
    pub step: usize,
    pub speed_cm_s: f64,
    pub omega_rad_s: f64,
}

#[derive(Debug, Serialize)]
pub struct StepMeans {
    pub step: usize,
    pub t_s: f64,
    pub pos_cm: f64,
    pub rot_deg: f64,
}

#[derive(Debug, Serialize)]
pub struct Definitions {
    pub single: &'static str,
    pub single_coord: &'static str,
    pub multi: &'static str,
    pub multi_avg: &'static str,
    pub final_state: &'static str,
    pub per_step: &'static str,
    pub stopping: &'static str,
    pub first_step: &'static str,
}

const DEFINITIONS: Definitions = Definitions {
    single: "true state fed at every step; mean over the horizon's transitions of the error of the \
        expected next state; position Euclidean in x-z (cm), yaw absolute (deg)",
    single_coord: "as single, but the position error is the mean absolute error per coordinate, as the \
        original code computed it (cm)",
    multi: "only frame 0 given; mean trajectory rolled out; error of the state at the horizon (the \
        report's definition); truth padded with the rest state",
    multi_avg: "as multi, but averaged over all states 0..=horizon including the initial one (the original \
        code's number)",
    final_state: "step models rolled out for `steps` steps (by then the simulation has come to rest); no-RNN \
        predicts the rest pose; compared with the simulator's last (rest) frame",
    per_step: "error of the mean rollout at every step against the truth padded with the rest state",
    stopping: "predicted speed (cm/s) and |yaw rate| (rad/s) at rollout step `step` of the mean rollout, \
        over the simulations at rest by frame `rest_by` (the truth is then still)",
    first_step: "one step from true frame `frame`: `fresh_*` predicted from the model's fresh state (a \
        recurrent model's zero state, as a rollout starts), `carried_*` with the state carried from frame 0 \
        (teacher forced); position error of the next state (cm), and predicted over true distance moved and \
        angle turned, summed over the trajectories that move on from that frame",
};

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 {
        f64::NAN
    } else {
        s / n as f64
    }
}

pub fn horizon_means(rows: &[HorizonRow]) -> Vec<HorizonMeans> {
    let mut horizons: Vec<usize> = rows.iter().map(|r| r.horizon).collect();
    horizons.sort_unstable();
    horizons.dedup();
    horizons
        .into_iter()
        .map(|h| {
            let of: Vec<&HorizonRow> = rows.iter().filter(|r| r.horizon == h).collect();
            HorizonMeans {
                horizon: h,
                trajectories: of.len(),
                padded: of.iter().filter(|r| r.frames < h + 1).count(),
                errors: HorizonErrors::from_values(std::array::from_fn(|k| mean(of.iter().map(|r| r.errors.values()[k])))),
            }
        })
        .collect()
}

fn summary(ev: &Evaluation) -> Summary {
    let final_state = (!ev.finals.is_empty()).then(|| FinalMeans {
        trajectories: ev.finals.len(),
        steps: ev.finals.iter().map(|f| f.steps as usize).max().unwrap_or(0),
        final_pos_cm: mean(ev.finals.iter().map(|f| f.final_pos_cm)),
        final_rot_deg: mean(ev.finals.iter().map(|f| f.final_rot_deg)),
    });
    let last_step = ev.steps.iter().map(|s| s.step).max();
    let per_step = last_step
        .map(|last| {
            (0..=last)
                .map(|step| StepMeans {
                    step,
                    t_s: frame_time_s(step),
                    pos_cm: mean(ev.steps.iter().filter(|s| s.step == step).map(|s| s.pos_cm)),
                    rot_deg: mean(ev.steps.iter().filter(|s| s.step == step).map(|s| s.rot_deg)),
                })
                .collect()
        })
        .unwrap_or_default();
    let stopping = ev.stops.first().map(|first| StopMeans {
        trajectories: ev.stops.len(),
        step: first.step as usize,
        speed_cm_s: mean(ev.stops.iter().map(|r| r.speed_cm_s)),
        omega_rad_s: mean(ev.stops.iter().map(|r| r.omega_rad_s)),
    });
    let mut qualitative_sim_ids: Vec<i64> = ev.rollouts.iter().map(|r| r.sim_id).collect();
    qualitative_sim_ids.dedup();
    Summary {
        model_kind: ev.kind,
        test_trajectories: ev.trajectories,
        horizons: horizon_means(&ev.horizons),
        final_state,
        per_step,
        stopping,
        first_step: first_step::means(&ev.first_steps),
        qualitative_sim_ids,
        definitions: DEFINITIONS,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluation::Source;
    use stage_api::schema::evaluation::StoppingRow;

    fn row(sim_id: i64, horizon: usize, frames: usize, pos: f64) -> HorizonRow {
        HorizonRow { sim_id, object_id: "o".into(), frames, horizon, errors: HorizonErrors::from_values([pos; 7]) }
    }

    #[test]
    fn means_per_horizon_count_padded_trajectories() {
        let m = horizon_means(&[row(1, 25, 20, 1.0), row(1, 15, 20, 2.0), row(2, 25, 30, 3.0), row(2, 15, 30, 6.0)]);
        assert_eq!(m.len(), 2);
        assert_eq!((m[0].horizon, m[0].padded, m[0].errors.multi_pos_cm), (15, 0, 4.0));
        assert_eq!((m[1].horizon, m[1].padded, m[1].errors.multi_pos_cm), (25, 1, 2.0));
    }

    #[test]
    fn written_tables_read_back() {
        let dir = tempfile::tempdir().unwrap();
        let ev = Evaluation {
            kind: DynamicsKind::Recurrent,
            trajectories: 1,
            horizons: vec![row(4, 15, 20, 1.5)],
            finals: vec![],
            steps: vec![StepRow { sim_id: 4, step: 6, pos_cm: 2.0, rot_deg: 3.0 }],
            stops: vec![StoppingRow { sim_id: 4, frames: 20, step: 40, speed_cm_s: 0.5, omega_rad_s: 0.01 }],
            first_steps: vec![],
            rollouts: vec![Rollout {
                sim_id: 4,
                object_id: "o".into(),
                scale: [1.0, 2.0, 3.0],
                source: Source::Sample,
                sample: 1,
                first_frame: 0,
                states: vec![[0.0; 6], [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]],
            }],
        };
        write(dir.path(), &ev).unwrap();
        let t = Rollouts::read(dir.path()).unwrap();
        assert_eq!(t.x, [0.0, 4.0]);
        assert_eq!(t.yaw, [0.0, 6.0]);
        assert_eq!(t.frame, [0, 1]);
        assert_eq!(t.source[1], "sample");
        assert_eq!(PerStep::read(dir.path()).unwrap().t_s, [1.0]);
        assert_eq!(FinalState::read(dir.path()).unwrap().rows(), 0);
        // The summary's keys are the per-trajectory table's error columns.
        let keys: Vec<&str> = PerTrajectory::ERRORS.to_vec();
        let mut summary_keys: Vec<String> =
            serde_json::to_value(ev.horizons[0].errors).unwrap().as_object().unwrap().keys().cloned().collect();
        summary_keys.sort();
        let mut sorted = keys.clone();
        sorted.sort();
        assert_eq!(summary_keys, sorted, "HorizonErrors' fields are the columns {keys:?}");
        let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join(SUMMARY)).unwrap()).unwrap();
        assert_eq!(json["horizons"][0]["multi_pos_cm"], 1.5);
        assert_eq!(json["model_kind"], "recurrent");
        assert!(json["final_state"].is_null());
        assert_eq!(json["stopping"]["speed_cm_s"], 0.5);
        assert_eq!(Stopping::read(dir.path()).unwrap().omega_rad_s, [0.01]);
    }
}
