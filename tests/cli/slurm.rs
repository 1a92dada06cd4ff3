//! The Slurm executor against a real one-node Slurm cluster (`scripts/slurm-up.sh`, which
//! `.ci/run` starts before the tests): the smoke profile through Slurm gives the same bytes as a
//! local run, a second Slurm run submits nothing, and a cancelled job fails its stage, cancels
//! its dependents, and a rerun completes. Where no cluster answers, each test says so and stops.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use crate::harness::text;

fn cluster() -> Result<(), String> {
    let out = Command::new("sinfo")
        .args(["-h", "-N", "-o", "%T"])
        .output()
        .map_err(|e| format!("`sinfo` cannot run ({e}): Slurm is not installed"))?;
    let states = String::from_utf8_lossy(&out.stdout).to_string();
    if states.lines().any(|s| matches!(s.trim(), "idle" | "mixed" | "allocated")) {
        Ok(())
    } else {
        Err(format!(
            "no Slurm node is up (sinfo: {:?}{}); start one with scripts/slurm-up.sh",
            states.trim(),
            String::from_utf8_lossy(&out.stderr).trim()
        ))
    }
}

macro_rules! need_cluster {
    () => {
        if let Err(why) = cluster() {
            eprintln!("SKIPPED: {why}");
            return;
        }
    };
}

fn pipeline(dir: &Path, args: &[&str]) -> Output {
    crate::harness::pipeline(dir, args).output().unwrap()
}

/// Stage → (fingerprint, content digest) of every stage a store's index records for `profile`.
fn built(store: &Path, profile: &str) -> Vec<(String, String, String)> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(store.join("index").join(profile)).unwrap() {
        let path = e.unwrap().path();
        let entry: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let (kind, fp) = (entry["record"]["kind"].as_str().unwrap(), entry["fingerprint"].as_str().unwrap());
        let m: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(store.join(kind).join(fp).join("manifest.json")).unwrap()).unwrap();
        out.push((m["stage"].as_str().unwrap().to_string(), fp.to_string(), m["content_digest"].as_str().unwrap().to_string()));
    }
    out.sort();
    out
}

#[test]
fn the_smoke_profile_through_slurm_gives_the_local_bytes_and_a_second_run_submits_nothing() {
    need_cluster!();
    let tmp = tempfile::tempdir().unwrap();
    std::fs::copy(concat!(env!("CARGO_MANIFEST_DIR"), "/experiments.yaml"), tmp.path().join("experiments.yaml")).unwrap();
    let (a, b) = (tmp.path().join("slurm-store"), tmp.path().join("local-store"));
    let (a_s, b_s) = (a.to_str().unwrap(), b.to_str().unwrap());
    let first = pipeline(tmp.path(), &["--artifacts", a_s, "run", "all", "--profile", "smoke", "--executor", "slurm"]);
    assert!(first.status.success(), "{}", text(&first));
    let t = text(&first);
    let queued = t.lines().filter(|l| l.starts_with("queued")).count();
    assert!(queued > 40 && t.contains(&format!("{queued} ran as Slurm jobs")), "{t}");
    let local = pipeline(tmp.path(), &["--artifacts", b_s, "run", "all", "--profile", "smoke"]);
    assert!(local.status.success(), "{}", text(&local));
    let (sa, sb) = (built(&a, "smoke"), built(&b, "smoke"));
    assert_eq!(sa.len(), queued);
    assert_eq!(sa, sb, "every stage: same fingerprint and the same bytes");
    let second = pipeline(tmp.path(), &["--artifacts", a_s, "run", "all", "--profile", "smoke", "--executor", "slurm"]);
    assert!(second.status.success(), "{}", text(&second));
    assert!(!text(&second).contains("queued") && text(&second).contains("nothing to run"), "{}", text(&second));
    // Each job wrote its log in the store.
    let logs = std::fs::read_dir(a.join("logs").join("slurm")).unwrap().count();
    assert_eq!(logs, queued);
}

const CHAIN: &str = "\
seed: 1
stages:
  - name: probe/a
    params: {value: 1, sleep_ms: 15000}
  - name: probe/b
    inputs: {up: probe/a}
    params: {value: 2}
  - name: probe/c
    inputs: {up: [probe/b]}
    params: {value: 3}
  - name: probe/side
    params: {value: 9}
profiles:
  cluster:
    executor: {kind: slurm, time: \"00:10:00\"}
";

#[test]
fn a_cancelled_job_fails_its_stage_cancels_its_dependents_and_a_rerun_completes() {
    need_cluster!();
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("experiments.yaml"), CHAIN).unwrap();
    // The profile's executor entry chooses Slurm; no flag needed.
    let driver = Command::new(env!("CARGO_BIN_EXE_pipeline"))
        .args(["run", "all", "--profile", "cluster"])
        .current_dir(tmp.path())
        .env_remove("PIPELINE_ARTIFACTS")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Cancel probe/a's job once it runs (it sleeps long enough that a loaded machine still cancels it mid-run).
    let jobs_file: PathBuf = tmp.path().join("artifacts/slurm/jobs.json");
    let start = Instant::now();
    let job = loop {
        assert!(start.elapsed() < Duration::from_secs(60), "the jobs were never submitted");
        if let Some(job) = std::fs::read_to_string(&jobs_file)
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|v| v.as_array()?.iter().find(|j| j["stage"] == "probe/a").and_then(|j| j["job"].as_u64()))
        {
            let st = Command::new("squeue").args(["-h", "-j", &job.to_string(), "-o", "%T"]).output().unwrap();
            if String::from_utf8_lossy(&st.stdout).trim() == "RUNNING" {
                break job;
            }
        }
        std::thread::sleep(Duration::from_millis(200));
    };
    let status = pipeline(tmp.path(), &["status", "--profile", "cluster"]);
    assert!(text(&status).contains(&format!("probe/a: never built (job {job} running)")), "{}", text(&status));
    assert!(Command::new("scancel").arg(job.to_string()).status().unwrap().success());
    let out = driver.wait_with_output().unwrap();
    let t = text(&out);
    assert_eq!(out.status.code(), Some(1), "{t}");
    assert!(
        t.lines().any(|l| l.starts_with("FAILED   probe/a") && l.contains(&format!("job {job} CANCELLED")) && l.contains("log: ")),
        "{t}"
    );
    for dependent in ["probe/b", "probe/c"] {
        assert!(t.lines().any(|l| l.starts_with(&format!("skipped  {dependent}")) && l.contains("an input failed")), "{dependent}: {t}");
    }
    assert!(t.lines().any(|l| l.starts_with("done     probe/side")), "{t}");
    // The rerun submits only what is missing, and completes.
    let rerun = pipeline(tmp.path(), &["run", "all", "--profile", "cluster"]);
    let t = text(&rerun);
    assert!(rerun.status.success(), "{t}");
    assert!(t.contains("cached   probe/side") && t.contains("3 ran as Slurm jobs"), "{t}");
    let value = pipeline(tmp.path(), &["path", "probe/c", "--profile", "cluster"]);
    let dir = PathBuf::from(String::from_utf8_lossy(&value.stdout).trim());
    assert_eq!(std::fs::read_to_string(dir.join("value.txt")).unwrap().trim(), "3 (2 (1))");
}
