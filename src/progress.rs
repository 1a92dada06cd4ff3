//! Whole-run progress: stages done of the total, time elapsed, and an estimate of the time left
//! from each stage's last recorded duration (weighted by its threads, over the run's thread
//! budget). On a terminal it is a bar above the stages' bars; without one (CI, nohup, a cluster
//! job) a heartbeat line every 30 s (`PIPELINE_HEARTBEAT_S` to change it).

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use indicatif::ProgressBar;

use crate::console::Console;
use crate::scheduler::seconds;

/// What is known of a stage before it runs: its last build's duration, if any, and its threads.
#[derive(Debug, Clone, Copy)]
pub struct Expected {
    pub seconds: Option<f64>,
    pub threads: usize,
}

struct State {
    total: usize,
    done: usize,
    started: Instant,
    budget: usize,
    waiting: BTreeMap<usize, Expected>,
    running: BTreeMap<usize, (String, ProgressBar, Expected, Instant)>,
}

impl State {
    fn summary(&self) -> String {
        let (mut work, mut unknown) = (0.0, 0usize);
        for e in self.waiting.values() {
            match e.seconds {
                Some(s) => work += s * e.threads as f64,
                None => unknown += 1,
            }
        }
        let mut shown = Vec::new();
        for (name, bar, e, since) in self.running.values() {
            let frac = if bar.length().unwrap_or(0) > 0 { bar.position() as f64 / bar.length().unwrap_or(1) as f64 } else { 0.0 };
            match e.seconds {
                Some(s) => work += (s - since.elapsed().as_secs_f64()).max(s * (1.0 - frac)).max(0.0) * e.threads as f64,
                None => unknown += 1,
            }
            shown.push(if frac > 0.0 { format!("{name} {:.0} %", frac * 100.0) } else { name.clone() });
        }
        let left = work / self.budget.max(1) as f64;
        let eta = match (work > 0.0, unknown) {
            (_, 0) | (true, _) => format!(
                ", about {} left{}",
                seconds(left),
                if unknown > 0 { format!(" (+ {unknown} stage(s) never timed)") } else { String::new() }
            ),
            (false, n) => format!(", time left unknown ({n} stage(s) never timed)"),
        };
        format!(
            "progress: {} of {} stage(s) done, {} running{}; {} elapsed{eta}",
            self.done,
            self.total,
            self.running.len(),
            if shown.is_empty() { String::new() } else { format!(" ({})", shown.join(", ")) },
            seconds(self.started.elapsed().as_secs_f64()),
        )
    }
}

pub struct Progress {
    state: Arc<Mutex<State>>,
    stop: Arc<AtomicBool>,
    ticker: Option<std::thread::JoinHandle<()>>,
}

fn interval() -> Duration {
    let s = std::env::var("PIPELINE_HEARTBEAT_S").ok().and_then(|v| v.parse::<f64>().ok()).filter(|s| *s > 0.0).unwrap_or(30.0);
    Duration::from_secs_f64(s)
}

impl Progress {
    /// Starts the heartbeat (or the overall bar) for `total` stages, `waiting` the ones that may run.
    pub fn start(display: &Console, total: usize, budget: usize, waiting: BTreeMap<usize, Expected>) -> Progress {
        let state = Arc::new(Mutex::new(State { total, done: 0, started: Instant::now(), budget, waiting, running: BTreeMap::new() }));
        let stop = Arc::new(AtomicBool::new(false));
        let (s, st, d) = (state.clone(), stop.clone(), display.clone());
        let bar = display.overall_bar();
        let every = if display.is_live() { Duration::from_millis(500) } else { interval() };
        let ticker = std::thread::spawn(move || {
            let mut last = Instant::now();
            while !st.load(Ordering::SeqCst) {
                std::thread::sleep(Duration::from_millis(100).min(every));
                if last.elapsed() < every {
                    continue;
                }
                last = Instant::now();
                let line = s.lock().map(|s| s.summary()).unwrap_or_default();
                match &bar {
                    Some(b) => b.set_message(line),
                    None => d.line(&line),
                }
            }
            if let Some(b) = bar {
                d.remove(&b);
            }
        });
        Progress { state, stop, ticker: Some(ticker) }
    }

    pub fn running(&self, i: usize, name: &str, bar: &ProgressBar) {
        if let Ok(mut s) = self.state.lock() {
            let e = s.waiting.remove(&i).unwrap_or(Expected { seconds: None, threads: 1 });
            s.running.insert(i, (name.to_string(), bar.clone(), e, Instant::now()));
        }
    }

    /// A stage is done, cached, failed or skipped.
    pub fn finished(&self, i: usize) {
        if let Ok(mut s) = self.state.lock() {
            s.waiting.remove(&i);
            s.running.remove(&i);
            s.done += 1;
        }
    }

    #[cfg(test)]
    fn summary(&self) -> String {
        self.state.lock().unwrap().summary()
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(t) = self.ticker.take() {
            t.join().ok();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_estimate_weighs_threads_over_the_budget_and_counts_what_was_never_timed() {
        let d = Console::hidden();
        let waiting = BTreeMap::from([
            (0, Expected { seconds: Some(100.0), threads: 2 }),
            (1, Expected { seconds: Some(60.0), threads: 1 }),
            (2, Expected { seconds: None, threads: 1 }),
        ]);
        let p = Progress::start(&d, 4, 2, waiting);
        p.finished(3);
        // (100·2 + 60·1) thread-seconds over 2 threads.
        let s = p.summary();
        assert!(
            s.starts_with("progress: 1 of 4 stage(s) done, 0 running;") && s.contains("about 2m 10s left (+ 1 stage(s) never timed)"),
            "{s}"
        );
        let bar = ProgressBar::hidden();
        bar.set_length(4);
        bar.set_position(1);
        p.running(1, "train/x", &bar);
        let s = p.summary();
        assert!(s.contains("1 running (train/x 25 %)"), "{s}");
    }
}
