//! Typed, documented and validated parameters of a `train` stage.

use serde::{Deserialize, Serialize};
use stage_api::params::check_range;
use stage_api::{ParamError, Params};

use stage_api::rollout_rules::{PoseIntegration, RestRule};

/// Which temporal module sits between the shape encoder and the Gaussian output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Variant {
    /// Vanilla tanh RNN cells.
    Rnn,
    /// GRU cells (TensorFlow `GRUCell` layout: reset/update gates, then candidate).
    Gru,
    /// LSTM cells (TensorFlow `LSTMCell`: gates i, j, f, o; forget bias 1).
    Lstm,
    /// Per-step fully connected tanh layers with no memory.
    Mlp,
    /// No temporal module: regresses the rest pose directly from the initial velocities.
    NoRnn,
}

impl Variant {
    pub fn name(self) -> &'static str {
        match self {
            Variant::Rnn => "rnn",
            Variant::Gru => "gru",
            Variant::Lstm => "lstm",
            Variant::Mlp => "mlp",
            Variant::NoRnn => "no_rnn",
        }
    }
    pub fn is_recurrent(self) -> bool {
        matches!(self, Variant::Rnn | Variant::Gru | Variant::Lstm)
    }
}

/// How the learning rate falls from `lr_start` to `lr_end`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LrSchedule {
    /// Smooth exponential decay from `lr_start` at step 0 to `lr_end` at the last step (the report).
    Exponential,
    /// The original code: `max(lr_end, lr_start · decay_rate^floor(samples / decay_samples))`.
    Staircase,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainParams {
    /// Temporal module: `rnn`, `gru`, `lstm`, `mlp` or `no_rnn`. Default `lstm`.
    pub model: Variant,
    /// Stacked recurrent cells (rnn/gru/lstm: 1–4), or fully connected layers (mlp/no_rnn: 1–8).
    /// `null` = 3 for recurrent models and 4 for mlp/no_rnn (the report's baselines).
    pub layers: Option<usize>,
    /// Units per recurrent cell or fully connected layer. Default 128.
    pub hidden: usize,
    /// Points per cloud fed to the encoder (the canonical cloud is resampled to this). Default 1024.
    pub points: usize,
    /// Widths of the shared per-point layers, each followed by batch norm and ReLU, before the max
    /// pool. The last is the global feature size. Default [64, 64, 64, 128, 1024].
    pub encoder: Vec<usize>,
    /// Widths of the shape head after the pool (each FC + batch norm + ReLU); the last is the shape
    /// feature size. Default [1024, 512, 128, 32, 9].
    pub head: Vec<usize>,
    /// Transitions per training window (the window holds `window + 1` frames). Default 15.
    pub window: usize,
    /// Windows per training step. Default 64.
    pub batch: usize,
    /// Optimiser steps. Default 1000.
    pub steps: usize,
    /// Learning rate at step 0. Default 1e-3.
    pub lr_start: f64,
    /// Learning rate at the last step (exponential) or its floor (staircase). Default 1e-5.
    pub lr_end: f64,
    /// `exponential` (default, the report) or `staircase` (the original code).
    pub lr_schedule: LrSchedule,
    /// Staircase only: factor per decay. Default 0.75.
    pub decay_rate: f64,
    /// Staircase only: training windows (samples) per decay. Default 200000.
    pub decay_samples: usize,
    /// Training windows between halvings of (1 − batch-norm EMA decay), which starts at 0.5 and is
    /// capped at 0.99 (the original's schedule, 200000 there). `null` (default) = a sixth of the
    /// run's windows, so the decay reaches its cap near the end as it did over the original's run
    /// (1.2 M windows); with 200000 a short run would end with running statistics averaged over
    /// only the last two batches.
    pub bn_decay_samples: Option<usize>,
    /// Work sharing: windows cut from each simulation per step, sharing one encoder pass
    /// (`batch / windows_per_cloud` clouds per step). 1 = the paper's computation. Must divide
    /// `batch`. Ignored by `no_rnn` (one sample per simulation). Default 4.
    pub windows_per_cloud: usize,
    /// Work sharing: points drawn (without replacement, seeded) from each cloud per training step;
    /// `null` = all `points`. Validation and inference always use all `points`. Default null.
    pub train_points: Option<usize>,
    /// Initialise the output layer's bias Xavier-random, U(±0.68), as the original did. Default
    /// false (zero): the random bias puts the first step's predicted means up to 0.68 normalised
    /// units off (metres here), the first step from the zero state learns slowest, and a short run
    /// does not recover — on a cylinders dataset, 400 steps left a 1.96 m error after one step of
    /// a mean rollout, against 0.22 m with a zero bias.
    pub xavier_output_bias: bool,
    /// Recurrent models only: steps the cells run on the first step's input before the first
    /// prediction, outputs discarded, in training and at inference alike. 0 (default) = the
    /// report's zero initial state. From the zero state the stack's first step is a transient
    /// (its cell states are a fraction of their size a few steps in) that a short training run
    /// does not learn to predict: after 1 000 steps, the cylinders' LSTM-3 made 19 of its 66 cm
    /// Multi-25 error in its first step.
    pub warmup: usize,
    /// β of the β-NLL loss: each step's and dimension's NLL term weighted by σ^2β (not
    /// differentiated). 0 (default) = the report's plain NLL. With the plain NLL, a term whose σ is
    /// large gets a gradient on its mean 1/σ² times smaller than the rest; 0.5 evens that out.
    /// Validation losses are always the plain NLL.
    pub nll_beta: f64,
    /// Frames at rest (v = ω = 0, the last pose) counted after each training trajectory when a
    /// window's start is drawn, so windows also show the object stopping and staying stopped.
    /// Default 12 (2 s of frames, the sleep timer that gave the original's data its rest tail);
    /// 0 = windows lie within the simulation (padded only when it is shorter than a window).
    pub rest_frames: usize,
    /// Learn and predict in each trajectory's canonical heading frame: the world turned so the
    /// initial velocity lies on +x and mirrored so the initial yaw rate is not negative, the
    /// cloud turned with it (`heading.rs`). Default false (the report's world frame).
    pub heading_frame: bool,
    /// Step models: each velocity input and each predicted change divided by its root mean square
    /// over the training data (`Normaliser::fit_rms`), so every dimension reaches the network at
    /// unit scale; the max-based units leave a typical yaw rate at a few hundredths. Default false
    /// (the report's max-based units alone).
    pub standardise: bool,
    /// Step models at inference: `true` = position and yaw integrated from the predicted
    /// velocities (trapezoid over the frame interval) instead of summed from the predicted pose
    /// changes; `position` = position integrated, yaw summed. Default false (the report).
    /// `evaluate` can override it.
    pub integrate_pose: PoseIntegration,
    /// Step models at inference: `{speed: m/s, omega: rad/s}` = a rollout comes to rest (velocities
    /// zero, pose held) at the first predicted state below both (`rollout_rules::RestRule`).
    /// Default null (the report: no rule). `evaluate` can override it.
    pub rest_rule: Option<RestRule>,
    /// Beyond the report, with `standardise` only: in training, each velocity fed to the model is
    /// perturbed by uniform noise of this standard deviation, in units of that dimension's
    /// per-frame change (`delta_rms`), drawn afresh at every step, and the velocity targets are
    /// measured from the perturbed input. The model so learns to pull a velocity that has drifted
    /// back to the data's, and one near rest back to rest: in a rollout it is fed its own
    /// slightly wrong predictions. Default 0 (the report: exact inputs). Validation is noise-free.
    pub input_noise: f64,
    /// Beyond the report, step models only: a hybrid of physics and learning. The fitted physics
    /// baseline of the stage's `physics` input advances each state by one frame; the network is
    /// fed that change beside the velocities and predicts a Gaussian over the residual between the
    /// true change and the physics' (`prior.rs`); rollouts add the two. Default false.
    pub physics_prior: bool,
    /// With `physics_prior`: whether the network predicts the residual on the physics' change
    /// (true, the hybrid) or the whole change with the physics' change only as an input (false,
    /// the ablation's "physics features only"). Default true, and then left out of the canonical
    /// form (and of `model.json`), so that every model trained before it existed keeps its bytes.
    #[serde(skip_serializing_if = "is_true")]
    pub prior_residual: bool,
    /// Steps between validation losses (and at the last step). 0 = never. Default 250.
    pub val_every: usize,
    /// Validation windows (one per validation simulation, fixed seeded starts). Default 512.
    pub val_windows: usize,
    /// Steps between checkpoints in the checkpoint folder. Default 200.
    pub checkpoint_every: usize,
}

fn is_true(b: &bool) -> bool {
    *b
}

impl Default for TrainParams {
    fn default() -> Self {
        TrainParams {
            model: Variant::Lstm,
            layers: None,
            hidden: 128,
            points: 1024,
            encoder: vec![64, 64, 64, 128, 1024],
            head: vec![1024, 512, 128, 32, 9],
            window: 15,
            batch: 64,
            steps: 1000,
            lr_start: 1e-3,
            lr_end: 1e-5,
            lr_schedule: LrSchedule::Exponential,
            decay_rate: 0.75,
            decay_samples: 200_000,
            bn_decay_samples: None,
            windows_per_cloud: 4,
            train_points: None,
            xavier_output_bias: false,
            warmup: 0,
            nll_beta: 0.0,
            rest_frames: 12,
            heading_frame: false,
            standardise: false,
            integrate_pose: PoseIntegration::Summed,
            rest_rule: None,
            input_noise: 0.0,
            physics_prior: false,
            prior_residual: true,
            val_every: 250,
            val_windows: 512,
            checkpoint_every: 200,
        }
    }
}

impl TrainParams {
    /// Stacked cells or FC layers, with the per-model default filled in.
    pub fn layers(&self) -> usize {
        self.layers.unwrap_or(if self.model.is_recurrent() { 3 } else { 4 })
    }
    /// Windows sharing one encoder pass (always 1 for `no_rnn`, which has no windows).
    pub fn windows_per_cloud(&self) -> usize {
        crate::objective::of(self.model).windows_per_cloud(self)
    }
    /// Windows between halvings of (1 − batch-norm decay), default filled in.
    pub fn bn_decay_samples(&self) -> usize {
        self.bn_decay_samples.unwrap_or((self.batch * self.steps / 6).max(1))
    }
    /// Points per cloud in a training step.
    pub fn train_points(&self) -> usize {
        self.train_points.unwrap_or(self.points)
    }
}

fn check_widths(key: &str, w: &[usize]) -> Result<(), ParamError> {
    if w.is_empty() || w.iter().any(|&c| c == 0 || c > 8192) {
        return Err(ParamError::Invalid { key: key.into(), reason: "needs at least one width, each in [1, 8192]".into() });
    }
    Ok(())
}

impl Params for TrainParams {
    const OMITTED_AT_DEFAULT: &'static [&'static str] = &["prior_residual"];

    fn validate(&self) -> Result<(), ParamError> {
        let max_layers = if self.model.is_recurrent() { 4 } else { 8 };
        check_range("layers", self.layers(), 1, max_layers)?;
        check_range("hidden", self.hidden, 1, 4096)?;
        check_range("points", self.points, 1, 1 << 16)?;
        check_widths("encoder", &self.encoder)?;
        check_widths("head", &self.head)?;
        check_range("window", self.window, 1, 1000)?;
        check_range("batch", self.batch, 2, 4096)?;
        check_range("steps", self.steps, 1, 100_000_000)?;
        check_range("lr_start", self.lr_start, 1e-12, 1e6)?;
        check_range("lr_end", self.lr_end, 1e-12, 1e6)?;
        check_range("decay_rate", self.decay_rate, 1e-6, 1.0)?;
        check_range("nll_beta", self.nll_beta, 0.0, 1.0)?;
        check_range("warmup", self.warmup, 0, 100)?;
        check_range("rest_frames", self.rest_frames, 0, 1000)?;
        check_range("input_noise", self.input_noise, 0.0, 10.0)?;
        let predicts_steps = crate::objective::of(self.model).predicts_steps();
        if self.input_noise > 0.0 && !(self.standardise && predicts_steps) {
            return Err(ParamError::Invalid {
                key: "input_noise".into(),
                reason: "needs a step model with `standardise: true` (the noise is measured in its per-frame units)".into(),
            });
        }
        if self.physics_prior && !predicts_steps {
            return Err(ParamError::Invalid {
                key: "physics_prior".into(),
                reason: "needs a step model (the no-RNN baseline predicts no steps for the physics to start)".into(),
            });
        }
        if !self.prior_residual && !self.physics_prior {
            return Err(ParamError::Invalid {
                key: "prior_residual".into(),
                reason: "says what the network does with a physics prior, and `physics_prior` is false".into(),
            });
        }
        if self.rest_rule.is_some_and(|r| !r.is_valid()) {
            return Err(ParamError::Invalid { key: "rest_rule".into(), reason: "speed and omega must be finite and not negative".into() });
        }
        check_range("decay_samples", self.decay_samples, 1, usize::MAX)?;
        if let Some(n) = self.bn_decay_samples {
            check_range("bn_decay_samples", n, 1, usize::MAX)?;
        }
        check_range("windows_per_cloud", self.windows_per_cloud, 1, self.batch)?;
        if !self.batch.is_multiple_of(self.windows_per_cloud()) {
            return Err(ParamError::Invalid { key: "windows_per_cloud".into(), reason: format!("must divide batch = {}", self.batch) });
        }
        // Batch norm in the shape head needs at least two clouds per step.
        if self.batch / self.windows_per_cloud() < 2 {
            return Err(ParamError::Invalid {
                key: "windows_per_cloud".into(),
                reason: "leaves fewer than 2 clouds per step for the head's batch norm".into(),
            });
        }
        if let Some(p) = self.train_points {
            check_range("train_points", p, 1, self.points)?;
        }
        check_range("val_windows", self.val_windows, 1, 1_000_000)?;
        check_range("checkpoint_every", self.checkpoint_every, 1, usize::MAX)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use stage_api::normalize_params;

    fn raw(v: serde_json::Value) -> serde_json::Map<String, serde_json::Value> {
        v.as_object().unwrap().clone()
    }

    #[test]
    fn defaults_are_valid_and_layers_follow_the_model() {
        let v = normalize_params::<TrainParams>(&raw(serde_json::json!({}))).unwrap();
        let p: TrainParams = serde_json::from_value(v).unwrap();
        assert_eq!(p.layers(), 3);
        let mlp = TrainParams { model: Variant::Mlp, ..TrainParams::default() };
        assert_eq!(mlp.layers(), 4);
    }

    #[test]
    fn bad_values_name_their_key() {
        let e = normalize_params::<TrainParams>(&raw(serde_json::json!({"model": "transformer"}))).unwrap_err();
        assert_eq!(e.key(), "model");
        let e = normalize_params::<TrainParams>(&raw(serde_json::json!({"windows_per_cloud": 5}))).unwrap_err();
        assert_eq!(e.key(), "windows_per_cloud");
        let e = normalize_params::<TrainParams>(&raw(serde_json::json!({"layers": 9}))).unwrap_err();
        assert_eq!(e.key(), "layers");
        let e = normalize_params::<TrainParams>(&raw(serde_json::json!({"train_points": 2048}))).unwrap_err();
        assert_eq!(e.key(), "train_points");
    }
}
