//! The tables of an `evaluate` artifact (its `summary.json` is [`SUMMARY`](super::SUMMARY)): what
//! the evaluate stage writes and the report stage reads.

use crate::columns;

columns! {
    /// `per_trajectory.parquet`: the errors of each test trajectory at each horizon.
    pub struct PerTrajectory / HorizonErrorRow in "per_trajectory.parquet" {
        sim_id: i64,
        object_id: String,
        frames: i64,
        horizon: i64,
        /// Teacher-forced, mean over the `horizon` transitions, Euclidean, cm.
        single_pos_cm: f64,
        /// Same, as the original code measured it: mean absolute error per coordinate, cm.
        single_coord_pos_cm: f64,
        single_rot_deg: f64,
        /// Mean rollout, error of the state at `horizon` (the report's definition).
        multi_pos_cm: f64,
        multi_rot_deg: f64,
        /// Mean rollout, error averaged over states 0..=horizon (the original code's number).
        multi_avg_pos_cm: f64,
        multi_avg_rot_deg: f64,
    }
}

impl PerTrajectory {
    /// The error columns, after the four that say which trajectory and horizon.
    pub const ERRORS: &'static [&'static str] = Self::COLUMNS.split_at(4).1;
}

columns! {
    /// `final_state.parquet`: the error of the predicted final state against the rest state.
    pub struct FinalState / FinalStateRow in "final_state.parquet" {
        sim_id: i64,
        object_id: String,
        frames: i64,
        /// Rollout steps taken (0 for a model that predicts the rest pose directly).
        steps: i64,
        final_pos_cm: f64,
        final_rot_deg: f64,
    }
}

columns! {
    /// `per_step.parquet`: the mean rollout's error at each step of a long rollout.
    pub struct PerStep / StepErrorRow in "per_step.parquet" {
        sim_id: i64,
        step: i64,
        /// The step's time (s).
        t_s: f64,
        pos_cm: f64,
        rot_deg: f64,
    }
}

columns! {
    /// `stopping.parquet`: the predicted motion late in the rollout of a simulation at rest early.
    pub struct Stopping / StoppingRow in "stopping.parquet" {
        sim_id: i64,
        frames: i64,
        /// Rollout step the motion is read at.
        step: i64,
        /// Predicted speed ‖(vx, vz)‖, cm/s.
        speed_cm_s: f64,
        /// Predicted |yaw rate|, rad/s.
        omega_rad_s: f64,
    }
}

columns! {
    /// `rollouts.parquet`: truth and predictions of the qualitative trajectories, one row per
    /// stored state.
    pub struct Rollouts / RolloutRow in "rollouts.parquet" {
        sim_id: i64,
        object_id: String,
        /// `truth`, `mean`, `sample` or `final`.
        source: String,
        sample: i64,
        frame: i64,
        t_s: f64,
        x: f64, z: f64, yaw: f64,
        vx: f64, vz: f64, omega: f64,
        scale_x: f64, scale_y: f64, scale_z: f64,
    }
}

pub const PER_TRAJECTORY: &str = PerTrajectory::FILE;
pub const FINAL_STATE: &str = FinalState::FILE;
pub const PER_STEP: &str = PerStep::FILE;
pub const ROLLOUTS: &str = Rollouts::FILE;
pub const STOPPING: &str = Stopping::FILE;
/// The classification of an `anomaly` artifact.
pub const ANOMALY: &str = "anomaly.json";
