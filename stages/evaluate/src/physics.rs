//! The physics baseline of a `baseline` artifact behind the `Dynamics` trait: a step model, so
//! every evaluation applies to it as to a recurrent network.

use std::path::Path;

use stage_api::dynamics::{Cloud, Dynamics, DynamicsError, DynamicsKind, TeacherForced};
use stage_api::StageError;
use stage_baseline::Physics;

use crate::state::State;

/// Whether `dir` is a baseline artifact.
pub fn is_baseline(dir: &Path) -> bool {
    Physics::is_baseline(dir)
}

pub fn load(dir: &Path) -> Result<Box<dyn Dynamics>, StageError> {
    let p = Physics::load(dir).map_err(|reason| StageError::Input { slot: "model".into(), reason })?;
    Ok(Box::new(Baseline(p)))
}

struct Baseline(Physics);

impl Dynamics for Baseline {
    fn kind(&self) -> DynamicsKind {
        DynamicsKind::Recurrent
    }

    fn prepare_cloud(&self, canonical: &[[f32; 3]], scale: [f64; 3]) -> Cloud {
        canonical
            .iter()
            .map(|p| [(p[0] as f64 * scale[0]) as f32, (p[1] as f64 * scale[1]) as f32, (p[2] as f64 * scale[2]) as f32])
            .collect()
    }

    fn rollout_mean(&self, clouds: &[Cloud], initial: &[State], steps: usize) -> Result<Vec<Vec<State>>, DynamicsError> {
        Ok(clouds.iter().zip(initial).map(|(c, s)| self.0.rollout_mean(c, s, steps)).collect())
    }

    fn rollout_sample(
        &self,
        clouds: &[Cloud],
        initial: &[State],
        steps: usize,
        samples: usize,
        seed: u64,
    ) -> Result<Vec<Vec<Vec<State>>>, DynamicsError> {
        Ok(clouds
            .iter()
            .zip(initial)
            .enumerate()
            .map(|(i, (c, s))| self.0.rollout_sample(c, s, steps, samples, seed.wrapping_add(i as u64)))
            .collect())
    }

    fn teacher_forced(&self, clouds: &[Cloud], trajectories: &[Vec<State>]) -> Result<TeacherForced, DynamicsError> {
        let (means, log_likelihood) = clouds.iter().zip(trajectories).map(|(c, t)| self.0.teacher_forced(c, t)).unzip();
        Ok(TeacherForced { means, log_likelihood })
    }

    fn predict_final(&self, _clouds: &[Cloud], _initial: &[State]) -> Result<Vec<[f64; 3]>, DynamicsError> {
        Err(DynamicsError("the physics baseline is a step model: roll it out to rest".into()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn baseline_dir() -> tempfile::TempDir {
        let dir = tempfile::tempdir().unwrap();
        let fitted = serde_json::json!({
            "coefficients": {"mu": 0.07, "radius_scale": 1.0, "inertia_scale": 1.0},
            "support_points": 8, "fit_loss_m2": 0.0, "fit_simulations": 1, "fit_horizon": 25,
            "one_step_sd": [0.01, 0.01, 0.05, 0.002, 0.002, 0.01], "test": [], "test_simulations": 0
        });
        std::fs::write(dir.path().join("baseline.json"), fitted.to_string()).unwrap();
        dir
    }

    /// A box of 0.4 × 0.2 × 0.4 m as surface-ish points.
    fn cube() -> Vec<[f32; 3]> {
        let mut c = Vec::new();
        for i in 0..11 {
            for j in 0..11 {
                let (a, b) = (i as f32 / 10.0 - 0.5, j as f32 / 10.0 - 0.5);
                c.push([a * 0.4, -0.1, b * 0.4]);
                c.push([a * 0.4, 0.1, b * 0.4]);
            }
        }
        c
    }

    #[test]
    fn the_baseline_answers_every_call_consistently() {
        let dir = baseline_dir();
        assert!(is_baseline(dir.path()));
        let m = load(dir.path()).unwrap();
        assert_eq!(m.kind(), DynamicsKind::Recurrent);
        let cloud = m.prepare_cloud(&cube(), [1.0, 1.0, 1.0]);
        let init = [1.2, 0.3, 2.0, 0.0, 0.0, 0.0];
        let roll = m.rollout_mean(std::slice::from_ref(&cloud), &[init], 10).unwrap();
        assert_eq!(roll[0].len(), 11);
        assert!(roll[0][10][3] > 0.5, "it slides along the push: {:?}", roll[0][10]);
        let tf = m.teacher_forced(std::slice::from_ref(&cloud), &[roll[0].clone()]).unwrap();
        assert_eq!(tf.means[0][0], roll[0][1], "teacher forcing on its own rollout predicts it");
        assert!(tf.log_likelihood[0].is_finite());
        let samples = m.rollout_sample(std::slice::from_ref(&cloud), &[init], 10, 3, 7).unwrap();
        assert_eq!((samples[0].len(), samples[0][0].len()), (3, 11));
        assert_ne!(samples[0][0][5], samples[0][1][5]);
        assert_eq!(samples, m.rollout_sample(std::slice::from_ref(&cloud), &[init], 10, 3, 7).unwrap(), "seeded");
        assert!(m.predict_final(&[cloud], &[init]).is_err());
    }
}
