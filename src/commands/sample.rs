//! `pipeline sample` and `pipeline score`: a trained model's rollouts from one simulation's initial
//! state (and its teacher-forced one-step predictions), and the log-likelihood it gives that simulation's trajectory.

use std::path::PathBuf;

use super::path::{built_dir, stage_index};
use crate::manifest::Plan;
use crate::registry::tools::{self, LoadedModel, Simulation, SimulationError, State};
use crate::store::Store;
use crate::CliError;

/// The model of a stage whose kind serves one, and the dataset it was trained on (or `data`, if
/// given).
fn model_and_data(plan: &Plan, store: &Store, model: &str, data: Option<&str>) -> Result<(Box<dyn LoadedModel>, PathBuf), CliError> {
    let i = stage_index(plan, model)?;
    if !crate::registry::offers(plan.stages[i].kind.kind()).serves_model {
        let kinds = crate::registry::kinds_offering(|c| c.serves_model).join(", ");
        return Err(CliError::Usage(format!("`{model}` is not a stage with a trained model (kinds: {kinds})")));
    }
    let data = match data {
        Some(d) => d.to_string(),
        None => plan.stages[plan.stages[i].inputs["data"][0]].name.clone(),
    };
    let dir = built_dir(plan, store, model)?;
    let m = tools::load_model(&dir).map_err(|source| CliError::ModelUnreadable { dir: dir.clone(), source })?;
    Ok((m, built_dir(plan, store, &data)?))
}

/// One simulation of a dataset; a simulation the dataset lacks, or one without frames, is an error.
fn read_simulation(dir: &std::path::Path, sim: i64) -> Result<Simulation, CliError> {
    tools::read_simulation(dir, sim).map_err(|e| match e {
        SimulationError::Missing { .. } => CliError::Usage(e.to_string()),
        SimulationError::NoCloud { .. } => CliError::Failed(e.to_string()),
        SimulationError::Unreadable { dir, source } => CliError::DatasetUnreadable { dir, source },
    })
}

/// Prints the mean rollout and `samples` sampled rollouts as CSV, beside the simulated truth.
/// Largest rollout `sample` writes (and so holds in memory): 10 000 steps is 28 minutes of
/// simulated time, far past any simulation's rest.
pub const MAX_STEPS: usize = 10_000;
/// Most sampled rollouts besides the mean.
pub const MAX_SAMPLES: usize = 1_000;

/// What `pipeline sample` is asked for: the model's stage, the dataset (its own when `None`), the
/// simulation, and how many steps and sampled rollouts, from which seed.
pub struct Request<'a> {
    pub model: &'a str,
    pub data: Option<&'a str>,
    pub sim: i64,
    pub steps: usize,
    pub samples: usize,
    pub seed: u64,
}

pub fn sample(plan: &Plan, store: &Store, request: Request) -> Result<(), CliError> {
    let Request { model, data, sim, steps, samples, seed } = request;
    if steps == 0 || steps > MAX_STEPS {
        return Err(CliError::Usage(format!("--steps {steps}: expected 1 to {MAX_STEPS}")));
    }
    if samples > MAX_SAMPLES {
        return Err(CliError::Usage(format!("--samples {samples}: expected at most {MAX_SAMPLES}")));
    }
    let (m, dir) = model_and_data(plan, store, model, data)?;
    let s = read_simulation(&dir, sim)?;
    let mean = m.rollout_mean(&s, steps).map_err(CliError::Model)?;
    let drawn = m.rollout_samples(&s, steps, samples, seed).map_err(CliError::Model)?;
    println!("source,sample,frame,vx,vz,omega,x,z,yaw");
    let print = |source: &str, k: usize, states: &[State]| {
        for (f, st) in states.iter().enumerate() {
            println!("{source},{k},{f},{}", st.iter().map(|v| format!("{v:.6}")).collect::<Vec<_>>().join(","));
        }
    };
    let truth: Vec<State> = (0..=steps).map(|f| *s.states.get(f).unwrap_or(s.states.last().unwrap())).collect();
    print("truth", 0, &truth);
    // Teacher-forced: the expected next state given the true state at every step.
    let (forced, _) = m.teacher_forced(&s, &truth).map_err(CliError::Model)?;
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
    let (_, ll) = m.teacher_forced(&s, &s.states).map_err(CliError::Model)?;
    let transitions = s.states.len() - 1;
    if json {
        let si = m.log_likelihood_si(ll, transitions);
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
