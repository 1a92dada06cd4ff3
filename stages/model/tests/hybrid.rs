//! The hybrid (`physics_prior`): trained on the residual of a fitted physics, it is fed the
//! physics' change, and with a zero correction it is exactly the physics, in rollouts and in
//! teacher forcing, in the heading frame as in the world.

mod common;

use std::collections::HashMap;
use std::path::Path;

use stage_api::{Stage, StageError};
use stage_baseline::stage::{Fitted, BASELINE_FILE};
use stage_baseline::{Coefficients, Physics};
use stage_model::data::dataset::TrainingSet;
use stage_model::prior::PhysicsPrior;
use stage_model::{TrainStage, TrainedModel};

/// A baseline artifact with fixed coefficients, as the `baseline` stage writes it.
fn write_baseline(dir: &Path) {
    std::fs::create_dir_all(dir).unwrap();
    let fitted = Fitted {
        coefficients: Coefficients::default(),
        support_points: 8,
        fit_loss_m2: 0.0,
        fit_simulations: 0,
        fit_horizon: 0,
        one_step_sd: [0.01; 6],
        test: Vec::new(),
        test_simulations: 0,
    };
    std::fs::write(dir.join(BASELINE_FILE), serde_json::to_string(&fitted).unwrap()).unwrap();
}

/// Trains a tiny hybrid (heading frame on, so the physics runs through the frame change).
fn trained_hybrid(root: &Path) -> std::path::PathBuf {
    common::write_dataset(&root.join("data"), 20);
    write_baseline(&root.join("physics"));
    let params = common::tiny_params(serde_json::json!({"steps": 30, "physics_prior": true, "heading_frame": true}));
    let mut ctx = common::context(&root.join("data"), root.join("out"), params);
    ctx.inputs.insert("physics".into(), vec![root.join("physics")]);
    TrainStage.run(&ctx).unwrap();
    ctx.out_dir.clone()
}

/// The model of `dir` with its output layer zeroed: it predicts no correction at all.
fn without_correction(dir: &Path) -> TrainedModel {
    let path = dir.join("weights.safetensors");
    let tensors = candle_core::safetensors::load(&path, &candle_core::Device::Cpu).unwrap();
    let zeroed: HashMap<String, candle_core::Tensor> =
        tensors.into_iter().map(|(k, t)| if k.starts_with("output") { (k, t.zeros_like().unwrap()) } else { (k, t) }).collect();
    candle_core::safetensors::save(&zeroed, &path).unwrap();
    TrainedModel::load(dir, "cpu").unwrap()
}

#[test]
fn a_hybrid_without_correction_is_its_physics() {
    let tmp = tempfile::tempdir().unwrap();
    let out = trained_hybrid(tmp.path());
    let file: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("model.json")).unwrap()).unwrap();
    assert_eq!(file["config"]["physics_prior"]["support_points"], 8, "the model carries its physics");
    let m = without_correction(&out);
    let physics = Physics::load(&tmp.path().join("physics")).unwrap();
    let data = TrainingSet::load(&tmp.path().join("data")).unwrap();
    let sims = &data.train[..4];
    let clouds: Vec<_> = sims.iter().map(|s| m.prepare_cloud(&data.clouds[s.cloud], s.scale)).collect();
    let init: Vec<_> = sims.iter().map(|s| s.frames[0]).collect();
    let rolled = m.rollout_mean(&clouds, &init, 8).unwrap();
    let trajectories: Vec<Vec<_>> = sims.iter().map(|s| s.frames[..6].to_vec()).collect();
    let forced = m.teacher_forced(&clouds, &trajectories).unwrap();
    let mut moved = 0.0;
    for (i, cloud) in clouds.iter().enumerate() {
        let expected = physics.rollout_mean(cloud, &init[i], 8);
        for (k, (a, b)) in rolled[i].iter().zip(&expected).enumerate() {
            assert!(a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-6), "trajectory {i} step {k}: {a:?} against the physics' {b:?}");
        }
        moved += (expected[8][3] - expected[0][3]).hypot(expected[8][4] - expected[0][4]);
        let (steps, _) = physics.teacher_forced(cloud, &trajectories[i]);
        for (a, b) in forced.means[i].iter().zip(&steps) {
            assert!(a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-6), "trajectory {i}: {a:?} against the physics' {b:?}");
        }
    }
    assert!(moved > 1.0, "the physics moves the objects (the check is not of a standing start): {moved} m");
}

#[test]
fn a_hybrid_is_fed_the_physics_change_and_learns_the_rest() {
    let tmp = tempfile::tempdir().unwrap();
    common::write_dataset(&tmp.path().join("data"), 12);
    write_baseline(&tmp.path().join("physics"));
    let prior = PhysicsPrior::load(&tmp.path().join("physics")).unwrap();
    let mut data = TrainingSet::load(&tmp.path().join("data")).unwrap();
    data.with_prior(&prior, 16);
    let norm = stage_model::train::fit_normaliser(&data);
    let maker = common::batch_maker(&data, norm, Some(&prior));
    let sims: Vec<_> = data.train.iter().take(4).collect();
    let starts: Vec<Vec<usize>> = sims.iter().map(|_| vec![0, 2]).collect();
    let b = maker.sequences::<rand_chacha::ChaCha8Rng>(&sims, &starts, None, None).unwrap();
    let (vel, delta) = (b.vel.to_vec3::<f32>().unwrap(), b.delta.to_vec3::<f32>().unwrap());
    assert_eq!(vel[0][0].len(), 9, "three velocities, then the physics' change of the six state dimensions");
    let dout = norm.delta_rms;
    let mut physics_moves = 0.0;
    for (row, (s, start)) in sims.iter().flat_map(|s| [(s, 0usize), (s, 2)]).enumerate() {
        let w = stage_model::data::windows::cut(&s.frames, start, 6);
        for k in 0..5 {
            let (now, next) = (norm.to_normalised(&w[k]), norm.to_normalised(&w[k + 1]));
            for d in 0..6 {
                // Fed physics change plus target residual is the true change.
                let sum = (vel[k][row][3 + d] as f64 + delta[k][row][d] as f64) * dout[d];
                assert!((sum - (next[d] - now[d])).abs() < 1e-5, "row {row} step {k} dim {d}");
            }
            physics_moves += (vel[k][row][3] as f64).abs();
        }
    }
    assert!(physics_moves > 0.1, "the physics' change is fed, not zeros");
}

#[test]
fn the_physics_input_goes_with_physics_prior_and_only_with_it() {
    let tmp = tempfile::tempdir().unwrap();
    common::write_dataset(&tmp.path().join("data"), 10);
    write_baseline(&tmp.path().join("physics"));
    let without =
        common::context(&tmp.path().join("data"), tmp.path().join("a"), common::tiny_params(serde_json::json!({"physics_prior": true})));
    let err = TrainStage.run(&without).unwrap_err();
    assert!(matches!(&err, StageError::Input { slot, reason } if slot == "physics" && reason.contains("exactly one")), "{err}");
    let mut stray = common::context(&tmp.path().join("data"), tmp.path().join("b"), common::tiny_params(serde_json::json!({})));
    stray.inputs.insert("physics".into(), vec![tmp.path().join("physics")]);
    let err = TrainStage.run(&stray).unwrap_err();
    assert!(matches!(&err, StageError::Input { slot, reason } if slot == "physics" && reason.contains("without")), "{err}");
    let p = serde_json::json!({"physics_prior": true, "model": "no_rnn"});
    assert!(stage_api::normalize_params::<stage_model::TrainParams>(p.as_object().unwrap()).is_err());
    let p = serde_json::json!({"prior_residual": false});
    let err = stage_api::normalize_params::<stage_model::TrainParams>(p.as_object().unwrap()).unwrap_err();
    assert!(err.to_string().contains("prior_residual"), "{err}");
}

#[test]
fn with_prior_residual_false_the_physics_is_an_input_and_no_offset() {
    let tmp = tempfile::tempdir().unwrap();
    common::write_dataset(&tmp.path().join("data"), 20);
    write_baseline(&tmp.path().join("physics"));
    let params = common::tiny_params(serde_json::json!({"steps": 6, "physics_prior": true, "prior_residual": false}));
    let mut ctx = common::context(&tmp.path().join("data"), tmp.path().join("out"), params);
    ctx.inputs.insert("physics".into(), vec![tmp.path().join("physics")]);
    TrainStage.run(&ctx).unwrap();
    let file: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(ctx.out_dir.join("model.json")).unwrap()).unwrap();
    assert_eq!(file["config"]["physics_prior"]["residual"], false, "the model says what its prediction is");

    // Fed the physics' change, its targets are the whole true change.
    let prior = PhysicsPrior { residual: false, ..PhysicsPrior::load(&tmp.path().join("physics")).unwrap() };
    let mut data = TrainingSet::load(&tmp.path().join("data")).unwrap();
    data.with_prior(&prior, 16);
    let norm = stage_model::train::fit_normaliser(&data);
    let maker = common::batch_maker(&data, norm, Some(&prior));
    let sims: Vec<_> = data.train.iter().take(4).collect();
    let starts: Vec<Vec<usize>> = sims.iter().map(|_| vec![1]).collect();
    let b = maker.sequences::<rand_chacha::ChaCha8Rng>(&sims, &starts, None, None).unwrap();
    let (vel, delta) = (b.vel.to_vec3::<f32>().unwrap(), b.delta.to_vec3::<f32>().unwrap());
    assert_eq!(vel[0][0].len(), 9, "the physics' change is still fed");
    let mut physics_moves = 0.0;
    for (row, s) in sims.iter().enumerate() {
        let w = stage_model::data::windows::cut(&s.frames, 1, 6);
        for k in 0..5 {
            let (now, next) = (norm.to_normalised(&w[k]), norm.to_normalised(&w[k + 1]));
            for d in 0..6 {
                let target = delta[k][row][d] as f64 * norm.delta_rms[d];
                assert!((target - (next[d] - now[d])).abs() < 1e-5, "row {row} step {k} dim {d}");
            }
            physics_moves += (vel[k][row][3] as f64).abs();
        }
    }
    assert!(physics_moves > 0.1, "the physics' change is fed, not zeros");

    // With its output zeroed it predicts no change at all: nothing is added to its prediction.
    let m = without_correction(&ctx.out_dir);
    let clouds: Vec<_> = sims.iter().map(|s| m.prepare_cloud(&data.clouds[s.cloud], s.scale)).collect();
    let init: Vec<_> = sims.iter().map(|s| s.frames[0]).collect();
    for (i, traj) in m.rollout_mean(&clouds, &init, 4).unwrap().iter().enumerate() {
        for s in traj {
            assert!(s.iter().zip(&init[i]).all(|(a, b)| (a - b).abs() < 1e-6), "trajectory {i}: {s:?} moved from {:?}", init[i]);
        }
    }
}
