//! The `trajectories` and `simulations` tables of a dataset, in the column layout of
//! `stage_api::schema`.

use stage_api::Table;

use crate::dataset::SimRecord;
use crate::object::Prepared;

/// (trajectories, simulations), rows in `sim_id` order; `sim_id` is the simulation index.
pub fn dataset_tables(records: &[SimRecord], splits: &[String], objects: &[Prepared]) -> (Table, Table) {
    let rows: usize = records.iter().map(|r| r.run.frames.len()).sum();
    let mut c = TrajColumns::with_capacity(rows);
    for (r, split) in records.iter().zip(splits) {
        let id = &objects[r.object].obj.id;
        for f in &r.run.frames {
            c.sim_id.push(r.index as i64);
            c.object_id.push(id.clone());
            c.split.push(split.clone());
            c.frame.push(f.frame as i64);
            c.step.push(f.step as i64);
            c.f[0].push(f.t);
            c.f[1].push(f.x);
            c.f[2].push(f.z);
            c.f[3].push(f.yaw);
            c.f[4].push(f.vx);
            c.f[5].push(f.vz);
            c.f[6].push(f.omega);
            c.f[7].push(f.y);
            for k in 0..4 {
                c.f[8 + k].push(f.q[k]);
            }
        }
    }
    let [t, x, z, yaw, vx, vz, omega, y, qx, qy, qz, qw] = c.f;
    let traj = Table::new()
        .i64("sim_id", c.sim_id)
        .str("object_id", c.object_id)
        .str("split", c.split)
        .i64("frame", c.frame)
        .i64("step", c.step)
        .f64("t", t)
        .f64("x", x)
        .f64("z", z)
        .f64("yaw", yaw)
        .f64("vx", vx)
        .f64("vz", vz)
        .f64("omega", omega)
        .f64("y", y)
        .f64("qx", qx)
        .f64("qy", qy)
        .f64("qz", qz)
        .f64("qw", qw);

    let col = |f: &dyn Fn(&SimRecord) -> f64| records.iter().map(f).collect::<Vec<f64>>();
    let int = |f: &dyn Fn(&SimRecord) -> i64| records.iter().map(f).collect::<Vec<i64>>();
    let sims = Table::new()
        .i64("sim_id", int(&|r| r.index as i64))
        .str("object_id", records.iter().map(|r| objects[r.object].obj.id.clone()).collect())
        .str("split", splits.to_vec())
        .f64("scale_x", col(&|r| r.scale[0]))
        .f64("scale_y", col(&|r| r.scale[1]))
        .f64("scale_z", col(&|r| r.scale[2]))
        .f64("mass", col(&|r| r.run.mass))
        .f64("inertia_yy", col(&|r| r.run.inertia_yy))
        .f64("impulse_x", col(&|r| r.run.impulse[0]))
        .f64("impulse_z", col(&|r| r.run.impulse[2]))
        .f64("contact_x", col(&|r| r.run.contact[0]))
        .f64("contact_y", col(&|r| r.run.contact[1]))
        .f64("contact_z", col(&|r| r.run.contact[2]))
        .f64("v0", col(&|r| r.run.frames[0].vx.hypot(r.run.frames[0].vz)))
        .f64("omega0", col(&|r| r.run.frames[0].omega))
        .i64("frames", int(&|r| r.run.frames.len() as i64))
        .f64("duration", col(&|r| r.run.frames.last().map_or(0.0, |f| f.t)))
        .i64("perturbed_frame", int(&|r| r.kick.map_or(-1, |k| k.frame as i64)))
        .f64("perturb_dvx", col(&|r| r.kick.map_or(0.0, |k| k.dv[0])))
        .f64("perturb_dvz", col(&|r| r.kick.map_or(0.0, |k| k.dv[2])))
        .f64("perturb_domega", col(&|r| r.kick.map_or(0.0, |k| k.domega)))
        .i64("redraws_fell", int(&|r| r.redraws_fell as i64))
        .i64("redraws_stuck", int(&|r| r.redraws_stuck as i64));
    (traj, sims)
}

struct TrajColumns {
    sim_id: Vec<i64>,
    object_id: Vec<String>,
    split: Vec<String>,
    frame: Vec<i64>,
    step: Vec<i64>,
    f: [Vec<f64>; 12],
}

impl TrajColumns {
    fn with_capacity(n: usize) -> Self {
        TrajColumns {
            sim_id: Vec::with_capacity(n),
            object_id: Vec::with_capacity(n),
            split: Vec::with_capacity(n),
            frame: Vec::with_capacity(n),
            step: Vec::with_capacity(n),
            f: std::array::from_fn(|_| Vec::with_capacity(n)),
        }
    }
}
