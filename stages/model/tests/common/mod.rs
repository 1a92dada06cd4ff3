//! A small synthetic dataset artifact (the tables a `simulate` stage writes, reduced to the
//! columns training reads) and a test context around it.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use rand::{Rng, SeedableRng};
use stage_api::schema::{FrameRow, Points, SimulationRow, Simulations, Trajectories};
use stage_api::StageContext;

/// Two objects (a cube and a long bar, 32 surface-ish points each); `n` simulations of planar
/// sliding with Coulomb-like deceleration, every 5th one in `val`.
pub fn write_dataset(dir: &Path, n: usize) {
    std::fs::create_dir_all(dir).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(42);
    let mut points = Points::default();
    for (o, half) in [(0usize, [0.3, 0.3, 0.3]), (1, [0.6, 0.2, 0.15])] {
        let cloud: Vec<[f64; 3]> = (0..32)
            .map(|k| {
                std::array::from_fn(|d| {
                    half[d] * if (k >> d) & 1 == 1 { 1.0 } else { -1.0 } * (0.5 + 0.5 * ((k * 7 + d * 3) % 5) as f64 / 4.0)
                })
            })
            .collect();
        points.push_cloud(&format!("obj/{o}"), &cloud);
    }
    points.write(dir).unwrap();

    let (mut sims, mut frames) = (Simulations::default(), Trajectories::default());
    for i in 0..n {
        let o = i % 2;
        let (object, split) = (format!("obj/{o}"), if i % 5 == 4 { "val" } else { "train" });
        let scale: [f64; 3] = std::array::from_fn(|_| rng.random_range(0.5..1.5));
        let speed = rng.random_range(1.0..2.0);
        let dir = rng.random_range(0.0..std::f64::consts::TAU);
        let w0: f64 = rng.random_range(-3.0..3.0);
        let decel = if o == 0 { 0.7 } else { 1.1 };
        let alpha = decel * 2.0 / (scale[0] + scale[2]);
        let dt = 1.0 / 6.0;
        let (mut v, mut w, mut x, mut z, mut yaw) = (speed, w0, 0.0, 0.0, 0.0);
        let mut frame = 0;
        loop {
            let s = [v * dir.cos(), v * dir.sin(), w, x, z, yaw];
            frames.push(FrameRow::planar(i as i64, &object, split, frame, frame as f64 * dt, s));
            frame += 1;
            if v == 0.0 && w == 0.0 {
                break;
            }
            let vn = (v - decel * dt).max(0.0);
            let wn = if w > 0.0 { (w - alpha * dt).max(0.0) } else { (w + alpha * dt).min(0.0) };
            x += 0.5 * (v + vn) * dt * dir.cos();
            z += 0.5 * (v + vn) * dt * dir.sin();
            yaw += 0.5 * (w + wn) * dt;
            v = vn;
            w = if vn == 0.0 { 0.0 } else { wn };
        }
        sims.push(SimulationRow {
            sim_id: i as i64,
            object_id: object,
            split: split.into(),
            scale_x: scale[0],
            scale_y: scale[1],
            scale_z: scale[2],
            frames: frame,
            perturbed_frame: -1,
            ..SimulationRow::default()
        });
    }
    sims.write(dir).unwrap();
    frames.write(dir).unwrap();
}

/// Tiny widths so a training step takes milliseconds.
pub fn tiny_params(extra: serde_json::Value) -> serde_json::Value {
    let mut p = serde_json::json!({
        "hidden": 16, "points": 32, "encoder": [8, 16], "head": [16, 4],
        "window": 5, "batch": 8, "windows_per_cloud": 2, "steps": 40,
        "lr_start": 1e-2, "lr_end": 1e-3, "val_every": 20, "checkpoint_every": 10, "val_windows": 8
    });
    for (k, v) in extra.as_object().unwrap() {
        p[k] = v.clone();
    }
    let raw = p.as_object().unwrap().clone();
    stage_api::normalize_params::<stage_model::TrainParams>(&raw).unwrap()
}

pub fn context(data: &Path, out: PathBuf, params: serde_json::Value) -> StageContext {
    std::fs::create_dir_all(&out).unwrap();
    let mut ctx = StageContext::for_test("train/test", params, out);
    ctx.inputs.insert("data".into(), vec![data.to_path_buf()]);
    ctx
}

/// The batch maker of the tests that read batches: 16 points per cloud, windows of 5 transitions,
/// f32 on the CPU; `prior` makes it a hybrid's.
pub fn batch_maker<'a>(
    data: &'a stage_model::data::dataset::TrainingSet,
    norm: stage_model::normalise::Normaliser,
    prior: Option<&'a stage_model::prior::PhysicsPrior>,
) -> stage_model::data::batch::BatchMaker<'a> {
    stage_model::data::batch::BatchMaker {
        data,
        norm,
        points: 16,
        window: 5,
        device: candle_core::Device::Cpu,
        dtype: candle_core::DType::F32,
        prior,
    }
}
