//! Small made-up trajectories and datasets for the tests of this crate.

use std::collections::BTreeMap;

use crate::dataset::{Trajectory, TrajectorySet};
use crate::metrics::FRAME_DT_S;
use crate::state::State;

/// An object pushed along +x at `v0` m/s, spinning at 2·v rad/s, slowing down linearly to rest at
/// the last of `frames` frames.
pub fn sliding(sim_id: i64, frames: usize, v0: f64) -> Trajectory {
    let mut states: Vec<State> = Vec::with_capacity(frames);
    let (mut x, mut yaw) = (0.0, 0.0);
    for f in 0..frames {
        let v = v0 * (1.0 - f as f64 / (frames - 1) as f64);
        states.push([v, 0.0, 2.0 * v, x, 0.0, yaw]);
        x += v * FRAME_DT_S;
        yaw += 2.0 * v * FRAME_DT_S;
    }
    Trajectory {
        sim_id,
        object_id: format!("cylinders/{:03}", sim_id % 3),
        split: "test".into(),
        scale: [1.0, 1.2, 0.8],
        perturbed_frame: -1,
        states,
    }
}

/// The same trajectory kicked after `frame`: from then on it is faster by `dv` m/s.
pub fn kicked(mut t: Trajectory, frame: usize, dv: f64) -> Trajectory {
    t.perturbed_frame = frame as i64;
    let last = t.states.len() - 1;
    for s in &mut t.states[frame + 1..last] {
        s[0] += dv;
    }
    t
}

/// A dataset of these trajectories with a unit cloud for each object.
pub fn dataset(trajectories: Vec<Trajectory>) -> TrajectorySet {
    let clouds: BTreeMap<String, Vec<[f32; 3]>> =
        trajectories.iter().map(|t| (t.object_id.clone(), vec![[0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]])).collect();
    TrajectorySet { trajectories, clouds }
}
