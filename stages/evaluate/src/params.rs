//! Parameters of the `evaluate` stage.

use serde::{Deserialize, Serialize};
use stage_api::params::check_range;
use stage_api::{ParamError, Params, PoseIntegration, RestRule};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EvaluateParams {
    /// Steps after frame 0 at which the single- and multi-step errors are measured (the report
    /// uses 15, 25 and 40). Strictly increasing.
    pub horizons: Vec<usize>,
    /// Length of the mean rollout whose error is recorded at every step (Figure 5).
    pub per_step_horizon: usize,
    /// Whether to measure the error of the final (rest) state (Table 3): step models are rolled
    /// out for as many steps as the longest evaluated trajectory has transitions (at most
    /// `final_max_steps`), by which time every simulation has come to rest; the no-RNN baseline
    /// predicts the rest pose directly.
    pub final_state: bool,
    /// Cap on the rollout length of the final-state evaluation.
    pub final_max_steps: usize,
    /// How many test trajectories to evaluate, the lowest sim_ids first; 0 = all.
    pub max_trajectories: usize,
    /// For how many test trajectories (the lowest sim_ids) to store the truth, the mean rollout
    /// and sampled rollouts for figures.
    pub qualitative: usize,
    /// Sampled rollouts stored per qualitative trajectory.
    pub samples: usize,
    /// Trajectories per model call.
    pub batch: usize,
    /// Step models: integrate position and yaw from the predicted velocities (`true`), position
    /// only (`position`), sum the predicted pose changes (`false`), or as the model was trained to
    /// (`null`, default).
    pub integrate_pose: Option<PoseIntegration>,
    /// Step models: bring rollouts to rest below `{speed: m/s, omega: rad/s}`, as the model was
    /// trained to (`null`, default); `{speed: 0, omega: 0}` turns a model's rule off.
    pub rest_rule: Option<RestRule>,
    /// Rollout step at which the predicted speed and yaw rate are measured for simulations at
    /// rest by frame `rest_by` (does the model stop?).
    pub stop_step: usize,
    /// Frame by which a simulation must be at rest to count in the stopping measurement.
    pub rest_by: usize,
}

impl Default for EvaluateParams {
    fn default() -> Self {
        EvaluateParams {
            horizons: vec![15, 25, 40],
            per_step_horizon: 40,
            final_state: true,
            final_max_steps: 60,
            max_trajectories: 0,
            qualitative: 8,
            samples: 1,
            batch: 256,
            integrate_pose: None,
            rest_rule: None,
            stop_step: 40,
            rest_by: 25,
        }
    }
}

impl Params for EvaluateParams {
    fn validate(&self) -> Result<(), ParamError> {
        if self.horizons.is_empty() {
            return Err(ParamError::Invalid { key: "horizons".into(), reason: "needs at least one horizon".into() });
        }
        for &h in &self.horizons {
            check_range("horizons", h, 1, 1000)?;
        }
        if self.horizons.windows(2).any(|w| w[0] >= w[1]) {
            return Err(ParamError::Invalid { key: "horizons".into(), reason: "must be strictly increasing".into() });
        }
        check_range("per_step_horizon", self.per_step_horizon, 1, 1000)?;
        check_range("final_max_steps", self.final_max_steps, 1, 10_000)?;
        check_range("qualitative", self.qualitative, 0, 1000)?;
        check_range("samples", self.samples, 0, 100)?;
        check_range("batch", self.batch, 1, 4096)?;
        check_range("stop_step", self.stop_step, 1, 10_000)?;
        check_range("rest_by", self.rest_by, 1, 10_000)?;
        if self.rest_rule.is_some_and(|r| !r.is_valid()) {
            return Err(ParamError::Invalid { key: "rest_rule".into(), reason: "speed and omega must be finite and not negative".into() });
        }
        Ok(())
    }
}

impl EvaluateParams {
    pub fn max_horizon(&self) -> usize {
        *self.horizons.iter().max().expect("validated: at least one horizon")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use stage_api::normalize_params;

    fn norm(v: serde_json::Value) -> Result<serde_json::Value, ParamError> {
        normalize_params::<EvaluateParams>(v.as_object().unwrap())
    }

    #[test]
    fn defaults_and_validation() {
        let d = norm(serde_json::json!({})).unwrap();
        assert_eq!(d["horizons"], serde_json::json!([15, 25, 40]));
        assert_eq!(d["per_step_horizon"], 40);
        assert_eq!(d["qualitative"], 8);
        assert!(norm(serde_json::json!({"horizons": []})).is_err());
        assert!(norm(serde_json::json!({"horizons": [25, 15]})).is_err());
        assert!(norm(serde_json::json!({"batch": 0})).is_err());
        assert_eq!(norm(serde_json::json!({"horizon": [5]})).unwrap_err().key(), "horizon");
    }
}
