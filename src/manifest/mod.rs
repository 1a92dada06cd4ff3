//! The experiments manifest: parsed into a raw serde mirror, then validated into a `Plan`, the only
//! thing the runner sees.

pub mod error;
pub mod executor;
pub mod expand;
pub mod expectations;
#[cfg(test)]
mod fuzz_tests;
pub mod limits;
pub mod locate;
pub mod overrides;
pub mod plan;
pub mod raw;
pub mod replicate;

pub use error::ManifestError;
pub use plan::{load, load_with, Plan};
