//! File names and column layouts of the tables that pass between stages. Units are SI: metres,
//! seconds, radians, kilograms; y is up, motion is in the x–z plane, yaw is about +y.
//!
//! Each table is declared once, with its columns in file order and their types, in
//! [`shapes`] (objects, points, mesh vertices and triangles: a `shapes` artifact, carried into
//! every dataset) and [`dataset`] (simulations and trajectories: a `simulate` or `combine`
//! artifact); every stage reads and writes them through those types. A dataset also holds
//! `summary.json`: its statistics and discard counts.
//!
//! An `evaluate` artifact holds the five tables of [`evaluation`] (errors per test trajectory and
//! horizon, final states, per-step errors, the stored rollouts, whether the model stops) and
//! `summary.json` (their means, with the definitions). An `anomaly` artifact holds `anomaly.json`.

pub mod dataset;
pub mod define;
pub mod evaluation;
pub mod shapes;

pub use dataset::{read_recorded, FrameRow, Recorded, SimulationRow, Simulations, Trajectories};
pub use shapes::{read_clouds, read_meshes, Mesh, MeshTriangles, MeshVertices, ObjectRow, Objects, PointRow, Points};

pub const OBJECTS: &str = Objects::FILE;
pub const POINTS: &str = Points::FILE;
pub const MESH_VERTICES: &str = MeshVertices::FILE;
pub const MESH_TRIANGLES: &str = MeshTriangles::FILE;
pub const TRAJECTORIES: &str = Trajectories::FILE;
pub const SIMULATIONS: &str = Simulations::FILE;
pub const SUMMARY: &str = "summary.json";

/// The tables a dataset artifact carries over from its shapes.
pub const SHAPE_TABLES: [&str; 4] = [OBJECTS, POINTS, MESH_VERTICES, MESH_TRIANGLES];

/// Split names.
pub const TRAIN: &str = "train";
pub const VAL: &str = "val";
pub const TEST: &str = "test";
/// Object split of a family with a single object: its simulations are split instead.
pub const ANY: &str = "any";
