//! The one-off velocity kick of a perturbed trajectory: when it happens and how large it is.

use rand::Rng;

use crate::impulse::uniform;
use crate::record::Frame;
use crate::run::Kick;

/// The random part of a kick, drawn before the frame it applies to is known.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KickDraw {
    /// Picks the frame among the moving ones, in [0, 1).
    pub when: f64,
    /// m/s, uniform in a disk of radius `linear`.
    pub dv: [f64; 2],
    /// rad/s: `angular` × U(0, 1), always positive as in the original.
    pub domega: f64,
}

impl KickDraw {
    pub fn draw(rng: &mut impl Rng, linear: f64, angular: f64) -> KickDraw {
        let when = rng.random::<f64>();
        let r = linear * rng.random::<f64>().sqrt();
        let a = uniform(rng, 0.0, std::f64::consts::TAU);
        let domega = angular * rng.random::<f64>();
        KickDraw { when, dv: [r * a.cos(), r * a.sin()], domega }
    }

    /// The kick for a trajectory whose unperturbed run recorded `frames`: at a frame ≥ 1 at which
    /// the object is still moving (at least `moving_speed` or `moving_omega`).
    pub fn kick(&self, frames: &[Frame], moving_speed: f64, moving_omega: f64) -> Kick {
        let moving = frames
            .iter()
            .rposition(|f| (f.vx * f.vx + f.vz * f.vz).sqrt() >= moving_speed || f.omega.abs() >= moving_omega)
            .unwrap_or(1)
            .max(1);
        // Frames 1..=moving are candidates; the final frame (recorded at rest) never is.
        let last = moving.min(frames.len().saturating_sub(2)).max(1);
        let frame = 1 + ((self.when * last as f64) as usize).min(last - 1);
        Kick { frame: frame as u32, dv: [self.dv[0], 0.0, self.dv[1]], domega: self.domega }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn frame(k: u32, v: f64) -> Frame {
        Frame {
            frame: k,
            step: 10 * k as u64,
            t: 0.0,
            x: 0.0,
            z: 0.0,
            yaw: 0.0,
            vx: v,
            vz: 0.0,
            omega: 0.0,
            y: 0.0,
            q: [0.0, 0.0, 0.0, 1.0],
        }
    }

    #[test]
    fn kick_lands_on_a_moving_frame_and_stays_in_the_disk() {
        let frames: Vec<Frame> = (0..10).map(|k| frame(k, if k < 7 { 1.0 - 0.1 * k as f64 } else { 0.0 })).collect();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut seen = [false; 10];
        for _ in 0..500 {
            let d = KickDraw::draw(&mut rng, 0.2, 0.2);
            assert!((d.dv[0].powi(2) + d.dv[1].powi(2)).sqrt() <= 0.2 && (0.0..0.2).contains(&d.domega));
            let k = d.kick(&frames, 0.01, 0.02).frame as usize;
            seen[k] = true;
        }
        // Frames 1..=6 move; 0 (the push) and 7.. (at rest) are never kicked.
        assert_eq!(seen, [false, true, true, true, true, true, true, false, false, false]);
    }
}
