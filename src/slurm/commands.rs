//! The Slurm commands the executor calls — `sbatch`, `squeue`, `scontrol`, `scancel` — found on
//! PATH, each failure a [`SlurmError`] naming the command that failed and what it said.

use std::process::Command;

/// A Slurm command that could not run, failed, or printed what it should not have.
#[derive(Debug, thiserror::Error)]
pub enum SlurmError {
    #[error("`{program}` is not on PATH: the Slurm executor needs Slurm's client commands (is Slurm installed here?)")]
    NotInstalled { program: String },
    #[error("`{command}` could not start")]
    Spawn {
        command: String,
        #[source]
        source: std::io::Error,
    },
    #[error("`{command}` failed ({status}): {said}")]
    Failed { command: String, status: std::process::ExitStatus, said: String },
    #[error("`{program}` printed `{printed}` where {expected} was expected")]
    Unexpected { program: String, printed: String, expected: &'static str },
}

/// A job's state as Slurm reports it (`PENDING`, `RUNNING`, `COMPLETED`, `FAILED`, `CANCELLED`,
/// `TIMEOUT`, …), with its reason and exit code when finished.
#[derive(Debug, Clone, PartialEq)]
pub struct JobState {
    pub state: String,
    pub reason: String,
    pub exit_code: String,
}

impl JobState {
    pub fn finished(&self) -> bool {
        !matches!(self.state.as_str(), "PENDING" | "RUNNING" | "CONFIGURING" | "COMPLETING" | "REQUEUED" | "RESIZING" | "SUSPENDED")
    }
    pub fn succeeded(&self) -> bool {
        self.state == "COMPLETED"
    }
}

fn run(program: &str, args: &[String]) -> Result<String, SlurmError> {
    let command = format!("{program} {}", args.join(" "));
    let out = Command::new(program).args(args).output().map_err(|source| match source.kind() {
        std::io::ErrorKind::NotFound => SlurmError::NotInstalled { program: program.to_string() },
        _ => SlurmError::Spawn { command: command.clone(), source },
    })?;
    if !out.status.success() {
        let said = String::from_utf8_lossy(&out.stderr).trim().to_string();
        return Err(SlurmError::Failed { command, status: out.status, said });
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// Submits a batch script; returns the job id.
pub fn sbatch(args: &[String]) -> Result<u64, SlurmError> {
    let mut all = vec!["--parsable".to_string()];
    all.extend_from_slice(args);
    let out = run("sbatch", &all)?;
    // `--parsable` prints `id` or `id;cluster`.
    let first = out.trim().split(';').next().unwrap_or("");
    first.parse().map_err(|_| SlurmError::Unexpected { program: "sbatch".into(), printed: out.trim().into(), expected: "a job id" })
}

/// The state of `job`: from `scontrol` while the controller keeps it.
pub fn state(job: u64) -> Result<Option<JobState>, SlurmError> {
    let out = match run("scontrol", &["show".into(), "job".into(), job.to_string(), "-o".into()]) {
        Ok(o) => o,
        // A job the controller has already forgotten (MinJobAge) is not an error here.
        Err(SlurmError::Failed { said, .. }) if said.contains("Invalid job id") => return Ok(None),
        Err(e) => return Err(e),
    };
    let field =
        |name: &str| out.split_whitespace().find_map(|w| w.strip_prefix(name).and_then(|r| r.strip_prefix('='))).unwrap_or("").to_string();
    let state = field("JobState");
    if state.is_empty() {
        return Ok(None);
    }
    Ok(Some(JobState { state, reason: field("Reason"), exit_code: field("ExitCode") }))
}

/// Cancels jobs (those already finished are left alone by Slurm).
pub fn scancel(jobs: &[u64]) -> Result<(), SlurmError> {
    if jobs.is_empty() {
        return Ok(());
    }
    run("scancel", &jobs.iter().map(u64::to_string).collect::<Vec<_>>()).map(|_| ())
}

/// Ids and states of the queued and running jobs among `jobs` (`squeue`).
pub fn queued(jobs: &[u64]) -> Result<Vec<(u64, String)>, SlurmError> {
    if jobs.is_empty() {
        return Ok(Vec::new());
    }
    let list = jobs.iter().map(u64::to_string).collect::<Vec<_>>().join(",");
    let out = run("squeue", &["-h".into(), "-j".into(), list, "-o".into(), "%i %T".into()])?;
    Ok(out
        .lines()
        .filter_map(|l| {
            let (id, st) = l.trim().split_once(' ')?;
            Some((id.parse().ok()?, st.to_string()))
        })
        .collect())
}
