//! The store's run journal, `journal.jsonl`: one line per `pipeline run` (appended under the
//! store lock), with what it was asked, how it ended and the fingerprint of every stage built at
//! its end — what `pipeline history` lists and `pipeline diff` compares.

use std::collections::BTreeMap;
use std::io::Write as _;

use serde::{Deserialize, Serialize};

use super::Store;

pub const FILE: &str = "journal.jsonl";

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunEntry {
    /// 1, 2, … in the order the runs ended.
    pub run: usize,
    /// UTC, RFC 3339.
    pub started: String,
    pub duration_s: f64,
    pub profile: String,
    /// `--set` overrides, as given.
    pub overrides: Vec<String>,
    pub targets: Vec<String>,
    /// `ok` or `failed`.
    pub outcome: String,
    pub ran: Vec<String>,
    pub failed: Vec<String>,
    /// Stage → fingerprint, for every selected stage built at the end of the run.
    pub stages: BTreeMap<String, String>,
    /// The fingerprints' kinds, to find the artifacts again.
    pub kinds: BTreeMap<String, String>,
}

/// Every entry, oldest first; lines that do not parse (a torn last line after a crash) are left out.
pub fn read(store: &Store) -> Vec<RunEntry> {
    let Ok(text) = std::fs::read_to_string(store.root.join(FILE)) else { return Vec::new() };
    text.lines().filter_map(|l| serde_json::from_str(l).ok()).collect()
}

/// Appends `entry` with the next run number, which it returns.
pub fn append(store: &Store, mut entry: RunEntry) -> std::io::Result<usize> {
    entry.run = read(store).last().map_or(1, |e| e.run + 1);
    let mut line = serde_json::to_string(&entry).expect("entries serialise");
    line.push('\n');
    let mut f = std::fs::OpenOptions::new().create(true).append(true).open(store.root.join(FILE))?;
    f.write_all(line.as_bytes())?;
    Ok(entry.run)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entries_are_numbered_and_a_torn_line_is_skipped() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::new(dir.path());
        let e = RunEntry {
            run: 0,
            started: "t".into(),
            duration_s: 1.0,
            profile: "default".into(),
            overrides: vec![],
            targets: vec!["all".into()],
            outcome: "ok".into(),
            ran: vec![],
            failed: vec![],
            stages: BTreeMap::from([("a/b".to_string(), "f1".to_string())]),
            kinds: BTreeMap::from([("a/b".to_string(), "a".to_string())]),
        };
        assert_eq!(append(&store, e.clone()).unwrap(), 1);
        std::fs::OpenOptions::new().append(true).open(dir.path().join(FILE)).unwrap().write_all(b"{\"run\": 2, \"sta").unwrap();
        std::fs::OpenOptions::new().append(true).open(dir.path().join(FILE)).unwrap().write_all(b"\n").unwrap();
        assert_eq!(append(&store, e).unwrap(), 2);
        let all = read(&store);
        assert_eq!(all.iter().map(|e| e.run).collect::<Vec<_>>(), vec![1, 2]);
        assert_eq!(all[1].stages["a/b"], "f1");
    }
}
