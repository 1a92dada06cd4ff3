//! The `trajectories` and `simulations` tables of a dataset, built through the typed tables of
//! `stage_api::schema`.

use stage_api::schema::{FrameRow, SimulationRow, Simulations, Trajectories};

use crate::dataset::SimRecord;
use crate::object::Prepared;

/// (trajectories, simulations), rows in `sim_id` order; `sim_id` is the simulation index.
pub fn dataset_tables(records: &[SimRecord], splits: &[String], objects: &[Prepared]) -> (Trajectories, Simulations) {
    let (mut traj, mut sims) = (Trajectories::default(), Simulations::default());
    for (r, split) in records.iter().zip(splits) {
        let id = &objects[r.object].obj.id;
        for f in &r.run.frames {
            traj.push(FrameRow {
                sim_id: r.index as i64,
                object_id: id.clone(),
                split: split.clone(),
                frame: f.frame as i64,
                step: f.step as i64,
                t: f.t,
                x: f.x,
                z: f.z,
                yaw: f.yaw,
                vx: f.vx,
                vz: f.vz,
                omega: f.omega,
                y: f.y,
                qx: f.q[0],
                qy: f.q[1],
                qz: f.q[2],
                qw: f.q[3],
            });
        }
        let first = &r.run.frames[0];
        sims.push(SimulationRow {
            sim_id: r.index as i64,
            object_id: id.clone(),
            split: split.clone(),
            scale_x: r.scale[0],
            scale_y: r.scale[1],
            scale_z: r.scale[2],
            mass: r.run.mass,
            inertia_yy: r.run.inertia_yy,
            impulse_x: r.run.impulse[0],
            impulse_z: r.run.impulse[2],
            contact_x: r.run.contact[0],
            contact_y: r.run.contact[1],
            contact_z: r.run.contact[2],
            v0: first.vx.hypot(first.vz),
            omega0: first.omega,
            frames: r.run.frames.len() as i64,
            duration: r.run.frames.last().map_or(0.0, |f| f.t),
            perturbed_frame: r.kick.map_or(-1, |k| k.frame as i64),
            perturb_dvx: r.kick.map_or(0.0, |k| k.dv[0]),
            perturb_dvz: r.kick.map_or(0.0, |k| k.dv[2]),
            perturb_domega: r.kick.map_or(0.0, |k| k.domega),
            redraws_fell: r.redraws_fell as i64,
            redraws_stuck: r.redraws_stuck as i64,
        });
    }
    (traj, sims)
}
