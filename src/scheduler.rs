//! Runs selected stages in dependency order, independent ones in parallel within a thread budget
//! (`-j`), each in a temporary folder published atomically when it succeeds.

use std::collections::{BTreeMap, BTreeSet};
use std::io::Write;
use std::sync::{mpsc, Arc, Mutex};
use std::time::{Instant, SystemTime};

use stage_api::StageContext;

use crate::console::{state, Console};
use crate::error_chain::chain;
use crate::fingerprint::{reason, FingerprintRecord, StaleReason};
use crate::manifest::Plan;
use crate::progress::{Expected, Progress};
use crate::resolve::record_for;
use crate::store::{index, lock, publish, record::BuildInfo, verify::verify, CompletionRecord, Store};

pub struct RunOptions {
    pub jobs: usize,
    /// Stages rebuilt even if they are fresh.
    pub force: BTreeSet<usize>,
    pub device: String,
    /// Inputs outside the selection, already built (`run --only`): their artifacts.
    pub prebuilt: BTreeMap<usize, CompletionRecord>,
    /// Take each fingerprint's own lock while building it (a one-stage run, which shares the
    /// store with others).
    pub stage_locks: bool,
}

#[derive(Default)]
pub struct RunSummary {
    pub ran: Vec<usize>,
    pub cached: Vec<usize>,
    pub failed: Vec<usize>,
    pub skipped: Vec<usize>,
    /// Stage → its artifact, for every stage that is built at the end.
    pub built: BTreeMap<usize, CompletionRecord>,
}

/// Boxed records keep the messages that carry them between threads small.
enum Outcome {
    Done(Box<CompletionRecord>, f64),
    Failed(String),
}

/// Runs `selection` (in dependency order). The caller holds the store lock.
pub fn run(plan: &Plan, store: &Store, selection: &[usize], opts: &RunOptions, display: &Console) -> RunSummary {
    let budget = opts.jobs.max(1);
    let mut ledger = Ledger::new(selection, opts);
    let waiting = selection
        .iter()
        .map(|&i| {
            let s = &plan.stages[i];
            (i, Expected { seconds: last_duration(plan, store, i), threads: s.kind.threads(&s.params, budget).clamp(1, budget) })
        })
        .collect();
    let progress = Progress::start(display, selection.len(), budget, waiting);
    let (tx, rx) = mpsc::channel::<(usize, Outcome)>();

    std::thread::scope(|scope| loop {
        // Start every stage that can start; each pass recomputes the free threads.
        while let Some(pos) = ledger.next_ready(plan) {
            let i = ledger.pending[pos];
            let s = &plan.stages[i];
            let (record, fingerprint, stage_lock, why) = match decide(plan, store, opts, i, &ledger.digests, &ledger.dead) {
                Decision::Build { record, fingerprint, lock, why } => (*record, fingerprint, lock, why),
                settled => {
                    ledger.pending.remove(pos);
                    progress.finished(i);
                    ledger.settle(plan, i, settled, display);
                    continue;
                }
            };
            let threads = s.kind.threads(&s.params, budget).clamp(1, budget);
            if ledger.threads_in_use() + threads > budget && !ledger.running.is_empty() {
                drop(stage_lock);
                break;
            }
            ledger.pending.remove(pos);
            let replace = matches!(why, StaleReason::Forced | StaleReason::Damaged { .. });
            display.line(&state("run", &s.name, &why.sentence()));
            let bar = display.stage_bar(&s.name);
            progress.running(i, &s.name, &bar);
            ledger.running.insert(i, (threads, bar.clone()));
            let inputs = s.inputs.iter().map(|(slot, ups)| {
                (
                    slot.clone(),
                    ups.iter().map(|u| store.artifact_dir(plan.stages[*u].kind.kind(), &ledger.summary.built[u].fingerprint)).collect(),
                )
            });
            let job =
                Job { plan, store, i, record, fingerprint, threads, bar, inputs: inputs.collect(), device: opts.device.clone(), replace };
            let (tx, display_ref) = (tx.clone(), &*display);
            scope.spawn(move || {
                let _held = stage_lock;
                let outcome = job.execute(display_ref);
                tx.send((i, outcome)).ok();
            });
        }
        if ledger.running.is_empty() {
            let left = std::mem::take(&mut ledger.pending);
            ledger.summary.skipped.extend(left);
            break;
        }
        let (i, outcome) = rx.recv().expect("a running stage reports back");
        progress.finished(i);
        let (_, bar) = ledger.running.remove(&i).expect("it was running");
        display.remove(&bar);
        ledger.record(plan, i, outcome, display);
    });
    ledger.summary
}

/// Where every selected stage stands during a run.
struct Ledger {
    summary: RunSummary,
    /// Stage → content digest of its artifact, for every stage built or found cached.
    digests: BTreeMap<usize, String>,
    /// Not started yet, in the selection's (dependency) order.
    pending: Vec<usize>,
    /// Running: its threads and progress bar.
    running: BTreeMap<usize, (usize, indicatif::ProgressBar)>,
    /// Failed or skipped: their dependents are skipped.
    dead: BTreeSet<usize>,
}

impl Ledger {
    fn new(selection: &[usize], opts: &RunOptions) -> Ledger {
        let mut ledger = Ledger {
            summary: RunSummary::default(),
            digests: BTreeMap::new(),
            pending: selection.to_vec(),
            running: BTreeMap::new(),
            dead: BTreeSet::new(),
        };
        for (&i, m) in &opts.prebuilt {
            ledger.digests.insert(i, m.content_digest.clone());
            ledger.summary.built.insert(i, m.clone());
        }
        ledger
    }

    /// The first pending stage whose inputs have all settled (built, cached, failed or skipped).
    fn next_ready(&self, plan: &Plan) -> Option<usize> {
        self.pending
            .iter()
            .position(|&i| plan.stages[i].inputs.values().flatten().all(|u| self.digests.contains_key(u) || self.dead.contains(u)))
    }

    fn threads_in_use(&self) -> usize {
        self.running.values().map(|r| r.0).sum()
    }

    /// A stage that is not built: skipped for a failed input, failed before it started, or cached.
    fn settle(&mut self, plan: &Plan, i: usize, decision: Decision, display: &Console) {
        let name = &plan.stages[i].name;
        match decision {
            Decision::Skip(bad) => {
                self.dead.insert(i);
                self.summary.skipped.push(i);
                display.line(&state("skipped", name, &format!("input `{}` failed", plan.stages[bad].name)));
            }
            Decision::Fail(message) => {
                self.dead.insert(i);
                self.summary.failed.push(i);
                display.line(&state("FAILED", name, &message));
            }
            Decision::Cached(m) => {
                self.digests.insert(i, m.content_digest.clone());
                self.summary.cached.push(i);
                self.summary.built.insert(i, *m);
                display.line(&state("cached", name, ""));
            }
            Decision::Build { .. } => unreachable!("a build is started, not settled"),
        }
    }

    /// A finished build.
    fn record(&mut self, plan: &Plan, i: usize, outcome: Outcome, display: &Console) {
        let name = &plan.stages[i].name;
        match outcome {
            Outcome::Done(m, secs) => {
                display.line(&state("done", name, &format!("in {}", seconds(secs))));
                self.digests.insert(i, m.content_digest.clone());
                self.summary.ran.push(i);
                self.summary.built.insert(i, *m);
            }
            Outcome::Failed(msg) => {
                display.line(&state("FAILED", name, &msg));
                self.dead.insert(i);
                self.summary.failed.push(i);
            }
        }
    }
}

/// What to do with a stage whose inputs are all settled.
enum Decision {
    /// An input failed (its index): the stage cannot run.
    Skip(usize),
    /// Its fingerprint cannot be computed or locked.
    Fail(String),
    /// A complete, verified artifact under its fingerprint exists: reuse it.
    Cached(Box<CompletionRecord>),
    /// Build it, and why; `lock` is its fingerprint's lock in a one-stage run.
    Build { record: Box<FingerprintRecord>, fingerprint: String, lock: Option<lock::StoreLock>, why: StaleReason },
}

/// Decides stage `i`'s fate: skipped behind a failed input, failed, reused (recorded as the
/// profile's last build) or to build (forced, damaged, or stale for the reason given).
fn decide(plan: &Plan, store: &Store, opts: &RunOptions, i: usize, digests: &BTreeMap<usize, String>, dead: &BTreeSet<usize>) -> Decision {
    let s = &plan.stages[i];
    if let Some(&bad) = s.inputs.values().flatten().find(|u| dead.contains(u)) {
        return Decision::Skip(bad);
    }
    // One-stage runs share the store, so each takes its fingerprint's lock: one builder per
    // artifact, whichever process gets there first; the others then find it complete. A whole run
    // holds the store alone and needs none.
    let record = match record_for(plan, i, digests) {
        Ok(Some(r)) => r,
        Ok(None) => unreachable!("inputs are built"),
        Err(e) => return Decision::Fail(chain(&e)),
    };
    let fingerprint = record.fingerprint();
    let lock = if opts.stage_locks {
        match lock::stage(&store.root, &fingerprint) {
            Ok(l) => Some(l),
            Err(e) => return Decision::Fail(chain(&e)),
        }
    } else {
        None
    };
    if opts.force.contains(&i) {
        return Decision::Build { record: Box::new(record), fingerprint, lock, why: StaleReason::Forced };
    }
    let mut damaged = None;
    if let Some(m) = store.complete(&record.kind, &fingerprint) {
        match verify(&store.artifact_dir(&record.kind, &fingerprint), &m) {
            Ok(()) => {
                index::record(store, &plan.profile, &s.name, &index::IndexEntry { fingerprint, record }).ok();
                return Decision::Cached(Box::new(m));
            }
            Err(damage) => damaged = Some(chain(&damage)),
        }
    }
    let why = match damaged {
        Some(reason) => StaleReason::Damaged { reason },
        None => reason(index::last_built(store, &plan.profile, &s.name).as_ref().map(|e| &e.record), &record),
    };
    Decision::Build { record: Box::new(record), fingerprint, lock, why }
}

/// How long stage `i` took when it was last built (its recorded provenance), if it ever was.
fn last_duration(plan: &Plan, store: &Store, i: usize) -> Option<f64> {
    let s = &plan.stages[i];
    let entry = index::last_built(store, &plan.profile, &s.name)?;
    store.complete(&entry.record.kind, &entry.fingerprint).map(|m| m.provenance.duration_s)
}

/// The text a panic carried (`panic!("…")` gives a `&str` or a `String`).
fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| p.downcast_ref::<String>().cloned()).unwrap_or_else(|| "(no message)".into())
}

pub fn seconds(s: f64) -> String {
    if s < 60.0 {
        format!("{s:.1} s")
    } else {
        format!("{}m {:02}s", (s / 60.0) as u64, (s % 60.0) as u64)
    }
}

struct Job<'a> {
    plan: &'a Plan,
    store: &'a Store,
    i: usize,
    record: FingerprintRecord,
    fingerprint: String,
    threads: usize,
    bar: indicatif::ProgressBar,
    inputs: BTreeMap<String, Vec<std::path::PathBuf>>,
    device: String,
    /// Replace an artifact already published under this fingerprint (forced, or damaged).
    replace: bool,
}

impl Job<'_> {
    fn execute(self, display: &Console) -> Outcome {
        let s = &self.plan.stages[self.i];
        let started = SystemTime::now();
        let clock = Instant::now();
        let partial = self.store.partial_dir(&self.fingerprint);
        let checkpoint = self.store.checkpoint_dir(&self.fingerprint);
        if partial.exists() {
            std::fs::remove_dir_all(&partial).ok();
        }
        if let Err(e) = std::fs::create_dir_all(&partial).and_then(|_| std::fs::create_dir_all(&checkpoint)) {
            return Outcome::Failed(format!("cannot create {}: {e}", partial.display()));
        }
        let log_file = match std::fs::File::create(partial.join("stage.log")) {
            Ok(f) => Arc::new(Mutex::new(f)),
            Err(e) => return Outcome::Failed(format!("cannot create the stage log: {e}")),
        };
        // Lines go to the display, prefixed with the stage, and to the stage's own log.
        let name = s.name.clone();
        let sink_display = display.clone();
        let sink_log = log_file.clone();
        let ctx = StageContext {
            name: s.name.clone(),
            params: s.params.clone(),
            seed: s.seed,
            fingerprint: self.fingerprint.clone(),
            inputs: self.inputs.clone(),
            out_dir: partial.clone(),
            checkpoint_dir: checkpoint.clone(),
            threads: self.threads,
            progress: self.bar.clone(),
            device: self.device.clone(),
            manifest_dir: self.plan.dir.clone(),
            log_sink: Arc::new(move |line: &str| {
                sink_display.line(&format!("  {name}: {line}"));
                if let Ok(mut f) = sink_log.lock() {
                    writeln!(f, "{line}").ok();
                }
            }),
        };
        let pool = match rayon::ThreadPoolBuilder::new().num_threads(self.threads).build() {
            Ok(p) => p,
            Err(e) => return Outcome::Failed(format!("cannot start {} threads: {e}", self.threads)),
        };
        // A panic inside a stage is that stage's failure (with the panic's message), never the
        // run's: the other branches go on and the scheduler still hears back.
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| pool.install(|| s.kind.run(&ctx))));
        drop(ctx);
        let failure = match result {
            Ok(Ok(())) => None,
            Ok(Err(e)) => Some(chain(&e)),
            Err(panic) => Some(format!("the stage panicked: {}", panic_message(panic.as_ref()))),
        };
        if let Some(msg) = failure {
            // The log outlives the unfinished outputs: it is what the user reads next.
            let kept = self.store.failed_log(&s.name, &self.fingerprint);
            let saved =
                std::fs::create_dir_all(kept.parent().expect("in the store")).and_then(|_| std::fs::copy(partial.join("stage.log"), &kept));
            std::fs::remove_dir_all(&partial).ok();
            return Outcome::Failed(match saved {
                Ok(_) => format!("{msg} (log: {})", kept.display()),
                Err(_) => msg,
            });
        }
        let secs = clock.elapsed().as_secs_f64();
        let mut provenance = BuildInfo::collect(&self.plan.dir, self.threads, started, secs);
        provenance.overrides = self.plan.overrides_of(&s.name, s.kind.kind());
        match publish::publish(self.store, &s.name, &self.record, &self.fingerprint, &partial, provenance, self.replace) {
            Ok(m) => {
                std::fs::remove_dir_all(&checkpoint).ok();
                index::record(
                    self.store,
                    &self.plan.profile,
                    &s.name,
                    &index::IndexEntry { fingerprint: self.fingerprint.clone(), record: self.record },
                )
                .ok();
                Outcome::Done(Box::new(m), secs)
            }
            Err(e) => Outcome::Failed(format!("cannot publish the outputs: {e}")),
        }
    }
}
