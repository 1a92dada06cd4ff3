//! What the commands other than `run` need from the stage crates (a trained model to sample and
//! score, a simulation to read, the benchmarks, the process set-up), behind types of the runner's
//! own, so that the commands name no stage crate.

use std::path::Path;

use stage_api::schema;
pub use stage_api::State;

/// A failure inside a stage crate's code, with its chain of causes.
pub type ToolError = Box<dyn std::error::Error + Send + Sync + 'static>;

/// Allocator and thread-pool settings for the model stages; called first, before any thread exists.
pub fn tune_process() {
    stage_model::tune_process();
}

/// One recorded simulation, ready for a model: its states in frame order, its object's cloud in
/// the object's own frame, and the object's scale.
pub struct Simulation {
    pub states: Vec<State>,
    pub canonical: Vec<[f32; 3]>,
    pub scale: [f64; 3],
}

/// Why a simulation could not be read from a dataset.
#[derive(Debug, thiserror::Error)]
pub enum SimulationError {
    /// The dataset's files cannot be read.
    #[error("{}", dir.display())]
    Unreadable {
        dir: std::path::PathBuf,
        #[source]
        source: ToolError,
    },
    /// The dataset has no simulation of that number with frames.
    #[error("the dataset in {} has no simulation {sim} with frames", dir.display())]
    Missing { dir: std::path::PathBuf, sim: i64 },
    /// The simulation's object has no points.
    #[error("{}: object `{object}` of simulation {sim} has no points", dir.display())]
    NoCloud { dir: std::path::PathBuf, object: String, sim: i64 },
}

/// Simulation `sim` of the dataset in `dir` (any split), read through the evaluation's reader.
pub fn read_simulation(dir: &Path, sim: i64) -> Result<Simulation, SimulationError> {
    let set = stage_evaluate::dataset::load(dir, &[schema::TRAIN, schema::VAL, schema::TEST])
        .map_err(|e| SimulationError::Unreadable { dir: dir.to_path_buf(), source: Box::new(e) })?;
    let t = set.trajectories.into_iter().find(|t| t.sim_id == sim).ok_or(SimulationError::Missing { dir: dir.to_path_buf(), sim })?;
    let canonical = set.clouds.get(&t.object_id).cloned().ok_or_else(|| SimulationError::NoCloud {
        dir: dir.to_path_buf(),
        object: t.object_id.clone(),
        sim,
    })?;
    Ok(Simulation { states: t.states, canonical, scale: t.scale })
}

/// A trained model as `sample` and `score` use it: one simulation in, rollouts and scores out.
pub trait LoadedModel {
    /// The mean rollout from the simulation's first state: `steps + 1` states, the first included.
    fn rollout_mean(&self, sim: &Simulation, steps: usize) -> Result<Vec<State>, ToolError>;
    /// `samples` rollouts drawn from the model's distribution, from the simulation's first state.
    fn rollout_samples(&self, sim: &Simulation, steps: usize, samples: usize, seed: u64) -> Result<Vec<Vec<State>>, ToolError>;
    /// Teacher forced along `truth` (the true state fed at every step): the expected next state
    /// at each step, and the log-likelihood of the whole trajectory in the model's units.
    fn teacher_forced(&self, sim: &Simulation, truth: &[State]) -> Result<(Vec<State>, f64), ToolError>;
    /// A log-likelihood in the model's units over `transitions` steps, in SI units.
    fn log_likelihood_si(&self, log_likelihood: f64, transitions: usize) -> f64;
}

/// The trained model in a `serves_model` kind's artifact folder, on the CPU.
pub fn load_model(dir: &Path) -> Result<Box<dyn LoadedModel>, ToolError> {
    Ok(Box::new(stage_model::TrainedModel::load(dir, "cpu")?))
}

impl LoadedModel for stage_model::TrainedModel {
    fn rollout_mean(&self, sim: &Simulation, steps: usize) -> Result<Vec<State>, ToolError> {
        let cloud = [self.prepare_cloud(&sim.canonical, sim.scale)];
        Ok(stage_model::TrainedModel::rollout_mean(self, &cloud, &sim.states[..1], steps)?.remove(0))
    }

    fn rollout_samples(&self, sim: &Simulation, steps: usize, samples: usize, seed: u64) -> Result<Vec<Vec<State>>, ToolError> {
        let cloud = [self.prepare_cloud(&sim.canonical, sim.scale)];
        Ok(self.rollout_sample(&cloud, &sim.states[..1], steps, samples, seed)?.remove(0))
    }

    fn teacher_forced(&self, sim: &Simulation, truth: &[State]) -> Result<(Vec<State>, f64), ToolError> {
        let cloud = [self.prepare_cloud(&sim.canonical, sim.scale)];
        let mut tf = stage_model::TrainedModel::teacher_forced(self, &cloud, &[truth.to_vec()])?;
        Ok((tf.means.remove(0), tf.log_likelihood[0]))
    }

    fn log_likelihood_si(&self, log_likelihood: f64, transitions: usize) -> f64 {
        self.log_likelihood_to_si(log_likelihood, transitions)
    }
}

/// Why a benchmark did not run: the caller's mistake (an unknown variant, a device this build
/// lacks), or a failure while it ran.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error("{0}")]
    Usage(String),
    #[error(transparent)]
    Failed(ToolError),
}

/// `bench simulate`: the simulation of a `simulates_from` kind's stage with parameters `params`
/// over the shapes in `shapes_dir`, timed; the table it prints.
pub fn bench_simulate(
    shapes_dir: &Path,
    params: &serde_json::Map<String, serde_json::Value>,
    threads: usize,
) -> Result<String, BenchError> {
    stage_simulate::bench(shapes_dir, params, threads).map(|r| r.to_string()).map_err(|e| BenchError::Failed(Box::new(e)))
}

/// `bench train`: milliseconds per training step, against the floor of its matrix products; the
/// table it prints.
pub fn bench_train(variant: Option<&str>, points: Option<usize>, threads: Option<usize>, device: &str) -> Result<String, BenchError> {
    stage_model::bench_train(variant, points, threads, device).map_err(|e| match e {
        stage_model::ModelError::Input(m) => BenchError::Usage(m),
        e @ stage_model::ModelError::Device(..) => BenchError::Usage(e.to_string()),
        e => BenchError::Failed(Box::new(e)),
    })
}
