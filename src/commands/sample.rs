//! `pipeline sample` and `pipeline score`: a trained model's rollouts from one simulation's initial
//! state (and its teacher-forced one-step predictions), and the log-likelihood it gives that simulation's trajectory.

use std::path::{Path, PathBuf};

use stage_api::{schema, Table};
use stage_model::{State, TrainedModel};

use super::path::{built_dir, stage_index};
use crate::manifest::Plan;
use crate::store::Store;
use crate::CliError;

/// One simulation of a dataset, ready for the model.
struct Simulation {
    states: Vec<State>,
    canonical: Vec<[f32; 3]>,
    scale: [f64; 3],
}

/// The model of a train stage and the dataset it was trained on (or `data`, if given).
fn model_and_data(plan: &Plan, store: &Store, model: &str, data: Option<&str>) -> Result<(TrainedModel, PathBuf), CliError> {
    let i = stage_index(plan, model)?;
    if plan.stages[i].kind.kind() != "train" {
        return Err(CliError::Usage(format!("`{model}` is not a train stage")));
    }
    let data = match data {
        Some(d) => d.to_string(),
        None => plan.stages[plan.stages[i].inputs["data"][0]].name.clone(),
    };
    let dir = built_dir(plan, store, model)?;
    let m = TrainedModel::load(&dir, "cpu").map_err(|e| CliError::Failed(format!("{}: {e}", dir.display())))?;
    Ok((m, built_dir(plan, store, &data)?))
}

fn read_simulation(dir: &Path, sim: i64) -> Result<Simulation, CliError> {
    let fail = |e: stage_api::TableError| CliError::Failed(e.to_string());
    let sims = Table::read_parquet(&dir.join(schema::SIMULATIONS)).map_err(fail)?;
    let row = sims.get_i64("sim_id").map_err(fail)?.iter().position(|&s| s == sim)
        .ok_or_else(|| CliError::Usage(format!("the dataset has no simulation {sim}")))?;
    let object = sims.get_str("object_id").map_err(fail)?[row].clone();
    let scale = [sims.get_f64("scale_x").map_err(fail)?[row], sims.get_f64("scale_y").map_err(fail)?[row], sims.get_f64("scale_z").map_err(fail)?[row]];
    let traj = Table::read_parquet(&dir.join(schema::TRAJECTORIES)).map_err(fail)?;
    let ids = traj.get_i64("sim_id").map_err(fail)?;
    let cols: Vec<&[f64]> = ["vx", "vz", "omega", "x", "z", "yaw"].iter().map(|c| traj.get_f64(c)).collect::<Result<_, _>>().map_err(fail)?;
    let states = (0..ids.len()).filter(|&r| ids[r] == sim).map(|r| std::array::from_fn(|k| cols[k][r])).collect();
    let points = Table::read_parquet(&dir.join(schema::POINTS)).map_err(fail)?;
    let owner = points.get_str("object_id").map_err(fail)?;
    let (px, py, pz) = (points.get_f64("x").map_err(fail)?, points.get_f64("y").map_err(fail)?, points.get_f64("z").map_err(fail)?);
    let canonical = (0..owner.len()).filter(|&r| owner[r] == object).map(|r| [px[r] as f32, py[r] as f32, pz[r] as f32]).collect();
    Ok(Simulation { states, canonical, scale })
}

/// Prints the mean rollout and `samples` sampled rollouts as CSV, beside the simulated truth.
/// Largest rollout `sample` writes (and so holds in memory): 10 000 steps is 28 minutes of
/// simulated time, far past any simulation's rest.
pub const MAX_STEPS: usize = 10_000;
/// Most sampled rollouts besides the mean.
pub const MAX_SAMPLES: usize = 1_000;

pub fn sample(plan: &Plan, store: &Store, model: &str, data: Option<&str>, sim: i64, steps: usize, samples: usize, seed: u64) -> Result<(), CliError> {
    if steps == 0 || steps > MAX_STEPS {
        return Err(CliError::Usage(format!("--steps {steps}: expected 1 to {MAX_STEPS}")));
    }
    if samples > MAX_SAMPLES {
        return Err(CliError::Usage(format!("--samples {samples}: expected at most {MAX_SAMPLES}")));
    }
    let (m, dir) = model_and_data(plan, store, model, data)?;
    let s = read_simulation(&dir, sim)?;
    let cloud = vec![m.prepare_cloud(&s.canonical, s.scale)];
    let fail = |e: stage_model::ModelError| CliError::Failed(e.to_string());
    let mean = m.rollout_mean(&cloud, &[s.states[0]], steps).map_err(fail)?.remove(0);
    let drawn = m.rollout_sample(&cloud, &[s.states[0]], steps, samples, seed).map_err(fail)?.remove(0);
    println!("source,sample,frame,vx,vz,omega,x,z,yaw");
    let print = |source: &str, k: usize, states: &[State]| {
        for (f, st) in states.iter().enumerate() {
            println!("{source},{k},{f},{}", st.iter().map(|v| format!("{v:.6}")).collect::<Vec<_>>().join(","));
        }
    };
    let truth: Vec<State> = (0..=steps).map(|f| *s.states.get(f).unwrap_or(s.states.last().unwrap())).collect();
    print("truth", 0, &truth);
    // Teacher-forced: the expected next state given the true state at every step.
    let forced = m.teacher_forced(&cloud, &[truth.clone()]).map_err(fail)?.means.remove(0);
    print("single", 0, &[&truth[..1], &forced[..]].concat());
    print("mean", 0, &mean);
    for (k, d) in drawn.iter().enumerate() {
        print("sample", k, d);
    }
    Ok(())
}

/// Prints the log-likelihood the model gives the simulation's recorded trajectory.
pub fn score(plan: &Plan, store: &Store, model: &str, data: Option<&str>, sim: i64) -> Result<(), CliError> {
    let (m, dir) = model_and_data(plan, store, model, data)?;
    let s = read_simulation(&dir, sim)?;
    let cloud = vec![m.prepare_cloud(&s.canonical, s.scale)];
    let tf = m.teacher_forced(&cloud, &[s.states.clone()]).map_err(|e| CliError::Failed(e.to_string()))?;
    println!("simulation {sim}: {} transitions, log-likelihood {:.4} (normalised units, summed over steps and dimensions)", s.states.len() - 1, tf.log_likelihood[0]);
    Ok(())
}
