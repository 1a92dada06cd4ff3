//! The `shapes` stage and its geometry: procedural shape families and mesh import, exact and
//! voxel mass properties, surface point clouds, the object split and preview images.

pub mod error;
pub mod generators;
pub mod import;
pub mod mass;
pub mod mesh;
pub mod object;
pub mod params;
pub mod preview;
pub mod raster;
pub mod rest_pose;
pub mod sample;
pub mod split;
pub mod stability;
pub mod stage;
pub mod summary;
pub mod tables;
pub mod topology;
pub mod vec3;
pub mod winding;

pub use error::{MeshProblem, ShapeError};
pub use generators::cuboid::cuboid;
pub use generators::cylinder::cylinder;
pub use generators::mug::{mug, MugSpec};
pub use generators::trashcan::{trashcan, TrashcanSpec};
pub use mass::{mass_properties, solid_of, Solid};
pub use mesh::TriMesh;
pub use object::{Method, ShapeObject};
pub use params::{Family, OnBadMesh, ShapesParams};
pub use sample::sample_surface;
pub use stage::ShapesStage;
pub use winding::{voxel_solid, winding_number};

#[cfg(test)]
mod properties;
