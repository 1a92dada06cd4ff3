//! Runs a model over test trajectories from frame 0 and measures its errors: single-step
//! (teacher-forced), multi-step (mean rollout) at each horizon, the final rest state, the error at
//! every step of a long rollout, and the rollouts kept for figures.

use serde::Serialize;
use stage_api::dynamics::{Cloud, Dynamics, DynamicsError, DynamicsKind};
use stage_api::schema::evaluation::{FinalStateRow, StoppingRow};

use crate::dataset::{Trajectory, TrajectorySet};
use crate::first_step::{self, FirstStepRow};
use crate::metrics::{average_errors, final_errors, rest_errors, single_errors, state_errors};
use crate::params::EvaluateParams;
use crate::state::{at_rest, padded, State};

/// The errors measured at a horizon: of one trajectory, or their means over trajectories. Their
/// names are the per-trajectory table's error columns (`PerTrajectory::ERRORS`), which the
/// summary's keys follow.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HorizonErrors {
    /// Teacher-forced, mean over the `horizon` transitions, Euclidean, cm.
    pub single_pos_cm: f64,
    /// Same, as the original code measured it: mean absolute error per coordinate, cm.
    pub single_coord_pos_cm: f64,
    pub single_rot_deg: f64,
    /// Mean rollout, error of the state at `horizon` (the report's definition).
    pub multi_pos_cm: f64,
    pub multi_rot_deg: f64,
    /// Mean rollout, error averaged over states 0..=horizon (the original code's number).
    pub multi_avg_pos_cm: f64,
    pub multi_avg_rot_deg: f64,
}

impl HorizonErrors {
    /// The errors in the order of their columns in the per-trajectory table.
    pub fn values(&self) -> [f64; 7] {
        [
            self.single_pos_cm,
            self.single_coord_pos_cm,
            self.single_rot_deg,
            self.multi_pos_cm,
            self.multi_rot_deg,
            self.multi_avg_pos_cm,
            self.multi_avg_rot_deg,
        ]
    }

    pub fn from_values(v: [f64; 7]) -> Self {
        let [single_pos_cm, single_coord_pos_cm, single_rot_deg, multi_pos_cm, multi_rot_deg, multi_avg_pos_cm, multi_avg_rot_deg] = v;
        HorizonErrors {
            single_pos_cm,
            single_coord_pos_cm,
            single_rot_deg,
            multi_pos_cm,
            multi_rot_deg,
            multi_avg_pos_cm,
            multi_avg_rot_deg,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct HorizonRow {
    pub sim_id: i64,
    pub object_id: String,
    pub frames: usize,
    pub horizon: usize,
    pub errors: HorizonErrors,
}

/// Error at one step of the long mean rollout.
#[derive(Debug, Clone, PartialEq)]
pub struct StepRow {
    pub sim_id: i64,
    pub step: usize,
    pub pos_cm: f64,
    pub rot_deg: f64,
}

/// Where a stored trajectory comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    Truth,
    Mean,
    Sample,
    /// The rest pose predicted directly by the no-RNN baseline.
    Final,
}

impl Source {
    pub fn label(self) -> &'static str {
        match self {
            Source::Truth => "truth",
            Source::Mean => "mean",
            Source::Sample => "sample",
            Source::Final => "final",
        }
    }
}

/// One stored trajectory for figures.
#[derive(Debug, Clone, PartialEq)]
pub struct Rollout {
    pub sim_id: i64,
    pub object_id: String,
    pub scale: [f64; 3],
    pub source: Source,
    pub sample: usize,
    /// Frame index of the first state (non-zero only for `Final`).
    pub first_frame: usize,
    pub states: Vec<State>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    pub kind: DynamicsKind,
    pub trajectories: usize,
    pub horizons: Vec<HorizonRow>,
    /// The final-state errors (a row of the final-state table per trajectory).
    pub finals: Vec<FinalStateRow>,
    pub steps: Vec<StepRow>,
    /// Whether the model stops: its predicted motion late in the rollout of each simulation at
    /// rest early.
    pub stops: Vec<StoppingRow>,
    /// One step from the model's fresh state and from its carried state, at a few frames.
    pub first_steps: Vec<FirstStepRow>,
    pub rollouts: Vec<Rollout>,
}

/// Rollout steps of the final-state evaluation: enough for the longest trajectory to have come to
/// rest, capped.
pub fn final_steps(trajs: &[Trajectory], cap: usize) -> usize {
    let longest = trajs.iter().map(Trajectory::frames).max().unwrap_or(1);
    longest.saturating_sub(1).clamp(1, cap)
}

/// Evaluates `model` on `data.trajectories` (already the chosen test trajectories). `progress` is
/// told how many trajectories each finished batch held.
pub fn evaluate(
    model: &dyn Dynamics,
    data: &TrajectorySet,
    p: &EvaluateParams,
    seed: u64,
    progress: &dyn Fn(usize),
) -> Result<Evaluation, DynamicsError> {
    let trajs = &data.trajectories;
    let kind = model.kind();
    let fsteps = final_steps(trajs, p.final_max_steps);
    let mut ev = Evaluation {
        kind,
        trajectories: trajs.len(),
        horizons: vec![],
        finals: vec![],
        steps: vec![],
        stops: vec![],
        first_steps: vec![],
        rollouts: vec![],
    };
    for chunk in trajs.chunks(p.batch) {
        let clouds = clouds_of(model, data, chunk);
        if kind.steps() {
            step_errors(model, &clouds, chunk, p, fsteps, &mut ev)?;
        } else if p.final_state {
            direct_final_errors(model, &clouds, chunk, &mut ev)?;
        }
        progress(chunk.len());
    }
    let shown = &trajs[..p.qualitative.min(trajs.len())];
    if !shown.is_empty() {
        let clouds = clouds_of(model, data, shown);
        ev.rollouts = qualitative(model, &clouds, shown, p, seed)?;
    }
    Ok(ev)
}

fn clouds_of(model: &dyn Dynamics, data: &TrajectorySet, trajs: &[Trajectory]) -> Vec<Cloud> {
    trajs.iter().map(|t| model.prepare_cloud(&data.clouds[&t.object_id], t.scale)).collect()
}

fn initial_states(trajs: &[Trajectory]) -> Vec<State> {
    trajs.iter().map(|t| t.states[0]).collect()
}

/// Single, multi, per-step and (rolled-out) final errors of one batch. A longer rollout starts
/// with the shorter one (the mean prediction at a step depends only on what came before), so one
/// rollout of the longest length serves every horizon, and one teacher-forced pass every horizon.
fn step_errors(
    model: &dyn Dynamics,
    clouds: &[Cloud],
    chunk: &[Trajectory],
    p: &EvaluateParams,
    fsteps: usize,
    ev: &mut Evaluation,
) -> Result<(), DynamicsError> {
    let hmax = p.max_horizon();
    let len = hmax.max(p.per_step_horizon).max(p.stop_step).max(if p.final_state { fsteps } else { 0 });
    let forced_truth: Vec<Vec<State>> = chunk.iter().map(|t| padded(&t.states, hmax + 1)).collect();
    let forced = model.teacher_forced(clouds, &forced_truth)?;
    check_count("teacher-forced means", forced.means.len(), chunk.len())?;
    let rolled = model.rollout_mean(clouds, &initial_states(chunk), len)?;
    check_count("mean rollouts", rolled.len(), chunk.len())?;
    ev.first_steps.extend(first_step::rows(model, clouds, chunk, &forced.means)?);
    for (i, t) in chunk.iter().enumerate() {
        if forced.means[i].len() < hmax {
            return Err(DynamicsError(format!("returned {} teacher-forced steps for {hmax} transitions", forced.means[i].len())));
        }
        check_count("rollout states", rolled[i].len(), len + 1)?;
        let truth = padded(&t.states, len + 1);
        for &h in &p.horizons {
            let (single_pos_cm, single_coord_pos_cm, single_rot_deg) = single_errors(&forced.means[i], &forced_truth[i], h);
            let (multi_pos_cm, multi_rot_deg) = final_errors(&rolled[i], &truth, h);
            let (multi_avg_pos_cm, multi_avg_rot_deg) = average_errors(&rolled[i], &truth, h);
            ev.horizons.push(HorizonRow {
                sim_id: t.sim_id,
                object_id: t.object_id.clone(),
                frames: t.frames(),
                horizon: h,
                errors: HorizonErrors {
                    single_pos_cm,
                    single_coord_pos_cm,
                    single_rot_deg,
                    multi_pos_cm,
                    multi_rot_deg,
                    multi_avg_pos_cm,
                    multi_avg_rot_deg,
                },
            });
        }
        for step in 0..=p.per_step_horizon {
            let (pos_cm, rot_deg) = state_errors(&rolled[i][step], &truth[step]);
            ev.steps.push(StepRow { sim_id: t.sim_id, step, pos_cm, rot_deg });
        }
        if t.frames() <= p.rest_by + 1 {
            let v = rolled[i][p.stop_step];
            ev.stops.push(StoppingRow {
                sim_id: t.sim_id,
                frames: t.frames() as i64,
                step: p.stop_step as i64,
                speed_cm_s: 100.0 * v[0].hypot(v[1]),
                omega_rad_s: v[2].abs(),
            });
        }
        if p.final_state {
            let rest = at_rest(t.states.last().expect("trajectories have frames"));
            let (final_pos_cm, final_rot_deg) = state_errors(&rolled[i][fsteps], &rest);
            ev.finals.push(FinalStateRow {
                sim_id: t.sim_id,
                object_id: t.object_id.clone(),
                frames: t.frames() as i64,
                steps: fsteps as i64,
                final_pos_cm,
                final_rot_deg,
            });
        }
    }
    Ok(())
}

fn direct_final_errors(model: &dyn Dynamics, clouds: &[Cloud], chunk: &[Trajectory], ev: &mut Evaluation) -> Result<(), DynamicsError> {
    let poses = model.predict_final(clouds, &initial_states(chunk))?;
    check_count("predicted rest poses", poses.len(), chunk.len())?;
    for (t, pose) in chunk.iter().zip(poses) {
        let (final_pos_cm, final_rot_deg) = rest_errors(pose, t.states.last().expect("trajectories have frames"));
        ev.finals.push(FinalStateRow {
            sim_id: t.sim_id,
            object_id: t.object_id.clone(),
            frames: t.frames() as i64,
            steps: 0,
            final_pos_cm,
            final_rot_deg,
        });
    }
    Ok(())
}

/// Truth, mean rollout and samples of the trajectories shown in figures, long enough to cover the
/// largest horizon and the whole of each shown trajectory (up to the final-state cap).
fn qualitative(
    model: &dyn Dynamics,
    clouds: &[Cloud],
    shown: &[Trajectory],
    p: &EvaluateParams,
    seed: u64,
) -> Result<Vec<Rollout>, DynamicsError> {
    let mut out = Vec::new();
    let row = |t: &Trajectory, source, sample, first_frame, states| Rollout {
        sim_id: t.sim_id,
        object_id: t.object_id.clone(),
        scale: t.scale,
        source,
        sample,
        first_frame,
        states,
    };
    if !model.kind().steps() {
        let poses = model.predict_final(clouds, &initial_states(shown))?;
        check_count("predicted rest poses", poses.len(), shown.len())?;
        for (t, pose) in shown.iter().zip(poses) {
            out.push(row(t, Source::Truth, 0, 0, t.states.clone()));
            out.push(row(t, Source::Final, 0, t.frames() - 1, vec![[0.0, 0.0, 0.0, pose[0], pose[1], pose[2]]]));
        }
        return Ok(out);
    }
    let steps = p.max_horizon().max(final_steps(shown, p.final_max_steps));
    let initial = initial_states(shown);
    let means = model.rollout_mean(clouds, &initial, steps)?;
    check_count("mean rollouts", means.len(), shown.len())?;
    let samples = if p.samples > 0 { model.rollout_sample(clouds, &initial, steps, p.samples, seed)? } else { vec![vec![]; shown.len()] };
    check_count("sampled rollouts", samples.len(), shown.len())?;
    for (i, t) in shown.iter().enumerate() {
        check_count("rollout states", means[i].len(), steps + 1)?;
        check_count("samples", samples[i].len(), p.samples)?;
        out.push(row(t, Source::Truth, 0, 0, padded(&t.states, steps + 1)));
        out.push(row(t, Source::Mean, 0, 0, means[i].clone()));
        for (k, s) in samples[i].iter().enumerate() {
            check_count("sample states", s.len(), steps + 1)?;
            out.push(row(t, Source::Sample, k, 0, s.clone()));
        }
    }
    Ok(out)
}

fn check_count(what: &str, got: usize, want: usize) -> Result<(), DynamicsError> {
    if got == want {
        Ok(())
    } else {
        Err(DynamicsError(format!("returned {got} {what}, expected {want}")))
    }
}

#[cfg(test)]
#[path = "evaluation_tests.rs"]
mod tests;
