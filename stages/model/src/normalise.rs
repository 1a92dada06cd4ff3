//! Max-based normalisation constants (as in the original), computed from the training split only
//! and stored with the weights.

use serde::{Deserialize, Serialize};

use crate::State;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Normaliser {
    /// max ‖final − initial centre of mass‖ in x–z over training simulations, m.
    pub com_max: f64,
    /// max |final − initial yaw| over training simulations, rad.
    pub total_rot_max: f64,
    /// max ‖(vx, vz)‖ at frame 0, m/s.
    pub init_vel_max: f64,
    /// max |omega| at frame 0, rad/s (the original used the signed max; the absolute value keeps
    /// normalised spins within [−1, 1] whatever their sign).
    pub init_angvel_max: f64,
    /// max point norm of the canonical training clouds × the largest training scale component, m.
    pub pc_max: f64,
    /// Seconds between recorded frames, for integrating the pose from velocities (0 = unknown).
    #[serde(default)]
    pub frame_dt: f64,
    /// Per-dimension divisors of the normalised velocities the network takes (`standardise`;
    /// ones = the report's max-based units alone).
    #[serde(default = "ones3")]
    pub input_rms: [f64; 3],
    /// Per-dimension divisors of the normalised state changes the network predicts.
    #[serde(default = "ones6")]
    pub delta_rms: [f64; 6],
}

fn ones3() -> [f64; 3] {
    [1.0; 3]
}

fn ones6() -> [f64; 6] {
    [1.0; 6]
}

/// Smallest per-dimension unit of `fit_rms`, in normalised units (where the largest values are 1).
pub const MIN_RMS: f64 = 1e-3;

/// A positive, finite constant, or 1 when the data give none (e.g. no spin at all).
fn or_one(v: f64) -> f64 {
    if v.is_finite() && v > 0.0 {
        v
    } else {
        1.0
    }
}

impl Normaliser {
    /// From the frames of each training simulation and the canonical clouds and scales it used.
    pub fn fit<'a>(
        trajectories: impl Iterator<Item = &'a [State]>,
        clouds: impl Iterator<Item = &'a [[f32; 3]]>,
        scales: impl Iterator<Item = [f64; 3]>,
    ) -> Normaliser {
        let (mut com, mut rot, mut vel, mut ang) = (0f64, 0f64, 0f64, 0f64);
        for t in trajectories {
            let (Some(first), Some(last)) = (t.first(), t.last()) else { continue };
            com = com.max((last[3] - first[3]).hypot(last[4] - first[4]));
            rot = rot.max((last[5] - first[5]).abs());
            vel = vel.max(first[0].hypot(first[1]));
            ang = ang.max(first[2].abs());
        }
        let pt = clouds.flat_map(|c| c.iter()).map(|p| (p[0] as f64).hypot(p[1] as f64).hypot(p[2] as f64)).fold(0f64, f64::max);
        let smax = scales.flat_map(|s| s.into_iter()).fold(0f64, f64::max);
        Normaliser {
            com_max: or_one(com),
            total_rot_max: or_one(rot),
            init_vel_max: or_one(vel),
            init_angvel_max: or_one(ang),
            pc_max: or_one(pt * or_one(smax)),
            frame_dt: 0.0,
            input_rms: ones3(),
            delta_rms: ones6(),
        }
    }

    /// Sets `input_rms` and `delta_rms` to the root mean squares, over every frame and transition
    /// of the training trajectories, of the normalised velocities and state changes, so that the
    /// network sees and predicts each dimension at unit scale. Not centred: zero stays "at rest".
    pub fn fit_rms<'a>(&mut self, trajectories: impl Iterator<Item = &'a [State]>) {
        let (mut v2, mut d2, mut nv, mut nd) = ([0f64; 3], [0f64; 6], 0usize, 0usize);
        for t in trajectories {
            let w: Vec<State> = t.iter().map(|s| self.to_normalised(s)).collect();
            for (k, s) in w.iter().enumerate() {
                for d in 0..3 {
                    v2[d] += s[d] * s[d];
                }
                nv += 1;
                if let Some(next) = w.get(k + 1) {
                    for d in 0..6 {
                        d2[d] += (next[d] - s[d]).powi(2);
                    }
                    nd += 1;
                }
            }
        }
        // A floor: a dimension the data barely use (the lateral speed in the heading frame of a
        // straight slide) would otherwise turn rounding noise into inputs of unit size.
        let rms = |sum: f64, n: usize| or_one((sum / n.max(1) as f64).sqrt().max(MIN_RMS));
        self.input_rms = std::array::from_fn(|d| rms(v2[d], nv));
        self.delta_rms = std::array::from_fn(|d| rms(d2[d], nd));
    }

    /// Divisors of [vx, vz, omega, x, z, yaw].
    pub fn scales(&self) -> [f64; 6] {
        let (v, w, p, r) = (self.init_vel_max, self.init_angvel_max, self.com_max, self.total_rot_max);
        [v, v, w, p, p, r]
    }

    pub fn to_normalised(&self, s: &State) -> State {
        let k = self.scales();
        std::array::from_fn(|i| s[i] / k[i])
    }

    pub fn to_si(&self, s: &State) -> State {
        let k = self.scales();
        std::array::from_fn(|i| s[i] * k[i])
    }

    /// Adds to a log-likelihood in normalised units (summed over `steps` × 6 dims) the Jacobian
    /// term that turns it into a log-density of the SI deltas.
    pub fn log_likelihood_to_si(&self, ll_normalised: f64, steps: usize) -> f64 {
        let log_det: f64 = self.scales().iter().map(|k| k.ln()).sum();
        ll_normalised - steps as f64 * log_det
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constants_are_maxima_over_the_training_data() {
        let a: Vec<State> = vec![[1.0, 0.0, -3.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 3.0, 4.0, -2.0]];
        let b: Vec<State> = vec![[0.0, 2.0, 1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0, 0.0, 0.5]];
        let clouds: Vec<Vec<[f32; 3]>> = vec![vec![[0.0, 0.3, 0.4]]];
        let n =
            Normaliser::fit([a.as_slice(), b.as_slice()].into_iter(), clouds.iter().map(|c| c.as_slice()), [[1.0, 2.0, 0.5]].into_iter());
        assert_eq!(n.com_max, 5.0);
        assert_eq!(n.total_rot_max, 2.0);
        assert_eq!(n.init_vel_max, 2.0);
        assert_eq!(n.init_angvel_max, 3.0);
        assert!((n.pc_max - 1.0).abs() < 1e-7);
        let mut r = n;
        r.fit_rms([a.as_slice(), b.as_slice()].into_iter());
        // Normalised vx over the four frames: 0.5, 0, 0, 0; its change: −0.5 then 0.
        assert!((r.input_rms[0] - (0.25f64 / 4.0).sqrt()).abs() < 1e-12, "{:?}", r.input_rms);
        assert!((r.delta_rms[0] - (0.25f64 / 2.0).sqrt()).abs() < 1e-12, "{:?}", r.delta_rms);
        let s = [1.0, -1.0, 0.5, 2.0, 3.0, 4.0];
        let back = n.to_si(&n.to_normalised(&s));
        assert!(s.iter().zip(back).all(|(a, b)| (a - b).abs() < 1e-12));
    }
}
