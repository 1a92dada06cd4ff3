//! The completion record of an artifact (`manifest.json`): what was built, the digest of every
//! output, and provenance (which never enters a fingerprint).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::fingerprint::FingerprintRecord;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CompletionRecord {
    pub stage: String,
    pub fingerprint: String,
    pub record: FingerprintRecord,
    /// Relative path → blake3 of every output file.
    pub files: BTreeMap<String, String>,
    /// One digest over `files` without logs: what downstream fingerprints use, so that a rerun that
    /// produces the same bytes does not invalidate them.
    pub content_digest: String,
    pub provenance: BuildInfo,
}

/// How, where and when an artifact was built: provenance only, never part of a fingerprint (the
/// run-level record of `reports/provenance.json` is `provenance::RunRecord`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BuildInfo {
    pub git_commit: String,
    pub pipeline_version: String,
    pub crate_versions: String,
    /// The compiler, target and features of the binary that built it.
    #[serde(default)]
    pub toolchain: String,
    pub cpu: String,
    pub threads: usize,
    /// UTC, RFC 3339.
    pub started: String,
    pub duration_s: f64,
    pub host_os: String,
    /// The command line's `--set` overrides that reached this stage, as given.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub overrides: Vec<String>,
}

impl BuildInfo {
    pub fn collect(dir: &std::path::Path, threads: usize, started: std::time::SystemTime, duration_s: f64) -> Self {
        BuildInfo {
            git_commit: git_commit(dir),
            pipeline_version: env!("CARGO_PKG_VERSION").into(),
            crate_versions: env!("TRACKED_VERSIONS").into(),
            toolchain: crate::registry::TOOLCHAIN.into(),
            cpu: cpu_model(),
            threads,
            started: rfc3339(started),
            duration_s,
            host_os: std::env::consts::OS.into(),
            overrides: Vec::new(),
        }
    }
}

/// What follows a commit made from a tree with uncommitted changes.
pub const DIRTY_SUFFIX: &str = "-dirty";

/// The commit checked out in `dir`, with `-dirty` if there are uncommitted changes, untracked
/// files included (an untracked source file under `stages/` is part of a stage's code digest).
pub fn git_commit(dir: &std::path::Path) -> String {
    let run = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .current_dir(dir)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    match run(&["rev-parse", "HEAD"]) {
        Some(c) => {
            let dirty = run(&["status", "--porcelain"]).map(|s| !s.is_empty()).unwrap_or(false);
            if dirty {
                format!("{c}{DIRTY_SUFFIX}")
            } else {
                c
            }
        }
        None => "unknown".into(),
    }
}

pub fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with("model name")).and_then(|l| l.split(':').nth(1)).map(|s| s.trim().to_string()))
        .unwrap_or_else(|| std::env::consts::ARCH.into())
}

/// UTC time as `YYYY-MM-DDTHH:MM:SSZ` (civil-from-days, so no date crate is needed).
pub fn rfc3339(t: std::time::SystemTime) -> String {
    let secs = t.duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs() as i64).unwrap_or(0);
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z", rem / 3600, rem / 60 % 60, rem % 60)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_utc_dates() {
        let t = std::time::UNIX_EPOCH + std::time::Duration::from_secs(1_796_876_400);
        assert_eq!(rfc3339(t), "2026-12-10T04:20:00Z");
        assert_eq!(rfc3339(std::time::UNIX_EPOCH), "1970-01-01T00:00:00Z");
    }
}
