//! The last fingerprint record built under each (profile, stage name), so that `status` can say
//! what changed since.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::Store;
use crate::fingerprint::FingerprintRecord;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct IndexEntry {
    pub fingerprint: String,
    pub record: FingerprintRecord,
}

fn entry_path(store: &Store, profile: &str, stage: &str) -> PathBuf {
    store.index_dir().join(profile).join(format!("{}.json", stage.replace('/', "__")))
}

pub fn last_built(store: &Store, profile: &str, stage: &str) -> Option<IndexEntry> {
    let text = crate::regular_file::read_to_string(&entry_path(store, profile, stage), crate::regular_file::RECORD_LIMIT).ok()?;
    serde_json::from_str(&text).ok()
}

/// Records that `stage` under `profile` now points at `entry` (written to a temporary file, then
/// renamed, so a crash never leaves half a record).
pub fn record(store: &Store, profile: &str, stage: &str, entry: &IndexEntry) -> std::io::Result<()> {
    let path = entry_path(store, profile, stage);
    std::fs::create_dir_all(path.parent().unwrap())?;
    let tmp = path.with_extension(format!("tmp{}", std::process::id()));
    std::fs::write(&tmp, serde_json::to_vec_pretty(entry).expect("entries serialise"))?;
    std::fs::rename(tmp, path)
}
