//! `pipeline run`: lock the store, run the selected stages, refresh `reports/`, summarise.

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

use crate::console::{state, Console};
use crate::manifest::Plan;
use crate::resolve::{resolve, Resolved};
use crate::scheduler::{self, seconds, RunOptions};
use crate::store::record::rfc3339;
use crate::store::{journal, lock, CompletionRecord, Store};
use crate::{publish_reports, CliError};

pub struct Options {
    pub jobs: usize,
    /// Rebuild the named targets even if fresh.
    pub force: bool,
    /// Rebuild everything they need too.
    pub force_upstream: bool,
    pub dry_run: bool,
    /// The dry run as one JSON object.
    pub json: bool,
    pub device: String,
    /// Where the reports go; `None`: not written (a run into another store than the default).
    pub reports: Option<PathBuf>,
    pub wait: bool,
    /// Run exactly the named stages, their inputs already built (`--only`; what a cluster job
    /// runs), under a shared store lock so several can write the store at once.
    pub only: bool,
    /// Send the run's lines to stderr, leaving stdout to a caller's machine output.
    pub quiet: bool,
}

pub fn run(plan: &Plan, store: &Store, targets: &[String], opts: Options) -> Result<(), CliError> {
    check_device(&opts.device)?;
    let (selection, prebuilt) = if opts.only {
        let named = plan.matched(targets)?;
        let selection: Vec<usize> = plan.order.iter().copied().filter(|i| named.contains(i)).collect();
        (selection.clone(), built_inputs(plan, store, &selection)?)
    } else {
        (plan.select(targets)?, BTreeMap::new())
    };
    let forced: BTreeSet<usize> = if opts.force_upstream {
        selection.iter().copied().collect()
    } else if opts.force {
        plan.matched(targets)?
    } else {
        BTreeSet::new()
    };
    if opts.dry_run {
        return dry_run(plan, store, &selection, &forced, opts.json);
    }
    let taken = if opts.only { lock::shared(&store.root) } else { lock::acquire(&store.root, opts.wait) };
    let _lock = match taken {
        Ok(l) => l,
        // A store that cannot be written (a read-only mount, a shared cache) can still answer a run
        // that has nothing to do; one that has work fails on the lock as before.
        Err(e) if e.is_read_only() && forced.is_empty() => {
            let resolved = resolve(plan, store, &selection);
            if !resolved.values().all(|r| matches!(r, Resolved::Fresh { .. })) {
                return Err(e.into());
            }
            let display = if opts.quiet { Console::new().on_stderr() } else { Console::new() };
            display.say(&format!(
                "nothing to run: all {} stage(s) are fresh (profile `{}`); the store {} is read-only, so the run is not journaled",
                selection.len(),
                plan.profile,
                store.root.display()
            ));
            return Ok(());
        }
        Err(e) => return Err(e.into()),
    };
    store.mark().map_err(CliError::io(format!("cannot mark {} as a store", store.root.display())))?;
    // Other one-stage runs may be writing beside this one; each clears its own partial folder.
    if !opts.only {
        store.clear_partials().map_err(CliError::io("cannot clear unfinished outputs"))?;
    }
    let started = std::time::Instant::now();
    let wall_start = std::time::SystemTime::now();
    let display = if opts.quiet { Console::new().on_stderr() } else { Console::new() };
    let summary = scheduler::run(
        plan,
        store,
        &selection,
        &RunOptions { jobs: opts.jobs, force: forced, device: opts.device.clone(), prebuilt, stage_locks: opts.only },
        &display,
    );
    let total = selection.len();
    if summary.ran.is_empty() && summary.failed.is_empty() && summary.skipped.is_empty() {
        display.say(&format!("nothing to run: all {total} stage(s) are fresh (profile `{}`)", plan.profile));
    } else {
        display.say(&format!(
            "{total} stage(s): {} ran, {} cached, {} failed, {} skipped, in {} (profile `{}`)",
            summary.ran.len(),
            summary.cached.len(),
            summary.failed.len(),
            summary.skipped.len(),
            seconds(started.elapsed().as_secs_f64()),
            plan.profile
        ));
    }
    // A one-stage run is part of a larger one (a cluster run), which journals and publishes.
    if opts.only {
        return finish(plan, &summary);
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
    let journal_run = match journal::append(store, entry) {
        Ok(run) => Some(run),
        Err(e) => {
            eprintln!("warning: cannot append to {}: {e}", store.root.join(journal::FILE).display());
            None
        }
    };
    let reports: Vec<usize> = selection
        .iter()
        .copied()
        .filter(|i| crate::registry::offers(plan.stages[*i].kind.kind()).publishes_reports && summary.built.contains_key(i))
        .collect();
    match (&opts.reports, reports.is_empty()) {
        (_, true) => {}
        (Some(dest), false) => {
            let wall = publish_reports::RunWall {
                seconds: started.elapsed().as_secs_f64(),
                ran: summary.ran.len(),
                cached: summary.cached.len(),
                jobs: opts.jobs,
                journal_run,
            };
            publish_reports::publish(plan, store, &summary.built, &reports, dest, Some(&wall))
                .map_err(CliError::io(format!("cannot write {}", dest.display())))?;
            display.say(&format!("reports written to {}", dest.display()));
        }
        (None, false) => display.say("reports not written: the store is not the default one (give --reports DIR to write them)"),
    }
    finish(plan, &summary)
}

fn finish(plan: &Plan, summary: &scheduler::RunSummary) -> Result<(), CliError> {
    if summary.failed.is_empty() && summary.skipped.is_empty() {
        Ok(())
    } else if summary.failed.is_empty() {
        Err(CliError::Failed(format!("{} stage(s) could not run", summary.skipped.len())))
    } else {
        let names: Vec<&str> = summary.failed.iter().map(|&i| plan.stages[i].name.as_str()).collect();
        Err(CliError::Failed(format!("{} stage(s) failed: {}", names.len(), names.join(", "))))
    }
}

/// `--json`: `{schema: "pipeline-dry-run/1", profile, would_run, stages: [{name, action, reason}]}`
/// in run order, `action` being `cached` or `run` and `reason` why (null when cached).
fn dry_run(plan: &Plan, store: &Store, selection: &[usize], forced: &BTreeSet<usize>, json: bool) -> Result<(), CliError> {
    let resolved = resolve(plan, store, selection);
    let mut rows = Vec::new();
    for &i in selection {
        let name = &plan.stages[i].name;
        let (action, reason) = match &resolved[&i] {
            Resolved::Fresh { .. } if !forced.contains(&i) => ("cached", None),
            Resolved::Fresh { .. } => ("run", Some("forced".to_string())),
            other => ("run", Some(other.sentence())),
        };
        rows.push((name.clone(), action, reason));
    }
    let would = rows.iter().filter(|r| r.1 == "run").count();
    if json {
        let stages: Vec<serde_json::Value> =
            rows.iter().map(|(n, a, r)| serde_json::json!({"name": n, "action": a, "reason": r})).collect();
        let j = serde_json::json!({"schema": "pipeline-dry-run/1", "profile": plan.profile, "would_run": would, "stages": stages});
        println!("{}", serde_json::to_string_pretty(&j).expect("JSON serialises"));
        return Ok(());
    }
    for (name, action, reason) in &rows {
        match reason {
            None => println!("{}", state("cached", name, "")),
            Some(r) => println!("{}", state(if *action == "run" { "would run" } else { action }, name, r)),
        }
    }
    println!("dry run: {would} of {} stage(s) would run (profile `{}`)", selection.len(), plan.profile);
    Ok(())
}

/// The artifacts of the inputs of `selection` that lie outside it, which must all be built.
fn built_inputs(plan: &Plan, store: &Store, selection: &[usize]) -> Result<BTreeMap<usize, CompletionRecord>, CliError> {
    let chosen: BTreeSet<usize> = selection.iter().copied().collect();
    let outside: BTreeSet<usize> =
        selection.iter().flat_map(|&i| plan.stages[i].inputs.values().flatten().copied()).filter(|u| !chosen.contains(u)).collect();
    let needed = plan.select(&outside.iter().map(|&u| plan.stages[u].name.clone()).collect::<Vec<_>>())?;
    let resolved = resolve(plan, store, &needed);
    let mut out = BTreeMap::new();
    for u in outside {
        match &resolved[&u] {
            Resolved::Fresh { manifest, .. } => {
                out.insert(u, manifest.clone());
            }
            other => {
                return Err(CliError::Failed(format!(
                    "--only: input `{}` is not built ({}); run it first",
                    plan.stages[u].name,
                    other.sentence()
                )))
            }
        }
    }
    Ok(out)
}

/// The one place that decides which devices this build supports.
pub(crate) fn check_device(device: &str) -> Result<(), CliError> {
    if device == "cpu" {
        return Ok(());
    }
    if device.starts_with("cuda") && cfg!(feature = "cuda") {
        return Ok(());
    }
    Err(CliError::Usage(format!("device `{device}` is not available in this build (use `cpu`; `cuda:N` needs the `cuda` feature)")))
}
