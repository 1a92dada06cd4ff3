//! A whole dataset: each simulation drawn from its own seeded stream, discarded and redrawn when
//! it falls over or never rests, run in parallel and returned in index order.

use std::sync::atomic::{AtomicU64, Ordering};

use rand::seq::SliceRandom;
use rand::Rng;
use rapier3d::prelude::FrictionModel;
use rayon::prelude::*;
use stage_api::rng::stream;
use stage_api::schema;

use crate::error::SimError;
use crate::impulse::{draw_push, uniform, Push};
use crate::object::Prepared;
use crate::params::{FrictionModelParam, FrictionPointsParam, SimulateParams};
use crate::perturb::KickDraw;
use crate::rest::SleepingRule;
use crate::run::{run, Kick, Outcome, Run, RunConfig};
use crate::scene::{FrictionKind, PhysicsConfig, DT};

/// One kept simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct SimRecord {
    pub index: u64,
    /// Index into the prepared objects.
    pub object: usize,
    pub scale: [f64; 3],
    pub push: Push,
    pub run: Run,
    pub kick: Option<Kick>,
    pub redraws_fell: u32,
    pub redraws_stuck: u32,
    /// Physics steps of every attempt, discarded ones included.
    pub steps: u64,
}

/// The run settings a parameter set implies.
pub fn run_config(p: &SimulateParams) -> RunConfig {
    let mut physics = PhysicsConfig::new(p.friction);
    physics.kind = match p.friction_model {
        FrictionModelParam::Coulomb => FrictionKind::Points,
        FrictionModelParam::RapierCoulomb => FrictionKind::Rapier(FrictionModel::Coulomb),
        FrictionModelParam::RapierSimplified => FrictionKind::Rapier(FrictionModel::Simplified),
    };
    physics.inset = match p.friction_points {
        FrictionPointsParam::Inset => p.friction_inset,
        FrictionPointsParam::Corners => 1.0,
    };
    RunConfig {
        density: p.density,
        physics,
        rest: SleepingRule { speed: p.rest_speed, omega: p.rest_omega, steps: p.rest_steps },
        record_every: p.record_every,
        max_steps: (p.max_duration / DT).round() as u64,
        max_tilt: p.max_tilt_deg.to_radians(),
    }
}

/// Simulation `index`: the object is drawn once (uniformly); each attempt draws the scale, the push
/// and, if perturbed, the kick. A perturbed simulation is first run unperturbed to learn which
/// frames move, then rerun from scratch with the kick (runs are deterministic, so the two agree up
/// to the kick).
pub fn simulate_one(index: u64, objects: &[Prepared], p: &SimulateParams, cfg: &RunConfig, seed: u64) -> Result<SimRecord, SimError> {
    // The object is the first draw of the simulation's stream, and attempt 0 continues that
    // stream; redraws get streams of their own.
    let mut first = Some(stream(seed, "simulation", index));
    let object = first.as_mut().expect("set above").random_range(0..objects.len());
    let prepared = &objects[object];
    let (mut fell, mut stuck, mut steps) = (0u32, 0u32, 0u64);
    for attempt in 0..p.max_redraws {
        let mut rng = match first.take() {
            Some(rng) => rng,
            None => stream(seed, &format!("simulation redraw {attempt}"), index),
        };
        let scale = [0; 3].map(|_| uniform(&mut rng, p.scale[0], p.scale[1]));
        let obj = prepared.scaled(scale);
        let push = draw_push(&obj, &mut rng, p.speed, p.force_dist_max)?;
        let kick_draw = p.perturbed(index).then(|| KickDraw::draw(&mut rng, p.perturb_linear, p.perturb_angular));

        let mut attempt_run = run(&obj, &push, None, cfg);
        steps += attempt_run.steps;
        let mut kick = None;
        if let (Some(draw), Outcome::Done(plain)) = (&kick_draw, &attempt_run.outcome) {
            let k = draw.kick(&plain.frames, p.moving_speed, p.moving_omega);
            attempt_run = run(&obj, &push, Some(k), cfg);
            steps += attempt_run.steps;
            kick = Some(k);
        }
        match attempt_run.outcome {
            Outcome::Done(r) => {
                return Ok(SimRecord { index, object, scale, push, run: r, kick, redraws_fell: fell, redraws_stuck: stuck, steps })
            }
            Outcome::FellOver => fell += 1,
            Outcome::NeverAtRest => stuck += 1,
        }
    }
    Err(SimError::TooManyRedraws { index, object: prepared.obj.id.clone(), attempts: p.max_redraws, fell, stuck })
}

/// Progress of a running dataset, for the progress bar.
#[derive(Debug, Default)]
pub struct Counters {
    pub done: AtomicU64,
    pub fell: AtomicU64,
    pub stuck: AtomicU64,
    pub steps: AtomicU64,
}

/// All simulations of the dataset, in index order, on the current rayon pool. `on_done` is called
/// after each one (from worker threads).
pub fn generate(
    objects: &[Prepared],
    p: &SimulateParams,
    seed: u64,
    counters: &Counters,
    on_done: &(dyn Fn(&Counters) + Sync),
) -> Result<Vec<SimRecord>, SimError> {
    if objects.is_empty() {
        return Err(SimError::Shapes("no objects to simulate".into()));
    }
    let cfg = run_config(p);
    (0..p.total())
        .into_par_iter()
        .map(|i| {
            let r = simulate_one(i, objects, p, &cfg, seed)?;
            counters.fell.fetch_add(r.redraws_fell as u64, Ordering::Relaxed);
            counters.stuck.fetch_add(r.redraws_stuck as u64, Ordering::Relaxed);
            counters.steps.fetch_add(r.steps, Ordering::Relaxed);
            counters.done.fetch_add(1, Ordering::Relaxed);
            on_done(counters);
            Ok(r)
        })
        .collect()
}

/// The split of each simulation: its object's split, or for objects with split `any` a seeded
/// shuffle of that object's simulations into test (`test_fraction`), val (`val_fraction` of the
/// rest) and train.
pub fn splits(records: &[SimRecord], objects: &[Prepared], p: &SimulateParams, seed: u64) -> Vec<String> {
    let mut out: Vec<String> = records.iter().map(|r| objects[r.object].obj.split.clone()).collect();
    for (o, prepared) in objects.iter().enumerate() {
        if prepared.obj.split != schema::ANY {
            continue;
        }
        let mut mine: Vec<usize> = (0..records.len()).filter(|&i| records[i].object == o).collect();
        mine.shuffle(&mut stream(seed, "split", o as u64));
        let n = mine.len();
        let n_test = (p.test_fraction * n as f64).round() as usize;
        let n_val = (p.val_fraction * (n - n_test) as f64).round() as usize;
        for (k, &i) in mine.iter().enumerate() {
            out[i] = if k < n_test {
                schema::TEST
            } else if k < n_test + n_val {
                schema::VAL
            } else {
                schema::TRAIN
            }
            .to_string();
        }
    }
    out
}
