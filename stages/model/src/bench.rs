//! Benchmark of a training step (forward, backward, Adam) at B = 64, m = 15 and the paper's
//! widths, for each variant, point count, thread count and encoder work-sharing scheme, plus
//! rollout throughput, on the CPU or a CUDA device. Not a test: `pipeline bench train` prints its
//! table. Its synthetic batches and seeded networks also serve the check of the plain-op graph.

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
use crate::trained::{State, TrainedModel};
use crate::ModelError;

const BATCH: usize = 64;
const WINDOW: usize = 15;
const TIMED_STEPS: usize = 9;
const ROLLOUT_BATCH: usize = 256;
const ROLLOUT_STEPS: usize = 25;

/// The report's variants: (label, model, layers).
pub(crate) const VARIANTS: [(&str, Variant, usize); 6] = [
    ("rnn", Variant::Rnn, 1),
    ("gru", Variant::Gru, 1),
    ("lstm1", Variant::Lstm, 1),
    ("lstm3", Variant::Lstm, 3),
    ("mlp", Variant::Mlp, 4),
    ("no_rnn", Variant::NoRnn, 4),
];

pub(crate) fn config(model: Variant, layers: usize, points: usize) -> ModelConfig {
    let p = TrainParams { model, layers: Some(layers), points, ..TrainParams::default() };
    ModelConfig::from_params(&p)
}

fn uniform(shape: &[usize], scale: f32, rng: &mut impl Rng, dev: &Device) -> Result<Tensor, ModelError> {
    let n: usize = shape.iter().product();
    let v: Vec<f32> = (0..n).map(|_| scale * (2.0 * rng.random::<f32>() - 1.0)).collect();
    Ok(Tensor::from_vec(v, shape, dev)?)
}

pub(crate) enum Batch {
    Seq(SeqBatch),
    Final(FinalBatch),
}

/// Random data of the right shapes on `dev`: `BATCH / share` clouds of `points`, `share` windows
/// each. The values are drawn on the host, so every device gets the same batch.
pub(crate) fn batch(variant: Variant, points: usize, share: usize, dev: &Device) -> Result<Batch, ModelError> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let clouds_n = BATCH / share;
    let clouds = uniform(&[clouds_n, points, 3], 1.0, &mut rng, dev)?;
    let sim_ids = (0..BATCH as i64).collect();
    Ok(if !crate::objective::of(variant).predicts_steps() {
        Batch::Final(FinalBatch {
            clouds,
            vel: uniform(&[BATCH, VEL_DIMS], 1.0, &mut rng, dev)?,
            target: uniform(&[BATCH, FINAL_DIMS], 1.0, &mut rng, dev)?,
            sim_ids,
        })
    } else {
        let owner: Vec<u32> = (0..BATCH as u32).map(|r| r / share as u32).collect();
        Batch::Seq(SeqBatch {
            clouds,
            owner: Tensor::from_vec(owner, BATCH, dev)?,
            vel: uniform(&[WINDOW, BATCH, VEL_DIMS], 1.0, &mut rng, dev)?,
            delta: uniform(&[WINDOW, BATCH, STATE_DIMS], 0.1, &mut rng, dev)?,
            sim_ids,
        })
    })
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The training loss of `b` under `net` in training mode (batch statistics, as a step sees them).
pub(crate) fn step_loss(net: &Network, b: &Batch) -> Result<Tensor, ModelError> {
    let mode = Mode::Train { bn_decay: 0.9 };
    Ok(match b {
        Batch::Seq(s) => sequence_loss(net, s, mode, 0.0)?,
        Batch::Final(f) => final_loss(net, f, mode)?,
    })
}

/// Median ms of a training step, and the loss of the first step (seeded weights, seeded batch:
/// the same on every device, so devices can be compared by it).
fn time_step(variant: Variant, layers: usize, points: usize, share: usize, dev: &Device) -> Result<(f64, f64), ModelError> {
    let net = Network::init(&config(variant, layers, points), 0, DType::F32, dev)?;
    let mut adam = Adam::new(net.store.trainable())?;
    let b = batch(variant, points, share, dev)?;
    let mut times = Vec::new();
    let mut first = f64::NAN;
    for i in 0..=TIMED_STEPS {
        let t = Instant::now();
        let loss = step_loss(&net, &b)?;
        let grads = loss.backward()?;
        adam.step(&grads, 1e-4)?;
        drop(grads);
        // A GPU runs the step asynchronously: wait for it before reading the clock.
        dev.synchronize()?;
        // The first step warms up the allocator and the thread pool (or the GPU's kernels).
        if i > 0 {
            times.push(t.elapsed().as_secs_f64() * 1e3);
        } else {
            first = loss.to_dtype(DType::F64)?.to_scalar::<f64>()?;
        }
    }
    Ok((median(times), first))
}

/// `net` as a trained model with unit normalisation, for timing and checking its inference.
pub(crate) fn untrained_model(net: Network, config: ModelConfig) -> TrainedModel {
    let norm = Normaliser {
        com_max: 1.0,
        total_rot_max: 1.0,
        init_vel_max: 1.0,
        init_angvel_max: 1.0,
        pc_max: 1.0,
        frame_dt: 0.0,
        input_rms: [1.0; 3],
        delta_rms: [1.0; 6],
    };
    let file = ModelFile {
        format: FORMAT,
        trainable_parameters: net.store.parameter_count(),
        config,
        normaliser: norm,
        window: WINDOW,
        steps: 0,
        train_simulations: 0,
        val_simulations: 0,
        final_loss: f64::NAN,
        final_val_loss: None,
        loss: "gaussian_nll".into(),
        params: TrainParams::default(),
        stage: "bench".into(),
        fingerprint: String::new(),
    };
    TrainedModel::from_parts(net, file)
}

/// `n` seeded random clouds of `points` and a common initial state, for rollouts.
pub(crate) fn rollout_inputs(n: usize, points: usize) -> (Vec<Vec<[f32; 3]>>, Vec<State>) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
    let clouds = (0..n).map(|_| (0..points).map(|_| std::array::from_fn(|_| 2.0 * rng.random::<f32>() - 1.0)).collect()).collect();
    (clouds, vec![[1.0, 0.5, 1.0, 0.0, 0.0, 0.0]; n])
}

/// Mean-rollout throughput, trajectories per second.
fn time_rollout(variant: Variant, layers: usize, points: usize, dev: &Device) -> Result<f64, ModelError> {
    let cfg = config(variant, layers, points);
    let net = Network::init(&cfg, 0, DType::F32, dev)?;
    let model = untrained_model(net, cfg);
    let (clouds, init) = rollout_inputs(ROLLOUT_BATCH, points);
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
/// pass), the first step's loss, and the rollout throughput, on `device` (`cpu` or `cuda:N`).
/// `variant` is one of rnn, gru, lstm1, lstm3, mlp, no_rnn; another is an input error naming them.
pub fn bench_train(variant: Option<&str>, points: Option<usize>, threads: Option<usize>, device: &str) -> Result<String, ModelError> {
    crate::process::tune_process();
    let variants: Vec<_> = VARIANTS.iter().filter(|v| variant.is_none_or(|name| name == v.0)).collect();
    if variants.is_empty() {
        let names: Vec<_> = VARIANTS.iter().map(|v| v.0).collect();
        return Err(ModelError::Input(format!("unknown variant `{}`; expected one of {}", variant.unwrap_or_default(), names.join(", "))));
    }
    let dev = crate::device::device(device)?;
    let point_list = points.map(|p| vec![p]).unwrap_or_else(|| vec![1024, 256]);
    let thread_list = threads.map(|t| vec![t]).unwrap_or_else(|| vec![1, 2]);
    let mut out = String::new();
    // The floor of each thread count: the step's matrix FLOPs at the best square fp32 product rate
    // this machine reaches with the same kernel (a CPU's floor; on another device, none).
    let mut rates = Vec::new();
    if dev.is_cpu() {
        for &t in &thread_list {
            if let Ok(pool) = rayon::ThreadPoolBuilder::new().num_threads(t).build() {
                let r = pool.install(crate::floor::gemm_rate);
                let _ = writeln!(out, "best square fp32 matrix product, {t} thread(s): {r:.1} GFLOP/s");
                rates.push((t, r));
            }
        }
        out.push('\n');
    }
    let _ = writeln!(
        out,
        "training step on {device}, B = {BATCH}, m = {WINDOW}, paper widths; median of {TIMED_STEPS} steps (ms); first loss: the paper computation's first step (seeded weights and batch); rollout: {ROLLOUT_BATCH} trajectories × {ROLLOUT_STEPS} steps, mean\n"
    );
    let _ = writeln!(
        out,
        "{:<8} {:>6} {:>7} {:>22} {:>22} {:>14} {:>16} {:>20} {:>20}",
        "variant",
        "points",
        "threads",
        "paper (1 window/pass)",
        "shared (4 windows/pass)",
        "first loss",
        "rollout traj/s",
        "paper: GFLOP, floor",
        "shared: GFLOP, floor"
    );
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
                let row = pool.install(|| -> Result<(f64, f64, Option<f64>, Option<f64>), ModelError> {
                    let (paper, first) = time_step(model, layers, p, 1, &dev)?;
                    let shared =
                        if !crate::objective::of(model).predicts_steps() { None } else { Some(time_step(model, layers, p, 4, &dev)?.0) };
                    let roll =
                        if !crate::objective::of(model).predicts_steps() { None } else { Some(time_rollout(model, layers, p, &dev)?) };
                    Ok((paper, first, shared, roll))
                });
                let fmt = |v: Option<f64>, d: usize| v.map(|x| format!("{x:.d$}")).unwrap_or_else(|| "—".into());
                // GFLOP of the step, its floor (ms) at the measured rate, and the step's time over it.
                let rate = rates.iter().find(|(n, _)| *n == t).map(|r| r.1);
                let cfg = config(model, layers, p);
                let floor = |share: usize, ms: Option<f64>| {
                    let gflop = crate::floor::step_flops(&cfg, BATCH / share, BATCH, WINDOW) / 1e9;
                    match (rate, ms) {
                        (Some(r), Some(ms)) => format!("{gflop:.2}, {:.0} ms ({:.2}x)", 1e3 * gflop / r, ms / (1e3 * gflop / r)),
                        _ => format!("{gflop:.2}"),
                    }
                };
                let _ = match row {
                    Ok((paper, first, shared, roll)) => writeln!(
                        out,
                        "{name:<8} {p:>6} {t:>7} {:>22} {:>22} {:>14} {:>16} {:>20} {:>20}",
                        format!("{paper:.0}"),
                        fmt(shared, 0),
                        format!("{first:.7e}"),
                        fmt(roll, 0),
                        floor(1, Some(paper)),
                        if !crate::objective::of(model).predicts_steps() { "—".into() } else { floor(4, shared) }
                    ),
                    Err(e) => writeln!(out, "{name:<8} {p:>6} {t:>7} failed: {e}"),
                };
            }
        }
    }
    Ok(out)
}
