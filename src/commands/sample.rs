//! `pipeline sample` and `pipeline score`: a trained model's rollouts from one simulation's initial
//! state (and its teacher-forced one-step predictions), and the log-likelihood it gives that simulation's trajectory.

use std::path::{Path, PathBuf};

use stage_api::schema;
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
    let m = TrainedModel::load(&dir, "cpu").map_err(|source| CliError::ModelUnreadable { dir: dir.clone(), source })?;
    Ok((m, built_dir(plan, store, &data)?))
}

/// One simulation of a dataset, read through the evaluation's dataset reader: frames in order,
/// its object's cloud; a simulation the dataset lacks, or one without frames, is an error.
fn read_simulation(dir: &Path, sim: i64) -> Result<Simulation, CliError> {
    let set = stage_evaluate::dataset::load(dir, &[schema::TRAIN, schema::VAL, schema::TEST])
        .map_err(|source| CliError::DatasetUnreadable { dir: dir.to_path_buf(), source })?;
    let t = set
        .trajectories
        .into_iter()
        .find(|t| t.sim_id == sim)
        .ok_or_else(|| CliError::Usage(format!("the dataset in {} has no simulation {sim} with frames", dir.display())))?;
    let canonical = set
        .clouds
        .get(&t.object_id)
        .cloned()
        .ok_or_else(|| CliError::Failed(format!("{}: object `{}` of simulation {sim} has no points", dir.display(), t.object_id)))?;
    Ok(Simulation { states: t.states, canonical, scale: t.scale })
}

/// Prints the mean rollout and `samples` sampled rollouts as CSV, beside the simulated truth.
/// Largest rollout `sample` writes (and so holds in memory): 10 000 steps is 28 minutes of
/// simulated time, far past any simulation's rest.
pub const MAX_STEPS: usize = 10_000;
/// Most sampled rollouts besides the mean.
pub const MAX_SAMPLES: usize = 1_000;

pub fn sample(
    plan: &Plan,
    store: &Store,
    model: &str,
    data: Option<&str>,
    sim: i64,
    steps: usize,
    samples: usize,
    seed: u64,
) -> Result<(), CliError> {
    if steps == 0 || steps > MAX_STEPS {
        return Err(CliError::Usage(format!("--steps {steps}: expected 1 to {MAX_STEPS}")));
    }
    if samples > MAX_SAMPLES {
        return Err(CliError::Usage(format!("--samples {samples}: expected at most {MAX_SAMPLES}")));
    }
    let (m, dir) = model_and_data(plan, store, model, data)?;
    let s = read_simulation(&dir, sim)?;
    let cloud = vec![m.prepare_cloud(&s.canonical, s.scale)];
    let mean = m.rollout_mean(&cloud, &[s.states[0]], steps)?.remove(0);
    let drawn = m.rollout_sample(&cloud, &[s.states[0]], steps, samples, seed)?.remove(0);
    println!("source,sample,frame,vx,vz,omega,x,z,yaw");
    let print = |source: &str, k: usize, states: &[State]| {
        for (f, st) in states.iter().enumerate() {
            println!("{source},{k},{f},{}", st.iter().map(|v| format!("{v:.6}")).collect::<Vec<_>>().join(","));
        }
    };
    let truth: Vec<State> = (0..=steps).map(|f| *s.states.get(f).unwrap_or(s.states.last().unwrap())).collect();
    print("truth", 0, &truth);
    // Teacher-forced: the expected next state given the true state at every step.
    let forced = m.teacher_forced(&cloud, &[truth.clone()])?.means.remove(0);
    print("single", 0, &[&truth[..1], &forced[..]].concat());
    print("mean", 0, &mean);
    for (k, d) in drawn.iter().enumerate() {
        print("sample", k, d);
    }
    Ok(())
}

/// Prints the log-likelihood the model gives the simulation's recorded trajectory.
pub fn score(plan: &Plan, store: &Store, model: &str, data: Option<&str>, sim: i64, json: bool) -> Result<(), CliError> {
    let (m, dir) = model_and_data(plan, store, model, data)?;
    let s = read_simulation(&dir, sim)?;
    let cloud = vec![m.prepare_cloud(&s.canonical, s.scale)];
    let tf = m.teacher_forced(&cloud, &[s.states.clone()])?;
    let (transitions, ll) = (s.states.len() - 1, tf.log_likelihood[0]);
    if json {
        let si = m.log_likelihood_to_si(ll, transitions);
        let out = serde_json::json!({
            "schema": "pipeline-score/1",
            "model": model,
            "sim": sim,
            "transitions": transitions,
            "log_likelihood": ll,
            "log_likelihood_si": si,
        });
        println!("{}", serde_json::to_string_pretty(&out).expect("JSON serialises"));
    } else {
        println!(
            "simulation {sim}: {transitions} transitions, log-likelihood {ll:.4} (normalised units, summed over steps and dimensions)"
        );
    }
    Ok(())
}
