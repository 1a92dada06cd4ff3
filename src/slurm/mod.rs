//! The Slurm executor: the plan is resolved here as for a local run; every stage that must run
//! becomes one `sbatch` job that runs exactly that stage (`pipeline run STAGE --only`) against
//! the same manifest and store, after the jobs of its inputs (`--dependency=afterok`). The store
//! decides freshness; this process only submits, watches, and cancels.

pub mod commands;
pub mod jobs;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use crate::console::state;
use crate::manifest::executor::ExecutorSettings;
use crate::manifest::Plan;
use crate::resolve::{resolve, Resolved};
use crate::scheduler::seconds;
use crate::store::Store;
use crate::CliError;

use commands::JobState;
use jobs::Submitted;

/// What a Slurm run needs besides the plan.
pub struct SlurmRun<'a> {
    /// The manifest and store as the jobs must name them (absolute).
    pub manifest: PathBuf,
    pub settings: ExecutorSettings,
    pub device: String,
    /// Threads a job may use at most (its `--cpus-per-task` is the stage's own need within it).
    pub jobs: usize,
    /// Return once the jobs are submitted.
    pub detach: bool,
    /// Where the reports go when the run ends (as for a local run).
    pub reports: Option<PathBuf>,
    pub targets: &'a [String],
}

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

extern "C" fn on_interrupt(_: libc::c_int) {
    INTERRUPTED.store(true, Ordering::SeqCst);
}

/// Poll interval of the wait loop.
const POLL: Duration = Duration::from_millis(500);

pub fn run(plan: &Plan, store: &Store, opts: &SlurmRun) -> Result<(), CliError> {
    let selection = plan.select(opts.targets)?;
    let resolved = resolve(plan, store, &selection);
    let folders = Folders::prepare(store)?;
    let started = Instant::now();
    let submitted = submit(plan, &selection, &resolved, &folders, opts)?;
    let record: Vec<Submitted> = submitted.iter().map(|(_, s)| s.clone()).collect();
    jobs::write(store, &record).map_err(CliError::io("cannot record the submitted jobs"))?;
    if submitted.is_empty() {
        println!("nothing to run: all {} stage(s) are fresh (profile `{}`)", selection.len(), plan.profile);
        return publish(plan, store, &selection, opts);
    }
    if opts.detach {
        println!("{} job(s) submitted; `pipeline status` shows them, `pipeline cancel` cancels them", submitted.len());
        return Ok(());
    }
    let done = watch(plan, store, &submitted)?;
    let failed: Vec<&str> = submitted.iter().filter(|(i, _)| !done[i].succeeded()).map(|(_, s)| s.stage.as_str()).collect();
    println!(
        "{} stage(s): {} ran as Slurm jobs, {} cached, {} failed or cancelled, in {} (profile `{}`)",
        selection.len(),
        submitted.len() - failed.len(),
        selection.len() - submitted.len(),
        failed.len(),
        seconds(started.elapsed().as_secs_f64()),
        plan.profile
    );
    publish(plan, store, &selection, opts)?;
    if failed.is_empty() {
        Ok(())
    } else {
        Err(CliError::Failed(format!("{} stage(s) did not complete: {}", failed.len(), failed.join(", "))))
    }
}

/// The store's absolute root and the folders the jobs' scripts and logs go to.
struct Folders {
    root: PathBuf,
    logs: PathBuf,
    scripts: PathBuf,
}

impl Folders {
    fn prepare(store: &Store) -> Result<Folders, CliError> {
        let root = std::fs::canonicalize(&store.root).or_else(|_| {
            std::fs::create_dir_all(&store.root)?;
            std::fs::canonicalize(&store.root)
        });
        let root = root.map_err(CliError::io(format!("cannot create the store {}", store.root.display())))?;
        store.mark().map_err(CliError::io(format!("cannot mark {} as a store", root.display())))?;
        let (logs, scripts) = (root.join("logs").join("slurm"), root.join("slurm").join("scripts"));
        for d in [&logs, &scripts] {
            std::fs::create_dir_all(d).map_err(CliError::io(format!("cannot create {}", d.display())))?;
        }
        Ok(Folders { root, logs, scripts })
    }
}

/// Submits one job per stage that is not fresh, in dependency order, each waiting on its inputs'
/// jobs; on a failed submission cancels what was submitted.
fn submit(
    plan: &Plan,
    selection: &[usize],
    resolved: &BTreeMap<usize, Resolved>,
    folders: &Folders,
    opts: &SlurmRun,
) -> Result<Vec<(usize, Submitted)>, CliError> {
    let exe = std::env::current_exe().map_err(CliError::io("cannot find this program's path"))?;
    let mut submitted: Vec<(usize, Submitted)> = Vec::new();
    let mut job_of: BTreeMap<usize, u64> = BTreeMap::new();
    for &i in selection {
        let s = &plan.stages[i];
        if matches!(resolved[&i], Resolved::Fresh { .. }) {
            println!("{}", state("cached", &s.name, ""));
            continue;
        }
        let threads = s.kind.threads(&s.params, opts.jobs).clamp(1, opts.jobs);
        let safe = s.name.replace('/', "__");
        let script = folders.scripts.join(format!("{safe}.sh"));
        std::fs::write(&script, job_script(&exe, &opts.manifest, &folders.root, plan, &s.name, threads, &opts.device))
            .map_err(CliError::io(format!("cannot write {}", script.display())))?;
        let deps: Vec<u64> = s.inputs.values().flatten().filter_map(|u| job_of.get(u).copied()).collect();
        let args = sbatch_args(&s.name, &folders.logs.join(format!("{safe}-%j.log")), threads, &deps, &opts.settings, &script);
        let job = match commands::sbatch(&args) {
            Ok(j) => j,
            Err(e) => {
                // Nothing half-submitted is left running.
                let ids: Vec<u64> = submitted.iter().map(|(_, s)| s.job).collect();
                commands::scancel(&ids).ok();
                return Err(CliError::Submit { stage: s.name.clone(), source: e });
            }
        };
        job_of.insert(i, job);
        let log = folders.logs.join(format!("{safe}-{job}.log"));
        println!("{}", state("queued", &s.name, &format!("job {job}")));
        submitted.push((i, Submitted { stage: s.name.clone(), job, log }));
    }
    Ok(submitted)
}

/// `sbatch`'s arguments for one stage's job.
fn sbatch_args(name: &str, log: &Path, threads: usize, deps: &[u64], st: &ExecutorSettings, script: &Path) -> Vec<String> {
    let mut args = vec![format!("--job-name={name}"), format!("--output={}", log.display()), format!("--cpus-per-task={threads}")];
    if !deps.is_empty() {
        let ids: Vec<String> = deps.iter().map(u64::to_string).collect();
        args.push(format!("--dependency=afterok:{}", ids.join(":")));
        // Without it a job behind a failed one waits forever ("DependencyNeverSatisfied").
        args.push("--kill-on-invalid-dep=yes".into());
    }
    for (flag, v) in [("partition", &st.partition), ("account", &st.account), ("time", &st.time), ("mem", &st.mem)] {
        if let Some(v) = v {
            args.push(format!("--{flag}={v}"));
        }
    }
    args.extend(st.args.iter().cloned());
    args.push(script.display().to_string());
    args
}

/// Polls the submitted jobs until every one has finished, printing each change of state;
/// Ctrl-C cancels those still open. Returns each stage's final job state.
fn watch(plan: &Plan, store: &Store, submitted: &[(usize, Submitted)]) -> Result<BTreeMap<usize, JobState>, CliError> {
    // SAFETY: the handler only stores to an atomic.
    unsafe {
        libc::signal(libc::SIGINT, on_interrupt as *const () as libc::sighandler_t);
    }
    let mut last: BTreeMap<u64, String> = BTreeMap::new();
    let mut done: BTreeMap<usize, JobState> = BTreeMap::new();
    while done.len() < submitted.len() {
        let open: Vec<u64> = submitted.iter().filter(|(i, _)| !done.contains_key(i)).map(|(_, s)| s.job).collect();
        if INTERRUPTED.load(Ordering::SeqCst) {
            commands::scancel(&open)?;
            return Err(CliError::Failed(format!("interrupted: cancelled {} job(s)", open.len())));
        }
        // One `squeue` per poll for every open job; `scontrol` only for those that left the queue.
        let queue = commands::queued(&open)?;
        for (i, sub) in submitted {
            if done.contains_key(i) {
                continue;
            }
            let js = match queue.iter().find(|(id, _)| *id == sub.job) {
                Some((_, st)) => JobState { state: st.clone(), reason: String::new(), exit_code: String::new() },
                None => match commands::state(sub.job)? {
                    Some(js) => js,
                    // Forgotten by the controller: the store says whether it built.
                    None => finished_by_store(plan, store, *i),
                },
            };
            if last.get(&sub.job) != Some(&js.state) {
                if !js.finished() {
                    println!("{}", state(&js.state.to_lowercase(), &sub.stage, &format!("job {}", sub.job)));
                }
                last.insert(sub.job, js.state.clone());
            }
            if js.finished() {
                println!("{}", finished_line(sub, &js));
                done.insert(*i, js);
            }
        }
        if done.len() < submitted.len() {
            std::thread::sleep(POLL);
        }
    }
    Ok(done)
}

/// The line that says how a finished job ended.
fn finished_line(sub: &Submitted, js: &JobState) -> String {
    if js.succeeded() {
        state("done", &sub.stage, &format!("job {}", sub.job))
    } else if js.reason == "DependencyNeverSatisfied" {
        state("skipped", &sub.stage, &format!("job {} cancelled: an input failed", sub.job))
    } else {
        state(
            "FAILED",
            &sub.stage,
            &format!("job {} {} (exit {}, {}); log: {}", sub.job, js.state, js.exit_code, js.reason, sub.log.display()),
        )
    }
}

/// A job Slurm no longer knows: completed if its stage is now fresh in the store.
fn finished_by_store(plan: &Plan, store: &Store, i: usize) -> JobState {
    let closure = plan.select(&[plan.stages[i].name.clone()]).unwrap_or_default();
    let fresh = matches!(resolve(plan, store, &closure).get(&i), Some(Resolved::Fresh { .. }));
    JobState {
        state: if fresh { "COMPLETED" } else { "FAILED" }.into(),
        reason: "forgotten by the controller".into(),
        exit_code: "?".into(),
    }
}

/// The reports of the built report stages, as a local run writes them.
fn publish(plan: &Plan, store: &Store, selection: &[usize], opts: &SlurmRun) -> Result<(), CliError> {
    let Some(dest) = &opts.reports else { return Ok(()) };
    let resolved = resolve(plan, store, selection);
    let built: BTreeMap<usize, crate::store::CompletionRecord> = resolved
        .iter()
        .filter_map(|(&i, r)| match r {
            Resolved::Fresh { manifest, .. } => Some((i, manifest.clone())),
            _ => None,
        })
        .collect();
    let reports: Vec<usize> = selection
        .iter()
        .copied()
        .filter(|i| crate::registry::offers(plan.stages[*i].kind.kind()).publishes_reports && built.contains_key(i))
        .collect();
    if reports.is_empty() {
        return Ok(());
    }
    crate::publish_reports::publish(plan, store, &built, &reports, dest, None)
        .map_err(CliError::io(format!("cannot write {}", dest.display())))?;
    println!("reports written to {}", dest.display());
    Ok(())
}

/// Single-quoted for `sh`.
fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', "'\\''"))
}

fn job_script(exe: &Path, manifest: &Path, store: &Path, plan: &Plan, stage: &str, threads: usize, device: &str) -> String {
    let mut cmd = vec![
        quote(&exe.display().to_string()),
        "--manifest".into(),
        quote(&manifest.display().to_string()),
        "--artifacts".into(),
        quote(&store.display().to_string()),
        "run".into(),
        quote(stage),
        "--only".into(),
        "--profile".into(),
        quote(&plan.profile),
        "--device".into(),
        quote(device),
        "-j".into(),
        threads.to_string(),
    ];
    for o in &plan.overrides {
        cmd.push("--set".into());
        cmd.push(quote(&o.text));
    }
    format!(
        "#!/bin/sh\n# Stage `{stage}` of profile `{}`, one Slurm job (written by `pipeline run --executor slurm`).\nexec {}\n",
        plan.profile,
        cmd.join(" ")
    )
}

/// `pipeline cancel`: cancels the jobs the last Slurm run submitted into this store.
pub fn cancel(store: &Store) -> Result<(), CliError> {
    let jobs = jobs::read(store);
    if jobs.is_empty() {
        println!("no Slurm jobs recorded in this store");
        return Ok(());
    }
    let open: Vec<u64> = commands::queued(&jobs.iter().map(|j| j.job).collect::<Vec<_>>())?.into_iter().map(|(id, _)| id).collect();
    commands::scancel(&open)?;
    println!("cancelled {} queued or running job(s) of {} submitted", open.len(), jobs.len());
    Ok(())
}

/// For `status`: stage → "job N PENDING" for the recorded jobs still queued or running.
pub fn queued_states(store: &Store) -> BTreeMap<String, String> {
    let jobs = jobs::read(store);
    let Ok(q) = commands::queued(&jobs.iter().map(|j| j.job).collect::<Vec<_>>()) else { return BTreeMap::new() };
    jobs.iter()
        .filter_map(|j| {
            q.iter().find(|(id, _)| *id == j.job).map(|(_, st)| (j.stage.clone(), format!("job {} {}", j.job, st.to_lowercase())))
        })
        .collect()
}
