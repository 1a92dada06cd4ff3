//! `pipeline run`: lock the store, run the selected stages, refresh `reports/`, summarise.

use std::collections::BTreeSet;
use std::path::PathBuf;

use crate::display::{state, Display};
use crate::manifest::Plan;
use crate::resolve::{resolve, Resolved};
use crate::scheduler::{self, seconds, RunOptions};
use crate::store::record::rfc3339;
use crate::store::{journal, lock, Store};
use crate::{publish_reports, CliError};

pub struct Options {
    pub jobs: usize,
    /// Rebuild the named targets even if fresh.
    pub force: bool,
    /// Rebuild everything they need too.
    pub force_upstream: bool,
    pub dry_run: bool,
    pub device: String,
    /// Where the reports go; `None`: not written (a run into another store than the default).
    pub reports: Option<PathBuf>,
    pub wait: bool,
}

pub fn run(plan: &Plan, store: &Store, targets: &[String], opts: Options) -> Result<(), CliError> {
    let selection = plan.select(targets).map_err(CliError::Usage)?;
    check_device(&opts.device)?;
    let forced: BTreeSet<usize> = if opts.force_upstream {
        selection.iter().copied().collect()
    } else if opts.force {
        plan.matched(targets).map_err(CliError::Usage)?
    } else {
        BTreeSet::new()
    };
    if opts.dry_run {
        return dry_run(plan, store, &selection, &forced);
    }
    let _lock = lock::acquire(&store.root, opts.wait).map_err(CliError::Failed)?;
    store.mark().map_err(|e| CliError::Failed(format!("cannot mark {} as a store: {e}", store.root.display())))?;
    store.clear_partials().map_err(|e| CliError::Failed(format!("cannot clear unfinished outputs: {e}")))?;
    let started = std::time::Instant::now();
    let wall_start = std::time::SystemTime::now();
    let display = Display::new();
    let summary = scheduler::run(plan, store, &selection, &RunOptions { jobs: opts.jobs, force: forced, device: opts.device.clone() }, &display);
    let total = selection.len();
    if summary.ran.is_empty() && summary.failed.is_empty() && summary.skipped.is_empty() {
        println!("nothing to run: all {total} stage(s) are fresh (profile `{}`)", plan.profile);
    } else {
        println!(
            "{total} stage(s): {} ran, {} cached, {} failed, {} skipped, in {} (profile `{}`)",
            summary.ran.len(),
            summary.cached.len(),
            summary.failed.len(),
            summary.skipped.len(),
            seconds(started.elapsed().as_secs_f64()),
            plan.profile
        );
    }
    let entry = journal::RunEntry {
        run: 0,
        started: rfc3339(wall_start),
        duration_s: started.elapsed().as_secs_f64(),
        profile: plan.profile.clone(),
        overrides: plan.overrides.iter().map(|o| o.text.clone()).collect(),
        targets: targets.to_vec(),
        outcome: if summary.failed.is_empty() { "ok" } else { "failed" }.into(),
        ran: summary.ran.iter().map(|&i| plan.stages[i].name.clone()).collect(),
        failed: summary.failed.iter().map(|&i| plan.stages[i].name.clone()).collect(),
        stages: summary.built.iter().map(|(&i, m)| (plan.stages[i].name.clone(), m.fingerprint.clone())).collect(),
        kinds: summary.built.keys().map(|&i| (plan.stages[i].name.clone(), plan.stages[i].kind.kind().to_string())).collect(),
    };
    if let Err(e) = journal::append(store, entry) {
        eprintln!("warning: cannot append to {}: {e}", store.root.join(journal::FILE).display());
    }
    let reports: Vec<usize> = selection.iter().copied().filter(|i| plan.stages[*i].kind.kind() == "report" && summary.built.contains_key(i)).collect();
    match (&opts.reports, reports.is_empty()) {
        (_, true) => {}
        (Some(dest), false) => {
            publish_reports::publish(plan, store, &summary.built, &reports, dest)
                .map_err(|e| CliError::Failed(format!("cannot write {}: {e}", dest.display())))?;
            println!("reports written to {}", dest.display());
        }
        (None, false) => println!("reports not written: the store is not the default one (give --reports DIR to write them)"),
    }
    if summary.failed.is_empty() {
        Ok(())
    } else {
        let names: Vec<&str> = summary.failed.iter().map(|&i| plan.stages[i].name.as_str()).collect();
        Err(CliError::Failed(format!("{} stage(s) failed: {}", names.len(), names.join(", "))))
    }
}

fn dry_run(plan: &Plan, store: &Store, selection: &[usize], forced: &BTreeSet<usize>) -> Result<(), CliError> {
    let resolved = resolve(plan, store, selection);
    let mut would = 0;
    for &i in selection {
        let name = &plan.stages[i].name;
        match &resolved[&i] {
            Resolved::Fresh { .. } if !forced.contains(&i) => println!("{}", state("cached", name, "")),
            Resolved::Fresh { .. } => {
                would += 1;
                println!("{}", state("would run", name, "forced"));
            }
            other => {
                would += 1;
                println!("{}", state("would run", name, &other.sentence()));
            }
        }
    }
    println!("dry run: {would} of {} stage(s) would run (profile `{}`)", selection.len(), plan.profile);
    Ok(())
}

/// The one place that decides which devices this build supports.
fn check_device(device: &str) -> Result<(), CliError> {
    if device == "cpu" {
        return Ok(());
    }
    if device.starts_with("cuda") && cfg!(feature = "cuda") {
        return Ok(());
    }
    Err(CliError::Usage(format!("device `{device}` is not available in this build (use `cpu`; `cuda:N` needs the `cuda` feature)")))
}
