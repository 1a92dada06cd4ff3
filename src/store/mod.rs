//! The content-addressed artifact store: one folder per stage fingerprint, published atomically,
//! guarded by an OS advisory lock.

pub mod digest;
pub mod index;
pub mod lock;
pub mod publish;
pub mod record;
pub mod verify;

use std::path::{Path, PathBuf};

pub use record::ArtifactManifest;

/// Name of the completion record, written last inside every artifact folder.
pub const MANIFEST_FILE: &str = "manifest.json";

pub struct Store {
    pub root: PathBuf,
}

impl Store {
    pub fn new(root: impl Into<PathBuf>) -> Self {
        Store { root: root.into() }
    }

    /// Folder of a complete artifact (which may not exist).
    pub fn artifact_dir(&self, kind: &str, fingerprint: &str) -> PathBuf {
        self.root.join(kind).join(fingerprint)
    }

    /// The completion record of an artifact, if the artifact is complete.
    pub fn complete(&self, kind: &str, fingerprint: &str) -> Option<ArtifactManifest> {
        let path = self.artifact_dir(kind, fingerprint).join(MANIFEST_FILE);
        let text = std::fs::read_to_string(path).ok()?;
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

    /// All complete artifact folders: (kind, fingerprint, path).
    pub fn artifacts(&self) -> Vec<(String, String, PathBuf)> {
        let mut out = Vec::new();
        let Ok(kinds) = std::fs::read_dir(&self.root) else { return out };
        for k in kinds.flatten() {
            let kind = k.file_name().to_string_lossy().to_string();
            if kind.starts_with('.') || kind == "index" || kind == "logs" || !k.path().is_dir() {
                continue;
            }
            let Ok(fps) = std::fs::read_dir(k.path()) else { continue };
            for f in fps.flatten() {
                out.push((kind.clone(), f.file_name().to_string_lossy().to_string(), f.path()));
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
