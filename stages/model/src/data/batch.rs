//! Tensors of one batch: normalised clouds, and for each window its owning cloud, its input
//! velocities and its target state changes (time-major); or, for the no-RNN baseline, initial
//! velocities and the rest pose change.

use candle_core::{DType, Device, Tensor};
use rand::seq::index::sample;
use rand::Rng;

use super::cloud::prepare_cloud;
use super::dataset::{Sim, TrainingSet};
use super::windows::cut;
use crate::config::{FINAL_DIMS, STATE_DIMS, VEL_DIMS};
use crate::heading::Heading;
use crate::normalise::Normaliser;
use crate::prior::{PhysicsPrior, PRIOR_DIMS};
use crate::{ModelError, State};

pub struct SeqBatch {
    /// (clouds, P, 3), normalised.
    pub clouds: Tensor,
    /// (B,) u32: the cloud of each window.
    pub owner: Tensor,
    /// (T, B, 3): normalised [vx, vz, omega] at steps 0..T, over `input_rms`; a hybrid's then
    /// (T, B, 9), the physics' normalised change of the step after them, over `delta_rms`.
    pub vel: Tensor,
    /// (T, B, 6): normalised frame[t+1] − frame[t], over `delta_rms`; a hybrid's less the
    /// physics' change.
    pub delta: Tensor,
    /// Simulation of each window.
    pub sim_ids: Vec<i64>,
}

pub struct FinalBatch {
    pub clouds: Tensor,
    /// (B, 3): normalised initial velocities.
    pub vel: Tensor,
    /// (B, 3): normalised [Δx, Δz, Δyaw] from the first to the last frame.
    pub target: Tensor,
    pub sim_ids: Vec<i64>,
}

pub struct BatchMaker<'a> {
    pub data: &'a TrainingSet,
    pub norm: Normaliser,
    /// Points per prepared cloud.
    pub points: usize,
    /// Transitions per window.
    pub window: usize,
    pub device: Device,
    pub dtype: DType,
    /// A hybrid model's physics (`prior.rs`); its simulations carry their bodies.
    pub prior: Option<&'a PhysicsPrior>,
}

impl BatchMaker<'_> {
    fn tensor(&self, v: Vec<f32>, shape: &[usize]) -> Result<Tensor, ModelError> {
        Ok(Tensor::from_vec(v, shape, &self.device)?.to_dtype(self.dtype)?)
    }

    /// Normalised clouds of `sims`; with `subsample = Some((p, rng))`, `p` points drawn without
    /// replacement from each.
    pub fn clouds<R: Rng>(&self, sims: &[&Sim], subsample: Option<(usize, &mut R)>) -> Result<Tensor, ModelError> {
        let inv = 1.0 / self.norm.pc_max as f32;
        let mut out = Vec::new();
        let mut sub = subsample;
        let mut per = self.points;
        for s in sims {
            let mut c = prepare_cloud(&self.data.clouds[s.cloud], s.scale, self.points);
            if s.heading != Heading::default() {
                c = s.heading.cloud(&c, s.yaw0);
            }
            let idx: Vec<usize> = match sub.as_mut() {
                Some((p, rng)) if *p < self.points => {
                    per = *p;
                    let mut i = sample(&mut **rng, self.points, *p).into_vec();
                    i.sort_unstable();
                    i
                }
                _ => (0..self.points).collect(),
            };
            for i in idx {
                out.extend(c[i].iter().map(|v| v * inv));
            }
        }
        self.tensor(out, &[sims.len(), per, 3])
    }

    /// Windows starting at `starts[c]` (several per simulation) of each simulation `sims[c]`;
    /// window rows are ordered simulation by simulation.
    /// Windows of `sims` from `starts`. With `noise = Some((σ, rng))`, each input velocity gets
    /// uniform noise of standard deviation σ·`delta_rms` (drawn per window, step and dimension in
    /// that order), and its target change is measured from the perturbed input, so that input plus
    /// target is still the next frame's velocity (see `TrainParams::input_noise`).
    pub fn sequences<R: Rng>(
        &self,
        sims: &[&Sim],
        starts: &[Vec<usize>],
        subsample: Option<(usize, &mut R)>,
        mut noise: Option<(f64, &mut R)>,
    ) -> Result<SeqBatch, ModelError> {
        let t = self.window;
        let b: usize = starts.iter().map(Vec::len).sum();
        let inputs = VEL_DIMS + if self.prior.is_some() { PRIOR_DIMS } else { 0 };
        let mut vel = vec![0f32; t * b * inputs];
        let mut delta = vec![0f32; t * b * STATE_DIMS];
        let mut owner = Vec::with_capacity(b);
        let mut sim_ids = Vec::with_capacity(b);
        let mut row = 0;
        for (c, (s, st)) in sims.iter().zip(starts).enumerate() {
            for &start in st {
                let w: Vec<_> = cut(&s.frames, start, t + 1).iter().map(|f| self.norm.to_normalised(f)).collect();
                let (vin, dout) = (self.norm.input_rms, self.norm.delta_rms);
                for k in 0..t {
                    let mut fed = w[k];
                    if let Some((sigma, rng)) = noise.as_mut() {
                        // Uniform on [−√3, √3] has unit variance, and needs no transcendental
                        // function, whose last bit could differ between machines' libm.
                        for (d, v) in fed.iter_mut().enumerate().take(VEL_DIMS) {
                            *v += *sigma * dout[d] * 3f64.sqrt() * (2.0 * rng.random::<f64>() - 1.0);
                        }
                    }
                    let at = (k * b + row) * inputs;
                    for d in 0..VEL_DIMS {
                        vel[at + d] = (fed[d] / vin[d]) as f32;
                    }
                    let physics = self.physics_change(s, &fed);
                    let base = physics.and_then(|c| self.prior.and_then(|p| p.base(c)));
                    for d in 0..STATE_DIMS {
                        if let Some(change) = &physics {
                            vel[at + VEL_DIMS + d] = (change[d] / dout[d]) as f32;
                        }
                        let change = match &base {
                            Some(c) => w[k + 1][d] - fed[d] - c[d],
                            None => w[k + 1][d] - fed[d],
                        };
                        delta[(k * b + row) * STATE_DIMS + d] = (change / dout[d]) as f32;
                    }
                }
                owner.push(c as u32);
                sim_ids.push(s.id);
                row += 1;
            }
        }
        Ok(SeqBatch {
            clouds: self.clouds(sims, subsample)?,
            owner: Tensor::from_vec(owner, b, &self.device)?,
            vel: self.tensor(vel, &[t, b, inputs])?,
            delta: self.tensor(delta, &[t, b, STATE_DIMS])?,
            sim_ids,
        })
    }

    /// A hybrid's physics change of one frame from the normalised state `fed` of `sim`, in
    /// normalised units (`None` without a prior).
    fn physics_change(&self, sim: &Sim, fed: &State) -> Option<State> {
        let (prior, body) = (self.prior?, sim.body.as_ref().expect("a hybrid's simulations carry their bodies"));
        Some(prior.normalised_change(body, &sim.heading, &self.norm, fed))
    }

    /// Initial velocities and whole-trajectory pose change of each simulation.
    pub fn finals<R: Rng>(&self, sims: &[&Sim], subsample: Option<(usize, &mut R)>) -> Result<FinalBatch, ModelError> {
        let mut vel = Vec::with_capacity(sims.len() * VEL_DIMS);
        let mut target = Vec::with_capacity(sims.len() * FINAL_DIMS);
        for s in sims {
            let first = self.norm.to_normalised(&s.frames[0]);
            let last = self.norm.to_normalised(s.frames.last().expect("non-empty"));
            vel.extend(first[..VEL_DIMS].iter().map(|&v| v as f32));
            target.extend((3..6).map(|d| (last[d] - first[d]) as f32));
        }
        Ok(FinalBatch {
            clouds: self.clouds(sims, subsample)?,
            vel: self.tensor(vel, &[sims.len(), VEL_DIMS])?,
            target: self.tensor(target, &[sims.len(), FINAL_DIMS])?,
            sim_ids: sims.iter().map(|s| s.id).collect(),
        })
    }
}
