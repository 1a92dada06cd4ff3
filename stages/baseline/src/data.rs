//! A dataset artifact as the baseline reads it: each simulation's object cloud at its scale and
//! its recorded states, by split.

use std::collections::BTreeMap;
use std::path::Path;

use stage_api::schema::{POINTS, SIMULATIONS, TRAJECTORIES};
use stage_api::{StageError, Table};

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
    let points = Table::read_parquet(&dir.join(POINTS))?;
    let (ids, px, py, pz) = (points.get_str("object_id")?, points.get_f64("x")?, points.get_f64("y")?, points.get_f64("z")?);
    let mut clouds: BTreeMap<&str, Vec<[f64; 3]>> = BTreeMap::new();
    for i in 0..ids.len() {
        clouds.entry(ids[i].as_str()).or_default().push([px[i], py[i], pz[i]]);
    }
    let sims = Table::read_parquet(&dir.join(SIMULATIONS))?;
    let (sid, obj, split) = (sims.get_i64("sim_id")?, sims.get_str("object_id")?, sims.get_str("split")?);
    let (sx, sy, sz) = (sims.get_f64("scale_x")?, sims.get_f64("scale_y")?, sims.get_f64("scale_z")?);
    let traj = Table::read_parquet(&dir.join(TRAJECTORIES))?;
    let (tid, frame) = (traj.get_i64("sim_id")?, traj.get_i64("frame")?);
    let cols = ["vx", "vz", "omega", "x", "z", "yaw"].map(|c| traj.get_f64(c));
    let cols: Vec<&[f64]> = cols.into_iter().collect::<Result<_, _>>()?;
    let mut frames: BTreeMap<i64, Vec<(i64, State)>> = BTreeMap::new();
    for r in 0..tid.len() {
        frames.entry(tid[r]).or_default().push((frame[r], std::array::from_fn(|d| cols[d][r])));
    }
    let mut out = Vec::with_capacity(sid.len());
    for i in 0..sid.len() {
        let cloud = clouds.get(obj[i].as_str()).ok_or_else(|| input(format!("simulation {} uses object `{}`, which has no points", sid[i], obj[i])))?;
        let mut f = frames.remove(&sid[i]).ok_or_else(|| input(format!("simulation {} has no frames", sid[i])))?;
        f.sort_by_key(|(k, _)| *k);
        out.push(Simulation {
            sim_id: sid[i],
            split: split[i].clone(),
            cloud: cloud.iter().map(|p| [p[0] * sx[i], p[1] * sy[i], p[2] * sz[i]]).collect(),
            frames: f.into_iter().map(|(_, s)| s).collect(),
        });
    }
    out.sort_by_key(|s| s.sim_id);
    Ok(out)
}
