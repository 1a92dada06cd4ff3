//! `pipeline gc`: removes artifacts that no stage of any profile points to — only inside a
//! folder that is a store, only folders of known stage kinds, never through a symbolic link.

use std::collections::BTreeSet;

use crate::manifest::Plan;
use crate::registry;
use crate::resolve::{resolve, Resolved};
use crate::store::{index, lock, tree_size, Store, MARKER_FILE};
use crate::CliError;

pub fn gc(plans: &[Plan], store: &Store, dry_run: bool) -> Result<(), CliError> {
    if !store.is_store() {
        return Err(CliError::Usage(format!(
            "{} is not a pipeline store (no {MARKER_FILE}); gc removes nothing there",
            store.root.display()
        )));
    }
    let _lock = lock::acquire(&store.root, true)?;
    // Kept: what any stage of any profile points to now, and what each last built (so that an
    // artifact whose inputs are briefly missing, e.g. a renamed mesh folder, survives).
    let mut keep = BTreeSet::new();
    for plan in plans {
        for (i, r) in resolve(plan, store, &plan.order) {
            // A damaged artifact is kept too: a run repairs it in place.
            if let Resolved::Fresh { fingerprint, .. } | Resolved::Damaged { fingerprint, .. } = r {
                keep.insert(fingerprint);
            }
            if let Some(entry) = index::last_built(store, &plan.profile, &plan.stages[i].name) {
                keep.insert(entry.fingerprint);
            }
        }
    }
    let kinds = registry::kind_names();
    let mut freed = 0u64;
    let mut removed = 0usize;
    for (kind, fp, path) in store.artifacts(&kinds) {
        if keep.contains(&fp) {
            continue;
        }
        let size = tree_size(&path);
        println!("{} {kind}/{fp} ({})", if dry_run { "would remove" } else { "removed" }, human(size));
        if !dry_run {
            std::fs::remove_dir_all(&path).map_err(CliError::io(format!("cannot remove {}", path.display())))?;
        }
        freed += size;
        removed += 1;
    }
    let partial = store.root.join(".partial");
    if std::fs::symlink_metadata(&partial).map(|m| m.is_dir()).unwrap_or(false) {
        freed += tree_size(&partial);
        if !dry_run {
            std::fs::remove_dir_all(&partial).ok();
        }
    }
    // Per-fingerprint lock files of one-stage runs: such runs hold the store's lock shared, so
    // while gc holds it exclusively none is running and every one of these files is free.
    let locks = store.root.join(".locks");
    if std::fs::symlink_metadata(&locks).map(|m| m.is_dir()).unwrap_or(false) {
        let n = std::fs::read_dir(&locks).map(|d| d.count()).unwrap_or(0);
        if n > 0 {
            println!("{} {n} lock file(s) of finished one-stage runs", if dry_run { "would remove" } else { "removed" });
        }
        if !dry_run {
            std::fs::remove_dir_all(&locks).map_err(CliError::io(format!("cannot remove {}", locks.display())))?;
        }
    }
    // Checkpoints belong to trainings that have not finished (a finished one removes its own):
    // kept, so that the training resumes.
    let checkpoints = tree_size(&store.root.join(".checkpoints"));
    if checkpoints > 0 {
        println!("kept the checkpoints of unfinished trainings ({})", human(checkpoints));
    }
    println!(
        "{} {removed} artifact(s), {} {}; {} kept",
        if dry_run { "would remove" } else { "removed" },
        human(freed),
        if dry_run { "would be freed" } else { "freed" },
        keep.len()
    );
    Ok(())
}

pub fn human(bytes: u64) -> String {
    let b = bytes as f64;
    if b >= 1e9 {
        format!("{:.2} GB", b / 1e9)
    } else if b >= 1e6 {
        format!("{:.1} MB", b / 1e6)
    } else if b >= 1e3 {
        format!("{:.1} kB", b / 1e3)
    } else {
        format!("{bytes} B")
    }
}
