//! Reads a dataset artifact (`simulations`, `trajectories`, `points` tables) into the training and
//! validation simulations, each with its frames in state order and its object's canonical cloud.

use std::collections::HashMap;
use std::path::Path;

use stage_api::schema::{self, TRAIN, VAL};
use stage_api::StageError;

use crate::data::cloud::prepare_cloud;
use crate::heading::Heading;
use crate::prior::PhysicsPrior;
use crate::State;
use stage_baseline::Body;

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
    /// A hybrid model's physics body of the object at its scale (`TrainingSet::with_prior`).
    pub body: Option<Body>,
}

pub struct TrainingSet {
    pub train: Vec<Sim>,
    pub val: Vec<Sim>,
    /// Canonical (unscaled) clouds by object, in `object_ids` order.
    pub clouds: Vec<Vec<[f32; 3]>>,
    pub object_ids: Vec<String>,
    /// Seconds between recorded frames (the median over training simulations; 0 if none has two).
    pub frame_dt: f64,
}

fn bad(slot_reason: String) -> StageError {
    StageError::Input { slot: "data".into(), reason: slot_reason }
}

impl TrainingSet {
    pub fn load(dir: &Path) -> Result<TrainingSet, StageError> {
        // Canonical clouds, in object-id order.
        let mut object_ids = Vec::new();
        let mut clouds = Vec::new();
        let mut object_index = HashMap::new();
        for (id, cloud) in schema::read_clouds(dir)? {
            object_index.insert(id.clone(), clouds.len());
            object_ids.push(id);
            clouds.push(cloud.iter().map(|p| p.map(|v| v as f32)).collect());
        }

        let (mut train, mut val) = (Vec::new(), Vec::new());
        let mut gaps = Vec::new();
        for r in schema::read_recorded(dir, |split| split == TRAIN || split == VAL)? {
            let s = &r.simulation;
            let cloud = *object_index
                .get(&s.object_id)
                .ok_or_else(|| bad(format!("simulation {} uses object `{}`, which has no points", s.sim_id, s.object_id)))?;
            let dest = if s.split == TRAIN {
                // The interval the pose is integrated over.
                if r.times.len() >= 2 {
                    gaps.push(r.times[1] - r.times[0]);
                }
                &mut train
            } else {
                &mut val
            };
            dest.push(Sim {
                id: s.sim_id,
                cloud,
                scale: s.scale(),
                heading: Heading::default(),
                yaw0: r.states[0][5],
                frames: r.states,
                body: None,
            });
        }
        if train.is_empty() {
            return Err(bad(format!("{}: no simulation of the `train` split", dir.display())));
        }
        gaps.sort_by(f64::total_cmp);
        let frame_dt = gaps.get(gaps.len() / 2).copied().unwrap_or(0.0);
        Ok(TrainingSet { train, val, clouds, object_ids, frame_dt })
    }

    /// Gives every simulation the physics body of its object at its scale, from the cloud the
    /// model is fed (`points` of it), as a trained hybrid will build it at inference.
    pub fn with_prior(&mut self, prior: &PhysicsPrior, points: usize) {
        for s in self.train.iter_mut().chain(self.val.iter_mut()) {
            s.body = Some(prior.body(&prepare_cloud(&self.clouds[s.cloud], s.scale, points)));
        }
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
