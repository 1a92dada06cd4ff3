//! A fitted baseline as a dynamics model: the same calls a trained network answers — mean
//! rollouts, sampled rollouts, teacher-forced one-step predictions with a log-likelihood (a
//! Gaussian of the fit's one-step residual spread), for clouds at their scale.

use std::path::Path;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::body::Body;
use crate::physics::{rollout, step, State};
use crate::stage::{Fitted, BASELINE_FILE};

pub struct Physics {
    pub fitted: Fitted,
}

impl Physics {
    /// The baseline of a `baseline` artifact folder.
    pub fn load(dir: &Path) -> Result<Physics, String> {
        let path = dir.join(BASELINE_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let fitted = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(Physics { fitted })
    }

    /// Whether `dir` holds a baseline (rather than, say, a trained network).
    pub fn is_baseline(dir: &Path) -> bool {
        dir.join(BASELINE_FILE).is_file()
    }

    /// The body of an object's cloud at its scale.
    pub fn body(&self, cloud: &[[f32; 3]]) -> Body {
        Body::from_stored_cloud(cloud, self.fitted.support_points)
    }

    pub fn rollout_mean(&self, cloud: &[[f32; 3]], initial: &State, steps: usize) -> Vec<State> {
        rollout(&self.body(cloud), &self.fitted.coefficients, initial, steps)
    }

    /// `samples` trajectories, each step the physics plus Gaussian noise of the one-step spread.
    pub fn rollout_sample(&self, cloud: &[[f32; 3]], initial: &State, steps: usize, samples: usize, seed: u64) -> Vec<Vec<State>> {
        let body = self.body(cloud);
        let noise: Vec<Normal<f64>> = self.fitted.one_step_sd.iter().map(|&sd| Normal::new(0.0, sd).expect("a positive spread")).collect();
        (0..samples)
            .map(|k| {
                let mut rng = ChaCha8Rng::seed_from_u64(seed ^ (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
                let mut out = vec![*initial];
                for _ in 0..steps {
                    let mean = step(&body, &self.fitted.coefficients, out.last().expect("non-empty"));
                    out.push(std::array::from_fn(|d| mean[d] + noise[d].sample(&mut rng)));
                }
                out
            })
            .collect()
    }

    /// The predicted next state after each recorded one, and the log-likelihood of the recorded
    /// transitions under the Gaussian around those predictions.
    pub fn teacher_forced(&self, cloud: &[[f32; 3]], frames: &[State]) -> (Vec<State>, f64) {
        let body = self.body(cloud);
        let sd = self.fitted.one_step_sd;
        let ln_norm: f64 = sd.iter().map(|s| s.ln() + 0.5 * (2.0 * std::f64::consts::PI).ln()).sum();
        let mut ll = 0.0;
        let means: Vec<State> = frames
            .windows(2)
            .map(|w| {
                let m = step(&body, &self.fitted.coefficients, &w[0]);
                ll -= ln_norm + (0..6).map(|d| 0.5 * ((w[1][d] - m[d]) / sd[d]).powi(2)).sum::<f64>();
                m
            })
            .collect();
        (means, ll)
    }
}
