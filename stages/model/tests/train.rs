//! End-to-end training on a small synthetic dataset: learning, determinism, resume, failure on a
//! non-finite loss, and the trained-model API on the result.

mod common;

use stage_api::{Stage, StageError, Table};
use stage_model::train::{train, Outcome};
use stage_model::{DynamicsKind, TrainParams, TrainStage, TrainedModel};

fn losses(dir: &std::path::Path) -> Vec<f64> {
    Table::read_parquet(&dir.join("loss.parquet")).unwrap().get_f64("loss").unwrap().to_vec()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn a_tiny_lstm_fits_a_tiny_dataset_and_its_api_is_consistent() {
    let tmp = tempfile::tempdir().unwrap();
    common::write_dataset(&tmp.path().join("data"), 20);
    let params = common::tiny_params(serde_json::json!({"steps": 1000, "val_every": 250}));
    let ctx = common::context(&tmp.path().join("data"), tmp.path().join("out"), params);
    TrainStage.run(&ctx).unwrap();
    for f in ["weights.safetensors", "model.json", "loss.parquet", "loss.svg", "loss.png"] {
        assert!(ctx.out(f).exists(), "{f} missing");
    }
    let l = losses(&ctx.out_dir);
    let (first, last) = (mean(&l[..10]), mean(&l[l.len() - 10..]));
    // 5 steps × 6 dims per window: the per-dimension likelihood ratio, last vs first.
    let factor = ((first - last) / 30.0).exp();
    eprintln!("loss {first:.2} → {last:.2}; per-dimension likelihood factor {factor:.1}");
    assert!(factor > 10.0, "loss {first} → {last}");
    let val = Table::read_parquet(&ctx.out("loss.parquet")).unwrap().get_f64("val_loss").unwrap().to_vec();
    assert_eq!(val.iter().filter(|v| v.is_finite()).count(), 4);

    let m = TrainedModel::load(&ctx.out_dir, "cpu").unwrap();
    assert_eq!(m.kind(), DynamicsKind::Recurrent);
    let data = stage_model::data::dataset::TrainingSet::load(&tmp.path().join("data")).unwrap();
    let sims = &data.train[..3];
    let clouds: Vec<_> = sims.iter().map(|s| m.prepare_cloud(&data.clouds[s.cloud], s.scale)).collect();
    let init: Vec<_> = sims.iter().map(|s| s.frames[0]).collect();
    let mean_roll = m.rollout_mean(&clouds, &init, 6).unwrap();
    assert_eq!(mean_roll.len(), 3);
    assert!(mean_roll.iter().all(|t| t.len() == 7));
    assert_eq!(mean_roll[1][0], init[1]);
    // Inference is per trajectory: batching does not change a result.
    let alone = m.rollout_mean(&clouds[1..2], &init[1..2], 6).unwrap();
    for (a, b) in alone[0].iter().zip(&mean_roll[1]) {
        assert!(a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-5), "{a:?} vs {b:?}");
    }
    // The fitted model moves the object roughly as the data do over a few steps.
    let truth = &sims[0].frames;
    let err = (mean_roll[0][3][3] - truth[3][3]).hypot(mean_roll[0][3][4] - truth[3][4]);
    // The object travels about 0.75 m in these 3 steps.
    assert!(err < 0.25, "position error after 3 steps {err} m");

    let trajs: Vec<Vec<_>> = sims.iter().map(|s| s.frames[..6].to_vec()).collect();
    let tf = m.teacher_forced(&clouds, &trajs).unwrap();
    assert_eq!(tf.means[0].len(), 5);
    // The teacher-forced first step is the mean rollout's first step (same input, same state).
    for d in 0..6 {
        assert!((tf.means[2][0][d] - mean_roll[2][1][d]).abs() < 1e-5);
    }
    assert!(tf.log_likelihood.iter().all(|l| l.is_finite()));
    // The teacher-forced likelihood of training windows is about minus the final training loss.
    let avg = mean(&tf.log_likelihood);
    assert!((avg + last).abs() < 40.0, "log-likelihood {avg} vs loss {last}");

    let samples = m.rollout_sample(&clouds, &init, 6, 4, 9).unwrap();
    assert_eq!((samples.len(), samples[0].len(), samples[0][0].len()), (3, 4, 7));
    assert_ne!(samples[0][0][6], samples[0][1][6]);
    assert_eq!(samples, m.rollout_sample(&clouds, &init, 6, 4, 9).unwrap());
    assert!(m.predict_final(&clouds, &init).is_err());
}

#[test]
fn two_trainings_give_identical_weight_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    common::write_dataset(&tmp.path().join("data"), 12);
    let run = |name: &str| {
        let ctx =
            common::context(&tmp.path().join("data"), tmp.path().join(name), common::tiny_params(serde_json::json!({"train_points": 24})));
        TrainStage.run(&ctx).unwrap();
        std::fs::read(ctx.out("weights.safetensors")).unwrap()
    };
    let (a, b) = (run("a"), run("b"));
    assert!(!a.is_empty());
    assert!(a == b, "weights differ between identical runs");
}

#[test]
fn one_and_two_threads_give_identical_weight_bytes() {
    // Sizes where products have an inner dimension above one depth block (512): the per-point
    // layers' weight gradients sum over 64 clouds × 32 points, the projections' over 128 × 5
    // rows. This guards the thread count only (threads split outputs, never a sum); the cache
    // sizes are guarded by the product's reference-order test in `ops::gemm`.
    let tmp = tempfile::tempdir().unwrap();
    common::write_dataset(&tmp.path().join("data"), 24);
    let extra = serde_json::json!({"batch": 128, "windows_per_cloud": 2, "steps": 4, "val_every": 2, "checkpoint_every": 100});
    for model in ["lstm", "gru", "mlp"] {
        let mut extra = extra.clone();
        extra["model"] = serde_json::json!(model);
        let run = |threads: usize| {
            let mut ctx = common::context(
                &tmp.path().join("data"),
                tmp.path().join(format!("{model}-{threads}")),
                common::tiny_params(extra.clone()),
            );
            ctx.threads = threads;
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| TrainStage.run(&ctx)).unwrap();
            (std::fs::read(ctx.out("weights.safetensors")).unwrap(), losses(&ctx.out_dir))
        };
        let (one, two) = (run(1), run(2));
        assert!(one.0 == two.0, "{model}: weights differ between 1 and 2 threads");
        assert_eq!(one.1, two.1, "{model}: losses differ between 1 and 2 threads");
    }
}

#[test]
fn a_stopped_training_resumes_to_the_uninterrupted_result() {
    let tmp = tempfile::tempdir().unwrap();
    common::write_dataset(&tmp.path().join("data"), 12);
    for model in ["gru", "mlp"] {
        let params = common::tiny_params(serde_json::json!({"model": model}));
        let p: TrainParams = serde_json::from_value(params.clone()).unwrap();
        let whole = common::context(&tmp.path().join("data"), tmp.path().join(format!("whole-{model}")), params.clone());
        TrainStage.run(&whole).unwrap();

        let parts = common::context(&tmp.path().join("data"), tmp.path().join(format!("parts-{model}")), params);
        // Stop between two periodic checkpoints: the resume starts from the stop itself.
        assert_eq!(train(&parts, &p, Some(15)).unwrap(), Outcome::Stopped(15));
        assert!(!parts.out("weights.safetensors").exists());
        assert_eq!(train(&parts, &p, None).unwrap(), Outcome::Finished);
        assert_eq!(losses(&parts.out_dir).len(), 40);
        assert!(
            std::fs::read(whole.out("weights.safetensors")).unwrap() == std::fs::read(parts.out("weights.safetensors")).unwrap(),
            "{model}: resumed weights differ from the uninterrupted run"
        );
        assert_eq!(losses(&whole.out_dir), losses(&parts.out_dir));
    }
}

#[test]
fn a_non_finite_loss_stops_training_naming_the_step() {
    let tmp = tempfile::tempdir().unwrap();
    common::write_dataset(&tmp.path().join("data"), 12);
    let params = common::tiny_params(serde_json::json!({"lr_start": 1e6, "lr_end": 1e6}));
    let ctx = common::context(&tmp.path().join("data"), tmp.path().join("out"), params);
    match TrainStage.run(&ctx) {
        Err(StageError::Numerical(msg)) => {
            assert!(msg.contains("at step"), "{msg}");
            assert!(msg.contains("simulations"), "{msg}");
        }
        other => panic!("expected a numerical error, got {other:?}"),
    }
    assert!(!ctx.out("weights.safetensors").exists());
}

#[test]
fn the_no_rnn_baseline_regresses_the_rest_pose() {
    let tmp = tempfile::tempdir().unwrap();
    common::write_dataset(&tmp.path().join("data"), 20);
    let params = common::tiny_params(serde_json::json!({"model": "no_rnn", "steps": 300, "val_every": 100}));
    let ctx = common::context(&tmp.path().join("data"), tmp.path().join("out"), params);
    TrainStage.run(&ctx).unwrap();
    let l = losses(&ctx.out_dir);
    let factor = mean(&l[..10]) / mean(&l[l.len() - 10..]);
    eprintln!("no_rnn MSE falls by {factor:.1}x");
    assert!(factor > 5.0, "{l:?}");
    let m = TrainedModel::load(&ctx.out_dir, "cpu").unwrap();
    assert_eq!(m.kind(), DynamicsKind::NoRnn);
    let data = stage_model::data::dataset::TrainingSet::load(&tmp.path().join("data")).unwrap();
    let s = &data.train[0];
    let cloud = m.prepare_cloud(&data.clouds[s.cloud], s.scale);
    let pred = m.predict_final(std::slice::from_ref(&cloud), &[s.frames[0]]).unwrap();
    let last = s.frames.last().unwrap();
    let err = (pred[0][0] - last[3]).hypot(pred[0][1] - last[4]);
    assert!(err < 0.5, "rest position error {err} m");
    assert!(m.rollout_mean(&[cloud], &[s.frames[0]], 3).is_err());
}

#[test]
fn warm_up_steps_run_alike_in_teacher_forcing_and_rollouts() {
    let tmp = tempfile::tempdir().unwrap();
    common::write_dataset(&tmp.path().join("data"), 8);
    let run = |warmup: usize, out: &str| {
        let params = common::tiny_params(serde_json::json!({"steps": 40, "warmup": warmup}));
        let ctx = common::context(&tmp.path().join("data"), tmp.path().join(out), params);
        TrainStage.run(&ctx).unwrap();
        TrainedModel::load(&ctx.out_dir, "cpu").unwrap()
    };
    let (warm, cold) = (run(2, "warm"), run(0, "cold"));
    assert_eq!(warm.config().warmup, 2);
    let data = stage_model::data::dataset::TrainingSet::load(&tmp.path().join("data")).unwrap();
    let sims = &data.train[..3];
    let clouds: Vec<_> = sims.iter().map(|s| warm.prepare_cloud(&data.clouds[s.cloud], s.scale)).collect();
    let init: Vec<_> = sims.iter().map(|s| s.frames[0]).collect();
    let trajs: Vec<Vec<_>> = sims.iter().map(|s| s.frames[..4].to_vec()).collect();
    for m in [&warm, &cold] {
        let roll = m.rollout_mean(&clouds, &init, 3).unwrap();
        let tf = m.teacher_forced(&clouds, &trajs).unwrap();
        for (i, r) in roll.iter().enumerate() {
            for d in 0..6 {
                assert!((tf.means[i][0][d] - r[1][d]).abs() < 1e-5, "warm-up {}: {} vs {}", m.config().warmup, tf.means[i][0][d], r[1][d]);
            }
        }
    }
}

#[test]
fn a_heading_frame_model_turns_with_the_world_and_integrates_its_pose() {
    use stage_model::heading::Heading;
    let tmp = tempfile::tempdir().unwrap();
    common::write_dataset(&tmp.path().join("data"), 12);
    let params = common::tiny_params(serde_json::json!({"steps": 30, "heading_frame": true, "standardise": true, "integrate_pose": true}));
    let ctx = common::context(&tmp.path().join("data"), tmp.path().join("out"), params);
    TrainStage.run(&ctx).unwrap();
    let m = TrainedModel::load(&ctx.out_dir, "cpu").unwrap();
    assert!(m.config().heading_frame && m.config().integrate_pose == stage_model::PoseIntegration::Pose);
    // Standardised: the network's units are the RMS of the training data's, none left at one.
    assert!(m.normaliser().delta_rms.iter().chain(&m.normaliser().input_rms).all(|&k| k != 1.0 && k > 0.0));
    let dt = m.normaliser().frame_dt;
    assert!((dt - 1.0 / 6.0).abs() < 1e-12, "frame interval {dt}");
    let data = stage_model::data::dataset::TrainingSet::load(&tmp.path().join("data")).unwrap();
    let sims = &data.train[..3];
    let clouds: Vec<_> = sims.iter().map(|s| m.prepare_cloud(&data.clouds[s.cloud], s.scale)).collect();
    let init: Vec<_> = sims.iter().map(|s| s.frames[0]).collect();
    let roll = m.rollout_mean(&clouds, &init, 5).unwrap();

    // The same objects and pushes in a world turned by 1.1 rad: the predictions turn with it (the
    // cloud is in the body frame, posed by the state's yaw, so only the states change).
    let turn = Heading::of(&[1.1f64.cos(), 1.1f64.sin(), 1.0, 0.0, 0.0, 0.0]);
    let turned: Vec<_> = init.iter().map(|s| turn.to_world(s)).collect();
    let roll_turned = m.rollout_mean(&clouds, &turned, 5).unwrap();
    for (a, b) in roll.iter().zip(&roll_turned) {
        for (s, t) in a.iter().zip(b) {
            let want = turn.to_world(s);
            assert!(want.iter().zip(t).all(|(x, y)| (x - y).abs() < 1e-4), "{want:?} vs {t:?}");
        }
    }
    // Position and yaw follow the predicted velocities by the trapezoid rule.
    for t in &roll {
        for k in 0..5 {
            let (s, n) = (t[k], t[k + 1]);
            for (p, v) in [(3, 0), (4, 1), (5, 2)] {
                let want = s[p] + dt * 0.5 * (s[v] + n[v]);
                assert!((n[p] - want).abs() < 1e-6, "dim {p} step {k}: {} vs {want}", n[p]);
            }
        }
    }
    // Without integration the pose is the summed predicted change, which does not follow it.
    let mut summed = TrainedModel::load(&ctx.out_dir, "cpu").unwrap();
    summed.set_integrate_pose(stage_model::PoseIntegration::Summed).unwrap();
    let r = summed.rollout_mean(&clouds, &init, 5).unwrap();
    assert!(r.iter().zip(&roll).any(|(a, b)| (a[5][3] - b[5][3]).abs() > 1e-6));
}

#[test]
fn position_integration_keeps_the_summed_yaw_and_the_rest_rule_holds_a_stopped_rollout() {
    use stage_model::{PoseIntegration, RestRule};
    let tmp = tempfile::tempdir().unwrap();
    common::write_dataset(&tmp.path().join("data"), 12);
    let params = common::tiny_params(serde_json::json!({"steps": 10}));
    let ctx = common::context(&tmp.path().join("data"), tmp.path().join("out"), params);
    TrainStage.run(&ctx).unwrap();
    let data = stage_model::data::dataset::TrainingSet::load(&tmp.path().join("data")).unwrap();
    let sims = &data.train[..3];
    let load = |how: PoseIntegration, rule: Option<RestRule>| {
        let mut m = TrainedModel::load(&ctx.out_dir, "cpu").unwrap();
        m.set_integrate_pose(how).unwrap();
        m.set_rest_rule(rule);
        m
    };
    let summed = load(PoseIntegration::Summed, None);
    let clouds: Vec<_> = sims.iter().map(|s| summed.prepare_cloud(&data.clouds[s.cloud], s.scale)).collect();
    let init: Vec<_> = sims.iter().map(|s| s.frames[0]).collect();
    let roll = |m: &TrainedModel| m.rollout_mean(&clouds, &init, 6).unwrap();
    let (s, p, q) = (roll(&summed), roll(&load(PoseIntegration::Position, None)), roll(&load(PoseIntegration::Pose, None)));
    for ((s, p), q) in s.iter().zip(&p).zip(&q) {
        for k in 0..=6 {
            assert!((p[k][5] - s[k][5]).abs() < 1e-9, "position-only integration keeps the summed yaw");
            assert!((p[k][3] - q[k][3]).abs() < 1e-9 && (p[k][4] - q[k][4]).abs() < 1e-9, "and integrates the position");
        }
    }
    // A rule every state meets stops each rollout at its first step: velocities zero after it, the
    // pose held at that step's; thresholds of zero never stop one.
    let stopped = roll(&load(PoseIntegration::Summed, Some(RestRule { speed: 1e9, omega: 1e9 })));
    for (t, free) in stopped.iter().zip(&s) {
        assert_eq!(t[0], free[0]);
        assert_eq!(&t[1][3..], &free[1][3..], "the pose of the step at which the rule first holds");
        for st in &t[1..] {
            assert_eq!(&st[..3], &[0.0; 3]);
            assert_eq!(&st[3..], &t[1][3..]);
        }
    }
    assert_eq!(roll(&load(PoseIntegration::Summed, Some(RestRule { speed: 0.0, omega: 0.0 }))), s);
}

#[test]
fn the_weights_file_describes_its_model_and_is_readable_like_the_others() {
    use std::os::unix::fs::PermissionsExt;
    let tmp = tempfile::tempdir().unwrap();
    common::write_dataset(&tmp.path().join("data"), 12);
    let mut ctx = common::context(&tmp.path().join("data"), tmp.path().join("out"), common::tiny_params(serde_json::json!({"steps": 3})));
    ctx.fingerprint = "0123abcd".into();
    TrainStage.run(&ctx).unwrap();
    let mode = |f: &str| std::fs::metadata(ctx.out_dir.join(f)).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode("weights.safetensors"), mode("model.json"));
    let bytes = std::fs::read(ctx.out_dir.join("weights.safetensors")).unwrap();
    let (_, meta) = safetensors::SafeTensors::read_metadata(&bytes).unwrap();
    let text = &meta.metadata().as_ref().expect("a metadata map")["pipeline.model"];
    let described: serde_json::Value = serde_json::from_str(text).unwrap();
    let model = TrainedModel::load(&ctx.out_dir, "cpu").unwrap();
    assert_eq!(described["config"], serde_json::to_value(model.config()).unwrap());
    assert_eq!(described["normaliser"], serde_json::to_value(model.normaliser()).unwrap());
    assert_eq!(described["format"], 1);
    // A copied weights file still names the stage and the artifact it came from.
    assert_eq!(described["stage"], "train/test");
    assert_eq!(described["fingerprint"], "0123abcd");
    assert_eq!(model.model_file().fingerprint, "0123abcd");
}

#[test]
fn an_unreadable_checkpoint_is_set_aside_and_the_training_starts_over() {
    let tmp = tempfile::tempdir().unwrap();
    common::write_dataset(&tmp.path().join("data"), 12);
    let params = common::tiny_params(serde_json::json!({"model": "gru"}));
    let p: TrainParams = serde_json::from_value(params.clone()).unwrap();
    let whole = common::context(&tmp.path().join("data"), tmp.path().join("whole"), params.clone());
    TrainStage.run(&whole).unwrap();
    let weights = |ctx: &stage_api::StageContext| std::fs::read(ctx.out("weights.safetensors")).unwrap();
    let tensors_of = |dir: &std::path::Path| {
        std::fs::read_dir(dir).unwrap().flatten().map(|e| e.path()).find(|f| f.to_string_lossy().ends_with(".safetensors")).unwrap()
    };
    // Three ways a checkpoint breaks: its tensors overwritten, its tensors deleted, its record
    // truncated. Each time the broken files are kept aside and the result is the uninterrupted one.
    type Damage = fn(&std::path::Path, &std::path::Path);
    let damages: [(&str, Damage); 3] = [
        ("overwritten", |_, t| std::fs::write(t, vec![0xFF; 4096]).unwrap()),
        ("deleted", |_, t| std::fs::remove_file(t).unwrap()),
        ("truncated record", |dir, _| std::fs::write(dir.join("checkpoint.json"), b"{\"step\": 1").unwrap()),
    ];
    for (what, damage) in damages {
        let mut parts = common::context(&tmp.path().join("data"), tmp.path().join(format!("parts-{what}")), params.clone());
        let lines = std::sync::Arc::new(std::sync::Mutex::new(Vec::<String>::new()));
        let sink = lines.clone();
        parts.log_sink = std::sync::Arc::new(move |l: &str| sink.lock().unwrap().push(l.to_string()));
        assert_eq!(train(&parts, &p, Some(15)).unwrap(), Outcome::Stopped(15));
        damage(&parts.checkpoint_dir, &tensors_of(&parts.checkpoint_dir));
        assert_eq!(train(&parts, &p, None).unwrap(), Outcome::Finished, "{what}");
        let log = lines.lock().unwrap().join("\n");
        let aside = stage_model::checkpoint::set_aside_path(&parts.checkpoint_dir);
        assert!(log.contains("cannot be read") && log.contains(&aside.display().to_string()), "{what}: {log}");
        assert!(aside.join("checkpoint.json").exists(), "{what}: the broken checkpoint was not kept");
        assert!(weights(&whole) == weights(&parts), "{what}: the restarted training differs from an uninterrupted one");
        assert_eq!(losses(&whole.out_dir), losses(&parts.out_dir), "{what}");
    }
}

#[test]
fn input_noise_perturbs_the_fed_velocities_and_keeps_input_plus_target_on_the_next_frame() {
    use stage_model::data::dataset::TrainingSet;
    let tmp = tempfile::tempdir().unwrap();
    common::write_dataset(&tmp.path().join("data"), 12);
    let data = TrainingSet::load(&tmp.path().join("data")).unwrap();
    let mut norm = stage_model::train::fit_normaliser(&data);
    norm.fit_rms(data.train.iter().map(|s| s.frames.as_slice()));
    let maker = common::batch_maker(&data, norm, None);
    let sims: Vec<_> = data.train.iter().take(4).collect();
    let starts: Vec<Vec<usize>> = sims.iter().map(|_| vec![0, 1]).collect();
    let rng = || stage_api::rng::stream(3, "test", 0);
    let batch = |noise: Option<f64>| {
        let (mut r, mut n) = (rng(), rng());
        let b = maker.sequences(&sims, &starts, Some((8, &mut r)), noise.map(|s| (s, &mut n))).unwrap();
        (b.vel.to_vec3::<f32>().unwrap(), b.delta.to_vec3::<f32>().unwrap())
    };
    let (vel, delta) = batch(None);
    let (nvel, ndelta) = batch(Some(0.5));
    let (vin, dout) = (norm.input_rms, norm.delta_rms);
    let mut dev = Vec::new();
    for k in 0..vel.len() {
        for r in 0..vel[k].len() {
            for d in 0..3 {
                // Input plus target change is the next frame's velocity, with or without noise.
                let next = |v: &[Vec<Vec<f32>>], c: &[Vec<Vec<f32>>]| v[k][r][d] as f64 * vin[d] + c[k][r][d] as f64 * dout[d];
                assert!((next(&vel, &delta) - next(&nvel, &ndelta)).abs() < 1e-5, "step {k} row {r} dim {d}");
                dev.push((nvel[k][r][d] - vel[k][r][d]) as f64 * vin[d] / dout[d]);
            }
            // The pose targets are the data's.
            assert_eq!(delta[k][r][3..], ndelta[k][r][3..]);
        }
    }
    // Uniform noise of standard deviation 0.5 (in per-frame units): bounded by 0.5·√3, spread.
    let rms = (dev.iter().map(|x| x * x).sum::<f64>() / dev.len() as f64).sqrt();
    assert!(dev.iter().all(|x| x.abs() <= 0.5 * 3f64.sqrt() + 1e-4), "{dev:?}");
    assert!((0.35..0.65).contains(&rms), "noise rms {rms} from {} draws", dev.len());
    // Same streams, same noise.
    assert_eq!(batch(Some(0.5)), (nvel, ndelta));
}

#[test]
fn input_noise_needs_standardised_step_models() {
    let tmp = tempfile::tempdir().unwrap();
    common::write_dataset(&tmp.path().join("data"), 12);
    let bad = serde_json::json!({"input_noise": 0.5}).as_object().unwrap().clone();
    let err = stage_api::normalize_params::<TrainParams>(&bad).unwrap_err().to_string();
    assert!(err.contains("input_noise") && err.contains("standardise"), "{err}");
    // With standardise it trains, and differs from the noise-free training.
    let run = |noise: f64| {
        let params = common::tiny_params(serde_json::json!({"input_noise": noise, "standardise": true, "steps": 10}));
        let ctx = common::context(&tmp.path().join("data"), tmp.path().join(format!("noise-{noise}")), params);
        TrainStage.run(&ctx).unwrap();
        losses(&ctx.out_dir)
    };
    assert_ne!(run(0.5), run(0.0));
}
