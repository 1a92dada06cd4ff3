//! Reads the trajectories, simulation records and object point clouds of a dataset artifact.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use stage_api::schema;
use stage_api::{StageError, TableError};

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

/// Loads the trajectories whose split is one of `splits`.
pub fn load(dir: &Path, splits: &[&str]) -> Result<TrajectorySet, DataError> {
    let trajectories: Vec<Trajectory> = schema::read_recorded(dir, |split| splits.contains(&split))?
        .into_iter()
        .map(|r| Trajectory {
            scale: r.simulation.scale(),
            sim_id: r.simulation.sim_id,
            object_id: r.simulation.object_id,
            split: r.simulation.split,
            perturbed_frame: r.simulation.perturbed_frame,
            states: r.states,
        })
        .collect();
    let wanted: std::collections::BTreeSet<&str> = trajectories.iter().map(|t| t.object_id.as_str()).collect();
    let clouds: BTreeMap<String, Vec<[f32; 3]>> = schema::read_clouds(dir)?
        .into_iter()
        .filter(|(id, _)| wanted.contains(id.as_str()))
        .map(|(id, cloud)| (id, cloud.iter().map(|p| p.map(|v| v as f32)).collect()))
        .collect();
    if let Some(missing) = trajectories.iter().find(|t| !clouds.contains_key(&t.object_id)) {
        return Err(DataError::Inconsistent {
            path: dir.join(schema::POINTS),
            reason: format!("no points for object `{}`", missing.object_id),
        });
    }
    Ok(TrajectorySet { trajectories, clouds })
}

#[cfg(test)]
pub(crate) mod fixture {
    //! A small dataset artifact written to disk, for the tests of this crate.
    use super::*;
    use stage_api::schema::{FrameRow, PointRow, Points, SimulationRow, Simulations, Trajectories};

    pub const CLOUD_POINTS: usize = 32;

    /// Point `i` of every fixture cloud: a ring of radius 0.1 m at four heights.
    pub fn cloud_point(i: usize) -> [f32; 3] {
        let a = i as f32 * std::f32::consts::TAU / CLOUD_POINTS as f32;
        [0.1 * a.cos(), 0.05 * (i % 4) as f32 - 0.075, 0.1 * a.sin()]
    }

    /// Writes `trajs` (with their scale, split and perturbation) and a 32-point cloud per object.
    pub fn write(dir: &Path, trajs: &[Trajectory]) {
        let (mut frames, mut sims) = (Trajectories::default(), Simulations::default());
        for tr in trajs {
            for (f, s) in tr.states.iter().enumerate() {
                frames.push(FrameRow::planar(tr.sim_id, &tr.object_id, &tr.split, f as i64, f as f64 / 6.0, *s));
            }
            sims.push(SimulationRow {
                sim_id: tr.sim_id,
                object_id: tr.object_id.clone(),
                split: tr.split.clone(),
                scale_x: tr.scale[0],
                scale_y: tr.scale[1],
                scale_z: tr.scale[2],
                frames: tr.frames() as i64,
                perturbed_frame: tr.perturbed_frame,
                ..SimulationRow::default()
            });
        }
        frames.write(dir).unwrap();
        sims.write(dir).unwrap();
        let mut objects: Vec<String> = trajs.iter().map(|t| t.object_id.clone()).collect();
        objects.sort();
        objects.dedup();
        // 32 points on a ring, written in descending point order (readers must sort them).
        let mut points = Points::default();
        for o in &objects {
            for i in (0..CLOUD_POINTS).rev() {
                let [x, y, z] = cloud_point(i).map(f64::from);
                points.push(PointRow { object_id: o.clone(), point: i as i64, x, y, z });
            }
        }
        points.write(dir).unwrap();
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
        let t = stage_api::schema::Trajectories::read(dir.path()).unwrap();
        t.select(&[0, 2]).write(dir.path()).unwrap();
        let e = load(dir.path(), &["test"]).unwrap_err().to_string();
        assert!(e.contains("trajectories.parquet") && e.contains("gaps"), "{e}");
    }
}
