//! A dataset artifact as the baseline reads it: each simulation's object cloud at its scale and
//! its recorded states, by split.

use std::path::Path;

use stage_api::schema;
use stage_api::StageError;

use crate::physics::State;

/// One recorded simulation.
pub struct Simulation {
    pub sim_id: i64,
    pub split: String,
    /// The object's cloud, scaled (m, centre-of-mass frame).
    pub cloud: Vec<[f64; 3]>,
    /// Recorded states, frame 0 first.
    pub frames: Vec<State>,
}

fn input(reason: String) -> StageError {
    StageError::Input { slot: "data".into(), reason }
}

/// Every simulation of the dataset in `dir`, in `sim_id` order.
pub fn read(dir: &Path) -> Result<Vec<Simulation>, StageError> {
    let clouds = schema::read_clouds(dir)?;
    schema::read_recorded(dir, |_| true)?
        .into_iter()
        .map(|r| {
            let s = r.simulation;
            let cloud = clouds
                .get(&s.object_id)
                .ok_or_else(|| input(format!("simulation {} uses object `{}`, which has no points", s.sim_id, s.object_id)))?;
            let k = s.scale();
            Ok(Simulation {
                sim_id: s.sim_id,
                split: s.split,
                cloud: cloud.iter().map(|p| [p[0] * k[0], p[1] * k[1], p[2] * k[2]]).collect(),
                frames: r.states,
            })
        })
        .collect()
}
