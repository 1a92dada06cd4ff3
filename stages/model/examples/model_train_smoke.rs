//! Times the `train` stage end to end (data loading, batches, validation, outputs) at the paper's
//! widths on a synthetic dataset, or on a dataset artifact given as the fifth argument:
//! `cargo run --release -p stage-model --example model_train_smoke -- [model] [points] [windows_per_cloud] [steps] [data dir]`.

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
        "val_every": steps / 2, "checkpoint_every": steps / 2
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
    std::fs::remove_dir_all(&dir).ok();
}
