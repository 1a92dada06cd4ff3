//! Atomic publication: digest every output of a finished stage, write the completion record last,
//! and rename the folder into place, so nothing incomplete ever looks complete.

use std::path::Path;

use super::digest::{combined, tree_digests};
use super::record::{BuildInfo, CompletionRecord};
use super::{Store, COMPLETION_FILE};
use crate::fingerprint::FingerprintRecord;

/// Files that describe a run rather than its results: kept, but not part of the content digest.
pub fn is_run_log(rel: &str) -> bool {
    rel.ends_with(".log")
}

pub fn publish(
    store: &Store,
    stage: &str,
    record: &FingerprintRecord,
    fingerprint: &str,
    partial: &Path,
    provenance: BuildInfo,
    replace: bool,
) -> std::io::Result<CompletionRecord> {
    let files = tree_digests(partial, &|rel| rel == COMPLETION_FILE)?;
    let content: std::collections::BTreeMap<String, String> =
        files.iter().filter(|(k, _)| !is_run_log(k)).map(|(k, v)| (k.clone(), v.clone())).collect();
    let manifest = CompletionRecord {
        stage: stage.into(),
        fingerprint: fingerprint.into(),
        record: record.clone(),
        content_digest: combined(&content),
        files,
        provenance,
    };
    let tmp = partial.join(format!("{COMPLETION_FILE}.tmp"));
    std::fs::write(&tmp, serde_json::to_vec_pretty(&manifest).expect("manifests serialise"))?;
    std::fs::rename(&tmp, partial.join(COMPLETION_FILE))?;
    let dest = store.artifact_dir(&record.kind, fingerprint);
    std::fs::create_dir_all(dest.parent().unwrap())?;
    let intact = store.complete(&record.kind, fingerprint).is_some();
    if dest.exists() && intact && !replace {
        // A complete artifact with this fingerprint is already there (same inputs, same code):
        // keep it, drop ours.
        std::fs::remove_dir_all(partial)?;
    } else {
        if dest.exists() {
            // Forced, damaged or without a readable record: ours replaces it. The old folder is
            // moved aside first so that the new one appears in one rename.
            let aside = store.root.join(".partial").join(format!("replaced-{fingerprint}-{}", std::process::id()));
            std::fs::rename(&dest, &aside)?;
            std::fs::rename(partial, &dest)?;
            std::fs::remove_dir_all(&aside).ok();
        } else {
            std::fs::rename(partial, &dest)?;
        }
    }
    Ok(manifest)
}
