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

/// The journal as read: its entries, and the lines that could not be read.
#[derive(Debug, Default)]
pub struct Journal {
    /// Oldest first.
    pub entries: Vec<RunEntry>,
    /// 1-based line numbers of lines that are not an entry (a torn last line after a crash, a
    /// damaged byte), each with why.
    pub skipped: Vec<(usize, String)>,
}

impl Journal {
    /// One warning line per skipped line, naming the file and the line.
    pub fn warnings(&self, store: &Store) -> Vec<String> {
        let file = store.root.join(FILE);
        self.skipped
            .iter()
            .map(|(l, why)| format!("warning: {}:{l}: skipped a line that is not a run entry ({why})", file.display()))
            .collect()
    }
}

/// Every entry. Each line stands alone: one that is not UTF-8 or not an entry is skipped and
/// the others are still read. A journal that is missing is empty; one that cannot be read (not a
/// regular file, too large) is an error.
pub fn read(store: &Store) -> std::io::Result<Journal> {
    let path = store.root.join(FILE);
    let bytes = match crate::regular_file::read(&path, crate::regular_file::JOURNAL_LIMIT) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Journal::default()),
        Err(e) => return Err(e),
    };
    let mut journal = Journal::default();
    for (i, line) in bytes.split(|&b| b == b'\n').enumerate() {
        if line.iter().all(u8::is_ascii_whitespace) {
            continue;
        }
        let entry = std::str::from_utf8(line)
            .map_err(|e| format!("not UTF-8 at byte {}", e.valid_up_to() + 1))
            .and_then(|l| serde_json::from_str::<RunEntry>(l).map_err(|e| e.to_string()));
        match entry {
            Ok(e) => journal.entries.push(e),
            Err(why) => journal.skipped.push((i + 1, why)),
        }
    }
    Ok(journal)
}

/// Appends `entry` with the next run number, which it returns. After a torn last line (no
/// newline at the end), the entry starts a line of its own.
pub fn append(store: &Store, mut entry: RunEntry) -> std::io::Result<usize> {
    let path = store.root.join(FILE);
    let journal = read(store)?;
    // A number is never given twice, not even one a line that can no longer be read had.
    let lines = journal.entries.len() + journal.skipped.len();
    entry.run = journal.entries.iter().map(|e| e.run).max().unwrap_or(0).max(lines) + 1;
    let mut line = serde_json::to_string(&entry).expect("entries serialise");
    line.push('\n');
    let mut f = crate::regular_file::open_append(&path)?;
    let len = f.metadata()?.len();
    if len > 0 && !ends_with_newline(&path, len)? {
        line.insert(0, '\n');
    }
    f.write_all(line.as_bytes())?;
    Ok(entry.run)
}

/// Whether the last byte of the regular file `path` (of `len` bytes) is a newline.
fn ends_with_newline(path: &std::path::Path, len: u64) -> std::io::Result<bool> {
    use std::io::{Read, Seek, SeekFrom};
    let mut f = crate::regular_file::open(path)?;
    f.seek(SeekFrom::Start(len - 1))?;
    let mut last = [0u8];
    f.read_exact(&mut last)?;
    Ok(last[0] == b'\n')
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A successful `run all` of the default profile that built `stages` (name → fingerprint).
    fn entry(stages: BTreeMap<String, String>) -> RunEntry {
        let kinds = stages.keys().map(|name| (name.clone(), name.split('/').next().unwrap_or_default().to_string())).collect();
        RunEntry {
            run: 0,
            started: "t".into(),
            duration_s: 1.0,
            profile: "default".into(),
            overrides: vec![],
            targets: vec!["all".into()],
            outcome: "ok".into(),
            ran: vec![],
            failed: vec![],
            stages,
            kinds,
        }
    }

    #[test]
    fn entries_are_numbered_and_a_torn_line_is_skipped() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::new(dir.path());
        let e = entry(BTreeMap::from([("a/b".to_string(), "f1".to_string())]));
        assert_eq!(append(&store, e.clone()).unwrap(), 1);
        std::fs::OpenOptions::new().append(true).open(dir.path().join(FILE)).unwrap().write_all(b"{\"run\": 2, \"sta").unwrap();
        std::fs::OpenOptions::new().append(true).open(dir.path().join(FILE)).unwrap().write_all(b"\n").unwrap();
        // The torn line keeps its number.
        assert_eq!(append(&store, e.clone()).unwrap(), 3);
        let all = read(&store).unwrap();
        assert_eq!(all.entries.iter().map(|e| e.run).collect::<Vec<_>>(), vec![1, 3]);
        assert_eq!(all.entries[1].stages["a/b"], "f1");
        assert_eq!(all.skipped.iter().map(|s| s.0).collect::<Vec<_>>(), vec![2]);
        // A torn line without its newline: the next entry still gets a line of its own.
        std::fs::OpenOptions::new().append(true).open(dir.path().join(FILE)).unwrap().write_all(b"{\"run\": 4").unwrap();
        assert_eq!(append(&store, e).unwrap(), 5);
        let all = read(&store).unwrap();
        assert_eq!(all.entries.iter().map(|e| e.run).collect::<Vec<_>>(), vec![1, 3, 5]);
        assert_eq!(all.skipped.iter().map(|s| s.0).collect::<Vec<_>>(), vec![2, 4]);
    }

    #[test]
    fn a_bad_byte_hides_only_its_own_line() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::new(dir.path());
        let e = entry(BTreeMap::new());
        for _ in 0..3 {
            append(&store, e.clone()).unwrap();
        }
        let path = dir.path().join(FILE);
        let mut bytes = std::fs::read(&path).unwrap();
        let second = bytes.iter().position(|&b| b == b'\n').unwrap() + 1;
        bytes[second] = 0xff;
        bytes[second + 1] = 0xfe;
        std::fs::write(&path, bytes).unwrap();
        let j = read(&store).unwrap();
        assert_eq!(j.entries.iter().map(|e| e.run).collect::<Vec<_>>(), vec![1, 3]);
        assert_eq!(j.skipped.len(), 1);
        assert_eq!(j.skipped[0].0, 2);
        assert!(j.warnings(&store)[0].contains("journal.jsonl:2: skipped a line"), "{:?}", j.warnings(&store));
        assert_eq!(append(&store, e).unwrap(), 4);
        assert_eq!(read(&store).unwrap().entries.iter().map(|e| e.run).collect::<Vec<_>>(), vec![1, 3, 4]);
    }
}
