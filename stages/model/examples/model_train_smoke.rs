//! Times the `train` stage end to end (data loading, batches, validation, outputs) at the paper's
//! widths on a synthetic dataset, or on a dataset artifact given as the fifth argument:
//! `cargo run --release -p stage-model --example model_train_smoke -- [model] [points] [windows_per_cloud] [steps] [data dir] [lr_end]`.

#[path = "../tests/common/mod.rs"]
mod common;

use std::time::Instant;

use stage_api::Stage;

fn main() {
    stage_model::tune_process();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let model = args.first().cloned().unwrap_or_else(|| "lstm".into());
    let points: usize = args.get(1).and_then(|v| v.parse().ok()).unwrap_or(256);
    let share: usize = args.get(2).and_then(|v| v.parse().ok()).unwrap_or(4);
    let steps: usize = args.get(3).and_then(|v| v.parse().ok()).unwrap_or(60);
    let dir = std::env::temp_dir().join(format!("model-train-smoke-{}", std::process::id()));
    let data = match args.get(4) {
        Some(d) => std::path::PathBuf::from(d),
        None => {
            common::write_dataset(&dir.join("data"), 400);
            dir.join("data")
        }
    };
    let raw = serde_json::json!({
        "model": model, "points": points, "windows_per_cloud": share, "steps": steps,
        "val_every": steps / 2, "checkpoint_every": steps / 2,
        "lr_end": args.get(5).and_then(|v| v.parse::<f64>().ok()).unwrap_or(1e-5)
    });
    let params = stage_model::TrainStage.params(raw.as_object().unwrap()).unwrap();
    let mut ctx = common::context(&data, dir.join("out"), params);
    ctx.threads = rayon::current_num_threads();
    let t = Instant::now();
    stage_model::TrainStage.run(&ctx).unwrap();
    let s = t.elapsed().as_secs_f64();
    println!("{model} P={points} windows/pass={share}: {steps} steps in {s:.1} s = {:.0} ms/step (all included)", 1e3 * s / steps as f64);
    let m = stage_model::TrainedModel::load(&ctx.out_dir, "cpu").unwrap();
    println!("{:?}", m.normaliser());
    // Mean rollouts of the validation simulations from frame 0: position error after 1, 5, 10 steps.
    let ds = stage_model::data::dataset::TrainingSet::load(&data).unwrap();
    if m.kind() != stage_model::DynamicsKind::NoRnn && !ds.val.is_empty() {
        let clouds: Vec<_> = ds.val.iter().map(|s| m.prepare_cloud(&ds.clouds[s.cloud], s.scale)).collect();
        let init: Vec<_> = ds.val.iter().map(|s| s.frames[0]).collect();
        let t = Instant::now();
        let roll = m.rollout_mean(&clouds, &init, 10).unwrap();
        let secs = t.elapsed().as_secs_f64();
        for k in [1usize, 5, 10] {
            let err = |s: &stage_model::data::dataset::Sim, r: &Vec<stage_model::State>| {
                let truth = s.frames.get(k).copied().unwrap_or(*s.frames.last().unwrap());
                (r[k][3] - truth[3]).hypot(r[k][4] - truth[4])
            };
            let still = |s: &stage_model::data::dataset::Sim| {
                let truth = s.frames.get(k).copied().unwrap_or(*s.frames.last().unwrap());
                (s.frames[0][3] - truth[3]).hypot(s.frames[0][4] - truth[4])
            };
            let n = ds.val.len() as f64;
            let model: f64 = ds.val.iter().zip(&roll).map(|(s, r)| err(s, r)).sum::<f64>() / n;
            let baseline: f64 = ds.val.iter().map(still).sum::<f64>() / n;
            println!("step {k}: mean position error {:.1} cm (not moving at all: {:.1} cm)", 100.0 * model, 100.0 * baseline);
        }
        println!("{} mean rollouts of 10 steps in {secs:.2} s", ds.val.len());
        let trajs: Vec<Vec<_>> = ds.val.iter().take(3).map(|s| s.frames[..4.min(s.frames.len())].to_vec()).collect();
        let tf = m.teacher_forced(&clouds[..3], &trajs).unwrap();
        for i in 0..3 {
            for k in 0..3 {
                let (f, n, p) = (ds.val[i].frames[k], ds.val[i].frames[k + 1], tf.means[i][k]);
                println!("  step {k}: true Δ [{:.3} {:.3} {:.2} {:.3} {:.3} {:.2}] predicted Δ [{:.3} {:.3} {:.2} {:.3} {:.3} {:.2}]",
                    n[0]-f[0], n[1]-f[1], n[2]-f[2], n[3]-f[3], n[4]-f[4], n[5]-f[5], p[0]-f[0], p[1]-f[1], p[2]-f[2], p[3]-f[3], p[4]-f[4], p[5]-f[5]);
            }
            println!("truth {:?}\n  next {:?}\n  roll {:?}\n  tf   {:?}", ds.val[i].frames[0], ds.val[i].frames[1], roll[i][1], tf.means[i][0]);
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}
