//! The training loop: seeded batches from the training split, Adam with the scheduled learning
//! rate, periodic validation and checkpoints, and the outputs (weights, model description, loss
//! curve) once the last step is done.

use std::time::Instant;

use candle_core::DType;
use rand::seq::SliceRandom;
use stage_api::rng::stream;
use stage_api::{StageContext, StageError};

use crate::checkpoint::{self, Checkpoint};
use crate::config::ModelConfig;
use crate::data::batch::BatchMaker;
use crate::data::dataset::{Sim, TrainingSet};
use crate::data::sampler::Sampler;
use crate::data::windows::random_start;
use crate::device::device;
use crate::history::{self, LossRow};
use crate::layers::Mode;
use crate::losses::scalar;
use crate::model_file::{ModelFile, FORMAT, LOSS_PARQUET};
use crate::network::Network;
use crate::normalise::Normaliser;
use crate::objective;
use crate::optim::Adam;
use crate::params::TrainParams;
use crate::plot::plot_losses;
use crate::prior::PhysicsPrior;
use crate::schedule::{bn_decay, learning_rate};

/// How a call to `train` ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// All steps done and the outputs written.
    Finished,
    /// Stopped (as asked) after this many steps, with a checkpoint written.
    Stopped(usize),
}

/// The normalisation constants of a dataset's training split.
pub fn fit_normaliser(data: &TrainingSet) -> Normaliser {
    let mut objects: Vec<usize> = data.train.iter().map(|s| s.cloud).collect();
    objects.sort_unstable();
    objects.dedup();
    Normaliser::fit(
        data.train.iter().map(|s| s.frames.as_slice()),
        objects.iter().map(|&o| data.clouds[o].as_slice()),
        data.train.iter().map(|s| s.scale),
    )
}

/// Fixed validation windows: up to `val_windows` validation simulations (seeded choice), one
/// window each at a seeded start.
struct Validation<'a> {
    sims: Vec<&'a Sim>,
    starts: Vec<usize>,
}

impl<'a> Validation<'a> {
    fn new(data: &'a TrainingSet, p: &TrainParams, seed: u64) -> Self {
        let mut sims: Vec<&Sim> = data.val.iter().collect();
        sims.shuffle(&mut stream(seed, "val", 0));
        sims.truncate(p.val_windows);
        let mut rng = stream(seed, "val", 1);
        let starts = sims.iter().map(|s| random_start(s.frames.len() + p.rest_frames, p.window + 1, &mut rng)).collect();
        Validation { sims, starts }
    }

    /// Mean loss over the validation windows with the running batch-norm statistics.
    fn loss(&self, net: &Network, maker: &BatchMaker, p: &TrainParams) -> Result<Option<f64>, StageError> {
        if self.sims.is_empty() {
            return Ok(None);
        }
        let mut total = 0.0;
        for (chunk, starts) in self.sims.chunks(p.batch).zip(self.starts.chunks(p.batch)) {
            let l = objective::of(p.model).validation_loss(net, maker, chunk, starts)?;
            total += scalar(&l)? * chunk.len() as f64;
        }
        Ok(Some(total / self.sims.len() as f64))
    }
}

/// The stage's dataset, in heading frames if asked, and the normaliser fitted on its training
/// split.
fn load_data(ctx: &StageContext, p: &TrainParams) -> Result<(TrainingSet, Normaliser, Option<PhysicsPrior>), StageError> {
    let mut data = TrainingSet::load(ctx.input("data")?)?;
    let prior = physics_prior(ctx, p)?;
    if let Some(prior) = &prior {
        data.with_prior(prior, p.points);
    }
    if p.heading_frame {
        data.to_heading_frames();
    }
    let mut norm = fit_normaliser(&data);
    norm.frame_dt = data.frame_dt;
    if p.standardise && objective::of(p.model).predicts_steps() {
        norm.fit_rms(data.train.iter().map(|s| s.frames.as_slice()));
    }
    if p.integrate_pose.integrates() && norm.frame_dt <= 0.0 {
        return Err(StageError::Input {
            slot: "data".into(),
            reason: "integrate_pose needs the interval between frames, and the trajectories give no `t` column".into(),
        });
    }
    Ok((data, norm, prior))
}

/// The physics of the `physics` input: one baseline with `physics_prior`, none without.
fn physics_prior(ctx: &StageContext, p: &TrainParams) -> Result<Option<PhysicsPrior>, StageError> {
    let given = ctx.inputs_of("physics");
    let bad = |reason: String| StageError::Input { slot: "physics".into(), reason };
    match (p.physics_prior, given) {
        (false, []) => Ok(None),
        (false, _) => Err(bad("given without `physics_prior: true`, which is what would use it".into())),
        (true, [one]) => PhysicsPrior::load(one).map(|prior| Some(PhysicsPrior { residual: p.prior_residual, ..prior })).map_err(bad),
        (true, _) => Err(bad(format!("`physics_prior: true` needs exactly one fitted baseline, got {}", given.len()))),
    }
}

/// The step and loss history of the checkpoint in `ctx.checkpoint_dir` written with these
/// parameters, restored into `net` and `adam`; `None` if there is none.
fn resume(
    ctx: &StageContext,
    params_json: &serde_json::Value,
    net: &Network,
    adam: &mut Adam,
) -> Result<Option<(usize, Vec<LossRow>)>, crate::ModelError> {
    let Some((ck, tensors)) = checkpoint::load(&ctx.checkpoint_dir, params_json)? else { return Ok(None) };
    net.store.restore(&tensors)?;
    adam.restore(&tensors, ck.adam_t)?;
    Ok(Some((ck.step, ck.history)))
}

/// Trains as `p` says on the stage's `data` input; resumes from a checkpoint of the same
/// parameters in `ctx.checkpoint_dir`. With `stop_after = Some(k)`, stops after step k with a
/// checkpoint and writes no outputs (how an interrupted training is reproduced in tests).
pub fn train(ctx: &StageContext, p: &TrainParams, stop_after: Option<usize>) -> Result<Outcome, StageError> {
    let dev = device(&ctx.device)?;
    let (data, norm, prior) = load_data(ctx, p)?;
    let cfg = ModelConfig { physics_prior: prior.clone(), ..ModelConfig::from_params(p) };
    let mut net = Network::init(&cfg, ctx.seed, DType::F32, &dev)?;
    let mut adam = Adam::new(net.store.trainable())?;
    let params_json = serde_json::to_value(p).expect("parameters serialise");
    ctx.log(format!(
        "{} training / {} validation simulations, {} objects; {} trainable parameters; normalisation {:?}",
        data.train.len(),
        data.val.len(),
        data.clouds.len(),
        net.store.parameter_count(),
        norm
    ));

    let (start, mut history) = start_or_resume(ctx, &cfg, &params_json, &mut net, &mut adam)?;

    let maker =
        BatchMaker { data: &data, norm, points: p.points, window: p.window, device: dev.clone(), dtype: DType::F32, prior: prior.as_ref() };
    let k = p.windows_per_cloud();
    let sampler = Sampler::new(ctx.seed, data.train.len(), p.batch / k);
    let validation = Validation::new(&data, p, ctx.seed);
    let batches = Batches { data: &data, maker: &maker, sampler: &sampler, p, seed: ctx.seed };
    let save_checkpoint = |step: usize, history: &[LossRow], adam: &Adam| -> Result<(), StageError> {
        let mut tensors = net.store.tensors();
        tensors.extend(adam.state());
        let ck = Checkpoint {
            step,
            adam_t: adam.t,
            history: history.to_vec(),
            params: params_json.clone(),
            tensors_file: String::new(),
            history_file: String::new(),
        };
        checkpoint::save(&ctx.checkpoint_dir, &ck, &tensors)?;
        Ok(())
    };

    ctx.progress.set_length(p.steps as u64);
    ctx.progress.set_position(start as u64);
    let t0 = Instant::now();
    for step in start..p.steps {
        let lr = learning_rate(p, step);
        let value = train_step(&net, &mut adam, &batches, step, lr)?;

        let done = step + 1;
        let val_loss =
            if (p.val_every > 0 && done % p.val_every == 0) || done == p.steps { validation.loss(&net, &maker, p)? } else { None };
        if let Some(v) = val_loss {
            ctx.log(format!("step {done}: loss {value:.4}, validation loss {v:.4}, lr {lr:.3e}"));
        }
        history.push(LossRow { step: done, loss: value, val_loss, lr });
        let rate = (done - start) as f64 / t0.elapsed().as_secs_f64().max(1e-9);
        ctx.progress.set_position(done as u64);
        ctx.progress.set_message(format!("step {done}/{} loss {value:.3} {rate:.2} steps/s", p.steps));

        let stop = stop_after == Some(done);
        if done % p.checkpoint_every == 0 || stop {
            save_checkpoint(done, &history, &adam)?;
        }
        if stop && done < p.steps {
            return Ok(Outcome::Stopped(done));
        }
    }

    write_outputs(ctx, p, &net, norm, &data, &history)?;
    Ok(Outcome::Finished)
}

/// Where the training starts: step 0 with an empty history, or the checkpoint of an interrupted
/// run of the same parameters. A checkpoint that cannot be read is set aside and the training
/// starts over from freshly initialised weights (a restore that failed half-way may have
/// overwritten some).
fn start_or_resume(
    ctx: &StageContext,
    cfg: &ModelConfig,
    params_json: &serde_json::Value,
    net: &mut Network,
    adam: &mut Adam,
) -> Result<(usize, Vec<LossRow>), StageError> {
    match resume(ctx, params_json, net, adam) {
        Ok(Some((step, history))) => {
            ctx.log(format!("resuming from the checkpoint after step {step}"));
            Ok((step, history))
        }
        Ok(None) => Ok((0, Vec::new())),
        Err(e) => {
            let aside = checkpoint::set_aside(&ctx.checkpoint_dir)?;
            ctx.log(format!(
                "warning: the checkpoint in {} cannot be read ({e}); it is kept as {} and the training starts over",
                ctx.checkpoint_dir.display(),
                aside.display()
            ));
            *net = Network::init(cfg, ctx.seed, DType::F32, &net.store.device.clone())?;
            *adam = Adam::new(net.store.trainable())?;
            Ok((0, Vec::new()))
        }
    }
}

/// What every training step draws its batch from.
struct Batches<'a> {
    data: &'a TrainingSet,
    maker: &'a BatchMaker<'a>,
    sampler: &'a Sampler,
    p: &'a TrainParams,
    seed: u64,
}

/// One optimiser step on the step's batch at learning rate `lr`; the batch's loss, which must be
/// finite.
fn train_step(net: &Network, adam: &mut Adam, b: &Batches, step: usize, lr: f64) -> Result<f64, StageError> {
    let mode = Mode::Train { bn_decay: bn_decay(b.p, step) };
    let sims: Vec<&Sim> = b.sampler.sims_for_step(step).iter().map(|&i| &b.data.train[i]).collect();
    let (loss, mut ids) =
        objective::of(b.p.model).train_loss(net, b.maker, b.p, objective::StepDraw { sims: &sims, mode, seed: b.seed, step })?;
    let value = scalar(&loss)?;
    if !value.is_finite() {
        ids.dedup();
        return Err(StageError::Numerical(format!(
            "training loss is {value} at step {} (learning rate {lr:.3e}); the batch's simulations: {ids:?}",
            step + 1
        )));
    }
    let grads = loss.backward().map_err(crate::ModelError::from)?;
    adam.step(&grads, lr)?;
    Ok(value)
}

fn write_outputs(
    ctx: &StageContext,
    p: &TrainParams,
    net: &Network,
    norm: Normaliser,
    data: &TrainingSet,
    history: &[LossRow],
) -> Result<(), StageError> {
    let tensors = net.store.tensors();
    let last = history.last();
    let file = ModelFile {
        format: FORMAT,
        config: net.cfg.clone(),
        normaliser: norm,
        window: p.window,
        steps: p.steps,
        trainable_parameters: net.store.parameter_count(),
        train_simulations: data.train.len(),
        val_simulations: data.val.len(),
        final_loss: last.map(|r| r.loss).unwrap_or(f64::NAN),
        final_val_loss: history.iter().rev().find_map(|r| r.val_loss),
        loss: objective::of(p.model).loss_name().into(),
        params: p.clone(),
        stage: ctx.name.clone(),
        fingerprint: ctx.fingerprint.clone(),
    };
    file.write_weights(&ctx.out_dir, &tensors)?;
    file.write(&ctx.out_dir)?;
    history::write_parquet(history, &ctx.out(LOSS_PARQUET))?;
    plot_losses(history, &format!("{} — training loss", ctx.name), &ctx.out_dir, "loss")?;
    Ok(())
}
