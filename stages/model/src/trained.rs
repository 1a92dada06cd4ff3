//! A trained model loaded from a `train` artifact, with batched inference for evaluation: mean and
//! sampled rollouts, teacher-forced likelihoods, and the no-RNN baseline's direct prediction.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::Path;
use std::sync::Mutex;

use candle_core::{DType, Device, Tensor};
use rand_distr::{Distribution, StandardNormal};

use crate::config::{ModelConfig, STATE_DIMS, VEL_DIMS};
use crate::data::cloud::prepare_cloud;
use crate::device::device;
use crate::gaussian::log_density;
use crate::heading::Heading;
use crate::layers::Mode;
use crate::model_file::{ModelFile, WEIGHTS};
use crate::network::Network;
use crate::normalise::Normaliser;
use crate::param_store::ParamStore;
use crate::params::Variant;
use crate::ModelError;
use stage_api::rollout_rules::{PoseIntegration, RestRule};
use stage_baseline::Body;

pub use stage_api::dynamics::{DynamicsKind, TeacherForced};
pub use stage_api::State;

/// Clouds per encoder pass at inference (bounds the (1024, N·P) activations to ~128 MB).
const CLOUD_CHUNK: usize = 32;
/// Trajectories per rollout pass.
const ROW_CHUNK: usize = 1024;

pub struct TrainedModel {
    net: Network,
    file: ModelFile,
    device: Device,
    /// Shape features already computed, by the exact bits of the cloud the encoder saw. An
    /// evaluation encodes each test cloud for its teacher-forced pass, its mean rollout and its
    /// one-step probes, and the encoder is most of its time; in inference mode a cloud's feature
    /// depends on that cloud alone, so a stored row is the row a new pass would compute.
    shape_rows: Mutex<HashMap<Vec<u32>, Vec<f32>>>,
}

impl TrainedModel {
    /// Loads `model.json` and `weights.safetensors` from a `train` artifact onto `device`.
    pub fn load(dir: &Path, device_name: &str) -> Result<Self, ModelError> {
        let dev = device(device_name)?;
        let file = ModelFile::read(dir)?;
        let path = dir.join(WEIGHTS);
        let tensors = candle_core::safetensors::load(&path, &Device::Cpu).map_err(|e| ModelError::io(&path, e))?;
        let store = ParamStore::from_tensors(tensors, DType::F32, &dev);
        let net = Network::new(&file.config, store.root(), store.clone())?;
        store.finish_loading()?;
        Ok(TrainedModel { net, file, device: dev, shape_rows: Mutex::default() })
    }

    /// A model from a network in memory (benchmarks and tests).
    pub fn from_parts(net: Network, file: ModelFile) -> Self {
        let device = net.store.device.clone();
        TrainedModel { net, file, device, shape_rows: Mutex::default() }
    }

    pub fn kind(&self) -> DynamicsKind {
        match self.file.config.variant {
            Variant::Mlp => DynamicsKind::Mlp,
            Variant::NoRnn => DynamicsKind::NoRnn,
            _ => DynamicsKind::Recurrent,
        }
    }

    /// Overrides where the rollout's pose comes from (evaluation's `integrate_pose`).
    pub fn set_integrate_pose(&mut self, how: PoseIntegration) -> Result<(), ModelError> {
        if how.integrates() && self.file.normaliser.frame_dt <= 0.0 {
            return Err(ModelError::Input("integrate_pose: the model file records no interval between frames".into()));
        }
        self.file.config.integrate_pose = how;
        Ok(())
    }

    /// Overrides the rule that brings a rollout to rest (evaluation's `rest_rule`).
    pub fn set_rest_rule(&mut self, rule: Option<RestRule>) {
        self.file.config.rest_rule = rule;
    }

    /// Integrates `s`'s position (and yaw, if set to) from its velocities and those of `prev`
    /// (trapezoid over one frame interval), both in normalised units.
    fn integrate(&self, prev: &State, s: &mut State) {
        let n = &self.file.normaliser;
        let pairs = self.file.config.integrate_pose.pairs();
        if pairs.is_empty() {
            return;
        }
        let k = n.scales();
        for &(p, v) in pairs {
            s[p] = prev[p] + n.frame_dt * 0.5 * (prev[v] + s[v]) * k[v] / k[p];
        }
    }

    /// Applies the rest rule to a rollout's new normalised state: once at rest, the velocities are
    /// zero and the pose stays where it was when the rule first held.
    fn come_to_rest(&self, at_rest: &mut bool, prev: &State, s: &mut State) {
        let Some(rule) = self.file.config.rest_rule else { return };
        if *at_rest {
            *s = *prev;
        } else if rule.at_rest(&self.file.normaliser.to_si(s)) {
            *at_rest = true;
        } else {
            return;
        }
        s[..VEL_DIMS].fill(0.0);
    }

    /// Per row, what a hybrid's physics steps: the body of its (unposed) cloud and its frame;
    /// `None` for a purely learned model.
    fn physics_rows(&self, clouds: &[Vec<[f32; 3]>], headings: &[Heading]) -> Option<Vec<(Body, Heading)>> {
        let prior = self.file.config.physics_prior.as_ref()?;
        Some(clouds.iter().zip(headings).map(|(c, h)| (prior.body(c), *h)).collect())
    }

    /// The network's motion inputs for a row at normalised state `s` (the velocities over
    /// `input_rms`, then a hybrid's physics change over `delta_rms`, as `BatchMaker` feeds them in
    /// training), and the change the network's prediction is added to (a residual hybrid's
    /// physics change; `None` otherwise).
    fn motion_inputs(&self, s: &State, physics: Option<&(Body, Heading)>) -> (Vec<f32>, Option<State>) {
        let n = &self.file.normaliser;
        let mut x: Vec<f32> = (0..VEL_DIMS).map(|d| (s[d] / n.input_rms[d]) as f32).collect();
        let base = physics.and_then(|(body, h)| {
            let prior = self.file.config.physics_prior.as_ref().expect("physics rows come from a prior");
            let c = prior.normalised_change(body, h, n, s);
            x.extend((0..STATE_DIMS).map(|d| (c[d] / n.delta_rms[d]) as f32));
            prior.base(c)
        });
        (x, base)
    }

    /// Per trajectory, the frame it is predicted in: its heading frame, or the world.
    fn headings(&self, initial: &[State]) -> Vec<Heading> {
        initial.iter().map(|s| if self.file.config.heading_frame { Heading::of(s) } else { Heading::default() }).collect()
    }

    /// Clouds seen in each trajectory's frame (unchanged in the world frame).
    fn posed_clouds(&self, clouds: &[Vec<[f32; 3]>], initial: &[State], headings: &[Heading]) -> Vec<Vec<[f32; 3]>> {
        if !self.file.config.heading_frame {
            return clouds.to_vec();
        }
        clouds.iter().zip(initial).zip(headings).map(|((c, s), h)| h.cloud(c, s[5])).collect()
    }

    pub fn config(&self) -> &ModelConfig {
        &self.file.config
    }
    pub fn normaliser(&self) -> &Normaliser {
        &self.file.normaliser
    }
    pub fn model_file(&self) -> &ModelFile {
        &self.file
    }

    /// A normalised-units log-likelihood over `steps` transitions → log-density of the SI changes.
    pub fn log_likelihood_to_si(&self, ll_normalised: f64, steps: usize) -> f64 {
        self.file.normaliser.log_likelihood_to_si(ll_normalised, steps)
    }

    /// Canonical point cloud scaled per axis by a simulation's scale, resampled to the model's point count.
    pub fn prepare_cloud(&self, canonical: &[[f32; 3]], scale: [f64; 3]) -> Vec<[f32; 3]> {
        prepare_cloud(canonical, scale, self.file.config.points)
    }

    fn need(&self, ok: bool, needed: &'static str) -> Result<(), ModelError> {
        if ok {
            Ok(())
        } else {
            Err(ModelError::WrongKind { needed, actual: self.file.config.variant.name() })
        }
    }

    /// Shape features (N, S) of SI clouds, encoder in inference mode, in chunks; each distinct
    /// cloud is encoded once per model (`shape_rows`).
    fn shapes(&self, clouds: &[Vec<[f32; 3]>]) -> Result<Tensor, ModelError> {
        if clouds.is_empty() {
            return Err(ModelError::Input("no clouds given".into()));
        }
        let p = self.file.config.points;
        // Clouds not prepared for this model are resampled to its point count.
        let mut prepared = Vec::with_capacity(clouds.len());
        for c in clouds {
            if c.is_empty() {
                return Err(ModelError::Input("empty point cloud".into()));
            }
            prepared.push(if c.len() == p {
                std::borrow::Cow::Borrowed(c)
            } else {
                std::borrow::Cow::Owned(prepare_cloud(c, [1.0; 3], p))
            });
        }
        let key = |c: &[[f32; 3]]| c.iter().flat_map(|q| q.iter().map(|v| v.to_bits())).collect::<Vec<u32>>();
        let keys: Vec<Vec<u32>> = prepared.iter().map(|c| key(c)).collect();
        let mut rows = self.shape_rows.lock().expect("no pass panicked holding the feature rows");
        let mut asked = HashSet::new();
        let missing: Vec<usize> = (0..keys.len()).filter(|&i| !rows.contains_key(&keys[i]) && asked.insert(&keys[i])).collect();
        let inv = 1.0 / self.file.normaliser.pc_max as f32;
        for chunk in missing.chunks(CLOUD_CHUNK) {
            let flat: Vec<f32> = chunk.iter().flat_map(|&i| prepared[i].iter().flat_map(|q| q.iter().map(|v| v * inv))).collect();
            let t = Tensor::from_vec(flat, (chunk.len(), p, 3), &self.device)?;
            let features = self.net.shape(&t, Mode::Eval)?.to_vec2::<f32>()?;
            for (&i, f) in chunk.iter().zip(features) {
                rows.insert(keys[i].clone(), f);
            }
        }
        let width = rows[&keys[0]].len();
        let flat: Vec<f32> = keys.iter().flat_map(|k| rows[k].iter().copied()).collect();
        Ok(Tensor::from_vec(flat, (clouds.len(), width), &self.device)?)
    }

    fn check_lengths(clouds: usize, other: usize, what: &str) -> Result<(), ModelError> {
        if clouds != other {
            return Err(ModelError::Input(format!("{clouds} clouds for {other} {what}")));
        }
        Ok(())
    }

    /// The headings of the initial states and the shape features of their clouds posed in them:
    /// what every rollout and prediction starts from (`None` for an empty batch).
    fn encode(&self, clouds: &[Vec<[f32; 3]>], initial: &[State]) -> Result<Option<(Vec<Heading>, Tensor)>, ModelError> {
        Self::check_lengths(clouds.len(), initial.len(), "initial states")?;
        if clouds.is_empty() {
            return Ok(None);
        }
        let headings = self.headings(initial);
        let shape = self.shapes(&self.posed_clouds(clouds, initial, &headings))?;
        Ok(Some((headings, shape)))
    }

    /// Rollouts of rows (shape feature row, normalised initial state); `noise[r]` draws row r's
    /// samples, none = the mean. Returns normalised states, steps + 1 per row.
    fn rollout_rows(
        &self,
        shape: &Tensor,
        initial: &[State],
        physics: Option<&[(Body, Heading)]>,
        steps: usize,
        mut noise: Option<&mut [rand_chacha::ChaCha8Rng]>,
    ) -> Result<Vec<Vec<State>>, ModelError> {
        let mut out = Vec::with_capacity(initial.len());
        let width = self.file.config.motion_inputs();
        let dout = self.file.normaliser.delta_rms;
        for (c, rows) in initial.chunks(ROW_CHUNK).enumerate() {
            let first = c * ROW_CHUNK;
            let shape = shape.narrow(0, first, rows.len())?;
            let mut cur: Vec<State> = rows.to_vec();
            let motion = |cur: &[State]| -> (Vec<f32>, Vec<Option<State>>) {
                let each: Vec<_> = cur.iter().enumerate().map(|(r, s)| self.motion_inputs(s, physics.map(|p| &p[first + r]))).collect();
                (each.iter().flat_map(|e| e.0.iter().copied()).collect(), each.into_iter().map(|e| e.1).collect())
            };
            let vel0 = Tensor::from_vec(motion(&cur).0, (rows.len(), width), &self.device)?;
            let mut states = self.net.initial_states(&shape, &vel0)?;
            let mut traj: Vec<Vec<State>> = cur.iter().map(|s| vec![*s]).collect();
            let mut resting = vec![false; rows.len()];
            for _ in 0..steps {
                let (vel, prior) = motion(&cur);
                let vel = Tensor::from_vec(vel, (rows.len(), width), &self.device)?;
                let params = self.net.step(&shape, &vel, &mut states)?.to_vec2::<f32>()?;
                for (r, (s, pr)) in cur.iter_mut().zip(&params).enumerate() {
                    let prev = *s;
                    for d in 0..STATE_DIMS {
                        let mut delta = pr[d] as f64;
                        if let Some(rngs) = noise.as_deref_mut() {
                            let z: f64 = StandardNormal.sample(&mut rngs[first + r]);
                            delta += (pr[STATE_DIMS + d] as f64).exp() * z;
                        }
                        s[d] += delta * dout[d];
                        // A hybrid's network predicts the residual on top of the physics' change.
                        if let Some(p) = prior[r] {
                            s[d] += p[d];
                        }
                    }
                    self.integrate(&prev, s);
                    self.come_to_rest(&mut resting[r], &prev, s);
                    traj[r].push(*s);
                }
            }
            out.extend(traj);
        }
        Ok(out)
    }

    /// Mean (most likely) rollout: returns, per trajectory, steps+1 states (index 0 = initial).
    pub fn rollout_mean(&self, clouds: &[Vec<[f32; 3]>], initial: &[State], steps: usize) -> Result<Vec<Vec<State>>, ModelError> {
        self.need(self.kind() != DynamicsKind::NoRnn, "recurrent or mlp")?;
        let Some((headings, shape)) = self.encode(clouds, initial)? else { return Ok(Vec::new()) };
        let n = &self.file.normaliser;
        let init: Vec<State> = initial.iter().zip(&headings).map(|(s, h)| n.to_normalised(&h.to_canonical(s))).collect();
        let physics = self.physics_rows(clouds, &headings);
        let rolled = self.rollout_rows(&shape, &init, physics.as_deref(), steps, None)?;
        Ok(rolled.into_iter().zip(&headings).map(|(t, h)| t.iter().map(|s| h.to_world(&n.to_si(s))).collect()).collect())
    }

    /// N sampled rollouts per trajectory from its initial state: [trajectory][sample][step].
    /// Sample s of trajectory i draws from its own stream (seed, "rollout", i·samples + s), so
    /// results do not depend on batching.
    pub fn rollout_sample(
        &self,
        clouds: &[Vec<[f32; 3]>],
        initial: &[State],
        steps: usize,
        samples: usize,
        seed: u64,
    ) -> Result<Vec<Vec<Vec<State>>>, ModelError> {
        self.need(self.kind() != DynamicsKind::NoRnn, "recurrent or mlp")?;
        if samples == 0 {
            Self::check_lengths(clouds.len(), initial.len(), "initial states")?;
            return Ok(vec![Vec::new(); clouds.len()]);
        }
        let Some((headings, shape)) = self.encode(clouds, initial)? else { return Ok(Vec::new()) };
        let n = &self.file.normaliser;
        let owner: Vec<u32> = (0..clouds.len() as u32).flat_map(|i| std::iter::repeat_n(i, samples)).collect();
        let rows = shape.index_select(&Tensor::new(owner.as_slice(), &self.device)?, 0)?;
        let init: Vec<State> =
            initial.iter().zip(&headings).flat_map(|(s, h)| std::iter::repeat_n(n.to_normalised(&h.to_canonical(s)), samples)).collect();
        let mut rngs: Vec<_> = (0..init.len()).map(|r| stage_api::rng::stream(seed, "rollout", r as u64)).collect();
        let physics = self
            .physics_rows(clouds, &headings)
            .map(|p| p.into_iter().flat_map(|row| std::iter::repeat_n(row, samples)).collect::<Vec<_>>());
        let rolled = self.rollout_rows(&rows, &init, physics.as_deref(), steps, Some(&mut rngs))?;
        let mut out = Vec::with_capacity(clouds.len());
        let mut it = rolled.into_iter();
        for h in &headings {
            out.push((0..samples).map(|_| it.next().expect("one per row").iter().map(|s| h.to_world(&n.to_si(s))).collect()).collect());
        }
        Ok(out)
    }

    /// Teacher-forced pass over given true trajectories (each T+1 states): the mean predicted next
    /// state at each of the T steps, and the log-likelihood of each trajectory (see
    /// `TeacherForced`). Trajectories may differ in length; equal lengths are batched together.
    pub fn teacher_forced(&self, clouds: &[Vec<[f32; 3]>], trajectories: &[Vec<State>]) -> Result<TeacherForced, ModelError> {
        self.need(self.kind() != DynamicsKind::NoRnn, "recurrent or mlp")?;
        Self::check_lengths(clouds.len(), trajectories.len(), "trajectories")?;
        let n = &self.file.normaliser;
        let mut means = vec![Vec::new(); trajectories.len()];
        let mut ll = vec![0.0; trajectories.len()];
        let mut by_len: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
        for (i, t) in trajectories.iter().enumerate() {
            if t.len() < 2 {
                return Err(ModelError::Input(format!("trajectory {i} has {} states; needs at least 2", t.len())));
            }
            by_len.entry(t.len()).or_default().push(i);
        }
        for (len, all) in by_len {
            let steps = len - 1;
            for idx in all.chunks(ROW_CHUNK) {
                let b = idx.len();
                let firsts: Vec<State> = idx.iter().map(|&i| trajectories[i][0]).collect();
                let headings = self.headings(&firsts);
                let cl: Vec<Vec<[f32; 3]>> = idx.iter().map(|&i| clouds[i].clone()).collect();
                let shape = self.shapes(&self.posed_clouds(&cl, &firsts, &headings))?;
                let norm: Vec<Vec<State>> = idx
                    .iter()
                    .zip(&headings)
                    .map(|(&i, h)| trajectories[i].iter().map(|s| n.to_normalised(&h.to_canonical(s))).collect())
                    .collect();
                let width = self.file.config.motion_inputs();
                let physics = self.physics_rows(&cl, &headings);
                let mut vel = Vec::with_capacity(steps * b * width);
                // The physics' change at each step of each row (a hybrid's), step-major as fed.
                let mut prior = vec![None; steps * b];
                for k in 0..steps {
                    for (r, t) in norm.iter().enumerate() {
                        let (x, change) = self.motion_inputs(&t[k], physics.as_ref().map(|p| &p[r]));
                        vel.extend(x);
                        prior[k * b + r] = change;
                    }
                }
                let vel = Tensor::from_vec(vel, (steps, b, width), &self.device)?;
                let params = self.net.sequence(&shape, &vel, Mode::Eval)?.to_vec3::<f32>()?;
                for (r, &i) in idx.iter().enumerate() {
                    let t = &norm[r];
                    let mut total = 0.0;
                    let mut m = Vec::with_capacity(steps);
                    for k in 0..steps {
                        let pr = &params[k][r];
                        let physics_change = prior[k * b + r];
                        let mut next = t[k];
                        for d in 0..STATE_DIMS {
                            let (mu, ls) = (pr[d] as f64, pr[STATE_DIMS + d] as f64);
                            // The density of the normalised change: the network's (of the residual
                            // on the physics' change, for a hybrid), over its per-dimension unit.
                            let unit = n.delta_rms[d];
                            let change = match physics_change {
                                Some(p) => t[k + 1][d] - t[k][d] - p[d],
                                None => t[k + 1][d] - t[k][d],
                            };
                            total += log_density(change / unit, mu, ls) - unit.ln();
                            next[d] += mu * unit;
                            if let Some(p) = physics_change {
                                next[d] += p[d];
                            }
                        }
                        self.integrate(&t[k], &mut next);
                        m.push(headings[r].to_world(&n.to_si(&next)));
                    }
                    means[i] = m;
                    ll[i] = total;
                }
            }
        }
        Ok(TeacherForced { means, log_likelihood: ll })
    }

    /// no_rnn only: predicted rest [x, z, total yaw] (SI) from the initial state: the initial pose
    /// plus the predicted change.
    pub fn predict_final(&self, clouds: &[Vec<[f32; 3]>], initial: &[State]) -> Result<Vec<[f64; 3]>, ModelError> {
        self.need(self.kind() == DynamicsKind::NoRnn, "no_rnn")?;
        let Some((headings, shape)) = self.encode(clouds, initial)? else { return Ok(Vec::new()) };
        let n = &self.file.normaliser;
        let canonical: Vec<State> = initial.iter().zip(&headings).map(|(s, h)| h.to_canonical(s)).collect();
        let vel: Vec<f32> =
            canonical.iter().flat_map(|s| n.to_normalised(s)[..VEL_DIMS].iter().map(|&v| v as f32).collect::<Vec<_>>()).collect();
        let vel = Tensor::from_vec(vel, (initial.len(), VEL_DIMS), &self.device)?;
        let pred = self.net.final_pose(&shape, &vel, Mode::Eval)?.to_vec2::<f32>()?;
        let k = [n.com_max, n.com_max, n.total_rot_max];
        Ok(canonical
            .iter()
            .zip(pred)
            .zip(&headings)
            .map(|((s, p), h)| {
                let rest = [0.0, 0.0, 0.0, s[3] + p[0] as f64 * k[0], s[4] + p[1] as f64 * k[1], s[5] + p[2] as f64 * k[2]];
                let w = h.to_world(&rest);
                [w[3], w[4], w[5]]
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    /// Evaluation may share one model between threads.
    #[test]
    fn trained_models_are_send_and_sync() {
        fn check<T: Send + Sync>() {}
        check::<super::TrainedModel>();
    }
}
