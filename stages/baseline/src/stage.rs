//! The `baseline` stage kind: fits the physics baseline's coefficients on a dataset's training
//! split and writes them (`baseline.json`), with the errors it reaches on the test split.

use serde::{Deserialize, Serialize};
use stage_api::schema::{TEST, TRAIN};
use stage_api::{InputSlot, StageContext, StageError, TypedStage};

use crate::body::Body;
use crate::data::{read, Simulation};
use crate::fit::{fit, one_step_sd, truth_at, Sample};
use crate::params::BaselineParams;
use crate::physics::{rollout, Coefficients};

pub struct BaselineStage;

/// The artifact's one file.
pub const BASELINE_FILE: &str = "baseline.json";

/// What `baseline.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fitted {
    pub coefficients: Coefficients,
    pub support_points: usize,
    /// Mean squared pose error (m²) of the fit's rollouts over its horizon.
    pub fit_loss_m2: f64,
    pub fit_simulations: usize,
    pub fit_horizon: usize,
    /// One-step residual standard deviation per state dimension (vx, vz, ω, x, z, yaw).
    pub one_step_sd: [f64; 6],
    /// Test split: mean position (cm) and yaw (degrees) error of the rollout from frame 0 at
    /// each horizon, the truth padded with its rest state.
    pub test: Vec<HorizonError>,
    pub test_simulations: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HorizonError {
    pub horizon: usize,
    pub pos_cm: f64,
    pub rot_deg: f64,
}

static INPUTS: [InputSlot; 1] = [InputSlot {
    name: "data",
    many: false,
    kinds: &["simulate", "combine"],
    about: "the dataset: its train split is fitted on, its test split measured",
}];

/// Mean rollout errors of `sims` at `horizons`.
pub fn errors(sims: &[(&Simulation, Body)], c: &Coefficients, horizons: &[usize]) -> Vec<HorizonError> {
    let last = horizons.iter().copied().max().unwrap_or(0);
    let rolls: Vec<Vec<[f64; 6]>> = sims.iter().map(|(s, b)| rollout(b, c, &s.frames[0], last)).collect();
    horizons
        .iter()
        .map(|&h| {
            let n = sims.len().max(1) as f64;
            let (mut p, mut r) = (0.0, 0.0);
            for ((s, _), roll) in sims.iter().zip(&rolls) {
                let t = truth_at(&s.frames, h);
                p += (roll[h][3] - t[3]).hypot(roll[h][4] - t[4]);
                r += (roll[h][5] - t[5]).abs();
            }
            HorizonError { horizon: h, pos_cm: 100.0 * p / n, rot_deg: (r / n).to_degrees() }
        })
        .collect()
}

impl TypedStage for BaselineStage {
    const KIND: &'static str = "baseline";
    const ABOUT: &'static str =
        "Fits a physics baseline (Coulomb friction at footprint points read off the point cloud) on a dataset's training split";
    const INPUTS: &'static [InputSlot] = &INPUTS;
    type Params = BaselineParams;
    fn produce(&self, ctx: &StageContext, p: &BaselineParams) -> Result<(), StageError> {
        let sims = read(ctx.input("data")?)?;
        let with_body = |split: &str| -> Vec<(&Simulation, Body)> {
            sims.iter()
                .filter(|s| s.split == split && !s.frames.is_empty())
                .map(|s| (s, Body::from_cloud(&s.cloud, p.support_points)))
                .collect()
        };
        let train: Vec<_> = with_body(TRAIN).into_iter().take(p.fit_simulations).collect();
        if train.is_empty() {
            return Err(StageError::Input { slot: "data".into(), reason: "no training simulations to fit on".into() });
        }
        let samples: Vec<Sample> = train.iter().map(|(s, b)| Sample { body: b, frames: &s.frames }).collect();
        let (c, fit_loss) = fit(&samples, p.fit_horizon, p.fit_rounds);
        ctx.log(format!(
            "fitted on {} simulations: μ = {:.4}, radius × {:.3}, inertia × {:.3}; loss {:.3e} m²",
            samples.len(),
            c.mu,
            c.radius_scale,
            c.inertia_scale,
            fit_loss
        ));
        let sd = one_step_sd(&samples, &c);
        let test = with_body(TEST);
        let test_errors = errors(&test, &c, &[15, 25, 40]);
        for e in &test_errors {
            ctx.log(format!("test, {} simulations: step {} error {:.2} cm, {:.1}°", test.len(), e.horizon, e.pos_cm, e.rot_deg));
        }
        let fitted = Fitted {
            coefficients: c,
            support_points: p.support_points,
            fit_loss_m2: fit_loss,
            fit_simulations: samples.len(),
            fit_horizon: p.fit_horizon,
            one_step_sd: sd,
            test: test_errors,
            test_simulations: test.len(),
        };
        let path = ctx.out(BASELINE_FILE);
        let text = serde_json::to_string_pretty(&fitted).expect("fits serialise") + "\n";
        std::fs::write(&path, text).map_err(|e| StageError::io(&path, e))
    }
}
