//! The content-addressed artifact store: one folder per stage fingerprint, published atomically,
//! guarded by an OS advisory lock.

pub mod digest;
pub mod index;
pub mod journal;
pub mod lock;
pub mod publish;
pub mod record;
pub mod verify;

use std::path::{Path, PathBuf};

pub use record::CompletionRecord;

/// Name of the completion record, written last inside every artifact folder. The file keeps the
/// name it has in every existing store; in the code "manifest" means `experiments.yaml` only.
pub const COMPLETION_FILE: &str = "manifest.json";

/// The file that marks a folder as a store (written by every run), so that `gc` never deletes
/// inside a folder that is not one.
pub const MARKER_FILE: &str = ".pipeline-store";

pub struct Store {
    pub root: PathBuf,
}

impl Store {
    pub fn new(root: impl Into<PathBuf>) -> Self {
        Store { root: root.into() }
    }

    /// Whether `root` is a store: it has the marker, or (made before the marker existed) both
    /// a lock file and an index.
    pub fn is_store(&self) -> bool {
        let plain = |p: PathBuf| std::fs::symlink_metadata(p).is_ok();
        plain(self.root.join(MARKER_FILE)) || (plain(self.root.join(".lock")) && self.root.join("index").is_dir())
    }

    /// Marks the root as a store.
    pub fn mark(&self) -> std::io::Result<()> {
        let path = self.root.join(MARKER_FILE);
        if !path.exists() {
            std::fs::write(path, "artifacts of `pipeline`; `pipeline gc` cleans it\n")?;
        }
        Ok(())
    }

    /// Folder of a complete artifact (which may not exist).
    pub fn artifact_dir(&self, kind: &str, fingerprint: &str) -> PathBuf {
        self.root.join(kind).join(fingerprint)
    }

    /// The completion record of an artifact, if the artifact is complete.
    pub fn complete(&self, kind: &str, fingerprint: &str) -> Option<CompletionRecord> {
        let path = self.artifact_dir(kind, fingerprint).join(COMPLETION_FILE);
        let text = crate::regular_file::read_to_string_no_follow(&path, crate::regular_file::RECORD_LIMIT).ok()?;
        serde_json::from_str(&text).ok()
    }

    /// Where a stage being built writes its outputs.
    pub fn partial_dir(&self, fingerprint: &str) -> PathBuf {
        self.root.join(".partial").join(format!("{fingerprint}-{}", std::process::id()))
    }

    /// Where a stage keeps checkpoints that survive a crash.
    pub fn checkpoint_dir(&self, fingerprint: &str) -> PathBuf {
        self.root.join(".checkpoints").join(fingerprint)
    }

    /// Where the log of a failed build of `stage` is kept.
    pub fn failed_log(&self, stage: &str, fingerprint: &str) -> PathBuf {
        self.root.join("logs").join(format!("{}-{fingerprint}.log", stage.replace('/', "_")))
    }

    pub fn index_dir(&self) -> PathBuf {
        self.root.join("index")
    }

    /// Removes unfinished outputs left by runs that died. Only called with the lock held, so no
    /// other run can be writing them.
    pub fn clear_partials(&self) -> std::io::Result<()> {
        let dir = self.root.join(".partial");
        if dir.exists() {
            std::fs::remove_dir_all(&dir)?;
        }
        Ok(())
    }

    /// Every artifact folder of the kinds `kinds`: (kind, fingerprint, path). Only real folders
    /// named like fingerprints are listed; symbolic links are never followed.
    pub fn artifacts(&self, kinds: &[&str]) -> Vec<(String, String, PathBuf)> {
        let real_dir = |e: &std::fs::DirEntry| e.file_type().map(|t| t.is_dir()).unwrap_or(false);
        let mut out = Vec::new();
        let Ok(entries) = std::fs::read_dir(&self.root) else { return out };
        for k in entries.flatten() {
            let kind = k.file_name().to_string_lossy().to_string();
            if !kinds.contains(&kind.as_str()) || !real_dir(&k) {
                continue;
            }
            let Ok(fps) = std::fs::read_dir(k.path()) else { continue };
            for f in fps.flatten() {
                let fp = f.file_name().to_string_lossy().to_string();
                if real_dir(&f) && fp.len() == 32 && fp.bytes().all(|b| b.is_ascii_hexdigit()) {
                    out.push((kind.clone(), fp, f.path()));
                }
            }
        }
        out.sort();
        out
    }
}

/// Total size in bytes of a folder tree.
pub fn tree_size(path: &Path) -> u64 {
    let Ok(meta) = std::fs::symlink_metadata(path) else { return 0 };
    if !meta.is_dir() {
        return meta.len();
    }
    std::fs::read_dir(path).map(|es| es.flatten().map(|e| tree_size(&e.path())).sum()).unwrap_or(0)
}
