//! What a model is trained to predict, and so how the training loop draws and scores its batches:
//! every step model (the recurrent cells and the MLP) a Gaussian over each step's change in
//! teacher-forced windows, the no-RNN baseline the rest pose from the initial state. The loop
//! asks the variant's objective and never tests the variant itself.

use candle_core::Tensor;
use rand_chacha::ChaCha8Rng;
use stage_api::rng::stream;

use crate::config::{FINAL_DIMS, STATE_DIMS};
use crate::data::batch::BatchMaker;
use crate::data::dataset::Sim;
use crate::data::windows::random_start;
use crate::layers::Mode;
use crate::losses::{final_loss, sequence_loss};
use crate::network::Network;
use crate::params::{TrainParams, Variant};
use crate::ModelError;

/// One training step's draw: its simulations, the batch-norm mode, and the run's seed and the
/// step, whose streams pick the points, window starts and input noise.
#[derive(Clone, Copy)]
pub struct StepDraw<'a> {
    pub sims: &'a [&'a Sim],
    pub mode: Mode,
    pub seed: u64,
    pub step: usize,
}

/// The loss of a batch of simulations, and the ids of the simulations it was drawn from.
pub type BatchLoss = (Tensor, Vec<i64>);

pub trait Objective: Sync {
    /// Width of the network's output layer.
    fn outputs(&self) -> usize;

    /// The loss's name in `model.json`.
    fn loss_name(&self) -> &'static str;

    /// Windows cut from each simulation for one encoder pass (`p.windows_per_cloud` where there
    /// are windows to share it).
    fn windows_per_cloud(&self, p: &TrainParams) -> usize;

    /// Whether the model predicts step by step, and so has per-step units to standardise, inputs
    /// to perturb and a state for a physics prior to advance.
    fn predicts_steps(&self) -> bool;

    /// The training loss of one step's draw: the points, window starts and input noise drawn from
    /// that step's own streams of the run's seed.
    fn train_loss(&self, net: &Network, maker: &BatchMaker, p: &TrainParams, draw: StepDraw) -> Result<BatchLoss, ModelError>;

    /// The validation loss over `sims`, one window each at `starts`, with every point and no
    /// noise.
    fn validation_loss(&self, net: &Network, maker: &BatchMaker, sims: &[&Sim], starts: &[usize]) -> Result<Tensor, ModelError>;
}

/// Every step model: the Gaussian negative log-likelihood of each step's change.
pub struct StepChange;

/// The no-RNN baseline: the squared error of the rest pose.
pub struct RestPose;

/// The objective a variant is trained to.
pub fn of(variant: Variant) -> &'static dyn Objective {
    match variant {
        Variant::NoRnn => &RestPose,
        _ => &StepChange,
    }
}

/// The seeded stream of step `step`'s point subsample.
fn points_stream(seed: u64, step: usize) -> ChaCha8Rng {
    stream(seed, "points", step as u64)
}

impl Objective for StepChange {
    fn outputs(&self) -> usize {
        2 * STATE_DIMS
    }

    fn loss_name(&self) -> &'static str {
        "gaussian_nll"
    }

    fn windows_per_cloud(&self, p: &TrainParams) -> usize {
        p.windows_per_cloud
    }

    fn predicts_steps(&self) -> bool {
        true
    }

    fn train_loss(&self, net: &Network, maker: &BatchMaker, p: &TrainParams, draw: StepDraw) -> Result<BatchLoss, ModelError> {
        let StepDraw { sims, mode, seed, step } = draw;
        let mut prng = points_stream(seed, step);
        let sub = Some((p.train_points(), &mut prng));
        let k = self.windows_per_cloud(p);
        let mut wrng = stream(seed, "windows", step as u64);
        let starts: Vec<Vec<usize>> =
            sims.iter().map(|s| (0..k).map(|_| random_start(s.frames.len() + p.rest_frames, p.window + 1, &mut wrng)).collect()).collect();
        let mut nrng = stream(seed, "input_noise", step as u64);
        let noise = (p.input_noise > 0.0).then_some((p.input_noise, &mut nrng));
        let b = maker.sequences(sims, &starts, sub, noise)?;
        Ok((sequence_loss(net, &b, mode, p.nll_beta)?, b.sim_ids))
    }

    fn validation_loss(&self, net: &Network, maker: &BatchMaker, sims: &[&Sim], starts: &[usize]) -> Result<Tensor, ModelError> {
        let none: Option<(usize, &mut ChaCha8Rng)> = None;
        let st: Vec<Vec<usize>> = starts.iter().map(|&s| vec![s]).collect();
        sequence_loss(net, &maker.sequences(sims, &st, none, None)?, Mode::Eval, 0.0)
    }
}

impl Objective for RestPose {
    fn outputs(&self) -> usize {
        FINAL_DIMS
    }

    fn loss_name(&self) -> &'static str {
        "mse"
    }

    fn windows_per_cloud(&self, _p: &TrainParams) -> usize {
        1
    }

    fn predicts_steps(&self) -> bool {
        false
    }

    fn train_loss(&self, net: &Network, maker: &BatchMaker, p: &TrainParams, draw: StepDraw) -> Result<BatchLoss, ModelError> {
        let StepDraw { sims, mode, seed, step } = draw;
        let mut prng = points_stream(seed, step);
        let b = maker.finals(sims, Some((p.train_points(), &mut prng)))?;
        Ok((final_loss(net, &b, mode)?, b.sim_ids))
    }

    fn validation_loss(&self, net: &Network, maker: &BatchMaker, sims: &[&Sim], _starts: &[usize]) -> Result<Tensor, ModelError> {
        let none: Option<(usize, &mut ChaCha8Rng)> = None;
        final_loss(net, &maker.finals(sims, none)?, Mode::Eval)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_variant_is_trained_to_its_own_objective() {
        for v in [Variant::Rnn, Variant::Gru, Variant::Lstm, Variant::Mlp] {
            assert_eq!(of(v).loss_name(), "gaussian_nll", "{v:?}");
            assert_eq!(of(v).outputs(), 12, "{v:?}: means and log σ of six dimensions");
        }
        let p = TrainParams { windows_per_cloud: 4, ..TrainParams::default() };
        assert_eq!(of(Variant::Lstm).windows_per_cloud(&p), 4);
        let no_rnn = of(Variant::NoRnn);
        assert_eq!((no_rnn.loss_name(), no_rnn.outputs(), no_rnn.windows_per_cloud(&p)), ("mse", 3, 1));
        assert!(!no_rnn.predicts_steps() && of(Variant::Mlp).predicts_steps());
    }
}
