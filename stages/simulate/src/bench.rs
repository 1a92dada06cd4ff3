//! Throughput of the simulator on a dataset's parameters: simulations and physics steps per
//! second, on one thread and on several, with every overhead of a real run included.

use std::path::Path;
use std::sync::atomic::Ordering;
use std::time::Instant;

use serde::Serialize;
use stage_api::normalize_params;
use stage_api::schema::{Simulations, Trajectories};

use crate::dataset::{generate, splits, Counters};
use crate::error::SimError;
use crate::object::Prepared;
use crate::params::SimulateParams;
use crate::shapes::ShapeSet;
use crate::stage::prepare;
use crate::tables::dataset_tables;

/// One timed run.
#[derive(Debug, Clone, Serialize)]
pub struct BenchRun {
    pub threads: usize,
    pub seconds: f64,
    pub simulations_per_s: f64,
    pub steps_per_s: f64,
    pub steps_per_s_per_core: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    pub simulations: u64,
    /// Physics steps of one run, discarded attempts included.
    pub physics_steps: u64,
    /// On 1 thread, then on the requested number (if more than 1).
    pub runs: Vec<BenchRun>,
    /// Speed-up of the last run over the first.
    pub scaling: f64,
}

impl std::fmt::Display for BenchReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "{} simulations, {} physics steps each run", self.simulations, self.physics_steps)?;
        for r in &self.runs {
            writeln!(
                f,
                "  {} thread(s): {:.2} s, {:.0} simulations/s, {:.0} steps/s ({:.0} per core)",
                r.threads, r.seconds, r.simulations_per_s, r.steps_per_s, r.steps_per_s_per_core
            )?;
        }
        write!(f, "  scaling {:.2}x", self.scaling)
    }
}

/// Benchmarks the `simulate` stage on a shapes artifact with the given (raw) dataset parameters;
/// `simulations` there sets the size of the run.
pub fn bench(shapes_dir: &Path, params: &serde_json::Map<String, serde_json::Value>, threads: usize) -> Result<BenchReport, SimError> {
    let p: SimulateParams =
        serde_json::from_value(normalize_params::<SimulateParams>(params)?).map_err(|e| SimError::Shapes(format!("parameters: {e}")))?;
    let objects = prepare(&ShapeSet::read(shapes_dir)?, p.scale[0], p.on_unstable)?.objects;
    bench_objects(&objects, &p, threads, 1)
}

/// Benchmarks prepared objects: one run on 1 thread, and one on `threads` if that is more.
pub fn bench_objects(objects: &[Prepared], p: &SimulateParams, threads: usize, seed: u64) -> Result<BenchReport, SimError> {
    let mut counts = [1, threads.max(1)].to_vec();
    counts.dedup();
    let mut runs = Vec::new();
    let mut steps = 0;
    for n in counts {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(n).build().map_err(|e| SimError::Shapes(format!("thread pool: {e}")))?;
        let start = Instant::now();
        let counters = Counters::default();
        pool.install(|| -> Result<(), SimError> {
            let records = generate(objects, p, seed, &counters, &|_| {})?;
            let split = splits(&records, objects, p, seed);
            let (traj, sims) = dataset_tables(&records, &split, objects);
            write_and_discard(&traj, &sims)
        })?;
        let seconds = start.elapsed().as_secs_f64();
        steps = counters.steps.load(Ordering::Relaxed);
        let per_s = steps as f64 / seconds;
        runs.push(BenchRun {
            threads: n,
            seconds,
            simulations_per_s: p.total() as f64 / seconds,
            steps_per_s: per_s,
            steps_per_s_per_core: per_s / n as f64,
        });
    }
    let scaling = runs[0].seconds / runs[runs.len() - 1].seconds;
    Ok(BenchReport { simulations: p.total(), physics_steps: steps, runs, scaling })
}

/// Writes the tables as a run would (Parquet encoding is part of the cost), then removes them.
fn write_and_discard(traj: &Trajectories, sims: &Simulations) -> Result<(), SimError> {
    let dir = std::env::temp_dir().join(format!("simulate-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| SimError::io(&dir, e))?;
    traj.write(&dir)?;
    sims.write(&dir)?;
    std::fs::remove_dir_all(&dir).map_err(|e| SimError::io(&dir, e))
}
