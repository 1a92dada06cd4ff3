//! Parameters of the `simulate` and `combine` stages, with their units, defaults and checks.

use serde::{Deserialize, Serialize};
use stage_api::params::{check_interval, check_range};
use stage_api::{ParamError, Params};

/// Friction model (see the `scene` module for what each does against the oracles).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrictionModelParam {
    /// Coulomb's law at points of the footprint (`friction_points`), solved exactly (default).
    Coulomb,
    /// rapier's `Coulomb` model (one friction cone per contact point of its manifold).
    RapierCoulomb,
    /// rapier's `Simplified` model (one cone per manifold plus a separate twist constraint).
    RapierSimplified,
}

/// What the simulate stage does with an object that cannot stand upright on the plane.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OnUnstable {
    /// Leave it out, naming it in the log and `summary.json` (default): one bad object of many
    /// should not cost the whole dataset. The stage still fails when no object stands.
    #[default]
    Skip,
    /// Fail the stage, naming every such object.
    Fail,
}

/// Where the `coulomb` model's friction points sit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrictionPointsParam {
    /// At `friction_inset` × the corners' (rim points') distance from the footprint's centre
    /// (default): the spin of the original's Bullet contacts.
    Inset,
    /// At the footprint's exact corners / rim points: the analytic corner and rim laws.
    Corners,
}

/// Parameters of a `simulate` stage: one dataset of pushed objects sliding to rest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimulateParams {
    /// Number of simulations (with `perturb` and `unperturbed_twins`, as many again unperturbed).
    /// Default 10000.
    pub simulations: u64,
    /// Effective Coulomb friction coefficient between object and ground (dimensionless). Default
    /// 0.07, the deceleration (≈0.69 m/s²) measured in the original data.
    pub friction: f64,
    /// Friction model: `coulomb` (default), `rapier_coulomb` or `rapier_simplified`.
    pub friction_model: FrictionModelParam,
    /// With `friction_model: coulomb`, where the friction points sit: `inset` (default) or
    /// `corners`.
    pub friction_points: FrictionPointsParam,
    /// With `friction_points: inset`, the points' distance from the footprint's centre as a
    /// fraction of the corners' (in (0, 1]). Default 0.9.
    pub friction_inset: f64,
    /// Density of every object (kg/m³), so mass ∝ volume. Default 25.
    pub density: f64,
    /// Range of the independent per-axis scale factors [lo, hi]. Default [0.5, 1.5].
    pub scale: [f64; 2],
    /// Range of the speed the impulse gives the centre of mass [lo, hi] (m/s). Default [1, 2].
    pub speed: [f64; 2],
    /// Largest sideways offset (m) added to the point→centre line to turn the impulse (the
    /// original's forceDistMax). Default 0.2.
    pub force_dist_max: f64,
    /// Physics steps (of 1/60 s) between recorded frames. Default 10.
    pub record_every: u32,
    /// At rest (the simulation ends) when the speed stays below this (m/s) ... Default 1.0.
    pub rest_speed: f64,
    /// ... and the angular speed below this (rad/s) ... Default 1.0.
    pub rest_omega: f64,
    /// ... for this many consecutive physics steps; then a final frame is recorded. Default 120
    /// (2 s): the original's sleeping rule (thresholds of about 1.0 in its data, Bullet's 2 s
    /// deactivation time), which gives its rest tail of 0.4–1.6 s (median 0.58 s) rather than
    /// one fixed length.
    pub rest_steps: u32,
    /// A frame counts as moving, and may be kicked in a perturbed simulation, while the speed is
    /// at least this (m/s) ... Default 0.01. (The sleeping thresholds above are far higher: the
    /// original kicked whatever was still awake, and a kick below them does not wake it up.)
    pub moving_speed: f64,
    /// ... or the angular speed at least this (rad/s). Default 0.02.
    pub moving_omega: f64,
    /// A simulation not at rest after this long (s) is discarded and redrawn. Default 7 (as in the
    /// original).
    pub max_duration: f64,
    /// A simulation whose object tilts more than this (degrees) fell over and is discarded and
    /// redrawn. Default 20.
    pub max_tilt_deg: f64,
    /// Discards in a row of one simulation after which the stage fails. Default 100.
    pub max_redraws: u32,
    /// Fraction of the simulations of an object with split `any` that go to `test`. Default 0.2.
    pub test_fraction: f64,
    /// Fraction of the remaining ones that go to `val`. Default 0.1.
    pub val_fraction: f64,
    /// Perturb each trajectory once at a random recorded frame while it moves. Default false.
    pub perturb: bool,
    /// Radius (m/s) of the disk the horizontal velocity change is drawn from. Default 0.2.
    pub perturb_linear: f64,
    /// The yaw-rate change is this (rad/s) times U(0, 1). Default 0.2.
    pub perturb_angular: f64,
    /// With `perturb`, add as many unperturbed simulations from the same distribution (flagged
    /// `perturbed_frame = -1`). Default false.
    pub unperturbed_twins: bool,
    /// Trajectories drawn in `trajectories.svg`/`.png`. Default 12.
    pub plot_trajectories: u32,
    /// `skip` (default) or `fail` on objects that cannot stand upright in the pose the shapes
    /// give them.
    pub on_unstable: OnUnstable,
}

impl Default for SimulateParams {
    fn default() -> Self {
        SimulateParams {
            simulations: 10_000,
            friction: 0.07,
            friction_model: FrictionModelParam::Coulomb,
            friction_points: FrictionPointsParam::Inset,
            friction_inset: crate::scene::DEFAULT_INSET,
            density: 25.0,
            scale: [0.5, 1.5],
            speed: [1.0, 2.0],
            force_dist_max: 0.2,
            record_every: 10,
            rest_speed: 1.0,
            rest_omega: 1.0,
            rest_steps: 120,
            moving_speed: 0.01,
            moving_omega: 0.02,
            max_duration: 7.0,
            max_tilt_deg: 20.0,
            max_redraws: 100,
            test_fraction: 0.2,
            val_fraction: 0.1,
            perturb: false,
            perturb_linear: 0.2,
            perturb_angular: 0.2,
            unperturbed_twins: false,
            plot_trajectories: 12,
            on_unstable: OnUnstable::Skip,
        }
    }
}

/// `x` must satisfy lo < x <= hi.
fn check_open_closed(key: &str, x: f64, lo: f64, hi: f64) -> Result<(), ParamError> {
    if x > lo && x <= hi {
        Ok(())
    } else {
        Err(ParamError::OutOfRange { key: key.into(), value: x.to_string(), range: format!("({lo}, {hi}]") })
    }
}

impl Params for SimulateParams {
    fn validate(&self) -> Result<(), ParamError> {
        check_range("simulations", self.simulations, 1, 100_000_000)?;
        check_open_closed("friction", self.friction, 0.0, 2.0)?;
        check_open_closed("friction_inset", self.friction_inset, 0.0, 1.0)?;
        check_open_closed("density", self.density, 0.0, 1e5)?;
        check_interval("scale", self.scale, 0.0, 100.0)?;
        if !(self.scale[0] > 0.0) {
            return Err(ParamError::Invalid {
                key: "scale".into(),
                reason: format!("[{}, {}] includes scale factors ≤ 0", self.scale[0], self.scale[1]),
            });
        }
        check_interval("speed", self.speed, 0.0, 100.0)?;
        if !(self.speed[0] > 0.0) {
            return Err(ParamError::Invalid { key: "speed".into(), reason: "the lowest speed must be above 0 m/s".into() });
        }
        check_range("force_dist_max", self.force_dist_max, 0.0, 100.0)?;
        check_range("record_every", self.record_every, 1, 10_000)?;
        check_open_closed("rest_speed", self.rest_speed, 0.0, 10.0)?;
        check_open_closed("rest_omega", self.rest_omega, 0.0, 10.0)?;
        check_range("rest_steps", self.rest_steps, 1, 100_000)?;
        check_open_closed("moving_speed", self.moving_speed, 0.0, 10.0)?;
        check_open_closed("moving_omega", self.moving_omega, 0.0, 10.0)?;
        check_open_closed("max_duration", self.max_duration, 0.0, 3600.0)?;
        check_open_closed("max_tilt_deg", self.max_tilt_deg, 0.0, 90.0)?;
        check_range("max_redraws", self.max_redraws, 1, 1_000_000)?;
        check_range("test_fraction", self.test_fraction, 0.0, 1.0)?;
        check_range("val_fraction", self.val_fraction, 0.0, 1.0)?;
        check_range("perturb_linear", self.perturb_linear, 0.0, 100.0)?;
        check_range("perturb_angular", self.perturb_angular, 0.0, 100.0)?;
        if self.unperturbed_twins && !self.perturb {
            return Err(ParamError::Invalid { key: "unperturbed_twins".into(), reason: "only makes sense with `perturb: true`".into() });
        }
        check_range("plot_trajectories", self.plot_trajectories, 0, 1000)?;
        Ok(())
    }
}

impl SimulateParams {
    /// Simulations in the dataset, twins included.
    pub fn total(&self) -> u64 {
        if self.perturb && self.unperturbed_twins {
            2 * self.simulations
        } else {
            self.simulations
        }
    }

    /// Whether simulation `index` is perturbed (the twins come after the perturbed ones).
    pub fn perturbed(&self, index: u64) -> bool {
        self.perturb && index < self.simulations
    }
}

/// Parameters of a `combine` stage, which concatenates datasets.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CombineParams {
    /// Trajectories drawn in `trajectories.svg`/`.png`. Default 12.
    pub plot_trajectories: u32,
}

impl Default for CombineParams {
    fn default() -> Self {
        CombineParams { plot_trajectories: 12 }
    }
}

impl Params for CombineParams {
    fn validate(&self) -> Result<(), ParamError> {
        check_range("plot_trajectories", self.plot_trajectories, 0, 1000)
    }
}
