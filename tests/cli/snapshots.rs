//! The text every command prints, as snapshots (`tests/cli/snapshots/`), on a tiny manifest of
//! `probe` stages run one at a time (`-j 1`, so the order of lines is fixed). What differs from
//! run to run is scrubbed first: the project's folder, fingerprints and digests, durations,
//! dates and sizes.

use crate::harness::{text, Project};

/// The CLI tests' chain of `probe` stages, with one expectation that holds and one that does not.
const MANIFEST: &str = concat!(
    include_str!("../fixtures/chain.yaml"),
    "expectations:\n",
    "  default:\n",
    "    - {cell: probe/c probe value, value: 3, abs: 0.5, note: \"the chain's last value\"}\n",
    "    - {cell: probe/c probe value, max: 2, required: false, note: \"an expectation that is not met\"}\n",
);

/// Replaces each run of at least `min` hex digits (a fingerprint, a digest, a commit) with `[HEX]`.
fn hex_runs(s: &str, min: usize) -> String {
    let (mut out, mut run) = (String::new(), String::new());
    for c in s.chars().chain(std::iter::once('\n')) {
        if c.is_ascii_hexdigit() {
            run.push(c);
            continue;
        }
        out.push_str(if run.len() >= min { "[HEX]" } else { &run });
        run.clear();
        out.push(c);
    }
    out.pop();
    out
}

/// Replaces every number that is a measure — followed by a unit, in the same word or the next —
/// with `[N]`, and dates and times with `[TIME]`: durations, sizes and timestamps differ from run
/// to run, counts do not.
fn measures(s: &str) -> String {
    const UNITS: [&str; 7] = ["s", "ms", "MB", "kB", "B", "KiB", "MiB"];
    let mut out = String::new();
    for line in s.lines() {
        let words: Vec<&str> = line.split(' ').collect();
        let scrubbed: Vec<String> = words
            .iter()
            .enumerate()
            .map(|(k, w)| {
                let core = w.trim_start_matches('(');
                let lead = &w[..w.len() - core.len()];
                let digits = core.trim_end_matches(|c: char| !(c.is_ascii_digit() || c == '.'));
                let tail = &core[digits.len()..];
                let next = words.get(k + 1).map_or("", |n| n.trim_end_matches([')', ',', ';']));
                let number = !digits.is_empty() && digits.chars().all(|c| c.is_ascii_digit() || c == '.');
                let unit =
                    UNITS.contains(&tail.trim_end_matches([')', ',', ';'])) || (tail.is_empty() || tail == ")") && UNITS.contains(&next);
                if w.contains('T') && w.contains(':') && w.chars().next().is_some_and(|c| c.is_ascii_digit()) {
                    "[TIME]".to_string()
                } else if number && unit {
                    format!("{lead}[N]{tail}")
                } else {
                    w.to_string()
                }
            })
            .collect();
        out.push_str(&scrubbed.join(" "));
        out.push('\n');
    }
    out
}

/// A command's text, scrubbed, with its exit code.
fn run(p: &Project, args: &[&str]) -> String {
    let out = p.cmd(args).env("NO_COLOR", "1").output().unwrap();
    let text = format!("{}[exit {}]\n", text(&out), out.status.code().unwrap_or(-1));
    scrub(p, &text)
}

fn scrub(p: &Project, text: &str) -> String {
    let dir = p.path().canonicalize().unwrap();
    let text = text.replace(&dir.display().to_string(), "[PROJECT]").replace(&p.path().display().to_string(), "[PROJECT]");
    measures(&hex_runs(&text, 12))
}

fn project() -> Project {
    Project::new(MANIFEST)
}

fn in_order(p: &Project, steps: &[(&str, &[&str])]) {
    for (name, args) in steps {
        insta::assert_snapshot!(*name, run(p, args));
    }
}

#[test]
fn the_scrubbers_hide_what_changes_between_runs_and_keep_the_rest() {
    assert_eq!(hex_runs("fp 0123456789abcdef0123 ok 12ab", 12), "fp [HEX] ok 12ab");
    assert_eq!(measures("done     probe/a: in 0.1 s\n4 ran, in 12ms (profile)"), "done     probe/a: in [N] s\n4 ran, in [N]ms (profile)\n");
    assert_eq!(measures("generated 2026-12-15T18:05:48Z from"), "generated [TIME] from\n");
    assert_eq!(measures("value 3 of 4 stage(s)"), "value 3 of 4 stage(s)\n");
    assert_eq!(measures("8 intact (0.0 MB read in 0.00 s)"), "8 intact ([N] MB read in [N] s)\n");
    assert_eq!(measures("would remove probe/x (1.3 kB)"), "would remove probe/x ([N] kB)\n");
}

#[test]
fn every_command_prints_what_its_snapshot_shows() {
    let p = project();
    in_order(
        &p,
        &[
            ("status_before_a_run", &["status"]),
            ("dry_run", &["run", "--dry-run"]),
            ("first_run", &["run", "all", "-j", "1"]),
            ("second_run", &["run", "all", "-j", "1"]),
            ("status_fresh", &["status"]),
            ("path", &["path", "probe/c"]),
            ("dag_mermaid", &["dag"]),
            ("dag_dot", &["dag", "--dot"]),
            ("check", &["check"]),
            ("check_markdown", &["check", "--format", "md"]),
            ("set_one_stage", &["run", "probe/c", "-j", "1", "--set", "probe/b.value=5"]),
            ("history", &["history"]),
            ("history_of_a_stage", &["history", "probe/b"]),
            ("diff_last_two_runs", &["diff", "-2", "-1"]),
            ("force_one_stage", &["run", "probe/b", "-j", "1", "--force"]),
            ("sweep", &["sweep", "probe/c", "-j", "1", "--sweep", "probe/c.value=4,5", "--cell", "probe/c probe value"]),
            ("verify", &["verify"]),
            ("gc_dry_run", &["gc", "--dry-run"]),
            ("unknown_set_key", &["status", "--set", "probe.valu=1"]),
        ],
    );
}
