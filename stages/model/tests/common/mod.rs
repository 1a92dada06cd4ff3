//! A small synthetic dataset artifact (the tables a `simulate` stage writes, reduced to the
//! columns training reads) and a test context around it.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use rand::{Rng, SeedableRng};
use stage_api::{StageContext, Table};

/// Two objects (a cube and a long bar, 32 surface-ish points each); `n` simulations of planar
/// sliding with Coulomb-like deceleration, every 5th one in `val`.
pub fn write_dataset(dir: &Path, n: usize) {
    std::fs::create_dir_all(dir).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(42);
    let mut pts = (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (o, half) in [(0usize, [0.3, 0.3, 0.3]), (1, [0.6, 0.2, 0.15])] {
        for k in 0..32 {
            let p: [f64; 3] = std::array::from_fn(|d| half[d] * if (k >> d) & 1 == 1 { 1.0 } else { -1.0 } * (0.5 + 0.5 * ((k * 7 + d * 3) % 5) as f64 / 4.0));
            pts.0.push(format!("obj/{o}"));
            pts.1.push(k as i64);
            pts.2.push(p[0]);
            pts.3.push(p[1]);
            pts.4.push(p[2]);
        }
    }
    Table::new()
        .str("object_id", pts.0)
        .i64("point", pts.1)
        .f64("x", pts.2)
        .f64("y", pts.3)
        .f64("z", pts.4)
        .write_parquet(&dir.join("points.parquet"))
        .unwrap();

    let mut sims = (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut tr: [Vec<f64>; 6] = Default::default();
    let (mut tid, mut tframe, mut tt) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..n {
        let o = i % 2;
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
            for d in 0..6 {
                tr[d].push(s[d]);
            }
            tid.push(i as i64);
            tframe.push(frame);
            tt.push(frame as f64 * dt);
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
        sims.0.push(i as i64);
        sims.1.push(format!("obj/{o}"));
        sims.2.push(if i % 5 == 4 { "val".to_string() } else { "train".to_string() });
        sims.3.push(scale[0]);
        sims.4.push(scale[1]);
        sims.5.push(scale[2]);
        sims.6.push(frame);
    }
    Table::new()
        .i64("sim_id", sims.0)
        .str("object_id", sims.1)
        .str("split", sims.2)
        .f64("scale_x", sims.3)
        .f64("scale_y", sims.4)
        .f64("scale_z", sims.5)
        .i64("frames", sims.6)
        .write_parquet(&dir.join("simulations.parquet"))
        .unwrap();
    let [vx, vz, om, x, z, yaw] = tr;
    Table::new()
        .i64("sim_id", tid)
        .i64("frame", tframe)
        .f64("t", tt)
        .f64("vx", vx)
        .f64("vz", vz)
        .f64("omega", om)
        .f64("x", x)
        .f64("z", z)
        .f64("yaw", yaw)
        .write_parquet(&dir.join("trajectories.parquet"))
        .unwrap();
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
