//! Fitting the coefficients: a coordinate search (golden sections, one coefficient at a time) on
//! the squared error between rolled-out and recorded poses over the first frames of training
//! trajectories, and the spread of the one-step residuals for a Gaussian likelihood.

use rayon::prelude::*;

use crate::body::Body;
use crate::physics::{rollout, step, Coefficients, State};

/// Metres a radian of yaw error counts as in the fitted loss (about an object's half-size).
const YAW_WEIGHT_M: f64 = 0.1;

/// A trajectory to fit: the body and its recorded states.
pub struct Sample<'a> {
    pub body: &'a Body,
    pub frames: &'a [State],
}

/// The recorded state at `frame`, continued with the rest state after the end.
pub fn truth_at(frames: &[State], frame: usize) -> State {
    match frames.get(frame) {
        Some(s) => *s,
        None => {
            let l = frames.last().expect("a trajectory has a frame");
            [0.0, 0.0, 0.0, l[3], l[4], l[5]]
        }
    }
}

/// Mean squared pose error (m²) of rollouts from frame 0 over frames 1..=horizon.
pub fn loss(samples: &[Sample<'_>], c: &Coefficients, horizon: usize) -> f64 {
    let total: f64 = samples
        .par_iter()
        .map(|s| {
            let roll = rollout(s.body, c, &s.frames[0], horizon);
            (1..=horizon)
                .map(|k| {
                    let t = truth_at(s.frames, k);
                    let p = roll[k];
                    (p[3] - t[3]).powi(2) + (p[4] - t[4]).powi(2) + (YAW_WEIGHT_M * (p[5] - t[5])).powi(2)
                })
                .sum::<f64>()
        })
        .collect::<Vec<f64>>()
        .iter()
        .sum();
    total / (samples.len() * horizon) as f64
}

/// The minimum of `f` on [lo, hi] by golden sections (`f` assumed unimodal there).
fn golden(lo: f64, hi: f64, iterations: usize, f: impl Fn(f64) -> f64) -> f64 {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (lo, hi);
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..iterations {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = f(d);
        }
    }
    (a + b) / 2.0
}

/// Coefficients fitted to `samples`, from the defaults, with the loss they reach.
pub fn fit(samples: &[Sample<'_>], horizon: usize, rounds: usize) -> (Coefficients, f64) {
    let mut c = Coefficients::default();
    for _ in 0..rounds {
        c.mu = golden(0.005, 0.5, 24, |mu| loss(samples, &Coefficients { mu, ..c }, horizon));
        c.radius_scale = golden(0.2, 2.0, 20, |radius_scale| loss(samples, &Coefficients { radius_scale, ..c }, horizon));
        c.inertia_scale = golden(0.2, 3.0, 20, |inertia_scale| loss(samples, &Coefficients { inertia_scale, ..c }, horizon));
    }
    let l = loss(samples, &c, horizon);
    (c, l)
}

/// Sample standard deviation of the one-step residual (recorded next state − predicted) per
/// state dimension, over every transition of `samples`.
pub fn one_step_sd(samples: &[Sample<'_>], c: &Coefficients) -> [f64; 6] {
    let residuals: Vec<State> = samples
        .par_iter()
        .flat_map_iter(|s| {
            s.frames.windows(2).map(|w| {
                let p = step(s.body, c, &w[0]);
                std::array::from_fn(|d| w[1][d] - p[d])
            })
        })
        .collect();
    let n = residuals.len().max(2) as f64;
    std::array::from_fn(|d| {
        let m = residuals.iter().map(|r| r[d]).sum::<f64>() / n;
        (residuals.iter().map(|r| (r[d] - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt().max(1e-6)
    })
}
