//! Why a mesh could not become an object, or the stage could not produce its outputs.

use std::path::PathBuf;

/// What is wrong with one mesh. Carried inside [`ShapeError::BadMesh`] with the file it came from.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshProblem {
    #[error("cannot be parsed: {0}")]
    Parse(String),
    #[error("has no triangles")]
    NoTriangles,
    #[error("is {bytes} bytes, more than the limit of {limit}")]
    TooLarge { bytes: u64, limit: u64 },
    #[error("vertex {vertex} has a non-finite coordinate {value:?}")]
    NonFinite { vertex: usize, value: [f64; 3] },
    #[error("triangle {triangle} refers to vertex {index}, but there are only {vertices} vertices")]
    BadIndex { triangle: usize, index: u64, vertices: usize },
    #[error("has zero extent along at least one axis (bounding box {min:?} to {max:?})")]
    ZeroExtent { min: [f64; 3], max: [f64; 3] },
    #[error("encloses no volume, not even by the voxel winding-number method at voxel size {voxel_size} m")]
    NoVolume { voxel_size: f64 },
    #[error("needs a voxel grid of {cells} cells at voxel size {voxel_size} m, more than the limit of {limit}; raise `voxel_size`")]
    VoxelGridTooLarge { cells: u64, limit: u64, voxel_size: f64 },
    #[error("finds no pose the simulator accepts on the plane: lowered in each orientation tried, it tips only onto faces that leave its centre of mass outside its support or within the simulator's margin of an edge")]
    NoRestingPose { tips: usize },
    #[error("is not closed and too large for the voxel method: {cells} voxels at {voxel_size} m times {triangles} triangles; raise `voxel_size` or repair the mesh")]
    VoxelWorkTooLarge { cells: u64, triangles: usize, voxel_size: f64 },
}

#[derive(Debug, thiserror::Error)]
pub enum ShapeError {
    /// A mesh file (or a generated mesh, named by its object id) that cannot be used.
    #[error("{path}: {problem}")]
    BadMesh { path: PathBuf, problem: MeshProblem },
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: is not a regular file (a FIFO, a device, or a link to one); mesh files must be")]
    NotAFile { path: PathBuf },
    #[error("{dir}: contains no .obj, .stl or .ply files")]
    NoMeshFiles { dir: PathBuf },
    #[error("{dir}: none of the {bad} mesh files could be used (`on_bad_mesh: skip` skipped them all)")]
    AllMeshesBad { dir: PathBuf, bad: usize },
    /// The random draws of a family kept producing objects that cannot stand.
    #[error("{object}: no standing shape found in {attempts} draws; narrow the family's ranges")]
    NoStandingShape { object: String, attempts: usize },
    #[error("writing {path}: {reason}")]
    Preview { path: PathBuf, reason: String },
}

impl From<ShapeError> for stage_api::StageError {
    fn from(e: ShapeError) -> Self {
        match e {
            ShapeError::Io { path, source } => stage_api::StageError::Io { path, source },
            other => stage_api::StageError::Failed(other.to_string()),
        }
    }
}
