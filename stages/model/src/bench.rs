//! Benchmark of a training step (forward, backward, Adam) at B = 64, m = 15 and the paper's
//! widths, for each variant, point count, thread count and encoder work-sharing scheme, plus
//! rollout throughput. Not a test: `pipeline bench train` prints its table.

use std::fmt::Write;
use std::time::Instant;

use candle_core::{DType, Device, Tensor};
use rand::{Rng, SeedableRng};

use crate::config::{ModelConfig, FINAL_DIMS, STATE_DIMS, VEL_DIMS};
use crate::data::batch::{FinalBatch, SeqBatch};
use crate::layers::Mode;
use crate::losses::{final_loss, sequence_loss};
use crate::model_file::{ModelFile, FORMAT};
use crate::network::Network;
use crate::normalise::Normaliser;
use crate::optim::Adam;
use crate::params::{TrainParams, Variant};
use crate::trained::TrainedModel;
use crate::ModelError;

const BATCH: usize = 64;
const WINDOW: usize = 15;
const TIMED_STEPS: usize = 9;
const ROLLOUT_BATCH: usize = 256;
const ROLLOUT_STEPS: usize = 25;

/// The report's variants: (label, model, layers).
const VARIANTS: [(&str, Variant, usize); 6] = [
    ("rnn", Variant::Rnn, 1),
    ("gru", Variant::Gru, 1),
    ("lstm1", Variant::Lstm, 1),
    ("lstm3", Variant::Lstm, 3),
    ("mlp", Variant::Mlp, 4),
    ("no_rnn", Variant::NoRnn, 4),
];

fn config(model: Variant, layers: usize, points: usize) -> ModelConfig {
    let p = TrainParams { model, layers: Some(layers), points, ..TrainParams::default() };
    ModelConfig::from_params(&p)
}

fn uniform(shape: &[usize], scale: f32, rng: &mut impl Rng) -> Result<Tensor, ModelError> {
    let n: usize = shape.iter().product();
    let v: Vec<f32> = (0..n).map(|_| scale * (2.0 * rng.random::<f32>() - 1.0)).collect();
    Ok(Tensor::from_vec(v, shape, &Device::Cpu)?)
}

enum Batch {
    Seq(SeqBatch),
    Final(FinalBatch),
}

/// Random data of the right shapes: `BATCH / share` clouds of `points`, `share` windows each.
fn batch(variant: Variant, points: usize, share: usize) -> Result<Batch, ModelError> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let clouds_n = BATCH / share;
    let clouds = uniform(&[clouds_n, points, 3], 1.0, &mut rng)?;
    let sim_ids = (0..BATCH as i64).collect();
    Ok(if variant == Variant::NoRnn {
        Batch::Final(FinalBatch {
            clouds,
            vel: uniform(&[BATCH, VEL_DIMS], 1.0, &mut rng)?,
            target: uniform(&[BATCH, FINAL_DIMS], 1.0, &mut rng)?,
            sim_ids,
        })
    } else {
        let owner: Vec<u32> = (0..BATCH as u32).map(|r| r / share as u32).collect();
        Batch::Seq(SeqBatch {
            clouds,
            owner: Tensor::from_vec(owner, BATCH, &Device::Cpu)?,
            vel: uniform(&[WINDOW, BATCH, VEL_DIMS], 1.0, &mut rng)?,
            delta: uniform(&[WINDOW, BATCH, STATE_DIMS], 0.1, &mut rng)?,
            sim_ids,
        })
    })
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Median ms of a training step.
fn time_step(variant: Variant, layers: usize, points: usize, share: usize) -> Result<f64, ModelError> {
    let net = Network::init(&config(variant, layers, points), 0, DType::F32, &Device::Cpu)?;
    let mut adam = Adam::new(net.store.trainable())?;
    let b = batch(variant, points, share)?;
    let mode = Mode::Train { bn_decay: 0.9 };
    let mut times = Vec::new();
    for i in 0..=TIMED_STEPS {
        let t = Instant::now();
        let loss = match &b {
            Batch::Seq(s) => sequence_loss(&net, s, mode, 0.0)?,
            Batch::Final(f) => final_loss(&net, f, mode)?,
        };
        let grads = loss.backward()?;
        adam.step(&grads, 1e-4)?;
        drop(grads);
        // The first step warms up the allocator and the thread pool.
        if i > 0 {
            times.push(t.elapsed().as_secs_f64() * 1e3);
        }
    }
    Ok(median(times))
}

/// Mean-rollout throughput, trajectories per second.
fn time_rollout(variant: Variant, layers: usize, points: usize) -> Result<f64, ModelError> {
    let cfg = config(variant, layers, points);
    let net = Network::init(&cfg, 0, DType::F32, &Device::Cpu)?;
    let norm = Normaliser { com_max: 1.0, total_rot_max: 1.0, init_vel_max: 1.0, init_angvel_max: 1.0, pc_max: 1.0, frame_dt: 0.0, input_rms: [1.0; 3], delta_rms: [1.0; 6] };
    let file = ModelFile {
        format: FORMAT,
        config: cfg,
        normaliser: norm,
        window: WINDOW,
        steps: 0,
        trainable_parameters: net.store.parameter_count(),
        train_simulations: 0,
        val_simulations: 0,
        final_loss: f64::NAN,
        final_val_loss: None,
        loss: "gaussian_nll".into(),
        params: TrainParams::default(),
        stage: "bench".into(),
        fingerprint: String::new(),
    };
    let model = TrainedModel::from_parts(net, file);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
    let clouds: Vec<Vec<[f32; 3]>> = (0..ROLLOUT_BATCH)
        .map(|_| (0..points).map(|_| std::array::from_fn(|_| 2.0 * rng.random::<f32>() - 1.0)).collect())
        .collect();
    let init: Vec<_> = (0..ROLLOUT_BATCH).map(|_| [1.0, 0.5, 1.0, 0.0, 0.0, 0.0]).collect();
    let mut times = Vec::new();
    for _ in 0..3 {
        let t = Instant::now();
        model.rollout_mean(&clouds, &init, ROLLOUT_STEPS)?;
        times.push(t.elapsed().as_secs_f64());
    }
    Ok(ROLLOUT_BATCH as f64 / median(times))
}

/// Prints one row per (variant, points, threads, scheme): the paper's computation (every window
/// its own encoder pass) and the shared scheme training uses by default (4 windows per encoder
/// pass), and the rollout throughput. `variant` is one of rnn, gru, lstm1, lstm3, mlp, no_rnn.
pub fn bench_train(variant: Option<&str>, points: Option<usize>, threads: Option<usize>) -> String {
    crate::process::tune_process();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "training step, B = {BATCH}, m = {WINDOW}, paper widths; median of {TIMED_STEPS} steps (ms); rollout: {ROLLOUT_BATCH} trajectories × {ROLLOUT_STEPS} steps, mean\n"
    );
    let _ = writeln!(out, "{:<8} {:>6} {:>7} {:>22} {:>22} {:>16}", "variant", "points", "threads", "paper (1 window/pass)", "shared (4 windows/pass)", "rollout traj/s");
    let variants: Vec<_> = VARIANTS.iter().filter(|v| variant.is_none_or(|name| name == v.0)).collect();
    if variants.is_empty() {
        let names: Vec<_> = VARIANTS.iter().map(|v| v.0).collect();
        let _ = writeln!(out, "unknown variant {variant:?}; one of {names:?}");
        return out;
    }
    let point_list = points.map(|p| vec![p]).unwrap_or_else(|| vec![1024, 256]);
    let thread_list = threads.map(|t| vec![t]).unwrap_or_else(|| vec![1, 2]);
    for &(name, model, layers) in variants {
        for &p in &point_list {
            for &t in &thread_list {
                let pool = match rayon::ThreadPoolBuilder::new().num_threads(t).build() {
                    Ok(pool) => pool,
                    Err(e) => {
                        let _ = writeln!(out, "cannot build a pool of {t} threads: {e}");
                        continue;
                    }
                };
                let row = pool.install(|| -> Result<(f64, Option<f64>, Option<f64>), ModelError> {
                    let paper = time_step(model, layers, p, 1)?;
                    let shared = if model == Variant::NoRnn { None } else { Some(time_step(model, layers, p, 4)?) };
                    let roll = if model == Variant::NoRnn { None } else { Some(time_rollout(model, layers, p)?) };
                    Ok((paper, shared, roll))
                });
                let fmt = |v: Option<f64>, d: usize| v.map(|x| format!("{x:.d$}")).unwrap_or_else(|| "—".into());
                let _ = match row {
                    Ok((paper, shared, roll)) => writeln!(
                        out,
                        "{name:<8} {p:>6} {t:>7} {:>22} {:>22} {:>16}",
                        format!("{paper:.0}"),
                        fmt(shared, 0),
                        fmt(roll, 0)
                    ),
                    Err(e) => writeln!(out, "{name:<8} {p:>6} {t:>7} failed: {e}"),
                };
            }
        }
    }
    out
}
