//! The stages end to end with a tiny model trained for a few steps: the adapter to the trained
//! model, and properties that hold whatever the model learnt.

use std::path::Path;

use stage_api::{Stage, StageContext, Table};
use stage_model::TrainStage;

use crate::dataset::{fixture, Trajectory};
use crate::testdata::{kicked, sliding};
use crate::{outputs, AnomalyStage, EvaluateStage};

fn split(i: i64) -> &'static str {
    match i % 4 {
        0 => "test",
        1 => "val",
        _ => "train",
    }
}

fn trajectories(with_fakes: bool) -> Vec<Trajectory> {
    let mut out = Vec::new();
    for i in 0..16i64 {
        let real = Trajectory { split: split(i).into(), ..sliding(2 * i, 8 + (i as usize % 5), 1.0 + 0.05 * i as f64) };
        if with_fakes && split(i) != "train" {
            out.push(kicked(Trajectory { sim_id: 2 * i + 1, ..real.clone() }, 2, 0.4));
        }
        out.push(real);
    }
    out
}

fn train(data: &Path, out: &Path, model: &str) {
    let raw = serde_json::json!({
        "model": model, "hidden": 16, "points": 32, "encoder": [8, 16], "head": [16, 4],
        "window": 5, "batch": 8, "windows_per_cloud": 2, "steps": 20,
        "val_every": 10, "checkpoint_every": 10, "val_windows": 4
    });
    let params = TrainStage.params(raw.as_object().unwrap()).unwrap();
    std::fs::create_dir_all(out).unwrap();
    let mut ctx = StageContext::for_test("train/tiny", params, out.to_path_buf());
    ctx.inputs.insert("data".into(), vec![data.to_path_buf()]);
    TrainStage.run(&ctx).unwrap();
}

fn run(stage: &dyn Stage, params: serde_json::Value, model: &Path, data: &Path, out: &Path) {
    let params = stage.params(params.as_object().unwrap()).unwrap();
    std::fs::create_dir_all(out).unwrap();
    let mut ctx = StageContext::for_test("evaluate/tiny", params, out.to_path_buf());
    ctx.inputs.insert("model".into(), vec![model.to_path_buf()]);
    ctx.inputs.insert("data".into(), vec![data.to_path_buf()]);
    stage.run(&ctx).unwrap();
}

#[test]
fn a_tiny_recurrent_model_is_evaluated_and_scored() {
    let tmp = tempfile::tempdir().unwrap();
    let (data, model, out) = (tmp.path().join("data"), tmp.path().join("model"), tmp.path().join("eval"));
    std::fs::create_dir_all(&data).unwrap();
    fixture::write(&data, &trajectories(false));
    train(&data, &model, "lstm");
    let params = serde_json::json!({"horizons": [1, 6], "per_step_horizon": 8, "qualitative": 2, "samples": 2, "batch": 3});
    run(&EvaluateStage, params.clone(), &model, &data, &out);

    let per = Table::read_parquet(&out.join(outputs::PER_TRAJECTORY)).unwrap();
    assert_eq!(per.rows(), 4 * 2);
    let (h, single, multi) = (per.get_i64("horizon").unwrap(), per.get_f64("single_pos_cm").unwrap(), per.get_f64("multi_pos_cm").unwrap());
    for i in 0..per.rows() {
        assert!(single[i].is_finite() && multi[i].is_finite());
        // After one step both measures compare the same prediction from the same true state.
        if h[i] == 1 {
            assert!((single[i] - multi[i]).abs() < 1e-3, "row {i}: single {} vs multi {}", single[i], multi[i]);
        }
    }
    let steps = Table::read_parquet(&out.join(outputs::PER_STEP)).unwrap();
    assert_eq!(steps.get_f64("pos_cm").unwrap()[0], 0.0);
    let roll = Table::read_parquet(&out.join(outputs::ROLLOUTS)).unwrap();
    let samples = roll.get_str("source").unwrap().iter().filter(|s| *s == "sample").count();
    assert!(samples > 0 && samples % (2 * 2) == 0, "{samples}");
    // The same inputs and seed give the same bytes.
    let again = tmp.path().join("again");
    run(&EvaluateStage, params, &model, &data, &again);
    for f in [outputs::PER_TRAJECTORY, outputs::ROLLOUTS, outputs::SUMMARY] {
        assert_eq!(std::fs::read(out.join(f)).unwrap(), std::fs::read(again.join(f)).unwrap(), "{f}");
    }

    let perturbed = tmp.path().join("perturbed");
    std::fs::create_dir_all(&perturbed).unwrap();
    fixture::write(&perturbed, &trajectories(true));
    let scored = tmp.path().join("anomaly");
    run(&AnomalyStage, serde_json::json!({"window": 8, "batch": 5}), &model, &perturbed, &scored);
    let a: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(scored.join("anomaly.json")).unwrap()).unwrap();
    assert_eq!((a["test"]["real"].as_u64(), a["test"]["fake"].as_u64()), (Some(4), Some(4)));
    let auc = a["auc"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&auc), "{auc}");
    let pct = &a["confusion_pct"];
    let real_sum = pct["real_classified_real_pct"].as_f64().unwrap() + pct["real_classified_fake_pct"].as_f64().unwrap();
    assert!((real_sum - 100.0).abs() < 1e-9);
}

#[test]
fn the_direct_baseline_gets_a_final_state_error_only() {
    let tmp = tempfile::tempdir().unwrap();
    let (data, model, out) = (tmp.path().join("data"), tmp.path().join("model"), tmp.path().join("eval"));
    std::fs::create_dir_all(&data).unwrap();
    fixture::write(&data, &trajectories(false));
    train(&data, &model, "no_rnn");
    run(&EvaluateStage, serde_json::json!({"qualitative": 1}), &model, &data, &out);
    assert_eq!(Table::read_parquet(&out.join(outputs::PER_TRAJECTORY)).unwrap().rows(), 0);
    let fin = Table::read_parquet(&out.join(outputs::FINAL_STATE)).unwrap();
    assert_eq!(fin.rows(), 4);
    assert!(fin.get_f64("final_pos_cm").unwrap().iter().all(|v| v.is_finite() && *v >= 0.0));
    assert_eq!(fin.get_i64("steps").unwrap(), &[0, 0, 0, 0]);
}
