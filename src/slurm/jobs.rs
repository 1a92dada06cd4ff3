//! `<store>/slurm/jobs.json`: the jobs the last Slurm run submitted into this store — what
//! `pipeline status` shows beside fresh and stale, and `pipeline cancel` cancels.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::store::Store;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Submitted {
    pub stage: String,
    pub job: u64,
    /// The job's stdout and stderr.
    pub log: PathBuf,
}

fn path(store: &Store) -> PathBuf {
    store.root.join("slurm").join("jobs.json")
}

pub fn read(store: &Store) -> Vec<Submitted> {
    crate::regular_file::read_to_string(&path(store), crate::regular_file::RECORD_LIMIT)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_default()
}

pub fn write(store: &Store, jobs: &[Submitted]) -> std::io::Result<()> {
    let p = path(store);
    std::fs::create_dir_all(p.parent().expect("in the store"))?;
    let tmp = p.with_extension(format!("tmp{}", std::process::id()));
    std::fs::write(&tmp, serde_json::to_vec_pretty(jobs).expect("jobs serialise"))?;
    std::fs::rename(tmp, p)
}
