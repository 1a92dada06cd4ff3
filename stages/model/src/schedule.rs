//! Learning-rate and batch-norm-decay schedules as functions of the step number.

use crate::params::{LrSchedule, TrainParams};

/// Learning rate at `step` (0-based).
pub fn learning_rate(p: &TrainParams, step: usize) -> f64 {
    match p.lr_schedule {
        LrSchedule::Exponential => {
            let frac = if p.steps > 1 { step as f64 / (p.steps - 1) as f64 } else { 0.0 };
            p.lr_start * (p.lr_end / p.lr_start).powf(frac)
        }
        LrSchedule::Staircase => {
            let decays = (step as u64 * p.batch as u64 / p.decay_samples as u64) as i32;
            (p.lr_start * p.decay_rate.powi(decays)).max(p.lr_end)
        }
    }
}

/// EMA decay of the batch-norm running statistics at `step`: 1 − 0.5·0.5^k capped at 0.99, with
/// k = ⌊windows seen / bn_decay_samples⌋ (the PointNet schedule of the original).
pub fn bn_decay(p: &TrainParams, step: usize) -> f64 {
    let k = (step as u64 * p.batch as u64 / p.bn_decay_samples() as u64).min(60) as i32;
    (1.0 - 0.5 * 0.5f64.powi(k)).min(0.99)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponential_runs_from_start_to_end_and_staircase_matches_the_original() {
        let p = TrainParams { steps: 101, ..TrainParams::default() };
        assert!((learning_rate(&p, 0) - 1e-3).abs() < 1e-15);
        assert!((learning_rate(&p, 100) - 1e-5).abs() < 1e-15);
        assert!((learning_rate(&p, 50) - 1e-4).abs() < 1e-12);
        let s = TrainParams { lr_schedule: LrSchedule::Staircase, bn_decay_samples: Some(200_000), ..TrainParams::default() };
        // 200 000 samples / 64 = 3125 iterations per decay.
        assert_eq!(learning_rate(&s, 3124), 1e-3);
        assert!((learning_rate(&s, 3125) - 7.5e-4).abs() < 1e-15);
        assert_eq!(learning_rate(&s, 10_000_000), 1e-5);
        assert_eq!(bn_decay(&s, 0), 0.5);
        assert_eq!(bn_decay(&s, 3125), 0.75);
        assert_eq!(bn_decay(&s, 1_000_000), 0.99);
        // By default the schedule spans the run: 600 steps × 64 / 6 = 6400 windows per halving.
        let d = TrainParams { steps: 600, ..TrainParams::default() };
        assert_eq!(bn_decay(&d, 99), 0.5);
        assert_eq!(bn_decay(&d, 100), 0.75);
        assert_eq!(bn_decay(&d, 599), 1.0 - 0.5 * 0.5f64.powi(5));
    }
}
