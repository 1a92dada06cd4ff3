//! Reads the trajectories, simulation records and object point clouds of a dataset artifact.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use stage_api::schema::{POINTS, SIMULATIONS, TRAJECTORIES};
use stage_api::{StageError, Table, TableError};

use crate::state::State;

#[derive(Debug, thiserror::Error)]
pub enum DataError {
    #[error(transparent)]
    Table(#[from] TableError),
    #[error("{path}: {reason}")]
    Inconsistent { path: PathBuf, reason: String },
}

impl From<DataError> for StageError {
    fn from(e: DataError) -> Self {
        StageError::Input { slot: "data".into(), reason: e.to_string() }
    }
}

/// One simulated trajectory with what is needed to feed it to a model.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    pub sim_id: i64,
    pub object_id: String,
    pub split: String,
    /// Per-axis scale applied to the canonical object.
    pub scale: [f64; 3],
    /// Frame after which the trajectory was perturbed, −1 if it was not.
    pub perturbed_frame: i64,
    /// Frames 0.. of the recording.
    pub states: Vec<State>,
}

impl Trajectory {
    pub fn frames(&self) -> usize {
        self.states.len()
    }
}

/// The trajectories of some splits of a dataset (sorted by `sim_id`) and the canonical clouds of
/// their objects.
#[derive(Debug, Clone, Default)]
pub struct TrajectorySet {
    pub trajectories: Vec<Trajectory>,
    pub clouds: BTreeMap<String, Vec<[f32; 3]>>,
}

/// Per-simulation record fields the evaluation uses.
struct SimRecord {
    object_id: String,
    scale: [f64; 3],
    perturbed_frame: i64,
}

/// Loads the trajectories whose split is one of `splits`.
pub fn load(dir: &Path, splits: &[&str]) -> Result<TrajectorySet, DataError> {
    let sims = read_simulations(&dir.join(SIMULATIONS))?;
    let path = dir.join(TRAJECTORIES);
    let t = Table::read_parquet(&path)?;
    let (sim, obj, split, frame) =
        (t.get_i64("sim_id")?, t.get_str("object_id")?, t.get_str("split")?, t.get_i64("frame")?);
    let cols = ["vx", "vz", "omega", "x", "z", "yaw"].map(|c| t.get_f64(c));
    let [vx, vz, om, x, z, yaw] = cols;
    let (vx, vz, om, x, z, yaw) = (vx?, vz?, om?, x?, z?, yaw?);
    let mut by_sim: BTreeMap<i64, (String, String, Vec<(i64, State)>)> = BTreeMap::new();
    for i in 0..t.rows() {
        if !splits.contains(&split[i].as_str()) {
            continue;
        }
        let entry = by_sim.entry(sim[i]).or_insert_with(|| (obj[i].clone(), split[i].clone(), Vec::new()));
        entry.2.push((frame[i], [vx[i], vz[i], om[i], x[i], z[i], yaw[i]]));
    }
    let inconsistent = |reason: String| DataError::Inconsistent { path: path.clone(), reason };
    let mut trajectories = Vec::with_capacity(by_sim.len());
    for (sim_id, (object_id, split, mut frames)) in by_sim {
        frames.sort_by_key(|f| f.0);
        if frames.iter().enumerate().any(|(i, f)| f.0 != i as i64) {
            return Err(inconsistent(format!("simulation {sim_id} does not have frames 0, 1, 2, ... without gaps")));
        }
        let rec =
            sims.get(&sim_id).ok_or_else(|| inconsistent(format!("simulation {sim_id} is not in {SIMULATIONS}")))?;
        if rec.object_id != object_id {
            return Err(inconsistent(format!(
                "simulation {sim_id} is of `{object_id}` here but `{}` in {SIMULATIONS}",
                rec.object_id
            )));
        }
        trajectories.push(Trajectory {
            sim_id,
            object_id,
            split,
            scale: rec.scale,
            perturbed_frame: rec.perturbed_frame,
            states: frames.into_iter().map(|f| f.1).collect(),
        });
    }
    let wanted: Vec<&str> = trajectories.iter().map(|t| t.object_id.as_str()).collect();
    let clouds = read_clouds(&dir.join(POINTS), &wanted)?;
    if let Some(missing) = trajectories.iter().find(|t| !clouds.contains_key(&t.object_id)) {
        return Err(DataError::Inconsistent {
            path: dir.join(POINTS),
            reason: format!("no points for object `{}`", missing.object_id),
        });
    }
    Ok(TrajectorySet { trajectories, clouds })
}

fn read_simulations(path: &Path) -> Result<BTreeMap<i64, SimRecord>, DataError> {
    let t = Table::read_parquet(path)?;
    let (sim, obj) = (t.get_i64("sim_id")?, t.get_str("object_id")?);
    let (sx, sy, sz) = (t.get_f64("scale_x")?, t.get_f64("scale_y")?, t.get_f64("scale_z")?);
    let perturbed = t.get_i64("perturbed_frame")?;
    Ok((0..t.rows())
        .map(|i| {
            (
                sim[i],
                SimRecord { object_id: obj[i].clone(), scale: [sx[i], sy[i], sz[i]], perturbed_frame: perturbed[i] },
            )
        })
        .collect())
}

/// Canonical clouds of the named objects, points in `point` order.
fn read_clouds(path: &Path, objects: &[&str]) -> Result<BTreeMap<String, Vec<[f32; 3]>>, DataError> {
    let t = Table::read_parquet(path)?;
    let (obj, point) = (t.get_str("object_id")?, t.get_i64("point")?);
    let (x, y, z) = (t.get_numbers("x")?, t.get_numbers("y")?, t.get_numbers("z")?);
    let mut by_obj: BTreeMap<String, Vec<(i64, [f32; 3])>> = BTreeMap::new();
    for i in 0..t.rows() {
        if objects.contains(&obj[i].as_str()) {
            by_obj.entry(obj[i].clone()).or_default().push((point[i], [x[i] as f32, y[i] as f32, z[i] as f32]));
        }
    }
    Ok(by_obj
        .into_iter()
        .map(|(k, mut pts)| {
            pts.sort_by_key(|p| p.0);
            (k, pts.into_iter().map(|p| p.1).collect())
        })
        .collect())
}

#[cfg(test)]
pub(crate) mod fixture {
    //! A small dataset artifact written to disk, for the tests of this crate.
    use super::*;

    pub const CLOUD_POINTS: usize = 32;

    /// Point `i` of every fixture cloud: a ring of radius 0.1 m at four heights.
    pub fn cloud_point(i: usize) -> [f32; 3] {
        let a = i as f32 * std::f32::consts::TAU / CLOUD_POINTS as f32;
        [0.1 * a.cos(), 0.05 * (i % 4) as f32 - 0.075, 0.1 * a.sin()]
    }

    /// Writes `trajs` (with their scale, split and perturbation) and a 32-point cloud per object.
    pub fn write(dir: &Path, trajs: &[Trajectory]) {
        let mut t = (vec![], vec![], vec![], vec![], vec![[0.0; 6]; 0]);
        for tr in trajs {
            for (f, s) in tr.states.iter().enumerate() {
                t.0.push(tr.sim_id);
                t.1.push(tr.object_id.clone());
                t.2.push(tr.split.clone());
                t.3.push(f as i64);
                t.4.push(*s);
            }
        }
        let col = |k: usize| t.4.iter().map(|s| s[k]).collect::<Vec<f64>>();
        Table::new()
            .i64("sim_id", t.0.clone())
            .str("object_id", t.1.clone())
            .str("split", t.2.clone())
            .i64("frame", t.3.clone())
            .f64("vx", col(0))
            .f64("vz", col(1))
            .f64("omega", col(2))
            .f64("x", col(3))
            .f64("z", col(4))
            .f64("yaw", col(5))
            .write_parquet(&dir.join(TRAJECTORIES))
            .unwrap();
        Table::new()
            .i64("sim_id", trajs.iter().map(|t| t.sim_id).collect())
            .str("object_id", trajs.iter().map(|t| t.object_id.clone()).collect())
            .str("split", trajs.iter().map(|t| t.split.clone()).collect())
            .f64("scale_x", trajs.iter().map(|t| t.scale[0]).collect())
            .f64("scale_y", trajs.iter().map(|t| t.scale[1]).collect())
            .f64("scale_z", trajs.iter().map(|t| t.scale[2]).collect())
            .i64("perturbed_frame", trajs.iter().map(|t| t.perturbed_frame).collect())
            .i64("frames", trajs.iter().map(|t| t.frames() as i64).collect())
            .write_parquet(&dir.join(SIMULATIONS))
            .unwrap();
        let mut objects: Vec<String> = trajs.iter().map(|t| t.object_id.clone()).collect();
        objects.sort();
        objects.dedup();
        // 32 points on a ring, written in descending point order (readers must sort them).
        let mut p = (vec![], vec![], vec![], vec![], vec![]);
        for o in &objects {
            for i in (0..CLOUD_POINTS).rev() {
                p.0.push(o.clone());
                p.1.push(i as i64);
                let q = cloud_point(i);
                p.2.push(q[0]);
                p.3.push(q[1]);
                p.4.push(q[2]);
            }
        }
        Table::new()
            .str("object_id", p.0)
            .i64("point", p.1)
            .with("x", stage_api::ColumnData::F32(p.2))
            .with("y", stage_api::ColumnData::F32(p.3))
            .with("z", stage_api::ColumnData::F32(p.4))
            .write_parquet(&dir.join(POINTS))
            .unwrap();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn traj(sim_id: i64, split: &str, frames: usize) -> Trajectory {
        Trajectory {
            sim_id,
            object_id: format!("cyl/{:03}", sim_id % 2),
            split: split.into(),
            scale: [1.0, 0.5 + sim_id as f64, 1.5],
            perturbed_frame: -1,
            states: (0..frames).map(|f| [1.0, 0.0, 0.0, f as f64, 0.0, 0.0]).collect(),
        }
    }

    #[test]
    fn loads_only_the_asked_splits_sorted_with_clouds() {
        let dir = tempfile::tempdir().unwrap();
        let all = vec![traj(4, "test", 3), traj(2, "train", 4), traj(1, "test", 2)];
        fixture::write(dir.path(), &all);
        let d = load(dir.path(), &["test"]).unwrap();
        assert_eq!(d.trajectories.len(), 2);
        assert_eq!(d.trajectories[0], all[2]);
        assert_eq!(d.trajectories[1], all[0]);
        assert_eq!(d.clouds.len(), 2);
        assert_eq!(d.clouds["cyl/001"].len(), fixture::CLOUD_POINTS);
        assert_eq!(d.clouds["cyl/001"][3], fixture::cloud_point(3));
        assert_eq!(d.trajectories[1].scale, [1.0, 4.5, 1.5]);
    }

    #[test]
    fn a_gap_in_the_frames_is_an_error_naming_the_file() {
        let dir = tempfile::tempdir().unwrap();
        fixture::write(dir.path(), &[traj(1, "test", 3)]);
        // Rewrite the trajectories without frame 1.
        let path = dir.path().join(TRAJECTORIES);
        let t = Table::read_parquet(&path).unwrap();
        let keep = [0usize, 2];
        let mut cut = Table::new();
        for c in &t.columns {
            let data = match &c.data {
                stage_api::ColumnData::F64(v) => stage_api::ColumnData::F64(keep.iter().map(|&i| v[i]).collect()),
                stage_api::ColumnData::I64(v) => stage_api::ColumnData::I64(keep.iter().map(|&i| v[i]).collect()),
                stage_api::ColumnData::Str(v) => {
                    stage_api::ColumnData::Str(keep.iter().map(|&i| v[i].clone()).collect())
                }
                other => other.clone(),
            };
            cut = cut.with(&c.name, data);
        }
        cut.write_parquet(&path).unwrap();
        let e = load(dir.path(), &["test"]).unwrap_err().to_string();
        assert!(e.contains("trajectories.parquet") && e.contains("gaps"), "{e}");
    }
}
