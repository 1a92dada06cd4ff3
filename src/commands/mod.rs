//! One module per subcommand; `dispatch` routes the parsed command line to it.

mod bench;
pub(crate) mod check;
mod dag;
pub(crate) mod expectations_file;
mod gc;
mod history;
mod path;
mod record_check;
mod run;
mod sample;
mod status;
pub(crate) mod sweep;
mod verify;

pub use sweep::AxisError;

use std::path::{Path, PathBuf};

use crate::cli::{Cli, Command};
use crate::manifest::executor::ExecutorKind;
use crate::manifest::{self, Plan};
use crate::slurm;
use crate::store::Store;
use crate::CliError;

pub fn dispatch(cli: Cli) -> Result<(), CliError> {
    let store_for = |manifest: &Path| Store::new(store_root(&cli.artifacts, manifest));
    match cli.command {
        Command::Run { targets, profile, jobs, force, force_upstream, dry_run, json, reports, no_wait, only, executor, detach, slurm } => {
            let plan = load_plan(&cli.manifest, &profile)?;
            let device = profile.device.clone();
            let store = store_for(&cli.manifest);
            let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1));
            if jobs == 0 {
                return Err(CliError::Usage("-j must be at least 1".into()));
            }
            // `reports/` beside the manifest is the record of the default store; a run into a scratch
            // store writes reports only where `--reports` says.
            let default_store = cli.artifacts.is_none() || cli.artifacts.as_deref() == Some(store_root(&None, &cli.manifest).as_path());
            // Nor does a run with `--set`: the committed reports are the manifest's.
            let reports = reports.or_else(|| (default_store && plan.overrides.is_empty()).then(|| plan.dir.join("reports")));
            let mut settings = plan.executor.clone();
            if let Some(kind) = executor {
                settings.kind = kind;
            }
            let use_slurm = settings.kind == ExecutorKind::Slurm && !only && !dry_run;
            if use_slurm {
                if force || force_upstream {
                    return Err(CliError::Usage(
                        "--force with the Slurm executor: force the stages with a local run, or remove their artifacts".into(),
                    ));
                }
                for (field, given) in [
                    (&mut settings.partition, slurm.slurm_partition),
                    (&mut settings.account, slurm.slurm_account),
                    (&mut settings.time, slurm.slurm_time),
                    (&mut settings.mem, slurm.slurm_mem),
                ] {
                    if given.is_some() {
                        *field = given;
                    }
                }
                settings.args.extend(slurm.slurm_arg);
                let manifest = std::fs::canonicalize(&cli.manifest).map_err(CliError::io(cli.manifest.display().to_string()))?;
                let opts = slurm::SlurmRun { manifest, settings, device, jobs, detach, reports, targets: &targets };
                return slurm::run(&plan, &store, &opts);
            }
            run::run(
                &plan,
                &store,
                &targets,
                run::Options { jobs, force, force_upstream, dry_run, json, device, reports, wait: !no_wait, only, quiet: false },
            )
        }
        Command::Sweep { targets, profile, sweep: axes, cell, jobs, json } => {
            let axes = axes.iter().map(|a| sweep::parse_axis(a)).collect::<Result<Vec<_>, _>>()?;
            let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)).max(1);
            let store = store_for(&cli.manifest);
            sweep::sweep(
                &store,
                sweep::SweepOptions { manifest: &cli.manifest, profile: &profile, axes, cells: cell, targets: &targets, jobs, json },
            )
        }
        Command::Status { profile, json } => {
            let plan = load_plan(&cli.manifest, &profile)?;
            status::status(&plan, &store_for(&cli.manifest), json)
        }
        Command::Path { stage, profile } => {
            let plan = load_plan(&cli.manifest, &profile)?;
            path::path(&plan, &store_for(&cli.manifest), &stage)
        }
        Command::Dag { dot, profile } => {
            let plan = load_plan(&cli.manifest, &profile)?;
            dag::dag(&plan, dot);
            Ok(())
        }
        Command::Gc { dry_run } => {
            let plans = all_profiles(&cli.manifest)?;
            gc::gc(&plans, &store_for(&cli.manifest), dry_run)
        }
        Command::Check { profile, reports, strict, json, format, record_only, write_expectations } => {
            let plan = load_plan(&cli.manifest, &profile)?;
            let reports = reports.unwrap_or_else(|| plan.dir.join("reports"));
            if record_only {
                return record_check::check(&plan, &reports, write_expectations);
            }
            check::check(&plan, &store_for(&cli.manifest), &reports, strict, json, format.as_deref() == Some("md"))
        }
        Command::Sample { of, steps, samples, seed, profile } => {
            let plan = load_plan(&cli.manifest, &profile)?;
            sample::sample(
                &plan,
                &store_for(&cli.manifest),
                sample::Request { model: &of.model, data: of.data.as_deref(), sim: of.sim, steps, samples, seed },
            )
        }
        Command::Score { of, profile, json } => {
            let plan = load_plan(&cli.manifest, &profile)?;
            sample::score(&plan, &store_for(&cli.manifest), &of.model, of.data.as_deref(), of.sim, json)
        }
        Command::Cancel => slurm::cancel(&store_for(&cli.manifest)),
        Command::Verify => verify::run(&store_for(&cli.manifest)),
        Command::History { stage, json } => history::history(&store_for(&cli.manifest), stage.as_deref(), json),
        Command::Diff { a, b, json } => history::diff(&store_for(&cli.manifest), &a, &b, json),
        Command::Bench(b) => bench::bench(&cli.manifest, &store_for(&cli.manifest), b),
    }
}

/// The plan of the profile, `--set` and `--device` a command was given.
fn load_plan(file: &Path, profile: &crate::cli::ProfileArg) -> Result<Plan, CliError> {
    plan_with(file, profile, &profile.set)
}

/// The same with `sets` in place of the command line's `--set` list (a sweep's combinations).
fn plan_with(file: &Path, profile: &crate::cli::ProfileArg, sets: &[String]) -> Result<Plan, CliError> {
    run::check_device(&profile.device)?;
    let mut plan = manifest::load_with(file, &profile.profile, sets)?;
    plan.device = profile.device.clone();
    Ok(plan)
}

/// `--artifacts`/`PIPELINE_ARTIFACTS`, else `artifacts/` beside the manifest.
fn store_root(given: &Option<PathBuf>, manifest: &Path) -> PathBuf {
    given.clone().unwrap_or_else(|| manifest.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new(".")).join("artifacts"))
}

/// The plan of every profile the manifest declares.
fn all_profiles(file: &Path) -> Result<Vec<Plan>, CliError> {
    let first = manifest::load(file, manifest::plan::DEFAULT_PROFILE)?;
    let mut plans = Vec::new();
    for p in first.profiles.clone() {
        plans.push(manifest::load(file, &p)?);
    }
    Ok(plans)
}
