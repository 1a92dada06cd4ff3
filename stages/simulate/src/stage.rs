//! The `simulate` and `combine` stage kinds: inputs, parameters, and writing the artifact.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::Ordering;
use std::time::Instant;

use stage_api::schema::{self, Simulations, Trajectories};
use stage_api::{InputSlot, StageContext, StageError, TypedStage};

use crate::combine::combine;
use crate::dataset::{generate, splits, Counters};
use crate::error::SimError;
use crate::object::Prepared as PreparedObject;
use crate::params::{CombineParams, OnUnstable, SimulateParams};
use crate::plot::{tracks, write_plots};
use crate::shapes::ShapeSet;
use crate::summary::Summary;
use crate::tables::dataset_tables;

/// Simulates a dataset of pushed objects sliding to rest on a plane.
pub struct SimulateStage;

/// Concatenates datasets into one.
pub struct CombineStage;

static SIMULATE_INPUTS: [InputSlot; 1] = [InputSlot {
    name: "shapes",
    many: false,
    kinds: &["shapes"],
    about: "the objects to simulate (meshes, mass properties, point clouds)",
}];

static COMBINE_INPUTS: [InputSlot; 1] =
    [InputSlot { name: "datasets", many: true, kinds: &["simulate", "combine"], about: "the datasets to concatenate, in order" }];

impl TypedStage for SimulateStage {
    const KIND: &'static str = "simulate";
    const ABOUT: &'static str =
        "simulates objects pushed once on a plane until they come to rest (rapier3d, 60 Hz), recording every 10th step";
    const INPUTS: &'static [InputSlot] = &SIMULATE_INPUTS;
    type Params = SimulateParams;
    fn threads_for(&self, _params: &Self::Params, available: usize) -> usize {
        available.max(1)
    }
    fn produce(&self, ctx: &StageContext, p: &SimulateParams) -> Result<(), StageError> {
        let shapes_dir = ctx.input("shapes")?;
        let Prepared { objects, unstable } = prepare(&ShapeSet::read(shapes_dir)?, p.scale[0], p.on_unstable)?;
        ctx.log(format!("{} objects from {}", objects.len(), shapes_dir.display()));
        if !unstable.is_empty() {
            ctx.log(format!(
                "skipped {} of {} objects that cannot stand upright (on_unstable: skip):",
                unstable.len(),
                objects.len() + unstable.len()
            ));
            for (object, reason) in &unstable {
                ctx.log(format!("  {object}: {reason}"));
            }
        }

        let total = p.total();
        ctx.progress.set_length(total);
        let start = Instant::now();
        let counters = Counters::default();
        let on_done = |c: &Counters| {
            let done = c.done.load(Ordering::Relaxed);
            let rate = done as f64 / start.elapsed().as_secs_f64().max(1e-9);
            ctx.progress.set_position(done);
            ctx.progress.set_message(format!(
                "{done}/{total} sims, {rate:.0} sims/s, discarded: fell {} stuck {}",
                c.fell.load(Ordering::Relaxed),
                c.stuck.load(Ordering::Relaxed)
            ));
        };
        let records = generate(&objects, p, ctx.seed, &counters, &on_done)?;
        let secs = start.elapsed().as_secs_f64();
        let steps = counters.steps.load(Ordering::Relaxed);
        ctx.log(format!(
            "simulated {total} in {secs:.1} s on {} threads: {:.0} sims/s, {:.0} physics steps/s",
            ctx.threads,
            total as f64 / secs,
            steps as f64 / secs
        ));

        let split = splits(&records, &objects, p, ctx.seed);
        let (traj, sims) = dataset_tables(&records, &split, &objects);
        // The shape tables are passed through whole, so consumers can look up any object.
        for name in schema::SHAPE_TABLES {
            let (from, to) = (shapes_dir.join(name), ctx.out(name));
            std::fs::copy(&from, &to).map_err(|e| StageError::io(&from, e))?;
        }
        finish(ctx, &traj, &sims, Some(p.friction), p.plot_trajectories, unstable.into_iter().collect())?;
        Ok(())
    }
}

impl TypedStage for CombineStage {
    const KIND: &'static str = "combine";
    const ABOUT: &'static str = "concatenates datasets: simulations renumbered in input order, objects and splits kept";
    const INPUTS: &'static [InputSlot] = &COMBINE_INPUTS;
    type Params = CombineParams;
    fn produce(&self, ctx: &StageContext, p: &CombineParams) -> Result<(), StageError> {
        let dirs = ctx.inputs_of("datasets");
        let c = combine(dirs)?;
        ctx.log(format!("combined {} datasets: {} simulations", dirs.len(), c.simulations.rows()));
        c.write_shapes(&ctx.out_dir)?;
        // The inputs may differ in μ, so the friction law is given per unit g.
        finish(ctx, &c.trajectories, &c.simulations, None, p.plot_trajectories, Default::default())?;
        Ok(())
    }
}

/// Prepares every object for scale factors ≥ `min_scale`. Objects that cannot stand upright fail
/// the stage, all named, with `OnUnstable::Fail`; with `Skip` they are left out and returned
/// with their reasons, unless none stands.
pub fn prepare(shapes: &ShapeSet, min_scale: f64, on_unstable: OnUnstable) -> Result<Prepared, SimError> {
    let (mut objects, mut unstable) = (Vec::new(), Vec::new());
    for o in &shapes.objects {
        match PreparedObject::new(o.clone(), min_scale) {
            Ok(p) => objects.push(p),
            Err(SimError::CannotStand { object, reason }) => unstable.push((object, reason)),
            Err(e) => return Err(e),
        }
    }
    if unstable.is_empty() || (on_unstable == OnUnstable::Skip && !objects.is_empty()) {
        return Ok(Prepared { objects, unstable });
    }
    match unstable.len() {
        1 => {
            let (object, reason) = unstable.remove(0);
            Err(SimError::CannotStand { object, reason })
        }
        _ => Err(SimError::CannotStandMany(unstable.iter().map(|(o, r)| format!("`{o}` ({r})")).collect::<Vec<_>>().join("; "))),
    }
}

/// The objects ready to simulate, and those left out as unable to stand (id, reason).
#[derive(Debug)]
pub struct Prepared {
    pub objects: Vec<PreparedObject>,
    pub unstable: Vec<(String, String)>,
}

/// Writes the dataset tables, the summary (also logged) and the plots.
fn finish(
    ctx: &StageContext,
    traj: &Trajectories,
    sims: &Simulations,
    mu: Option<f64>,
    plot_n: u32,
    skipped_unstable: BTreeMap<String, String>,
) -> Result<(), StageError> {
    traj.write(&ctx.out_dir)?;
    sims.write(&ctx.out_dir)?;
    let summary = Summary { skipped_unstable, ..Summary::from_tables(traj, sims, mu)? };
    write_json(&ctx.out(schema::SUMMARY), &summary)?;
    for line in summary.lines() {
        ctx.log(line);
    }
    if plot_n > 0 {
        let title = format!("{}: first {} of {} trajectories, from above", ctx.name, plot_n.min(sims.rows() as u32), sims.rows());
        write_plots(&ctx.out_dir, "trajectories", &title, &tracks(traj, plot_n as usize)?)?;
    }
    Ok(())
}

fn write_json(path: &Path, v: &impl serde::Serialize) -> Result<(), StageError> {
    let text = serde_json::to_string_pretty(v).map_err(|e| StageError::failed(format!("{}: {e}", path.display())))?;
    std::fs::write(path, text + "\n").map_err(|e| StageError::io(path, e))
}
