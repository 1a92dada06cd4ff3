//! Reads a dataset artifact (`simulations`, `trajectories`, `points` tables) into the training and
//! validation simulations, each with its frames in state order and its object's canonical cloud.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use stage_api::schema::{POINTS, SIMULATIONS, TRAIN, TRAJECTORIES, VAL};
use stage_api::{StageError, Table};

use crate::heading::Heading;
use crate::State;

pub struct Sim {
    pub id: i64,
    /// Index into `TrainingSet::clouds`.
    pub cloud: usize,
    pub scale: [f64; 3],
    /// [vx, vz, omega, x, z, yaw] per recorded frame, SI (in the canonical heading frame once
    /// `TrainingSet::to_heading_frames` has run).
    pub frames: Vec<State>,
    /// The frame the cloud is seen in: identity, or the trajectory's heading frame.
    pub heading: Heading,
    /// World yaw at frame 0, the object's pose the cloud is turned to.
    pub yaw0: f64,
}

pub struct TrainingSet {
    pub train: Vec<Sim>,
    pub val: Vec<Sim>,
    /// Canonical (unscaled) clouds by object, in `object_ids` order.
    pub clouds: Vec<Vec<[f32; 3]>>,
    pub object_ids: Vec<String>,
    /// Seconds between recorded frames (the median over training simulations; 0 if none has two
    /// or the table has no times).
    pub frame_dt: f64,
}

fn bad(slot_reason: String) -> StageError {
    StageError::Input { slot: "data".into(), reason: slot_reason }
}

impl TrainingSet {
    pub fn load(dir: &Path) -> Result<TrainingSet, StageError> {
        let sims = Table::read_parquet(&dir.join(SIMULATIONS))?;
        let traj = Table::read_parquet(&dir.join(TRAJECTORIES))?;
        let pts = Table::read_parquet(&dir.join(POINTS))?;

        // Canonical clouds, points in index order.
        let mut by_object: BTreeMap<String, Vec<(i64, [f32; 3])>> = BTreeMap::new();
        let (pid, pidx) = (pts.get_str("object_id")?, pts.get_i64("point")?);
        let (px, py, pz) = (pts.get_numbers("x")?, pts.get_numbers("y")?, pts.get_numbers("z")?);
        for i in 0..pts.rows() {
            by_object.entry(pid[i].clone()).or_default().push((pidx[i], [px[i] as f32, py[i] as f32, pz[i] as f32]));
        }
        let mut object_ids = Vec::new();
        let mut clouds = Vec::new();
        let mut object_index = HashMap::new();
        for (id, mut p) in by_object {
            p.sort_by_key(|(k, _)| *k);
            object_index.insert(id.clone(), clouds.len());
            object_ids.push(id);
            clouds.push(p.into_iter().map(|(_, q)| q).collect());
        }

        // Frames per simulation, in frame order.
        let tid = traj.get_i64("sim_id")?;
        let tframe = traj.get_i64("frame")?;
        let cols: Vec<Vec<f64>> =
            ["vx", "vz", "omega", "x", "z", "yaw"].iter().map(|c| traj.get_numbers(c)).collect::<Result<_, _>>()?;
        // Frame times give the interval the pose is integrated over; a table without them
        // (hand-made test data) leaves it unknown.
        let times = if traj.columns.iter().any(|c| c.name == "t") { traj.get_numbers("t")? } else { vec![0.0; traj.rows()] };
        let mut frames: HashMap<i64, Vec<(i64, State)>> = HashMap::new();
        let mut first_times: HashMap<i64, Vec<(i64, f64)>> = HashMap::new();
        for i in 0..traj.rows() {
            frames.entry(tid[i]).or_default().push((tframe[i], std::array::from_fn(|d| cols[d][i])));
            if tframe[i] < 2 {
                first_times.entry(tid[i]).or_default().push((tframe[i], times[i]));
            }
        }

        let (sid, sobj, ssplit) = (sims.get_i64("sim_id")?, sims.get_str("object_id")?, sims.get_str("split")?);
        let scales = [sims.get_numbers("scale_x")?, sims.get_numbers("scale_y")?, sims.get_numbers("scale_z")?];
        let (mut train, mut val) = (Vec::new(), Vec::new());
        let mut gaps = Vec::new();
        for i in 0..sims.rows() {
            let dest = match ssplit[i].as_str() {
                TRAIN => &mut train,
                VAL => &mut val,
                _ => continue,
            };
            let cloud = *object_index
                .get(&sobj[i])
                .ok_or_else(|| bad(format!("simulation {} uses object `{}`, which has no points", sid[i], sobj[i])))?;
            if dest_is_train(&ssplit[i]) {
                if let Some(mut t) = first_times.remove(&sid[i]).filter(|t| t.len() == 2) {
                    t.sort_by_key(|(k, _)| *k);
                    gaps.push(t[1].1 - t[0].1);
                }
            }
            let mut f = frames.remove(&sid[i]).ok_or_else(|| bad(format!("simulation {} has no frames", sid[i])))?;
            f.sort_by_key(|(k, _)| *k);
            let frames: Vec<State> = f.into_iter().map(|(_, s)| s).collect();
            dest.push(Sim {
                id: sid[i],
                cloud,
                scale: [scales[0][i], scales[1][i], scales[2][i]],
                heading: Heading::default(),
                yaw0: frames[0][5],
                frames,
            });
        }
        train.sort_by_key(|s| s.id);
        val.sort_by_key(|s| s.id);
        if train.is_empty() {
            return Err(bad(format!("{}: no simulation of the `train` split", dir.display())));
        }
        gaps.sort_by(f64::total_cmp);
        let frame_dt = gaps.get(gaps.len() / 2).copied().unwrap_or(0.0);
        Ok(TrainingSet { train, val, clouds, object_ids, frame_dt })
    }

    /// Turns every simulation into its canonical heading frame (`heading.rs`).
    pub fn to_heading_frames(&mut self) {
        for s in self.train.iter_mut().chain(self.val.iter_mut()) {
            let h = Heading::of(&s.frames[0]);
            s.frames = s.frames.iter().map(|f| h.to_canonical(f)).collect();
            s.heading = h;
        }
    }
}

fn dest_is_train(split: &str) -> bool {
    split == TRAIN
}
