//! End-to-end tests of the `pipeline` binary on tiny manifests of `probe` stages: caching, reruns
//! and their reasons, crashes, concurrent runs, bad input, `path`, `dag`, `gc` and `check`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use crate::harness::{code, text, Project};
use crate::json_schema;

/// Four `probe` stages: a chain a → b → c and one on the side.
const CHAIN: &str = include_str!("../fixtures/chain.yaml");

#[test]
fn second_run_executes_nothing() {
    let p = Project::new(CHAIN);
    let first = p.run(&["run", "all", "--profile", "smoke"]);
    assert_eq!(code(&first), 0, "{}", text(&first));
    assert_eq!(text(&first).matches("\nrun ").count() + usize::from(text(&first).starts_with("run ")), 4, "{}", text(&first));
    let second = p.run(&["run", "all", "--profile", "smoke"]);
    assert_eq!(code(&second), 0);
    assert!(text(&second).contains("nothing to run: all 4 stage(s) are fresh"), "{}", text(&second));
    assert!(!text(&second).contains("\nrun "), "{}", text(&second));
    let value = std::fs::read_to_string(p.artifact("probe/c").join("value.txt")).unwrap();
    assert_eq!(value.trim(), "3 (2 (1))");
}

#[test]
fn editing_one_parameter_reruns_that_stage_and_its_dependents_only() {
    let p = Project::new(CHAIN);
    assert_eq!(code(&p.run(&["run"])), 0);
    p.write(&CHAIN.replace("params: {value: 2}", "params: {value: 5}"));
    let status = text(&p.run(&["status"]));
    assert!(status.contains("probe/b: parameter `value` changed from 2 to 5"), "{status}");
    assert!(status.contains("probe/c: waits on `probe/b`, which will be rebuilt"), "{status}");
    assert!(status.contains("fresh  probe/a"), "{status}");
    let out = text(&p.run(&["run"]));
    assert!(out.contains("run      probe/b: parameter `value` changed from 2 to 5"), "{out}");
    assert!(out.contains("run      probe/c: the contents of input `up` changed"), "{out}");
    assert!(out.contains("cached   probe/a") && out.contains("cached   probe/side"), "{out}");
    assert!(out.contains("2 ran, 2 cached"), "{out}");
}

#[test]
fn set_overrides_a_parameter_by_kind_or_stage_and_is_recorded() {
    let p = Project::new(CHAIN);
    assert_eq!(code(&p.run(&["run"])), 0);
    // A stage override: that stage and its dependents rerun; the reason names the parameter.
    let status = text(&p.run(&["status", "--set", "probe/b.value=7"]));
    assert!(status.contains("probe/b: parameter `value` changed from 2 to 7"), "{status}");
    assert!(status.contains("fresh  probe/a") && status.contains("fresh  probe/side"), "{status}");
    let out = p.run(&["run", "--set", "probe/b.value=7"]);
    assert_eq!(code(&out), 0, "{}", text(&out));
    assert!(text(&out).contains("2 ran, 2 cached"), "{}", text(&out));
    let path = p.run(&["path", "probe/b", "--set", "probe/b.value=7"]);
    let b = PathBuf::from(String::from_utf8(path.stdout).unwrap().trim());
    assert_ne!(b, p.artifact("probe/b"), "overridden artifacts do not replace the manifest's");
    let manifest: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(b.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["provenance"]["overrides"], serde_json::json!(["probe/b.value=7"]), "{manifest}");
    // The manifest's own artifacts were kept: without the override everything is fresh again
    // once the index points back at them.
    let back = text(&p.run(&["run"]));
    assert!(back.contains("cached   probe/a"), "{back}");
    // A kind override reaches every stage of the kind; a stage override wins over it.
    let both = ["--set", "probe/c.value=4", "--set", "probe.value=8"];
    let status = text(&p.run(&[&["status"][..], &both].concat()));
    assert!(status.contains("probe/a: parameter `value` changed from 1 to 8"), "{status}");
    assert_eq!(code(&p.run(&[&["run"][..], &both].concat())), 0);
    let c = p.run(&[&["path", "probe/c"][..], &both].concat());
    let c = PathBuf::from(String::from_utf8(c.stdout).unwrap().trim());
    assert_eq!(std::fs::read_to_string(c.join("value.txt")).unwrap().trim(), "4 (8 (8))");
    // Mistakes are usage errors that say what was expected.
    for (set, want) in [
        ("probe.valeu=3", "--set probe.valeu=3"),
        ("prob.value=3", "did you mean `probe`?"),
        ("probe.value", "SCOPE.KEY=VALUE"),
        ("probe.value=[1", "not YAML"),
        ("probe.sleep_ms=-5", "--set probe.sleep_ms=-5"),
    ] {
        let out = p.run(&["status", "--set", set]);
        assert_eq!(code(&out), 2, "{set}: {}", text(&out));
        assert!(text(&out).contains(want), "{set}: {}", text(&out));
    }
}

#[test]
fn history_lists_runs_and_diff_names_the_changed_parameter_and_the_moved_cells() {
    let p = Project::new(CHAIN);
    assert_eq!(code(&p.run(&["run"])), 0);
    assert_eq!(code(&p.run(&["run", "--set", "probe/b.value=7"])), 0);
    let h = text(&p.run(&["history"]));
    let lines: Vec<&str> = h.lines().collect();
    assert_eq!(lines.len(), 3, "{h}");
    assert!(lines[1].trim_start().starts_with("1 ") && lines[1].contains(" ok ") && lines[1].ends_with("all"), "{h}");
    assert!(lines[2].contains("--set probe/b.value=7"), "{h}");
    let hb = text(&p.run(&["history", "probe/b"]));
    assert!(hb.lines().nth(1).unwrap().contains("first (built)") && hb.lines().nth(2).unwrap().contains("changed (built)"), "{hb}");
    let ha = text(&p.run(&["history", "probe/a"]));
    assert!(ha.lines().nth(2).unwrap().contains("same (cached)"), "{ha}");

    // Exactly the overridden stage's parameter, its dependent's input, and the one moved cell.
    let d = p.run(&["diff", "1", "-1"]);
    assert_eq!(code(&d), 0, "{}", text(&d));
    let t = text(&d);
    assert!(t.contains("stages whose fingerprint differs: 2"), "{t}");
    assert!(t.contains("probe/b: parameter `value`: 2 → 7"), "{t}");
    assert!(t.contains("probe/c: the contents of input `up` changed"), "{t}");
    assert!(t.contains("cells that moved: 0"), "value.txt is not a table: {t}");
    let j: serde_json::Value = serde_json::from_slice(&p.run(&["diff", "1", "2", "--json"]).stdout).unwrap();
    assert_eq!(j["schema"], "pipeline-diff/1");
    assert_eq!(j["stages"].as_array().unwrap().len(), 2, "{j}");
    // A change that reaches a table: the cell moves, with both values.
    assert_eq!(code(&p.run(&["run", "--set", "probe/c.value=30"])), 0);
    let t = text(&p.run(&["diff", "1", "-1"]));
    assert!(t.contains("probe/c: parameter `value`: 3 → 30"), "{t}");
    assert!(t.contains("cells that moved: 1") && t.contains("probe value  3 → 30 (+27.0000)"), "{t}");
    let bad = p.run(&["diff", "1", "9"]);
    assert_eq!(code(&bad), 2);
    assert!(text(&bad).contains("no run 9"), "{}", text(&bad));
}

#[test]
fn only_runs_exactly_the_named_stage_once_its_inputs_are_built() {
    let p = Project::new(CHAIN);
    let out = p.run(&["run", "probe/b", "--only"]);
    assert_eq!(code(&out), 1);
    assert!(text(&out).contains("--only: input `probe/a` is not built (never built); run it first"), "{}", text(&out));
    assert_eq!(code(&p.run(&["run", "probe/a"])), 0);
    let out = p.run(&["run", "probe/b", "--only"]);
    assert_eq!(code(&out), 0, "{}", text(&out));
    let t = text(&out);
    assert!(t.contains("run      probe/b: never built") && !t.contains("probe/a") && t.contains("1 stage(s): 1 ran"), "{t}");
    assert_eq!(std::fs::read_to_string(p.artifact("probe/b").join("value.txt")).unwrap().trim(), "2 (1)");
    // A one-stage run is part of a larger one: it leaves the journal to that one.
    assert_eq!(text(&p.run(&["history"])).lines().count(), 2, "only the plain run is journalled");
}

#[test]
fn without_a_terminal_a_heartbeat_gives_stages_done_elapsed_and_time_left() {
    let slow =
        "seed: 1\nstages:\n  - name: probe/a\n    params: {value: 1, sleep_ms: 1200}\n  - name: probe/b\n    inputs: {up: probe/a}\n";
    let p = Project::new(slow);
    let out = p.cmd(&["run"]).env("PIPELINE_HEARTBEAT_S", "0.3").output().unwrap();
    assert_eq!(code(&out), 0, "{}", text(&out));
    let t = text(&out);
    // Never built before: no estimate yet.
    assert!(
        t.lines().any(|l| l.starts_with("progress: 0 of 2 stage(s) done, 1 running (probe/a")
            && l.contains("elapsed")
            && l.contains("time left unknown (2 stage(s) never timed)")),
        "{t}"
    );
    // Rebuilt, each stage's last duration gives the estimate.
    let out = p.cmd(&["run", "--force-upstream", "probe/b"]).env("PIPELINE_HEARTBEAT_S", "0.3").output().unwrap();
    let t = text(&out);
    assert!(t.lines().any(|l| l.starts_with("progress: 0 of 2 stage(s) done") && l.contains(" left")), "{t}");
}

#[test]
fn verify_checks_every_artifact_and_names_the_damaged_one() {
    let p = Project::new(CHAIN);
    assert_eq!(code(&p.run(&["run"])), 0);
    let out = p.run(&["verify"]);
    assert_eq!(code(&out), 0, "{}", text(&out));
    assert!(text(&out).contains("4 of 4 artifact(s) intact"), "{}", text(&out));
    let b = p.artifact("probe/b");
    std::fs::write(b.join("value.txt"), "forged\n").unwrap();
    let out = p.run(&["verify"]);
    assert_eq!(code(&out), 1);
    let fp = b.file_name().unwrap().to_string_lossy().to_string();
    assert!(text(&out).contains(&format!("damaged  probe/{fp}: output `value.txt` does not match its recorded digest")), "{}", text(&out));
    assert!(text(&out).contains("3 of 4 artifact(s) intact"), "{}", text(&out));
}

#[test]
fn identical_upstream_bytes_do_not_invalidate_downstream() {
    let p = Project::new(CHAIN);
    assert_eq!(code(&p.run(&["run"])), 0);
    // sleep_ms changes probe/a's fingerprint but not the bytes it writes.
    p.write(&CHAIN.replace("params: {value: 1}", "params: {value: 1, sleep_ms: 40}"));
    let out = text(&p.run(&["run"]));
    assert!(out.contains("run      probe/a: parameter `sleep_ms` changed from 0 to 40"), "{out}");
    assert!(out.contains("cached   probe/b") && out.contains("cached   probe/c"), "{out}");
}

#[test]
fn a_killed_run_leaves_nothing_complete_and_the_rerun_finishes() {
    let p = Project::new(&CHAIN.replace("params: {value: 2}", "params: {value: 2, sleep_ms: 4000}"));
    let mut child = p.cmd(&["run"]).stdout(std::process::Stdio::null()).spawn().unwrap();
    // Wait until probe/a is published (an artifact holding its value, 1) and probe/b is being
    // built (a partial artifact), then kill without warning. Both conditions, not a pause: on a
    // loaded machine probe/a's own partial may still be there long after the run started.
    let a_published = || {
        let Ok(dirs) = p.path().join("artifacts/probe").read_dir() else { return false };
        dirs.flatten().any(|d| std::fs::read_to_string(d.path().join("value.txt")).is_ok_and(|v| v.trim() == "1"))
    };
    let b_running = || p.path().join("artifacts/.partial").read_dir().is_ok_and(|mut d| d.next().is_some());
    let deadline = Instant::now() + Duration::from_secs(120);
    while !(a_published() && b_running()) {
        assert!(Instant::now() < deadline, "probe/b never started");
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let status = text(&p.run(&["status"]));
    assert!(status.contains("stale  probe/b: never built"), "{status}");
    let out = p.run(&["run"]);
    assert_eq!(code(&out), 0, "{}", text(&out));
    let out = text(&out);
    assert!(out.contains("cached   probe/a"), "{out}");
    assert!(out.contains("run      probe/b"), "{out}");
    assert_eq!(std::fs::read_to_string(p.artifact("probe/c").join("value.txt")).unwrap().trim(), "3 (2 (1))");
    assert!(!p.path().join("artifacts/.partial").exists() || p.path().join("artifacts/.partial").read_dir().unwrap().next().is_none());
}

#[test]
fn a_full_disk_fails_the_stage_cleanly_and_the_rerun_finishes() {
    use std::os::unix::process::CommandExt;
    let p = Project::new(&CHAIN.replace("params: {value: 2}", "params: {value: 2, pad_bytes: 1048576}"));
    // Files may not grow past 256 KiB: a write past it fails with EFBIG, as on a full disk, once
    // SIGXFSZ (which would kill the process instead) is ignored.
    let mut cmd = p.cmd(&["run"]);
    // SAFETY: only async-signal-safe calls between fork and exec.
    unsafe {
        cmd.pre_exec(|| {
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            let lim = libc::rlimit { rlim_cur: 256 * 1024, rlim_max: 256 * 1024 };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let full = cmd.output().unwrap();
    let out = text(&full);
    assert_eq!(code(&full), 1, "{out}");
    assert!(!out.contains("panicked"), "{out}");
    assert!(out.contains("pad.bin") && out.contains("File too large"), "the failure names the file and the cause: {out}");
    assert!(out.contains("skipped") && out.contains("probe/c"), "{out}");
    // Nothing half-written is published: b and c are still unbuilt, a and side are built.
    let status = text(&p.run(&["status"]));
    assert!(status.contains("stale  probe/b: never built"), "{status}");
    assert!(status.contains("fresh  probe/a") && status.contains("fresh  probe/side"), "{status}");
    let again = p.run(&["run"]);
    assert_eq!(code(&again), 0, "{}", text(&again));
    assert_eq!(std::fs::read_to_string(p.artifact("probe/c").join("value.txt")).unwrap().trim(), "3 (2 (1))");
    assert_eq!(std::fs::metadata(p.artifact("probe/b").join("pad.bin")).unwrap().len(), 1 << 20);
}

#[test]
fn a_second_concurrent_run_waits_or_refuses() {
    let p = Project::new(&CHAIN.replace("params: {value: 1}", "params: {value: 1, sleep_ms: 1500}"));
    let mut first = p.cmd(&["run"]).stdout(std::process::Stdio::null()).spawn().unwrap();
    let deadline = Instant::now() + Duration::from_secs(20);
    while !p.path().join("artifacts/.partial").exists() {
        assert!(Instant::now() < deadline, "first run never started");
        std::thread::sleep(Duration::from_millis(20));
    }
    let refused = p.run(&["run", "--no-wait"]);
    assert_eq!(code(&refused), 1, "{}", text(&refused));
    assert!(text(&refused).contains("another pipeline run (pid"), "{}", text(&refused));
    let waited = p.run(&["run"]);
    assert_eq!(code(&waited), 0, "{}", text(&waited));
    assert!(text(&waited).contains("waiting for another pipeline run"), "{}", text(&waited));
    assert!(text(&waited).contains("nothing to run"), "{}", text(&waited));
    assert!(first.wait().unwrap().success());
}

#[test]
fn failures_exit_1_and_skip_dependents_but_not_others() {
    let p = Project::new(&CHAIN.replace("params: {value: 2}", "params: {value: 2, fail: true}"));
    let out = p.run(&["run"]);
    assert_eq!(code(&out), 1);
    let t = text(&out);
    assert!(t.contains("FAILED   probe/b: failing on purpose"), "{t}");
    assert!(t.contains("skipped  probe/c: input `probe/b` failed"), "{t}");
    assert!(t.contains("done     probe/side"), "{t}");
    assert_eq!(code(&p.run(&["path", "probe/b"])), 1);
    // The failed stage's log is kept in the store, where the failure line says.
    let log = t.split("(log: ").nth(1).and_then(|r| r.split(')').next()).unwrap_or_else(|| panic!("no log path in {t}"));
    assert!(log.contains("artifacts/logs/probe_b-"), "{log}");
    assert!(p.path().join(log).is_file(), "{log} is missing");
}

#[test]
fn a_panicking_stage_fails_alone_and_the_run_ends() {
    let p = Project::new(&CHAIN.replace("params: {value: 2}", "params: {value: 2, panic: true}"));
    let mut child = p.cmd(&["run"]).stdout(std::process::Stdio::piped()).stderr(std::process::Stdio::piped()).spawn().unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(30) {
            child.kill().ok();
            panic!("a panicking stage hung the run");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let out = child.wait_with_output().unwrap();
    assert_eq!(code(&out), 1);
    let t = text(&out);
    assert!(t.contains("FAILED   probe/b: the stage panicked: panicking on purpose"), "{t}");
    assert!(t.contains("skipped  probe/c: input `probe/b` failed"), "{t}");
    assert!(t.contains("done     probe/side"), "{t}");
}

#[test]
fn output_into_a_closed_pipe_ends_quietly() {
    let p = Project::new(CHAIN);
    let mut child = p.cmd(&["run", "--dry-run"]).stdout(std::process::Stdio::piped()).stderr(std::process::Stdio::piped()).spawn().unwrap();
    drop(child.stdout.take()); // the reader is gone before the first line is written
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_ne!(out.status.code(), Some(101), "{err}");
    assert!(!err.contains("panicked") && !err.contains("Broken pipe"), "{err}");
}

#[test]
fn force_reruns_the_named_stage_and_force_upstream_what_it_needs() {
    let p = Project::new(CHAIN);
    assert_eq!(code(&p.run(&["run"])), 0);
    let t = text(&p.run(&["run", "probe/c", "--force"]));
    assert!(t.contains("run      probe/c: forced"), "{t}");
    assert!(t.contains("cached   probe/a") && t.contains("cached   probe/b"), "{t}");
    let t = text(&p.run(&["run", "probe/c", "--force-upstream"]));
    for s in ["probe/a", "probe/b", "probe/c"] {
        assert!(t.contains(&format!("run      {s}: forced")), "{t}");
    }
    assert!(!t.contains("probe/side"), "{t}");
}

#[test]
fn a_damaged_artifact_is_rebuilt_before_it_is_used() {
    let p = Project::new(CHAIN);
    assert_eq!(code(&p.run(&["run"])), 0);
    let a = p.artifact("probe/a");
    let good = std::fs::read(a.join("value.txt")).unwrap();
    std::fs::write(a.join("value.txt"), b"garbage").unwrap();
    let t = text(&p.run(&["run"]));
    assert!(t.contains("run      probe/a: output `value.txt` does not match its recorded digest; rebuilding it"), "{t}");
    assert!(
        t.contains("cached   probe/b") && t.contains("cached   probe/c"),
        "the same bytes came back, so nothing downstream reruns: {t}"
    );
    assert_eq!(std::fs::read(a.join("value.txt")).unwrap(), good, "repaired in place");
    // A completion record that cannot be read: rebuilt once, then fresh.
    let b = p.artifact("probe/b");
    std::fs::write(b.join("manifest.json"), b"{ trunc").unwrap();
    let t = text(&p.run(&["run"]));
    assert!(t.contains("run      probe/b"), "{t}");
    assert!(text(&p.run(&["run"])).contains("nothing to run"));
    // --force replaces what is there (a damaged file included).
    std::fs::write(a.join("value.txt"), b"garbage").unwrap();
    assert_eq!(code(&p.run(&["run", "probe/a", "--force"])), 0);
    assert_eq!(std::fs::read(a.join("value.txt")).unwrap(), good);
}

#[test]
fn selection_by_name_or_prefix_runs_what_is_needed() {
    let p = Project::new(CHAIN);
    let out = text(&p.run(&["run", "probe/b"]));
    assert!(out.contains("run      probe/a") && out.contains("run      probe/b"), "{out}");
    assert!(!out.contains("probe/c") && !out.contains("probe/side"), "{out}");
    let out = p.run(&["run", "prob/x"]);
    assert_eq!(code(&out), 2);
    assert!(text(&out).contains("no stage matches `prob/x`"), "{}", text(&out));
    let dry = text(&p.run(&["run", "--dry-run"]));
    assert!(dry.contains("cached   probe/a") && dry.contains("would run probe/c: never built"), "{dry}");
}

#[test]
fn dag_prints_mermaid_and_dot() {
    let p = Project::new(CHAIN);
    let m = text(&p.run(&["dag"]));
    assert!(m.starts_with("flowchart LR"), "{m}");
    assert!(m.contains("-->|up|"), "{m}");
    let d = text(&p.run(&["dag", "--dot"]));
    assert!(d.starts_with("digraph pipeline") && d.contains("[label=\"up\"]"), "{d}");
}

#[test]
fn gc_removes_only_unreferenced_artifacts() {
    let p = Project::new(CHAIN);
    assert_eq!(code(&p.run(&["run"])), 0);
    let old = p.artifact("probe/side");
    p.write(&CHAIN.replace("params: {value: 9}", "params: {value: 10}"));
    assert_eq!(code(&p.run(&["run"])), 0);
    let out = text(&p.run(&["gc"]));
    assert!(out.contains("removed 1 artifact(s)"), "{out}");
    assert!(!old.exists());
    assert!(p.artifact("probe/side").exists() && p.artifact("probe/c").exists());
    // A one-stage run leaves a lock file per fingerprint it built; gc clears them.
    p.write(&CHAIN.replace("params: {value: 9}", "params: {value: 11}"));
    assert_eq!(code(&p.run(&["run", "probe/side", "--only"])), 0);
    assert!(p.path().join("artifacts/.locks").read_dir().unwrap().count() > 0);
    let out = text(&p.run(&["gc"]));
    assert!(out.contains("lock file(s) of finished one-stage runs"), "{out}");
    assert!(!p.path().join("artifacts/.locks").exists());
}

#[test]
fn gc_touches_only_a_store_and_never_follows_links() {
    // A folder that is not a store: refused, nothing deleted.
    let p = Project::new(CHAIN);
    let other = p.path().join("src");
    std::fs::create_dir_all(other.join("probe/0123456789abcdef0123456789abcdef")).unwrap();
    std::fs::write(other.join("main.rs"), "fn main() {}").unwrap();
    let out = p.run(&["--artifacts", other.to_str().unwrap(), "gc"]);
    assert_eq!(code(&out), 2, "{}", text(&out));
    assert!(text(&out).contains("is not a pipeline store"), "{}", text(&out));
    assert!(other.join("main.rs").exists() && other.join("probe/0123456789abcdef0123456789abcdef").exists());
    // A kind folder that is a link into somewhere else: left alone, and so is its target.
    assert_eq!(code(&p.run(&["run"])), 0);
    let outside = p.path().join("outside");
    std::fs::create_dir_all(outside.join("fedcba9876543210fedcba9876543210")).unwrap();
    std::os::unix::fs::symlink(&outside, p.path().join("artifacts/train")).unwrap();
    let out = text(&p.run(&["gc"]));
    assert!(out.contains("removed 0 artifact(s)"), "{out}");
    assert!(outside.join("fedcba9876543210fedcba9876543210").exists());
}

#[test]
fn artifacts_can_be_relocated() {
    let p = Project::new(CHAIN);
    let store = p.path().join("elsewhere");
    let out = p.cmd(&["run"]).env("PIPELINE_ARTIFACTS", &store).output().unwrap();
    assert_eq!(code(&out), 0);
    assert!(store.join("probe").is_dir());
    assert!(!p.path().join("artifacts/probe").exists());
    let out = p.run(&["--artifacts", store.to_str().unwrap(), "run"]);
    assert!(text(&out).contains("nothing to run"), "{}", text(&out));
}

#[test]
fn check_passes_and_fails_with_a_clear_row() {
    let good = format!("{CHAIN}expectations:\n  default:\n    - {{cell: probe/c probe value, value: 3, abs: 0.5}}\n    - {{cell: probe/c probe value, min: 1}}\n");
    let p = Project::new(&good);
    assert_eq!(code(&p.run(&["run"])), 0);
    let out = p.run(&["check"]);
    assert_eq!(code(&out), 0, "{}", text(&out));
    assert!(text(&out).contains("2 passed, 0 failed"), "{}", text(&out));
    p.write(&good.replace("min: 1", "min: 100"));
    let out = p.run(&["check"]);
    assert_eq!(code(&out), 1);
    let t = text(&out);
    assert!(t.lines().any(|l| l.starts_with("probe/c probe value") && l.contains("≥ 100") && l.ends_with("FAIL: outside")), "{t}");
    assert!(t.contains("1 passed, 1 failed"), "{t}");

    // The same as one JSON object on stdout, with the same exit status.
    let out = p.run(&["check", "--json"]);
    assert_eq!(code(&out), 1);
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).expect("check --json prints JSON alone");
    assert_eq!(j["schema"], "pipeline-check/1");
    assert_eq!((j["expectations"]["passed"].as_u64(), j["expectations"]["failed"].as_u64()), (Some(1), Some(1)), "{j}");
    let rows = j["expectations"]["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(
        (rows[1]["expected"].as_str(), rows[1]["pass"].as_bool(), rows[1]["required"].as_bool()),
        (Some("≥ 100"), Some(false), Some(true)),
        "{j}"
    );
    assert!(j["provenance"].is_null(), "no record to compare with: {j}");
    // For a CI job summary: a Markdown table.
    let md = text(&p.run(&["check", "--format", "md"]));
    assert!(md.contains("| expectation | expected | got | tolerance | result |\n|---|---|---|---|---|\n"), "{md}");
    assert!(md.contains("| ≥ 100 |") && md.contains("| FAIL: outside |"), "{md}");
}

#[test]
fn status_json_lists_every_stage_with_its_state_and_reason() {
    let p = Project::new(CHAIN);
    assert_eq!(code(&p.run(&["run", "probe/b"])), 0);
    let out = p.run(&["status", "--json", "--set", "probe/b.value=4"]);
    assert_eq!(code(&out), 0, "{}", text(&out));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).expect("status --json prints JSON alone");
    assert_eq!(j["schema"], "pipeline-status/1");
    assert_eq!((j["profile"].as_str(), j["overrides"].clone()), (Some("default"), serde_json::json!(["probe/b.value=4"])));
    let stages = j["stages"].as_array().unwrap();
    let by = |n: &str| stages.iter().find(|s| s["name"] == n).unwrap().clone();
    assert_eq!(stages.len(), 4);
    assert_eq!((by("probe/a")["state"].as_str(), by("probe/a")["reason"].is_null()), (Some("fresh"), true));
    assert_eq!(by("probe/a")["fingerprint"].as_str().map(str::len), Some(32));
    assert_eq!(by("probe/b")["state"], "stale");
    assert_eq!(by("probe/b")["reason"], "parameter `value` changed from 2 to 4");
    assert_eq!(by("probe/c")["state"], "blocked");
    assert_eq!(by("probe/c")["waits_on"], serde_json::json!(["probe/b"]));
    assert_eq!(by("probe/side")["reason"], "never built");
    assert_eq!((j["fresh"].as_u64(), j["stale"].as_u64()), (Some(1), Some(3)));
    // The dry run says the same in run order.
    let out = p.run(&["run", "--dry-run", "--json", "--set", "probe/b.value=4"]);
    assert_eq!(code(&out), 0, "{}", text(&out));
    let d: serde_json::Value = serde_json::from_slice(&out.stdout).expect("run --dry-run --json prints JSON alone");
    assert_eq!((d["schema"].as_str(), d["would_run"].as_u64()), (Some("pipeline-dry-run/1"), Some(3)));
    let first = &d["stages"][0];
    assert_eq!((first["name"].as_str(), first["action"].as_str(), first["reason"].is_null()), (Some("probe/a"), Some("cached"), true));
    assert_eq!(code(&p.run(&["run", "--json"])), 2, "--json needs --dry-run");
}

/// Runs `status` on a bad manifest: exit 2, nothing run, and the message (with the relative file
/// name) is what the snapshot holds.
fn bad(manifest: &str, args: &[&str]) -> String {
    let p = Project::new(manifest);
    let out = p.run(args);
    assert_eq!(code(&out), 2, "{}", text(&out));
    assert!(!p.path().join("artifacts").exists(), "nothing may be written");
    String::from_utf8_lossy(&out.stderr).trim().to_string()
}

#[test]
fn bad_manifests_are_named_with_file_line_and_expectation() {
    insta::assert_snapshot!("yaml_syntax", bad("stages:\n  - name: probe/a\n    params: {value: 1\n", &["run"]));
    insta::assert_snapshot!("unknown_top_key", bad("seed: 1\nstagez: []\n", &["run"]));
    insta::assert_snapshot!("unknown_stage_key", bad("stages:\n  - name: probe/a\n    parms: {value: 1}\n", &["run"]));
    insta::assert_snapshot!("unknown_param", bad("stages:\n  - name: probe/a\n    params:\n      valeu: 1\n", &["run"]));
    insta::assert_snapshot!("wrong_type", bad("stages:\n  - name: probe/a\n    params:\n      value: many\n", &["run"]));
    insta::assert_snapshot!(
        "unknown_reference",
        bad("stages:\n  - name: probe/a\n  - name: probe/b\n    inputs: {up: probe/aa}\n", &["run"])
    );
    insta::assert_snapshot!("cycle", bad("stages:\n  - name: probe/a\n    inputs: {up: probe/c}\n  - name: probe/b\n    inputs: {up: probe/a}\n  - name: probe/c\n    inputs: {up: probe/b}\n", &["run"]));
    insta::assert_snapshot!("duplicate", bad("stages:\n  - name: probe/a\n  - name: probe/a\n", &["run"]));
    insta::assert_snapshot!("unknown_profile", bad("stages:\n  - name: probe/a\nprofiles:\n  smoke: {}\n", &["run", "--profile", "smoek"]));
    insta::assert_snapshot!("out_of_range", bad("stages:\n  - name: probe/a\n    params:\n      threads: 0\n", &["run"]));
    insta::assert_snapshot!("unknown_kind", bad("stages:\n  - name: prob/a\n", &["status"]));
    insta::assert_snapshot!(
        "unknown_slot",
        bad("stages:\n  - name: probe/a\n  - name: probe/b\n    inputs: {upp: probe/a}\n", &["status"])
    );
    insta::assert_snapshot!(
        "bad_profile_overlay",
        bad("stages:\n  - name: probe/a\nprofiles:\n  smoke:\n    probe/aa: {value: 1}\n", &["status"])
    );
}

#[test]
fn a_stage_without_the_input_it_works_on_is_refused_at_validation() {
    let p = Project::new("seed: 1\nstages:\n  - name: train/orphan\n    params: {steps: 1}\n");
    let out = p.run(&["status"]);
    assert_eq!(code(&out), 2, "{}", text(&out));
    assert!(text(&out).contains("experiments.yaml:3: stage `train/orphan`: input `data` is missing"), "{}", text(&out));
}

#[test]
fn a_refused_part_of_the_manifest_is_named_with_its_line_context_and_cause_once() {
    // The executor settings of a profile other than the one asked for: named once, with the key.
    let executor = "stages:\n  - name: probe/a\nprofiles:\n  ci:\n    executor: {kind: slurm, partiton: gpu}\n";
    let msg = bad(executor, &["status"]);
    assert!(msg.starts_with("error: experiments.yaml:5: profile `ci`: `executor`: unknown field `partiton`, expected one of"), "{msg}");
    let msg = bad("stages:\n  - name: probe/a\nexpectations:\n  default:\n    - {cell: probe/a value, value: 1, abs: 1}\n", &["status"]);
    assert_eq!(msg, "error: experiments.yaml:4: expectation under `default`: cell `probe/a value` must be written `STAGE ROW COLUMN`");
    let msg = bad(CHAIN, &["sweep", "--sweep", "probe.value=1,,2"]);
    assert_eq!(msg, "error: --sweep `probe.value=1,,2`: expected KEY=V1,V2,… with no empty value");
    let msg = bad(CHAIN, &["sweep", "--sweep", "probe.value=1,2", "--cell", "probe/c value"]);
    assert_eq!(msg, "error: --cell: cell `probe/c value` must be written `STAGE ROW COLUMN`");
}

#[test]
fn names_that_would_leave_the_store_are_refused() {
    for (manifest, says) in [
        ("stages:\n  - name: probe/a\nprofiles:\n  ../../esc: {}\n", "profile name `../../esc`"),
        ("stages:\n  - name: probe/a\nprofiles:\n  /tmp/abs: {}\n", "profile name `/tmp/abs`"),
        ("stages:\n  - name: probe/../../x\n", "stage name `probe/../../x`"),
        ("stages:\n  - name: probe/{cell}\n", "unexpanded"),
        ("stages:\n  - name: probe/a@1\n", "reserved for replicates"),
    ] {
        let msg = bad(manifest, &["run"]);
        assert!(msg.contains(says), "{manifest}: {msg}");
    }
    let p = Project::new(CHAIN);
    assert_eq!(code(&p.run(&["run", "--profile", "../../esc"])), 2);
    assert!(!p.path().parent().unwrap().join("esc").exists());
}

#[test]
fn hostile_manifests_end_quickly_in_located_errors() {
    let deep = format!("stages:\n  - name: probe/a\n    params: {{value: {}1{}}}\n", "[".repeat(100_000), "]".repeat(100_000));
    let long = format!("stages:\n  - name: probe/a\n  - name: probe/b\n    inputs: {{up: probe/{}}}\n", "x".repeat(100_000));
    let matrix = format!(
        "stages:\n  - name: \"probe/{{a}}{{b}}{{c}}{{d}}{{e}}{{f}}{{g}}\"\n    matrix: {{{}}}\n",
        ["a", "b", "c", "d", "e", "f", "g"].iter().map(|k| format!("{k}: [0,1,2,3,4,5,6,7,8,9]")).collect::<Vec<_>>().join(", ")
    );
    for (manifest, says) in [
        (deep.as_str(), "experiments.yaml:3: collections nested more than 64 deep"),
        ("stages:\n  - name: probe/a\n    params: {value: .nan}\n", "experiments.yaml:3: `stages.0.params.value` is not a finite number"),
        ("defaults:\n  probe: {sleep_ms: .inf}\nstages:\n  - name: probe/a\n", "experiments.yaml:2:"),
        (
            "stages:\n  - name: probe/a\nexpectations:\n  default:\n    - {cell: probe/a probe value, value: .NaN}\n",
            "is not a finite number",
        ),
        ("stages:\n  - name: probe/a\n---\nstages: []\n", "experiments.yaml:3: a second YAML document"),
        (matrix.as_str(), "expands to more than 10000 stages (a: 10 × b: 10"),
        (long.as_str(), "refers to unknown stage `probe/xxxx"),
        // A broken overlay of a profile other than the one selected.
        ("stages:\n  - name: probe/a\nprofiles:\n  smoke:\n    probe: {threads: 0}\n", "profile `smoke`: stage `probe/a`"),
    ] {
        let start = Instant::now();
        let msg = bad(manifest, &["status"]);
        assert!(msg.contains(says), "{}: {msg}", &manifest[..manifest.len().min(80)]);
        assert!(start.elapsed() < Duration::from_secs(5), "took {:?}", start.elapsed());
    }
    let p = Project::new("");
    std::fs::write(p.path().join("experiments.yaml"), b"seed: 1\nstages:\n  - name: probe/\xff\n").unwrap();
    let out = p.run(&["status"]);
    assert_eq!(code(&out), 2);
    assert!(text(&out).contains("experiments.yaml:3: not UTF-8 text"), "{}", text(&out));
    // Commands with unbounded arguments refuse them.
    let p = Project::new(CHAIN);
    let out = p.run(&["bench", "train", "--variant", "nope"]);
    assert_eq!(code(&out), 2, "{}", text(&out));
    assert!(text(&out).contains("unknown variant"), "{}", text(&out));
    let start = Instant::now();
    let out = p.run(&["run", &"y".repeat(100_000)]);
    assert_eq!(code(&out), 2);
    assert!(start.elapsed() < Duration::from_secs(5));
    let out = p.run(&["sample", "--model", "train/x", "--sim", "0", "--steps", "100000"]);
    assert_eq!(code(&out), 2, "{}", text(&out));
    assert!(text(&out).contains("--steps 100000: expected 1 to 10000"), "{}", text(&out));
}

#[test]
fn duplicate_keys_are_errors_with_their_line() {
    for (manifest, line) in [
        ("stages:\n  - name: probe/a\nprofiles:\n  smoke: {probe: {value: 2}}\n  smoke: {probe: {value: 3}}\n", "(lines 4 and 5)"),
        ("stages:\n  - name: probe/a\nprofiles:\n  smoke:\n    probe: {value: 2}\n    probe: {value: 3}\n", "(lines 5 and 6)"),
        ("defaults:\n  probe: {value: 1}\n  probe: {value: 2}\nstages:\n  - name: probe/a\n", "(lines 2 and 3)"),
    ] {
        let msg = bad(manifest, &["status"]);
        assert!(msg.contains("duplicate key `") && msg.contains(line), "{manifest}: {msg}");
    }
}

#[test]
fn bad_usage_exits_2() {
    let p = Project::new(CHAIN);
    assert_eq!(code(&p.run(&["run", "-j", "0"])), 2);
    assert_eq!(code(&p.run(&["frobnicate"])), 2);
    assert_eq!(code(&p.run(&["run", "--device", "tpu"])), 2);
    let missing = Project::new(CHAIN);
    std::fs::remove_file(missing.path().join("experiments.yaml")).unwrap();
    let out = missing.run(&["status"]);
    assert_eq!(code(&out), 2);
    assert!(text(&out).contains("experiments.yaml: cannot read the manifest"), "{}", text(&out));
}

/// Stages of the real manifest's smoke profile: every stage its end-to-end test counts.
const SMOKE_STAGES: u64 = 142;

/// Two expectations given to the smoke profile, which declares none, so that its record's folder
/// holds their verdicts: a bound every error meets, and an ordering one seed per row cannot
/// resolve (reported, not required).
const SMOKE_EXPECTATIONS: &str = "expectations:\n  smoke:\n    - {cell: report/table1 lstm3 single_15_pos_cm, min: 0}\n    \
     - {order: [report/table1 lstm3+ multi_25_pos_cm, report/table1 rnn multi_25_pos_cm], required: false}\n";

/// The real manifest at the `smoke` profile, end to end: every stage runs, the reports appear, and
/// a second run executes nothing, says so, and is quick.
#[test]
fn the_smoke_profile_of_the_real_manifest_runs_end_to_end_then_is_fresh() {
    let real = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/experiments.yaml")).unwrap();
    let manifest = real.replacen("expectations:\n", SMOKE_EXPECTATIONS, 1);
    assert_ne!(manifest, real, "the manifest has an `expectations:` block");
    let p = Project::new(&manifest);
    let first = p.run(&["run", "all", "--profile", "smoke"]);
    assert_eq!(code(&first), 0, "{}", text(&first));
    // The run judges the expectations on the tables it published, beside its record.
    let verdicts = std::fs::read_to_string(p.path().join("reports/expectations.md")).unwrap();
    assert!(verdicts.contains("| report/table1 lstm3 single_15_pos_cm | ≥ 0 | "), "{verdicts}");
    assert!(verdicts.contains("| order of lstm3+ multi_25_pos_cm < rnn multi_25_pos_cm | ascending | "), "{verdicts}");
    assert!(verdicts.contains("1 passed, 0 failed, 1 not required and not met"), "{verdicts}");
    for f in ["table1", "table2", "table3", "table4", "first_step"] {
        for ext in ["md", "csv", "json"] {
            assert!(p.path().join(format!("reports/{f}.{ext}")).is_file(), "reports/{f}.{ext}");
        }
    }
    // The studies publish under their own names beside the report's tables and figures.
    for f in ["lr_schedule", "figure5_rise", "ablation", "hybrid_beta", "hybrid_window"] {
        for ext in ["md", "csv", "json"] {
            assert!(p.path().join(format!("reports/{f}.{ext}")).is_file(), "reports/{f}.{ext}");
        }
    }
    assert!(p.path().join("reports/figure5_rise_curve.csv").is_file());
    for f in ["figure3", "figure4", "figure5", "lr_schedule", "figure5_rise", "ablation", "hybrid_beta", "hybrid_window"] {
        for ext in ["svg", "png"] {
            let path = p.path().join(format!("reports/{f}.{ext}"));
            assert!(std::fs::metadata(&path).map(|m| m.len() > 1000).unwrap_or(false), "{}", path.display());
        }
    }
    // Figure 3 shows a cube and a cylinder, as the paper's, each with every model.
    let figure3 = std::fs::read_to_string(p.path().join("reports/figure3.md")).unwrap();
    assert!(figure3.contains("cuboid/") && figure3.contains("cylinders/") && figure3.contains("physics-cube"), "{figure3}");
    let csv = std::fs::read_to_string(p.path().join("reports/table1.csv")).unwrap();
    assert!(csv.starts_with("row,column,replicate,ours,sd,n,paper"), "{csv}");
    assert!(csv.contains("lstm3,multi_25_pos_cm,mean,") && csv.contains(",4.497"), "{csv}");
    let index = std::fs::read_to_string(p.path().join("reports/README.md")).unwrap();
    assert!(index.contains("Profile `smoke`") && index.contains("figure5.png"), "{index}");
    assert!(index.contains("[expectations.md](expectations.md)"), "{index}");
    // The run's own wall time, beside the sum of stage times, is what a user waits for.
    assert!(index.contains("and found 0 already built, in ") && index.contains("of wall time"), "{index}");
    let sampled =
        p.run(&["sample", "--model", "train/cylinders-lstm3", "--sim", "0", "--steps", "5", "--samples", "2", "--profile", "smoke"]);
    assert_eq!(code(&sampled), 0, "{}", text(&sampled));
    let csv = String::from_utf8_lossy(&sampled.stdout);
    assert_eq!(csv.lines().count(), 1 + 5 * 6, "{csv}");
    assert!(csv.lines().nth(1).unwrap().starts_with("truth,0,0,"), "{csv}");
    assert_eq!(csv.lines().filter(|l| l.starts_with("sample,1,")).count(), 6, "{csv}");
    let scored = text(&p.run(&["score", "--model", "train/cylinders-lstm3", "--sim", "0", "--profile", "smoke"]));
    assert!(scored.contains("simulation 0:") && scored.contains("log-likelihood"), "{scored}");
    let scored = p.run(&["score", "--model", "train/cylinders-lstm3", "--sim", "0", "--profile", "smoke", "--json"]);
    let json: serde_json::Value = serde_json::from_slice(&scored.stdout).unwrap();
    assert_eq!(json["schema"], "pipeline-score/1");
    json_schema::assert_matches("pipeline-score-1", &json);
    assert!(json["log_likelihood"].as_f64().unwrap().is_finite() && json["transitions"].as_u64().unwrap() > 0, "{json}");
    let missing = p.run(&["sample", "--model", "train/cylinders-lstm3", "--sim", "999999", "--profile", "smoke"]);
    assert_eq!(code(&missing), 2, "{}", text(&missing));
    assert!(text(&missing).contains("has no simulation 999999"), "{}", text(&missing));
    // Damaged weights: `sample` and `score` verify the model's artifact first, as a run does.
    let weights = p.artifact_in("train/cylinders-lstm3", "smoke").join("weights.safetensors");
    let good = std::fs::read(&weights).unwrap();
    let mut damaged = good.clone();
    let n = damaged.len();
    damaged[n - 256..].fill(0xff);
    std::fs::write(&weights, &damaged).unwrap();
    for args in [
        &["score", "--model", "train/cylinders-lstm3", "--sim", "0", "--profile", "smoke"][..],
        &["sample", "--model", "train/cylinders-lstm3", "--sim", "0", "--steps", "5", "--profile", "smoke"],
    ] {
        let out = p.run(args);
        assert_eq!(code(&out), 1, "{}", text(&out));
        assert!(
            text(&out).contains(
                "the artifact of `train/cylinders-lstm3` is damaged: output `weights.safetensors` does not match its recorded digest"
            ),
            "{}",
            text(&out)
        );
    }
    std::fs::write(&weights, &good).unwrap();
    // A truncated point cloud: `status` calls its stage stale and says which output.
    let points = p.artifact_in("shapes/cylinders", "smoke").join("points.parquet");
    let good = std::fs::read(&points).unwrap();
    std::fs::write(&points, &good[..good.len() / 2]).unwrap();
    let status = p.run(&["status", "--profile", "smoke"]);
    assert_eq!(code(&status), 0, "{}", text(&status));
    assert!(
        text(&status)
            .contains("stale  shapes/cylinders: damaged: output `points.parquet` does not match its recorded digest; a run rebuilds it"),
        "{}",
        text(&status)
    );
    std::fs::write(&points, &good).unwrap();
    let second = p.run(&["run", "all", "--profile", "smoke"]);
    assert_eq!(code(&second), 0);
    assert!(text(&second).contains(&format!("nothing to run: all {SMOKE_STAGES} stage(s) are fresh")), "{}", text(&second));
    // Its index says which run built what it found, and what that run cost.
    let index = std::fs::read_to_string(p.path().join("reports/README.md")).unwrap();
    assert!(index.contains(&format!("This run built 0 stage(s) and found {SMOKE_STAGES} already built")), "{index}");
    assert!(
        index.contains(&format!("{SMOKE_STAGES} of the stage(s) it found were built by run 1 of this store"))
            && index.contains(&format!("with profile `smoke`: it built {SMOKE_STAGES} stage(s) and found 0 already built, in ")),
        "{index}"
    );

    // The run's provenance record: every stage identical to the store that made it.
    let checked = p.run(&["check", "--profile", "smoke", "--strict"]);
    assert_eq!(code(&checked), 0, "{}", text(&checked));
    assert!(text(&checked).contains(&format!("{SMOKE_STAGES} of {SMOKE_STAGES} stage(s) identical to the record")), "{}", text(&checked));
    // A run of one report keeps the others' record and index sections, marked as kept.
    let one = p.run(&["run", "report/table1", "--profile", "smoke"]);
    assert_eq!(code(&one), 0, "{}", text(&one));
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p.path().join("reports/provenance.json")).unwrap()).unwrap();
    let kept = |name: &str| record["stages"].as_array().unwrap().iter().find(|s| s["stage"] == name).map(|s| s.get("kept_from").is_some());
    assert_eq!((kept("report/table1"), kept("train/cylinders-lstm3")), (Some(false), Some(false)), "{record}");
    assert_eq!((kept("report/table3"), kept("train/combined-mlp+")), (Some(true), Some(true)), "{record}");
    let index = std::fs::read_to_string(p.path().join("reports/README.md")).unwrap();
    assert!(index.contains("# Model performance on Cylinders"), "{index}");
    assert!(
        index.contains("# Final-state error against baselines") && index.contains("`report/table3` was not rebuilt by this run"),
        "{index}"
    );
    assert!(!index.contains("`report/table1` was not rebuilt"), "{index}");
    let again = p.run(&["check", "--profile", "smoke", "--strict"]);
    assert!(text(&again).contains(&format!("{SMOKE_STAGES} of {SMOKE_STAGES} stage(s) identical to the record")), "{}", text(&again));
    // Identical bytes are not enough for --strict: the record must be one run of one committed
    // tree, so one that keeps stages from another run, or names a dirty commit, is refused.
    assert_eq!(code(&again), 1, "{}", text(&again));
    assert!(text(&again).contains("stage(s) from other runs"), "{}", text(&again));
    let record_path = p.path().join("reports/provenance.json");
    let original = std::fs::read_to_string(&record_path).unwrap();
    let mut record: serde_json::Value = serde_json::from_str(&original).unwrap();
    for s in record["stages"].as_array_mut().unwrap() {
        s.as_object_mut().unwrap().remove("kept_from");
    }
    std::fs::write(&record_path, serde_json::to_string_pretty(&record).unwrap()).unwrap();
    let whole = p.run(&["check", "--profile", "smoke", "--strict"]);
    assert_eq!(code(&whole), 0, "{}", text(&whole));
    // Without a store, the record is what this code and manifest compute; a changed parameter
    // makes the stage it reaches stale, and only that one (its readers are taken at the recorded
    // digests of their inputs).
    let store = p.path().join("artifacts");
    let hidden = p.path().join("artifacts-hidden");
    std::fs::rename(&store, &hidden).unwrap();
    let current = p.run(&["check", "--profile", "smoke", "--record-only"]);
    assert_eq!(code(&current), 0, "{}", text(&current));
    assert!(
        text(&current).contains(&format!("{SMOKE_STAGES} of {SMOKE_STAGES} recorded stage(s) have the fingerprint this code computes")),
        "{}",
        text(&current)
    );
    // The verdicts are the committed tables': a table edited by hand leaves them stale, and
    // --write-expectations judges it again.
    let table1 = p.path().join("reports/table1.json");
    let table1_bytes = std::fs::read(&table1).unwrap();
    let mut edited: serde_json::Value = serde_json::from_slice(&table1_bytes).unwrap();
    for c in edited["cells"].as_array_mut().unwrap() {
        if c["row"] == "lstm3" && c["column"] == "single_15_pos_cm" {
            c["ours"] = serde_json::json!(-1.0);
        }
    }
    std::fs::write(&table1, serde_json::to_string(&edited).unwrap()).unwrap();
    let stale_verdicts = p.run(&["check", "--profile", "smoke", "--record-only"]);
    assert_eq!(code(&stale_verdicts), 1, "{}", text(&stale_verdicts));
    assert!(
        text(&stale_verdicts).contains("expectations.md is missing or is not what the folder's tables give"),
        "{}",
        text(&stale_verdicts)
    );
    let rewritten = p.run(&["check", "--profile", "smoke", "--record-only", "--write-expectations"]);
    assert_eq!(code(&rewritten), 0, "{}", text(&rewritten));
    let verdicts = std::fs::read_to_string(p.path().join("reports/expectations.md")).unwrap();
    assert!(
        verdicts.contains("| report/table1 lstm3 single_15_pos_cm | ≥ 0 | -1.0000") && verdicts.contains(" | - | FAIL: outside |"),
        "{verdicts}"
    );
    std::fs::write(&table1, &table1_bytes).unwrap();
    let restored = p.run(&["check", "--profile", "smoke", "--record-only", "--write-expectations"]);
    assert_eq!(code(&restored), 0, "{}", text(&restored));
    let changed = manifest.replace("    shapes/cylinders: {count: 8}", "    shapes/cylinders: {count: 7}");
    assert_ne!(changed, manifest, "the smoke profile sets the cylinders' count");
    p.write(&changed);
    let stale = p.run(&["check", "--profile", "smoke", "--record-only"]);
    assert_eq!(code(&stale), 1, "{}", text(&stale));
    assert!(text(&stale).contains("other fingerprint  shapes/cylinders (recorded "), "{}", text(&stale));
    assert!(
        text(&stale).contains(&format!("{} of {SMOKE_STAGES} recorded stage(s)", SMOKE_STAGES - 1))
            && text(&stale).contains("1 stage(s) are stale"),
        "{}",
        text(&stale)
    );
    p.write(&manifest);
    std::fs::rename(&hidden, &store).unwrap();
    record["commit"] = serde_json::json!(format!("{}-dirty", record["commit"].as_str().unwrap()));
    std::fs::write(&record_path, serde_json::to_string_pretty(&record).unwrap()).unwrap();
    let dirty = p.run(&["check", "--profile", "smoke", "--strict"]);
    assert_eq!(code(&dirty), 1, "{}", text(&dirty));
    assert!(text(&dirty).contains("it was made from an uncommitted tree"), "{}", text(&dirty));
    let dirty_record = p.run(&["check", "--profile", "smoke", "--record-only"]);
    assert_eq!(code(&dirty_record), 1, "{}", text(&dirty_record));
    assert!(text(&dirty_record).contains("--record-only: ") && text(&dirty_record).contains("uncommitted tree"), "{}", text(&dirty_record));
    let lenient = p.run(&["check", "--profile", "smoke"]);
    assert_eq!(code(&lenient), 0, "{}", text(&lenient));
    assert!(text(&lenient).contains("warning: ") && text(&lenient).contains("uncommitted tree"), "{}", text(&lenient));
    std::fs::write(&record_path, &original).unwrap();
    // A record from a machine whose training gave other bytes under the same fingerprint.
    let record_path = p.path().join("reports/provenance.json");
    let mut record: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&record_path).unwrap()).unwrap();
    let stages = record["stages"].as_array_mut().unwrap();
    let at = stages.iter().position(|s| s["stage"] == "train/cylinders-gru").unwrap();
    stages[at]["content_digest"] = serde_json::json!("0".repeat(32));
    std::fs::write(&record_path, serde_json::to_string_pretty(&record).unwrap()).unwrap();
    let warned = p.run(&["check", "--profile", "smoke"]);
    assert_eq!(code(&warned), 0, "a difference is a warning by default: {}", text(&warned));
    let t = text(&warned);
    assert!(t.lines().any(|l| l.starts_with("same fingerprint, different bytes") && l.contains("train/cylinders-gru")), "{t}");
    assert!(t.contains("first stage whose bytes part from the record with the same fingerprint is `train/cylinders-gru`"), "{t}");
    assert!(t.contains(&format!("{} of {SMOKE_STAGES} stage(s) identical", SMOKE_STAGES - 1)), "{t}");
    assert_eq!(code(&p.run(&["check", "--profile", "smoke", "--strict"])), 1);
    // The same in JSON, with the record compared stage by stage.
    let out = p.run(&["check", "--profile", "smoke", "--json"]);
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    json_schema::assert_matches("pipeline-check-1", &j);
    assert_eq!(
        (j["provenance"]["identical"].as_u64(), j["provenance"]["total"].as_u64()),
        (Some(SMOKE_STAGES - 1), Some(SMOKE_STAGES)),
        "{j}"
    );
}

/// `seeds: N` trains N replicates, each its own artifact; raising N trains only the new ones, and
/// the tables show each cell's mean and spread.
#[test]
fn replicates_are_their_own_artifacts_and_tables_aggregate_them() {
    let manifest = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/experiments.yaml")).unwrap();
    let two = manifest.replace("    train: {seeds: 1, points: 32,", "    train: {seeds: 2, points: 32,");
    assert_ne!(two, manifest, "the smoke profile sets `seeds`");
    let p = Project::new(&two);
    let first = p.run(&["run", "report/table1", "--profile", "smoke"]);
    assert_eq!(code(&first), 0, "{}", text(&first));
    let (a, b) = (p.artifact_in("train/cylinders-lstm3", "smoke"), p.artifact_in("train/cylinders-lstm3@1", "smoke"));
    assert_ne!(a, b);
    let weights = |d: &Path| std::fs::read(d.join("weights.safetensors")).unwrap();
    assert!(weights(&a) != weights(&b), "replicates must train from different seeds");
    let table: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(p.path().join("reports/table1.json")).unwrap()).unwrap();
    let cell = table["cells"].as_array().unwrap().iter().find(|c| c["row"] == "gru" && c["column"] == "multi_25_pos_cm").unwrap().clone();
    let reps: Vec<f64> = cell["replicates"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    assert_eq!(reps.len(), 2, "{cell}");
    assert!((cell["ours"].as_f64().unwrap() - (reps[0] + reps[1]) / 2.0).abs() < 1e-9, "{cell}");
    assert!(cell["sd"].as_f64().unwrap() > 0.0, "{cell}");
    let md = std::fs::read_to_string(p.path().join("reports/table1.md")).unwrap();
    assert!(md.contains("| gru (n = 2) |") && md.contains(" ± "), "{md}");

    // Three seeds: only the third replicate of each of Table 1's six learned models (and its
    // evaluation) would run, then the table.
    p.write(&manifest.replace("    train: {seeds: 1, points: 32,", "    train: {seeds: 3, points: 32,"));
    let dry = text(&p.run(&["run", "report/table1", "--profile", "smoke", "--dry-run"]));
    let would: Vec<&str> = dry.lines().filter(|l| l.starts_with("would run")).collect();
    assert_eq!(would.len(), 6 + 6 + 1, "{dry}");
    assert!(would.iter().filter(|l| l.contains("train/")).all(|l| l.contains("@2")), "{dry}");
}

/// A sweep runs the cartesian product of the swept values, each combination its own artifacts,
/// and tabulates the chosen cell once per combination; the manifest's own artifacts and
/// `reports/` are left alone.
#[test]
fn a_sweep_runs_every_combination_and_tabulates_the_chosen_cell() {
    let p = Project::new(CHAIN);
    let out = p.run(&["sweep", "probe/c", "--sweep", "probe/a.value=1,5", "--sweep", "probe/c.value=4,5", "--cell", "probe/c probe value"]);
    assert_eq!(code(&out), 0, "{}", text(&out));
    let t = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(t.contains("sweep 4 of 4: probe/a.value=5 probe/c.value=5"), "{t}");
    let table: Vec<&str> = t.lines().filter(|l| l.starts_with("| ") && !l.starts_with("| probe/a.value")).collect();
    assert_eq!(table, vec!["| 1 | 4 | 4.0000 |", "| 1 | 5 | 5.0000 |", "| 5 | 4 | 4.0000 |", "| 5 | 5 | 5.0000 |"], "{t}");
    assert!(!p.path().join("reports").exists(), "a sweep writes no reports/");
    // Rerun: every combination is already built, so nothing runs again.
    let again = p.run(&[
        "sweep",
        "probe/c",
        "--sweep",
        "probe/a.value=1,5",
        "--sweep",
        "probe/c.value=4,5",
        "--cell",
        "probe/c probe value",
        "--json",
    ]);
    assert_eq!(code(&again), 0, "{}", text(&again));
    let json: serde_json::Value = serde_json::from_slice(&again.stdout).unwrap();
    assert_eq!(json["rows"].as_array().unwrap().len(), 4);
    assert_eq!(json["rows"][3]["values"][0]["mean"], 5.0);
    // The manifest's own probe/c (value 3) is not among them: it is still to build, while a
    // combination that restates the manifest's values is the manifest's artifact.
    let status = text(&p.run(&["status"]));
    assert!(status.lines().any(|l| l.starts_with("stale") && l.contains("probe/c")), "{status}");
    // A key the manifest does not know is a usage error before anything runs.
    let bad = p.run(&["sweep", "--sweep", "probe.valu=1,2", "--cell", "probe/c probe value"]);
    assert_eq!(code(&bad), 2, "{}", text(&bad));
    assert!(text(&bad).contains("unknown parameter `valu` (did you mean `value`?)"), "{}", text(&bad));
}

#[test]
fn every_json_output_matches_its_published_schema() {
    let manifest = format!("{CHAIN}expectations:\n  default:\n    - {{cell: probe/c probe value, value: 3, abs: 0.5}}\n");
    let p = Project::new(&manifest);
    let json = |args: &[&str]| -> serde_json::Value {
        let out = p.run(args);
        serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{args:?} prints JSON alone ({e}): {}", text(&out)))
    };
    json_schema::assert_matches("pipeline-status-1", &json(&["status", "--json"]));
    json_schema::assert_matches("pipeline-dry-run-1", &json(&["run", "--dry-run", "--json"]));
    assert_eq!(code(&p.run(&["run", "all"])), 0);
    assert_eq!(code(&p.run(&["run", "all", "--set", "probe/c.value=30"])), 0);
    let status = json(&["status", "--json"]);
    json_schema::assert_matches("pipeline-status-1", &status);
    assert!(status["stages"].as_array().unwrap().iter().all(|s| s["state"] == "stale" || s["state"] == "fresh"));
    // (With a provenance record to compare against, in the smoke profile's test.)
    let check = json(&["check", "--json"]);
    json_schema::assert_matches("pipeline-check-1", &check);
    assert_eq!(check["expectations"]["passed"], 1, "the manifest's probe/c, not the overridden one: {check}");
    json_schema::assert_matches("pipeline-history", &json(&["history", "--json"]));
    let diff = json(&["diff", "1", "2", "--json"]);
    json_schema::assert_matches("pipeline-diff-1", &diff);
    assert_eq!(diff["cells"].as_array().map(Vec::len), Some(1), "{diff}");
    let sweep = json(&["sweep", "probe/c", "--sweep", "probe/b.value=2,4", "--cell", "probe/c probe value", "--json"]);
    json_schema::assert_matches("pipeline-sweep-1", &sweep);

    // The checker is not vacuous: a missing key, a wrong type and a stray key are each caught.
    let schema = json_schema::load("pipeline-status-1");
    let mut broken = status.clone();
    broken.as_object_mut().unwrap().remove("stages");
    assert!(json_schema::check(&schema, &broken, "").unwrap_err().contains("missing `stages`"));
    let mut broken = status.clone();
    broken["stages"][0]["waits_on"] = serde_json::json!("probe/a");
    assert!(json_schema::check(&schema, &broken, "").unwrap_err().contains(".stages[0].waits_on"));
    let mut broken = status;
    broken["stages"][1]["state"] = serde_json::json!("done");
    assert!(json_schema::check(&schema, &broken, "").is_err());
    broken["stages"][1]["state"] = serde_json::json!("fresh");
    broken["extra"] = serde_json::json!(1);
    assert!(json_schema::check(&schema, &broken, "").unwrap_err().contains("unexpected key `extra`"));
}

/// Writes a closed triangle mesh as an OBJ file.
fn write_obj(path: &Path, vertices: &[[f64; 3]], triangles: &[[usize; 3]]) {
    let mut s = String::new();
    for v in vertices {
        s += &format!("v {} {} {}\n", v[0], v[1], v[2]);
    }
    for t in triangles {
        s += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    std::fs::write(path, s).unwrap();
}

/// Meshes in poses that cannot stand — a cone on its tip, a box on one corner, an L-shape on its
/// short foot — are imported in the poses they come to rest in, and the simulator takes them all;
/// kept in the file's pose (`rest_poses: 0`) the simulator refuses each of them by name.
#[test]
fn imported_meshes_come_to_rest_before_they_are_simulated() {
    let p = Project::new(
        "\
seed: 1
stages:
  - name: shapes/odd
    params: {family: mesh_dir, mesh_dir: meshes, points_per_object: 64, test_fraction: 0.5, val_fraction: 0.0}
  - name: simulate/odd
    inputs: {shapes: shapes/odd}
    params: {simulations: 24, plot_trajectories: 0}
",
    );
    let meshes = p.path().join("meshes");
    std::fs::create_dir_all(&meshes).unwrap();
    // A 24-sided cone standing on its apex: apex, base centre, rim; outward windings.
    let n = 24;
    let mut v = vec![[0.0, 0.0, 0.0], [0.0, 0.4, 0.0]];
    v.extend((0..n).map(|k| {
        let phi = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
        [0.15 * phi.cos(), 0.4, 0.15 * phi.sin()]
    }));
    let rim = |k: usize| 2 + k % n;
    let mut t: Vec<[usize; 3]> = (0..n).map(|k| [0, rim(k + 1), rim(k)]).collect();
    t.extend((0..n).map(|k| [1, rim(k), rim(k + 1)]));
    write_obj(&meshes.join("cone.obj"), &v, &t);
    // A box balanced on one corner: the unit cube turned so its diagonal is nearly vertical.
    let (c, s) = (0.8f64, 0.6f64);
    let corners: Vec<[f64; 3]> = (0..8)
        .map(|k| {
            let p = [(k & 1) as f64, (k >> 1 & 1) as f64, (k >> 2 & 1) as f64];
            // A turn about z, then about x: the lowest corner is the origin.
            let q = [c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]];
            [q[0], c * q[1] - s * q[2], s * q[1] + c * q[2]]
        })
        .collect();
    let quads = [[1, 3, 7, 5], [0, 4, 6, 2], [2, 6, 7, 3], [0, 1, 5, 4], [4, 5, 7, 6], [0, 2, 3, 1]];
    let t: Vec<[usize; 3]> = quads.iter().flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect();
    write_obj(&meshes.join("corner.obj"), &corners, &t);
    // An L-shaped prism standing on its short foot, its arm reaching past the foot's edge.
    let outline = [[0.0, 0.0], [0.1, 0.0], [0.1, 0.3], [0.4, 0.3], [0.4, 0.4], [0.1, 0.4], [0.0, 0.4]];
    let v: Vec<[f64; 3]> = [0.0, 0.1].iter().flat_map(|&z| outline.iter().map(move |p| [p[0], p[1], z])).collect();
    let m = outline.len();
    let mut t: Vec<[usize; 3]> = Vec::new();
    for cap in [[0, 1, 2], [0, 2, 5], [0, 5, 6], [2, 3, 4], [2, 4, 5]] {
        t.push([m + cap[0], m + cap[1], m + cap[2]]);
        t.push([cap[0], cap[2], cap[1]]);
    }
    for a in 0..m {
        let b = (a + 1) % m;
        t.push([a, b, m + b]);
        t.push([a, m + b, m + a]);
    }
    write_obj(&meshes.join("ell.obj"), &v, &t);

    let refused = p.run(&["run", "simulate/odd", "--set", "shapes.rest_poses=0"]);
    assert_eq!(code(&refused), 1, "{}", text(&refused));
    let why = text(&refused);
    for id in ["meshes/cone", "meshes/corner", "meshes/ell"] {
        assert!(why.contains(&format!("`{id}`")), "{id} cannot stand in the file's pose: {why}");
    }
    assert!(why.contains("not above its footprint") || why.contains("no flat bottom"), "{why}");

    let out = p.run(&["run", "simulate/odd"]);
    assert_eq!(code(&out), 0, "{}", text(&out));
    let log = std::fs::read_to_string(p.artifact("shapes/odd").join("stage.log")).unwrap();
    for id in ["meshes/cone", "meshes/corner", "meshes/ell"] {
        assert!(log.contains(&format!("{id}: rests after tipping over")), "{id} should have tipped: {log}");
    }
    // Lowered in 8 orientations, the box rests on more than one of its faces; each pose is an
    // object of its own, and the simulations name the pose they start from.
    assert!(log.contains("meshes/corner@2"), "{log}");
    let objects = stage_api::Table::read_parquet(&p.artifact("shapes/odd").join("objects.parquet")).unwrap();
    let ids = objects.get_str("object_id").unwrap();
    assert!(ids.len() > 3, "{ids:?}");
    // A mesh's poses share its split: none is trained on while another is tested.
    let splits = objects.get_str("split").unwrap();
    for (id, split) in ids.iter().zip(splits) {
        let mesh = id.split('@').next().unwrap();
        let first = ids.iter().position(|i| i == mesh).unwrap();
        assert_eq!(split, &splits[first], "{id}");
    }
    let sims = stage_api::Table::read_parquet(&p.artifact("simulate/odd").join("simulations.parquet")).unwrap();
    let simulated = sims.get_str("object_id").unwrap();
    assert!(simulated.iter().all(|id| ids.contains(id)) && simulated.iter().any(|id| id.contains('@')), "{simulated:?}");
}

/// A folder of meshes like a user's own: two public models (the Stanford bunny, y-up and open
/// underneath; a torus, z-up, open along its seams), a cone on its tip and an open cup (z-up),
/// ten random blobs (closed, not convex, half of them y-up) and a file that is no mesh, imported
/// with `z_up: true` and `on_bad_mesh: skip`. Every resting pose the shapes stage emits is then
/// simulated; kept in the files' poses, the objects that cannot stand are skipped by name, or
/// fail the stage with `on_unstable: fail`.
#[test]
fn every_resting_pose_of_a_folder_of_public_and_random_meshes_is_simulated() {
    let p = Project::new(
        "\
seed: 3
stages:
  - name: shapes/mine
    params: {family: mesh_dir, mesh_dir: meshes, z_up: true, on_bad_mesh: skip, points_per_object: 64, voxel_size: 0.04}
  - name: simulate/mine
    inputs: {shapes: shapes/mine}
    params: {simulations: 400, plot_trajectories: 0}
",
    );
    let meshes = p.path().join("meshes");
    std::fs::create_dir_all(&meshes).unwrap();
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/meshes");
    for name in ["bunny.obj", "torus.obj"] {
        std::fs::copy(fixtures.join(name), meshes.join(name)).unwrap();
    }
    let tau = 2.0 * std::f64::consts::PI;
    // A 16-sided cone on its apex, z-up: apex, base centre, rim.
    let n = 16;
    let mut v = vec![[0.0, 0.0, 0.0], [0.0, 0.0, 0.5]];
    v.extend((0..n).map(|k| [0.2 * (tau * k as f64 / n as f64).cos(), 0.2 * (tau * k as f64 / n as f64).sin(), 0.5]));
    let rim = |k: usize| 2 + k % n;
    let mut t: Vec<[usize; 3]> = (0..n).map(|k| [0, rim(k + 1), rim(k)]).collect();
    t.extend((0..n).map(|k| [1, rim(k), rim(k + 1)]));
    write_obj(&meshes.join("cone.obj"), &v, &t);
    // An open cup, z-up: a bottom disc and a wall, no lid.
    let mut v = vec![[0.0, 0.0, 0.0]];
    for z in [0.0, 0.3] {
        v.extend((0..n).map(|k| [0.15 * (tau * k as f64 / n as f64).cos(), 0.15 * (tau * k as f64 / n as f64).sin(), z]));
    }
    let (lo, hi) = (|k: usize| 1 + k % n, |k: usize| 1 + n + k % n);
    let mut t: Vec<[usize; 3]> = (0..n).map(|k| [0, lo(k + 1), lo(k)]).collect();
    t.extend((0..n).flat_map(|k| [[lo(k), lo(k + 1), hi(k + 1)], [lo(k), hi(k + 1), hi(k)]]));
    write_obj(&meshes.join("cup.obj"), &v, &t);
    // Random blobs: latitude-longitude spheres whose vertices lie at random radii (closed, star
    // shaped, not convex) and stretched at random; odd ones are tall along y (y-up files).
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut uniform = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let (rings, segs) = (6, 10);
    for b in 0..10 {
        let axes = [0.2 + 0.3 * uniform(), 0.2 + 0.3 * uniform(), 0.2 + 0.3 * uniform()];
        let tall = if b % 2 == 1 { [1.0, 2.0, 1.0] } else { [1.0, 1.0, 2.0] };
        let mut radius = || 0.6 + 0.4 * uniform();
        let mut v = vec![[0.0, 0.0, axes[2] * tall[2] * radius()], [0.0, 0.0, -axes[2] * tall[2] * radius()]];
        for i in 1..rings {
            let theta = std::f64::consts::PI * i as f64 / rings as f64;
            for j in 0..segs {
                let (phi, r) = (tau * j as f64 / segs as f64, radius());
                let d = [theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos()];
                v.push(std::array::from_fn(|k| axes[k] * tall[k] * r * d[k]));
            }
        }
        let at = |i: usize, j: usize| 2 + (i - 1) * segs + j % segs;
        let mut t = Vec::new();
        for j in 0..segs {
            t.push([0, at(1, j), at(1, j + 1)]);
            t.push([1, at(rings - 1, j + 1), at(rings - 1, j)]);
        }
        for i in 1..rings - 1 {
            for j in 0..segs {
                t.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
                t.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            }
        }
        write_obj(&meshes.join(format!("random_{b:03}.obj")), &v, &t);
    }
    std::fs::write(meshes.join("broken.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 7\n").unwrap();

    let out = p.run(&["run", "simulate/mine"]);
    assert_eq!(code(&out), 0, "{}", text(&out));
    let log = std::fs::read_to_string(p.artifact("shapes/mine").join("stage.log")).unwrap();
    assert!(log.contains("broken.obj") && log.contains("skipped 1 of 15 mesh files"), "{log}");
    let objects = stage_api::Table::read_parquet(&p.artifact("shapes/mine").join("objects.parquet")).unwrap();
    let ids = objects.get_str("object_id").unwrap();
    // Fourteen meshes, most of them in several poses.
    let meshes_in =
        |ids: &[String]| ids.iter().map(|id| id.split('@').next().unwrap().to_string()).collect::<std::collections::BTreeSet<_>>();
    assert_eq!(meshes_in(ids).len(), 14, "{ids:?}");
    assert!(ids.len() > 30, "{} poses: {ids:?}", ids.len());
    let dataset = p.artifact("simulate/mine");
    let sims = stage_api::Table::read_parquet(&dataset.join("simulations.parquet")).unwrap();
    let simulated: std::collections::BTreeSet<&String> = sims.get_str("object_id").unwrap().iter().collect();
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dataset.join("summary.json")).unwrap()).unwrap();
    assert!(summary.get("skipped_unstable").is_none(), "no pose the shapes stage emits is refused: {summary}");
    let sim_log = std::fs::read_to_string(dataset.join("stage.log")).unwrap();
    assert!(!sim_log.contains("cannot stand"), "{sim_log}");
    let missing: Vec<&String> = ids.iter().filter(|id| !simulated.contains(id)).collect();
    assert!(missing.is_empty(), "poses never simulated: {missing:?}");

    // In the files' own poses some objects cannot stand (the cone on its tip): skipped by name by
    // default, in the log and the summary, while the others are simulated ...
    let kept = p.run(&["run", "simulate/mine", "--set", "shapes.rest_poses=0"]);
    assert_eq!(code(&kept), 0, "{}", text(&kept));
    // The overridden dataset is its own artifact.
    let path = p.run(&["path", "simulate/mine", "--set", "shapes.rest_poses=0"]);
    assert!(path.status.success(), "{}", text(&path));
    let as_written = PathBuf::from(String::from_utf8(path.stdout).unwrap().trim());
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(as_written.join("summary.json")).unwrap()).unwrap();
    let skipped = summary["skipped_unstable"].as_object().unwrap_or_else(|| panic!("{summary}"));
    assert!(skipped.contains_key("meshes/cone") && !skipped.contains_key("meshes/torus"), "{skipped:?}");
    let sim_log = std::fs::read_to_string(as_written.join("stage.log")).unwrap();
    assert!(sim_log.contains("cannot stand upright") && sim_log.contains("meshes/cone: "), "{sim_log}");
    let sims = stage_api::Table::read_parquet(&as_written.join("simulations.parquet")).unwrap();
    assert!(sims.get_str("object_id").unwrap().iter().all(|id| !skipped.contains_key(id.as_str())));
    // ... and with `on_unstable: fail` they fail the stage, named.
    let failed = p.run(&["run", "simulate/mine", "--set", "shapes.rest_poses=0", "--set", "simulate.on_unstable=fail"]);
    assert_eq!(code(&failed), 1, "{}", text(&failed));
    assert!(text(&failed).contains("`meshes/cone`"), "{}", text(&failed));
}

/// Runs the command, killing it if it has not ended within `secs`: a hang fails the test
/// instead of blocking it.
fn run_within(p: &Project, args: &[&str], secs: u64) -> Output {
    let mut child = p.cmd(args).stdout(std::process::Stdio::piped()).stderr(std::process::Stdio::piped()).spawn().unwrap();
    // Read while it runs, so that a full pipe cannot stall it.
    let drain = |mut r: Box<dyn std::io::Read + Send>| {
        std::thread::spawn(move || {
            let mut buf = Vec::new();
            r.read_to_end(&mut buf).ok();
            buf
        })
    };
    let (out, err) = (drain(Box::new(child.stdout.take().unwrap())), drain(Box::new(child.stderr.take().unwrap())));
    let deadline = Instant::now() + Duration::from_secs(secs);
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if Instant::now() > deadline {
            child.kill().unwrap();
            child.wait().unwrap();
            let said = String::from_utf8_lossy(&err.join().unwrap()).to_string();
            panic!("`{}` did not end within {secs} s: {said}", args.join(" ").chars().take(200).collect::<String>());
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Output { status, stdout: out.join().unwrap(), stderr: err.join().unwrap() }
}

fn mkfifo(path: &Path) {
    let c = std::ffi::CString::new(path.as_os_str().as_encoded_bytes()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0, "mkfifo {}", path.display());
}

/// A FIFO or a device where the program expects a file — the journal, an artifact's output or
/// record, an index entry, the lock, the manifest, a report table — is an error naming it, never
/// a read that blocks or fills the memory.
#[test]
fn special_files_where_files_belong_are_errors_not_hangs() {
    let p = Project::new(CHAIN);
    assert_eq!(code(&p.run(&["run"])), 0);
    let store = p.path().join("artifacts");
    // The journal: the run finishes and warns; history and diff name the file.
    std::fs::remove_file(store.join("journal.jsonl")).unwrap();
    mkfifo(&store.join("journal.jsonl"));
    let out = run_within(&p, &["run", "all"], 20);
    assert_eq!(code(&out), 0, "{}", text(&out));
    assert!(text(&out).contains("warning: cannot append to") && text(&out).contains("is a FIFO, not a regular file"), "{}", text(&out));
    for args in [&["history"][..], &["diff", "1", "2"]] {
        let out = run_within(&p, args, 20);
        assert_eq!(code(&out), 1, "{}", text(&out));
        assert!(text(&out).contains("cannot read the run journal") && text(&out).contains("journal.jsonl is a FIFO"), "{}", text(&out));
    }
    std::fs::remove_file(store.join("journal.jsonl")).unwrap();
    // An output of an artifact: damaged for verify, status and path; rebuilt by run.
    let b = p.artifact("probe/b");
    std::fs::remove_file(b.join("value.txt")).unwrap();
    mkfifo(&b.join("value.txt"));
    let out = run_within(&p, &["verify"], 20);
    assert_eq!(code(&out), 1, "{}", text(&out));
    assert!(text(&out).contains("output `value.txt` cannot be read") && text(&out).contains("is a FIFO"), "{}", text(&out));
    let out = run_within(&p, &["status"], 20);
    assert!(text(&out).contains("stale  probe/b: damaged: output `value.txt` cannot be read"), "{}", text(&out));
    assert_eq!(code(&run_within(&p, &["path", "probe/b"], 20)), 1);
    let out = run_within(&p, &["run", "all"], 20);
    assert_eq!(code(&out), 0, "{}", text(&out));
    assert!(text(&out).contains("run      probe/b: output `value.txt` cannot be read"), "{}", text(&out));
    assert!(std::fs::symlink_metadata(b.join("value.txt")).unwrap().is_file());
    // An artifact's completion record and an index entry: not read, so the stage is rebuilt.
    let c = p.artifact("probe/c");
    std::fs::remove_file(c.join("manifest.json")).unwrap();
    mkfifo(&c.join("manifest.json"));
    let index = store.join("index/default/probe__side.json");
    std::fs::remove_file(&index).unwrap();
    mkfifo(&index);
    let out = run_within(&p, &["verify"], 20);
    assert!(
        text(&out).contains("its completion record cannot be read") && text(&out).contains("manifest.json is a FIFO"),
        "{}",
        text(&out)
    );
    let out = run_within(&p, &["run", "all"], 20);
    assert_eq!(code(&out), 0, "{}", text(&out));
    assert!(text(&out).contains("run      probe/c"), "{}", text(&out));
    std::fs::remove_file(&index).unwrap();
    // The lock file.
    std::fs::remove_file(store.join(".lock")).unwrap();
    mkfifo(&store.join(".lock"));
    let out = run_within(&p, &["run", "all"], 20);
    assert_eq!(code(&out), 1, "{}", text(&out));
    assert!(text(&out).contains(".lock: not a regular file"), "{}", text(&out));
    std::fs::remove_file(store.join(".lock")).unwrap();
    // A report table in a folder given to diff: left out with a warning.
    let reports = p.path().join("tables");
    std::fs::create_dir_all(&reports).unwrap();
    mkfifo(&reports.join("t.json"));
    let out = run_within(&p, &["diff", "tables", "tables"], 20);
    assert_eq!(code(&out), 0, "{}", text(&out));
    assert!(text(&out).contains("warning: left out") && text(&out).contains("t.json is a FIFO"), "{}", text(&out));
    // The manifest: a FIFO, or a link to an endless device.
    let manifest = p.path().join("fifo.yaml");
    mkfifo(&manifest);
    let out = run_within(&p, &["--manifest", "fifo.yaml", "status"], 20);
    assert_eq!(code(&out), 2, "{}", text(&out));
    assert!(text(&out).contains("fifo.yaml: cannot read the manifest: fifo.yaml is a FIFO, not a regular file"), "{}", text(&out));
    for dev in ["/dev/zero", "/dev/urandom"] {
        let link = p.path().join("dev.yaml");
        std::fs::remove_file(&link).ok();
        std::os::unix::fs::symlink(dev, &link).unwrap();
        let out = run_within(&p, &["--manifest", "dev.yaml", "status"], 20);
        assert_eq!(code(&out), 2, "{}", text(&out));
        assert!(text(&out).contains("dev.yaml is a character device, not a regular file"), "{}", text(&out));
    }
}

/// `status` verifies what it calls fresh: a damaged output makes its stage stale, with the
/// reason; what reads it stays fresh (a rebuild gives the same bytes back), and `path` refuses it.
#[test]
fn status_calls_a_damaged_artifact_stale_with_the_reason() {
    let p = Project::new(CHAIN);
    assert_eq!(code(&p.run(&["run"])), 0);
    let a = p.artifact("probe/a");
    let f = std::fs::OpenOptions::new().write(true).open(a.join("value.txt")).unwrap();
    f.set_len(1).unwrap();
    let out = p.run(&["status"]);
    assert_eq!(code(&out), 0, "{}", text(&out));
    let t = text(&out);
    assert!(t.contains("stale  probe/a: damaged: output `value.txt` does not match its recorded digest; a run rebuilds it"), "{t}");
    assert!(t.contains("fresh  probe/b") && t.contains("1 stale"), "{t}");
    let json: serde_json::Value = serde_json::from_slice(&p.run(&["status", "--json"]).stdout).unwrap();
    json_schema::assert_matches("pipeline-status-1", &json);
    assert_eq!(json["stages"][0]["state"], "stale", "{json}");
    let out = p.run(&["path", "probe/a"]);
    assert_eq!(code(&out), 1);
    assert!(
        text(&out).contains("the artifact of `probe/a` is damaged: output `value.txt` does not match its recorded digest"),
        "{}",
        text(&out)
    );
    let dry = text(&p.run(&["run", "--dry-run"]));
    assert!(dry.contains("would run") && dry.contains("probe/a: damaged"), "{dry}");
    assert_eq!(code(&p.run(&["run"])), 0);
    assert!(text(&p.run(&["status"])).contains("0 stale"));
}

/// A link inside an artifact, even to an identical file outside the store, is not its output.
#[test]
fn verify_does_not_follow_a_link_inside_an_artifact() {
    let p = Project::new(CHAIN);
    assert_eq!(code(&p.run(&["run"])), 0);
    let b = p.artifact("probe/b");
    let outside = p.path().join("copy.txt");
    std::fs::copy(b.join("value.txt"), &outside).unwrap();
    std::fs::remove_file(b.join("value.txt")).unwrap();
    std::os::unix::fs::symlink(&outside, b.join("value.txt")).unwrap();
    let out = p.run(&["verify"]);
    assert_eq!(code(&out), 1, "{}", text(&out));
    assert!(text(&out).contains("output `value.txt` cannot be read") && text(&out).contains("is a symbolic link"), "{}", text(&out));
    assert!(text(&p.run(&["status"])).contains("stale  probe/b: damaged"));
}

/// One bad line of the journal hides only itself: it is warned about by its line, and later
/// runs are still numbered, recorded and listed.
#[test]
fn a_damaged_journal_line_is_skipped_with_a_warning() {
    let p = Project::new(CHAIN);
    assert_eq!(code(&p.run(&["run"])), 0);
    assert_eq!(code(&p.run(&["run", "--set", "probe/b.value=7"])), 0);
    let path = p.path().join("artifacts/journal.jsonl");
    let mut bytes = std::fs::read(&path).unwrap();
    let second = bytes.iter().position(|&b| b == b'\n').unwrap() + 1;
    bytes.splice(second..second, [0xff, 0xfe]);
    std::fs::write(&path, bytes).unwrap();
    assert_eq!(code(&p.run(&["run"])), 0);
    let out = p.run(&["history"]);
    assert_eq!(code(&out), 0, "{}", text(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let runs: Vec<&str> = stdout.lines().skip(1).map(|l| l.split_whitespace().next().unwrap()).collect();
    assert_eq!(runs, vec!["1", "3"], "{stdout}");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("journal.jsonl:2: skipped a line that is not a run entry (not UTF-8 at byte 1)"), "{stderr}");
    assert_eq!(code(&p.run(&["diff", "1", "3"])), 0);
}

/// A sweep is counted before anything is planned, against the limit of a matrix.
#[test]
fn a_sweep_past_ten_thousand_combinations_is_refused_at_once() {
    let p = Project::new(CHAIN);
    let values: Vec<String> = (0..1000).map(|i| i.to_string()).collect();
    let (a, b) = (format!("probe/a.value={}", values.join(",")), format!("probe/b.value={}", values.join(",")));
    let start = Instant::now();
    let out = run_within(&p, &["sweep", "--sweep", &a, "--sweep", &b, "--cell", "probe/c probe value"], 20);
    assert_eq!(code(&out), 2, "{}", text(&out));
    assert!(
        text(&out).contains("the sweep has more than 10000 combinations (probe/a.value: 1000 × probe/b.value: 1000)"),
        "{}",
        text(&out)
    );
    assert!(start.elapsed() < Duration::from_secs(2), "took {:?}", start.elapsed());
    assert!(!p.path().join("artifacts").exists());
}

/// Every list a stage needs is checked at validation, as are values of `defaults` that every
/// stage replaces, and a YAML error without a position in the parser still gets its line.
#[test]
fn empty_required_lists_shadowed_defaults_and_alias_bombs_are_refused_with_their_line() {
    let combine = "seed: 1\nstages:\n  - name: combine/all\n";
    assert_eq!(bad(combine, &["status"]), "error: experiments.yaml:3: stage `combine/all`: input `datasets` names no stage (the datasets to concatenate, in order; a `combine` stage needs at least one)");
    let combine = "seed: 1\nstages:\n  - name: combine/all\n    inputs: {datasets: []}\n";
    assert!(bad(combine, &["status"]).starts_with("error: experiments.yaml:4: stage `combine/all`: input `datasets` names no stage"));
    let report = "seed: 1\nstages:\n  - name: report/t\n    params: {table: table1, rows: [a]}\n";
    assert!(bad(report, &["status"]).contains("experiments.yaml:3: stage `report/t`: input `evaluations` names no stage"));
    let probe = "defaults:\n  probe: {threads: 0}\nstages:\n  - name: probe/a\n    params: {threads: 1}\n";
    let msg = bad(probe, &["status"]);
    assert!(msg.starts_with("error: experiments.yaml:2: `defaults.probe`: parameter `threads`"), "{msg}");
    assert!(msg.contains("checked although stages replace it"), "{msg}");
    let seeds = "\
defaults:
  train:
    seeds: lots
stages:
  - name: shapes/s
  - name: simulate/d
    inputs: {shapes: shapes/s}
  - name: train/t
    inputs: {data: simulate/d}
    params: {seeds: 1}
";
    let msg = bad(seeds, &["status"]);
    assert!(
        msg.starts_with("error: experiments.yaml:3: `defaults.train`: `seeds` must be a whole number from 1 to 100, got \"lots\""),
        "{msg}"
    );
    let profile = "stages:\n  - name: probe/a\nprofiles:\n  smoke:\n    probe: {threads: 0}\n    probe/a: {threads: 2}\n";
    let msg = bad(profile, &["status"]);
    assert!(msg.starts_with("error: experiments.yaml:5: profile `smoke`: `probe`: parameter `threads`"), "{msg}");
    // Aliases that expand past the parser's limit, which gives no position: the first line
    // that uses one.
    let mut bomb = String::from("stages:\n  - name: probe/a\n    params:\n      a: &a [x, x, x, x, x, x, x, x, x, x]\n");
    for k in 0..8u8 {
        let (name, prev) = ((b'b' + k) as char, (b'a' + k) as char);
        bomb.push_str(&format!("      {name}: &{name} [{}]\n", vec![format!("*{prev}"); 9].join(", ")));
    }
    let msg = bad(&bomb, &["status"]);
    assert!(msg.starts_with("error: experiments.yaml:5: YAML syntax error: repetition limit exceeded"), "{msg}");
}

/// The small ones: a NaN given with `--set`, an unknown benchmark variant, a run with nothing to
/// do on a store it cannot write.
#[test]
fn non_finite_overrides_unknown_variants_and_read_only_stores() {
    let p = Project::new(CHAIN);
    let out = p.run(&["status", "--set", "probe.value=.nan"]);
    assert_eq!(code(&out), 2);
    assert!(text(&out).contains("`--set probe.value=.nan`: the value is not a finite number"), "{}", text(&out));
    let out = p.run(&["bench", "train", "--variant", "nope"]);
    assert_eq!(code(&out), 2);
    assert!(text(&out).contains("unknown variant `nope`; expected one of rnn, gru,") && !text(&out).contains("Some("), "{}", text(&out));

    assert_eq!(code(&p.run(&["run"])), 0);
    let store = p.path().join("artifacts");
    // Read-only for whoever runs the command: for root (who may write anything), the command
    // runs as `nobody` on a store it does not own.
    let as_root = unsafe { libc::geteuid() } == 0;
    let run = |args: &[&str]| -> Output {
        if as_root {
            let mut c = Command::new("setpriv");
            c.args(["--reuid=65534", "--regid=65534", "--clear-groups", env!("CARGO_BIN_EXE_pipeline")]);
            c.args(args).current_dir(p.path()).env_remove("PIPELINE_ARTIFACTS").output().unwrap()
        } else {
            p.run(args)
        }
    };
    use std::os::unix::fs::PermissionsExt;
    let walk = |mode_dir: u32, mode_file: u32| {
        fn each(dir: &Path, f: &dyn Fn(&Path, bool)) {
            for e in std::fs::read_dir(dir).unwrap().flatten() {
                let t = e.file_type().unwrap();
                if t.is_dir() {
                    each(&e.path(), f);
                }
                f(&e.path(), t.is_dir());
            }
        }
        each(&store, &|path, dir| {
            std::fs::set_permissions(path, std::fs::Permissions::from_mode(if dir { mode_dir } else { mode_file })).unwrap()
        });
        std::fs::set_permissions(&store, std::fs::Permissions::from_mode(mode_dir)).unwrap();
    };
    std::fs::set_permissions(p.path(), std::fs::Permissions::from_mode(0o755)).unwrap();
    walk(0o555, 0o444);
    let out = run(&["run"]);
    let fresh = run(&["run", "--set", "probe/a.value=5"]);
    walk(0o755, 0o644);
    assert_eq!(code(&out), 0, "{}", text(&out));
    assert!(text(&out).contains("nothing to run: all 4 stage(s) are fresh") && text(&out).contains("is read-only"), "{}", text(&out));
    // With work to do, the lock's error stands.
    assert_eq!(code(&fresh), 1, "{}", text(&fresh));
    assert!(text(&fresh).contains(".lock"), "{}", text(&fresh));
}

/// A FIFO among the meshes of a `mesh_dir`: named when the folder is digested, before the
/// stage could open it.
#[test]
fn a_special_file_among_the_meshes_is_named_not_read() {
    let p = Project::new("seed: 1\nstages:\n  - name: shapes/m\n    params: {family: mesh_dir, mesh_dir: meshes, points_per_object: 64}\n");
    let meshes = p.path().join("meshes");
    std::fs::create_dir_all(&meshes).unwrap();
    write_obj(
        &meshes.join("a.obj"),
        &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        &[[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    );
    mkfifo(&meshes.join("b.obj"));
    let status = run_within(&p, &["status"], 20);
    assert!(text(&status).contains("cannot read `meshes`") && text(&status).contains("b.obj is not a regular file"), "{}", text(&status));
    let out = run_within(&p, &["run"], 20);
    assert_eq!(code(&out), 1, "{}", text(&out));
    assert!(text(&out).contains("FAILED   shapes/m: cannot read `meshes`"), "{}", text(&out));
}
