//! The command line: global options and one subcommand per job.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "pipeline",
    version,
    about = "Reproduces 'Generating Physical Dynamics of 3D Rigid Objects': shapes → simulation → training → evaluation → reports, as content-hashed stages",
    long_about = "Reproduces 'Generating Physical Dynamics of 3D Rigid Objects' end to end.\n\n\
        experiments.yaml declares stages (shapes/…, simulate/…, train/…, evaluate/…, report/…), their\n\
        parameters, inputs and profiles. Each stage's outputs are stored under a fingerprint of its code,\n\
        parameters and input contents; a stage reruns only when one of these changes, and says why.\n\n\
        Exit codes: 0 success, 1 a stage or check failed, 2 bad usage or a bad manifest."
)]
pub struct Cli {
    /// The experiments manifest.
    #[arg(long, global = true, default_value = "experiments.yaml", value_name = "FILE")]
    pub manifest: PathBuf,
    /// The artifact store [default: `artifacts/` beside the manifest].
    #[arg(long, global = true, env = "PIPELINE_ARTIFACTS", value_name = "DIR")]
    pub artifacts: Option<PathBuf>,
    #[command(subcommand)]
    pub command: Command,
}

/// `sbatch` settings; each overrides the profile's `executor` entry.
#[derive(Args, Clone, Default)]
pub struct SlurmArgs {
    /// `sbatch --partition`.
    #[arg(long, value_name = "NAME")]
    pub slurm_partition: Option<String>,
    /// `sbatch --account`.
    #[arg(long, value_name = "NAME")]
    pub slurm_account: Option<String>,
    /// `sbatch --time`, per job (e.g. `02:00:00`).
    #[arg(long, value_name = "LIMIT")]
    pub slurm_time: Option<String>,
    /// `sbatch --mem`, per job (e.g. `8G`).
    #[arg(long, value_name = "SIZE")]
    pub slurm_mem: Option<String>,
    /// A further `sbatch` argument (repeatable), e.g. `--slurm-arg=--gres=gpu:1`.
    #[arg(long, value_name = "ARG", allow_hyphen_values = true)]
    pub slurm_arg: Vec<String>,
}

/// A trained model and one simulation of a dataset, for `sample` and `score`.
#[derive(Debug, Args)]
pub struct ModelAndSimulation {
    /// A train stage, e.g. `train/cylinders-lstm3`.
    #[arg(long)]
    pub model: String,
    /// The dataset stage to take the simulation from [default: the one the model was trained on].
    #[arg(long)]
    pub data: Option<String>,
    /// The simulation's `sim_id`.
    #[arg(long)]
    pub sim: i64,
}

#[derive(Args, Clone)]
pub struct ProfileArg {
    /// Profile whose parameter overlay applies (smoke, ci, default, paper, … as the manifest declares).
    #[arg(long, short = 'p', default_value = "default")]
    pub profile: String,
    /// Override one parameter, as a last layer over the manifest and profile: `KIND.KEY=VALUE`
    /// for every stage of a kind (`train.steps=5000`), `STAGE.KEY=VALUE` for one stage and its
    /// replicates (`train/cylinders-gru.steps=5000`); nested keys dotted
    /// (`shapes.cylinder.radius=[0.1,0.2]`); values in YAML. Repeatable. Changed parameters give
    /// new fingerprints, so overridden artifacts never replace the manifest's.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Compute device for model stages: `cpu`, or `cuda:N` in builds with the `cuda` feature. It
    /// joins the fingerprints of the stages whose results depend on it.
    #[arg(long, default_value = "cpu")]
    pub device: String,
}

#[derive(Subcommand)]
pub enum Command {
    /// Run stages (and whatever they need); `all` runs every stage and refreshes `reports/`.
    Run {
        /// `all`, stage names, kinds (`train`) or name prefixes (`train/cylinders-`).
        #[arg(default_value = "all")]
        targets: Vec<String>,
        #[command(flatten)]
        profile: ProfileArg,
        /// Threads in all, shared by stages running at once [default: the number of cores].
        #[arg(short = 'j', long = "jobs", value_name = "N")]
        jobs: Option<usize>,
        /// Rerun the named stages even if they are fresh (not what they need: see --force-upstream).
        #[arg(long)]
        force: bool,
        /// Rerun the named stages and everything they need, even if fresh.
        #[arg(long)]
        force_upstream: bool,
        /// Show what would run and why, without running anything.
        #[arg(long)]
        dry_run: bool,
        /// With --dry-run: one JSON object (schema `pipeline-dry-run/1`) instead of lines.
        #[arg(long, requires = "dry_run")]
        json: bool,
        /// Where report stages' tables and figures are copied [default: `reports/` beside the manifest].
        #[arg(long, value_name = "DIR")]
        reports: Option<PathBuf>,
        /// Refuse instead of waiting when another run holds the store.
        #[arg(long)]
        no_wait: bool,
        /// Run exactly the named stages, whose inputs must already be built, under a shared store
        /// lock (what each cluster job runs; several may write one store at once).
        #[arg(long)]
        only: bool,
        /// Where stages run: `local` (this process) or `slurm` (one `sbatch` job per stage that
        /// must run) [default: the profile's `executor`, else local].
        #[arg(long, value_enum)]
        executor: Option<crate::manifest::executor::ExecutorKind>,
        /// Slurm: return once the jobs are submitted (`status` shows them, `cancel` cancels them).
        #[arg(long)]
        detach: bool,
        #[command(flatten)]
        slurm: SlurmArgs,
    },
    /// Run the targets once per combination of swept values (each combination a layer of `--set`
    /// overrides, so its own artifacts; the manifest's stay), then print the chosen report cells
    /// side by side, one row per combination. `reports/` is not written.
    Sweep {
        /// `all`, stage names, kinds or name prefixes, as for `run`.
        #[arg(default_value = "all")]
        targets: Vec<String>,
        #[command(flatten)]
        profile: ProfileArg,
        /// `KEY=V1,V2,…` (repeatable; the runs are the cartesian product, the first key slowest):
        /// keys as for `--set`, values in YAML; commas inside `[…]` or `{…}` belong to a value.
        #[arg(long, value_name = "KEY=V1,V2", required = true)]
        sweep: Vec<String>,
        /// A cell to tabulate, `"STAGE ROW COLUMN"` (repeatable) [default: the cells the profile's
        /// expectations read, among the targets' report stages].
        #[arg(long, value_name = "CELL")]
        cell: Vec<String>,
        /// Threads in all, as for `run` [default: the number of cores].
        #[arg(short = 'j', long = "jobs", value_name = "N")]
        jobs: Option<usize>,
        /// One JSON object (schema `pipeline-sweep/1`) instead of the Markdown table.
        #[arg(long)]
        json: bool,
    },
    /// Cancel the Slurm jobs the last `run --executor slurm` submitted into the store.
    Cancel,
    /// Check every artifact of the store against its recorded digests, in parallel (exit 1 if any
    /// is damaged; a run rebuilds a damaged artifact before using it).
    Verify,
    /// Every stage, fresh or stale, and why stale, without running anything.
    Status {
        #[command(flatten)]
        profile: ProfileArg,
        /// One JSON object (schema `pipeline-status/1`, see the README) instead of lines.
        #[arg(long)]
        json: bool,
    },
    /// Print the artifact folder of a stage's current fingerprint (exit 1 if it is not built).
    Path {
        stage: String,
        #[command(flatten)]
        profile: ProfileArg,
    },
    /// Print the stage graph as Mermaid (or Graphviz dot).
    Dag {
        /// Graphviz dot instead of Mermaid.
        #[arg(long)]
        dot: bool,
        #[command(flatten)]
        profile: ProfileArg,
    },
    /// Remove artifacts that no stage of any profile points to, and report the space freed.
    Gc {
        /// Only list what would be removed.
        #[arg(long)]
        dry_run: bool,
    },
    /// Compare the regenerated tables with the manifest's expectations (exit 1 on any failure),
    /// then every stage of the store with the record in `reports/provenance.json`: "identical", or
    /// "same fingerprint, different bytes" (a warning, an error with `--strict`).
    Check {
        #[command(flatten)]
        profile: ProfileArg,
        /// Where the provenance record is [default: `reports/` beside the manifest].
        #[arg(long, value_name = "DIR")]
        reports: Option<PathBuf>,
        /// Fail unless every recorded stage is identical to the record.
        #[arg(long)]
        strict: bool,
        /// One JSON object (schema `pipeline-check/1`, see the README) instead of the tables.
        #[arg(long, conflicts_with = "format")]
        json: bool,
        /// `text` (default) or `md`: the expectations as a Markdown table and only the stages
        /// that part from the record, for a CI job summary.
        #[arg(long, value_name = "FORMAT", value_parser = ["text", "md"])]
        format: Option<String>,
        /// Without a store: whether the record is what this commit computes, each recorded
        /// stage's fingerprint recomputed from the code, the manifest and the recorded digests of
        /// its inputs. Fails on any stale stage, a record of an uncommitted tree, stages kept
        /// from other runs, or an `expectations.md` that is not what the folder's tables give; the
        /// store's tables are not read.
        #[arg(long, conflicts_with_all = ["strict", "json", "format"])]
        record_only: bool,
        /// With --record-only: first rewrite the folder's `expectations.md` (the expectations
        /// judged on its committed tables, which --record-only otherwise requires to be current).
        #[arg(long, requires = "record_only")]
        write_expectations: bool,
    },
    /// Roll a trained model out from a simulation's initial state: the mean and sampled
    /// trajectories, beside the simulated truth, as CSV.
    Sample {
        #[command(flatten)]
        of: ModelAndSimulation,
        /// Steps to roll out.
        #[arg(long, default_value_t = 25)]
        steps: usize,
        /// Sampled rollouts besides the mean.
        #[arg(long, default_value_t = 3)]
        samples: usize,
        /// Seed of the samples.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        #[command(flatten)]
        profile: ProfileArg,
    },
    /// The log-likelihood a trained model gives a simulation's recorded trajectory.
    Score {
        #[command(flatten)]
        of: ModelAndSimulation,
        #[command(flatten)]
        profile: ProfileArg,
        /// One JSON object (schema `pipeline-score/1`) instead of the sentence.
        #[arg(long)]
        json: bool,
    },
    /// The store's runs, newest last: when, profile, outcome, what was asked (from the journal
    /// every `run` appends to); with a stage, the runs that built it and whether its fingerprint
    /// changed.
    History {
        /// Only the runs that ended with this stage built.
        stage: Option<String>,
        /// The journal's entries as a JSON array instead of lines.
        #[arg(long)]
        json: bool,
    },
    /// What differs between two runs (numbers from `history`; -1 the last, -2 the one before) or
    /// two folders of reports: the parameters, code and inputs behind every stage whose
    /// fingerprint changed, and every table cell that moved, with both values.
    Diff {
        #[arg(allow_hyphen_values = true)]
        a: String,
        #[arg(allow_hyphen_values = true)]
        b: String,
        /// One JSON object (schema `pipeline-diff/1`) instead of lines.
        #[arg(long)]
        json: bool,
    },
    /// Benchmarks that print a table (simulation and training speed).
    #[command(subcommand)]
    Bench(BenchCommand),
}

#[derive(Subcommand)]
pub enum BenchCommand {
    /// Simulations and physics steps per second for a dataset of the manifest.
    Simulate {
        /// A simulate stage name or its short name (e.g. `cylinders`).
        #[arg(long, default_value = "cuboids")]
        dataset: String,
        /// Threads (default: 1 and 2).
        #[arg(long)]
        threads: Option<usize>,
        /// Simulations to run per configuration.
        #[arg(long, default_value_t = 400)]
        simulations: usize,
        #[command(flatten)]
        profile: ProfileArg,
    },
    /// Milliseconds per training step and rollout throughput, at the paper's widths.
    Train {
        /// Only this variant (rnn, gru, lstm1, lstm3, mlp, no_rnn).
        #[arg(long)]
        variant: Option<String>,
        /// Only this point count (default: 1024 and 256).
        #[arg(long)]
        points: Option<usize>,
        /// Only this thread count (default: 1 and 2).
        #[arg(long)]
        threads: Option<usize>,
        /// Device the steps run on: `cpu`, or `cuda:N` in builds with the `cuda` feature.
        #[arg(long, default_value = "cpu")]
        device: String,
    },
}
