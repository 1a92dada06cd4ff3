//! Shapes artifacts built from the test meshes, and running a stage into a temporary folder.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use stage_api::{normalize_params, Stage, StageContext};
use stage_simulate::{meshes, ShapeRecord, ShapeSet, SimulateParams, SimulateStage};

/// Writes a shapes artifact with these objects into `dir`.
pub fn write_shapes(dir: &Path, objects: Vec<ShapeRecord>) {
    std::fs::create_dir_all(dir).unwrap();
    let points: Vec<Vec<[f64; 3]>> = objects.iter().map(|o| meshes::surface_points(o, 64)).collect();
    ShapeSet { objects }.write(dir, &points).unwrap();
}

pub fn cube() -> Vec<ShapeRecord> {
    vec![meshes::cuboid("cuboids/000", [0.6, 0.6, 0.6])]
}

pub fn cylinders() -> Vec<ShapeRecord> {
    let mut v = Vec::new();
    for (k, (r, h)) in [(0.3, 0.6), (0.2, 0.8), (0.4, 0.3)].into_iter().enumerate() {
        let mut o = meshes::cylinder(&format!("cylinders/{k:03}"), r, h, 48);
        o.split = ["train", "train", "test"][k].into();
        v.push(o);
    }
    v
}

pub fn cups() -> Vec<ShapeRecord> {
    let mut a = meshes::cup("mugs/000", 0.3, 0.7, 0.03, 0.05, 48);
    let mut b = meshes::mug("mugs/001", 0.25, 0.5, 0.02, 0.04, 48);
    a.split = "train".into();
    b.split = "test".into();
    vec![a, b]
}

pub fn bins() -> Vec<ShapeRecord> {
    let mut a = meshes::bin_on_foot("trashcans/000", meshes::Bin::TALL, 48);
    let mut b = meshes::bin_on_foot(
        "trashcans/001",
        meshes::Bin { radius: 0.25, height: 0.6, wall: 0.02, base: 0.03, foot_outer: 0.24, foot_inner: 0.2, foot_height: 0.03 },
        48,
    );
    a.split = "train".into();
    b.split = "val".into();
    vec![a, b]
}

/// Runs the simulate stage on `shapes` with raw `params` and `threads` rayon threads; returns the
/// output folder.
pub fn run_simulate(root: &Path, name: &str, shapes: &Path, params: serde_json::Value, threads: usize) -> PathBuf {
    let out = root.join(name);
    std::fs::create_dir_all(&out).unwrap();
    let stage = SimulateStage;
    let normal = stage.params(params.as_object().unwrap()).unwrap();
    let mut ctx = StageContext::for_test(&format!("simulate/{name}"), normal, out.clone());
    ctx.inputs.insert("shapes".into(), vec![shapes.to_path_buf()]);
    ctx.threads = threads;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| stage.run(&ctx)).unwrap();
    out
}

pub fn typed(params: serde_json::Value) -> SimulateParams {
    serde_json::from_value(normalize_params::<SimulateParams>(params.as_object().unwrap()).unwrap()).unwrap()
}
