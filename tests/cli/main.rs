//! The `pipeline` binary's tests, one test binary with one harness: runs on tiny manifests of
//! `probe` stages and on the real manifest's smoke profile (`runs`), every command's text as
//! snapshots (`snapshots`), the Slurm executor on a real cluster (`slurm`), and the links of the
//! documentation (`links`). They need the `probe` kind: `cargo test --features probe`.

mod harness;
mod json_schema;
mod links;
mod runs;
mod slurm;
mod snapshots;
