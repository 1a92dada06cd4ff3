//! Parameters of the `baseline` stage.

use serde::{Deserialize, Serialize};
use stage_api::params::check_range;
use stage_api::{ParamError, Params};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BaselineParams {
    /// Training simulations the coefficients are fitted on (the first ones of the split).
    pub fit_simulations: usize,
    /// Frames of each fitted trajectory compared with the rollout.
    pub fit_horizon: usize,
    /// Support points along the footprint's outline.
    pub support_points: usize,
    /// Rounds of the coordinate search over the three coefficients.
    pub fit_rounds: usize,
}

impl Default for BaselineParams {
    fn default() -> Self {
        BaselineParams { fit_simulations: 500, fit_horizon: 25, support_points: 8, fit_rounds: 3 }
    }
}

impl Params for BaselineParams {
    fn validate(&self) -> Result<(), ParamError> {
        check_range("fit_simulations", self.fit_simulations, 1, 1_000_000)?;
        check_range("fit_horizon", self.fit_horizon, 1, 10_000)?;
        check_range("support_points", self.support_points, 1, 1024)?;
        check_range("fit_rounds", self.fit_rounds, 1, 20)
    }
}
