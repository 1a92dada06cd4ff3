//! Writes an evaluation as Parquet tables and a JSON summary of its means.

use std::path::Path;

use serde::Serialize;
use stage_api::dynamics::DynamicsKind;
use stage_api::{StageError, Table};

use crate::evaluation::{Evaluation, FinalRow, HorizonErrors, HorizonRow, Rollout, StepRow, StopRow};
use crate::metrics::frame_time_s;

pub use stage_api::schema::evaluation::{FINAL_STATE, PER_STEP, PER_TRAJECTORY, ROLLOUTS, STOPPING};
pub use stage_api::schema::SUMMARY;

/// Writes the five tables and `summary.json` into `dir`.
pub fn write(dir: &Path, ev: &Evaluation) -> Result<(), StageError> {
    horizon_table(&ev.horizons).write_parquet(&dir.join(PER_TRAJECTORY))?;
    final_table(&ev.finals).write_parquet(&dir.join(FINAL_STATE))?;
    step_table(&ev.steps).write_parquet(&dir.join(PER_STEP))?;
    rollout_table(&ev.rollouts).write_parquet(&dir.join(ROLLOUTS))?;
    stop_table(&ev.stops).write_parquet(&dir.join(STOPPING))?;
    let path = dir.join(SUMMARY);
    let json = serde_json::to_string_pretty(&summary(ev)).expect("summary serialises");
    std::fs::write(&path, json + "\n").map_err(|e| StageError::io(path, e))
}

fn col<T, U>(rows: &[T], f: impl Fn(&T) -> U) -> Vec<U> {
    rows.iter().map(f).collect()
}

fn horizon_table(r: &[HorizonRow]) -> Table {
    let table = Table::new()
        .i64("sim_id", col(r, |r| r.sim_id))
        .str("object_id", col(r, |r| r.object_id.clone()))
        .i64("frames", col(r, |r| r.frames as i64))
        .i64("horizon", col(r, |r| r.horizon as i64));
    HorizonErrors::NAMES.iter().enumerate().fold(table, |t, (k, name)| t.f64(name, col(r, |r| r.errors.values()[k])))
}

fn final_table(r: &[FinalRow]) -> Table {
    Table::new()
        .i64("sim_id", col(r, |r| r.sim_id))
        .str("object_id", col(r, |r| r.object_id.clone()))
        .i64("frames", col(r, |r| r.frames as i64))
        .i64("steps", col(r, |r| r.steps as i64))
        .f64("final_pos_cm", col(r, |r| r.final_pos_cm))
        .f64("final_rot_deg", col(r, |r| r.final_rot_deg))
}

fn step_table(r: &[StepRow]) -> Table {
    Table::new()
        .i64("sim_id", col(r, |r| r.sim_id))
        .i64("step", col(r, |r| r.step as i64))
        .f64("t_s", col(r, |r| frame_time_s(r.step)))
        .f64("pos_cm", col(r, |r| r.pos_cm))
        .f64("rot_deg", col(r, |r| r.rot_deg))
}

fn stop_table(r: &[StopRow]) -> Table {
    Table::new()
        .i64("sim_id", col(r, |r| r.sim_id))
        .i64("frames", col(r, |r| r.frames as i64))
        .i64("step", col(r, |r| r.step as i64))
        .f64("speed_cm_s", col(r, |r| r.speed_cm_s))
        .f64("omega_rad_s", col(r, |r| r.omega_rad_s))
}

/// One row per stored state.
fn rollout_table(rollouts: &[Rollout]) -> Table {
    let rows: Vec<(&Rollout, usize)> = rollouts.iter().flat_map(|r| (0..r.states.len()).map(move |i| (r, i))).collect();
    let state = |k: usize| col(&rows, |(r, i)| r.states[*i][k]);
    Table::new()
        .i64("sim_id", col(&rows, |(r, _)| r.sim_id))
        .str("object_id", col(&rows, |(r, _)| r.object_id.clone()))
        .str("source", col(&rows, |(r, _)| r.source.label().to_string()))
        .i64("sample", col(&rows, |(r, _)| r.sample as i64))
        .i64("frame", col(&rows, |(r, i)| (r.first_frame + i) as i64))
        .f64("t_s", col(&rows, |(r, i)| frame_time_s(r.first_frame + i)))
        .f64("x", state(3))
        .f64("z", state(4))
        .f64("yaw", state(5))
        .f64("vx", state(0))
        .f64("vz", state(1))
        .f64("omega", state(2))
        .f64("scale_x", col(&rows, |(r, _)| r.scale[0]))
        .f64("scale_y", col(&rows, |(r, _)| r.scale[1]))
        .f64("scale_z", col(&rows, |(r, _)| r.scale[2]))
}

#[derive(Debug, Serialize)]
pub struct Summary {
    pub model_kind: DynamicsKind,
    pub test_trajectories: usize,
    pub horizons: Vec<HorizonMeans>,
    pub final_state: Option<FinalMeans>,
    pub per_step: Vec<StepMeans>,
    pub stopping: Option<StopMeans>,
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
        steps: ev.finals.iter().map(|f| f.steps).max().unwrap_or(0),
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
        step: first.step,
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
        qualitative_sim_ids,
        definitions: DEFINITIONS,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluation::Source;

    fn row(sim_id: i64, horizon: usize, frames: usize, pos: f64) -> HorizonRow {
        HorizonRow {
            sim_id,
            object_id: "o".into(),
            frames,
            horizon,
            errors: HorizonErrors::from_values([pos; 7]),
        }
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
            stops: vec![StopRow { sim_id: 4, frames: 20, step: 40, speed_cm_s: 0.5, omega_rad_s: 0.01 }],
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
        let t = Table::read_parquet(&dir.path().join(ROLLOUTS)).unwrap();
        assert_eq!(t.get_f64("x").unwrap(), &[0.0, 4.0]);
        assert_eq!(t.get_f64("yaw").unwrap(), &[0.0, 6.0]);
        assert_eq!(t.get_i64("frame").unwrap(), &[0, 1]);
        assert_eq!(t.get_str("source").unwrap()[1], "sample");
        let s = Table::read_parquet(&dir.path().join(PER_STEP)).unwrap();
        assert_eq!(s.get_f64("t_s").unwrap(), &[1.0]);
        assert_eq!(Table::read_parquet(&dir.path().join(FINAL_STATE)).unwrap().rows(), 0);
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.path().join(SUMMARY)).unwrap()).unwrap();
        assert_eq!(json["horizons"][0]["multi_pos_cm"], 1.5);
        assert_eq!(json["model_kind"], "recurrent");
        assert!(json["final_state"].is_null());
        assert_eq!(json["stopping"]["speed_cm_s"], 0.5);
        assert_eq!(Table::read_parquet(&dir.path().join(STOPPING)).unwrap().get_f64("omega_rad_s").unwrap(), &[0.01]);
    }
}
