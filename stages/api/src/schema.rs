//! File names and column layouts of the tables that pass between stages. Units are SI: metres,
//! seconds, radians, kilograms; y is up, motion is in the x–z plane, yaw is about +y.
//!
//! A `shapes` artifact holds:
//! - `objects.parquet`: one row per object — `object_id` (str, `family/NNN` or `family/file-stem`),
//!   `family` (str), `split` (str: `train`, `val`, `test`, or `any` for a family of one object,
//!   which is then split by simulation), `volume` (m³), `sxx syy szz sxy sxz syz` (second moments
//!   about the centre of mass at density 1, m⁵, see `MassProperties`), `min_x min_y min_z max_x
//!   max_y max_z` (bounding box in the centre-of-mass frame, m), `method` (str: `exact` or
//!   `voxel`), `triangles` (i64), `source` (str).
//! - `points.parquet`: `object_id`, `point` (i64), `x y z` (m, centre-of-mass frame, unscaled).
//! - `mesh_vertices.parquet`: `object_id`, `vertex` (i64), `x y z` (m, centre-of-mass frame).
//! - `mesh_triangles.parquet`: `object_id`, `triangle` (i64), `a b c` (i64 vertex indices within
//!   the object, counter-clockwise seen from outside).
//!
//! A `simulate` (or `combine`) artifact holds the four tables above for the objects it used, plus:
//! - `trajectories.parquet`: one row per recorded frame — `sim_id` (i64), `object_id`, `split`,
//!   `frame` (i64, 0 = right after the impulse), `step` (i64 physics step), `t` (s), `x z` (m,
//!   centre of mass), `yaw` (rad, unwrapped), `vx vz` (m/s), `omega` (rad/s, yaw rate), and the
//!   full pose for rendering: `y` (m), `qx qy qz qw`.
//! - `simulations.parquet`: one row per simulation — `sim_id`, `object_id`, `split`,
//!   `scale_x scale_y scale_z`, `mass` (kg), `inertia_yy` (kg·m²), `impulse_x impulse_z` (N·s),
//!   `contact_x contact_y contact_z` (m, world), `v0` (m/s), `omega0` (rad/s), `frames` (i64),
//!   `duration` (s), `perturbed_frame` (i64, −1 if none), `perturb_dvx perturb_dvz` (m/s),
//!   `perturb_domega` (rad/s), `redraws_fell redraws_stuck` (i64).
//! - `summary.json`: dataset statistics and discard counts.
//!
//! An `evaluate` artifact holds `per_trajectory.parquet` (errors per test trajectory and horizon),
//! `final_state.parquet`, `per_step.parquet`, `rollouts.parquet` (truth and predictions of the
//! qualitative trajectories), `stopping.parquet` and `summary.json` (their means, with the
//! definitions); their columns are written by evaluate's `outputs.rs`. An `anomaly` artifact
//! holds `anomaly.json`.

pub const OBJECTS: &str = "objects.parquet";
pub const POINTS: &str = "points.parquet";
pub const MESH_VERTICES: &str = "mesh_vertices.parquet";
pub const MESH_TRIANGLES: &str = "mesh_triangles.parquet";
pub const TRAJECTORIES: &str = "trajectories.parquet";
pub const SIMULATIONS: &str = "simulations.parquet";
pub const SUMMARY: &str = "summary.json";

/// The tables of an `evaluate` artifact (its `summary.json` is [`SUMMARY`]).
pub mod evaluation {
    pub const PER_TRAJECTORY: &str = "per_trajectory.parquet";
    pub const FINAL_STATE: &str = "final_state.parquet";
    pub const PER_STEP: &str = "per_step.parquet";
    pub const ROLLOUTS: &str = "rollouts.parquet";
    pub const STOPPING: &str = "stopping.parquet";
    /// The classification of an `anomaly` artifact.
    pub const ANOMALY: &str = "anomaly.json";
}

/// The tables a dataset artifact carries over from its shapes.
pub const SHAPE_TABLES: [&str; 4] = [OBJECTS, POINTS, MESH_VERTICES, MESH_TRIANGLES];

/// Split names.
pub const TRAIN: &str = "train";
pub const VAL: &str = "val";
pub const TEST: &str = "test";
/// Object split of a family with a single object: its simulations are split instead.
pub const ANY: &str = "any";
