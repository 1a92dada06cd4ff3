//! `pipeline gc`: removes artifacts that no stage of any profile points to.

use std::collections::BTreeSet;

use crate::manifest::Plan;
use crate::resolve::{resolve, Resolved};
use crate::store::{lock, tree_size, Store};
use crate::CliError;

pub fn gc(plans: &[Plan], store: &Store, dry_run: bool) -> Result<(), CliError> {
    let _lock = lock::acquire(&store.root, true).map_err(CliError::Failed)?;
    let mut keep = BTreeSet::new();
    for plan in plans {
        for r in resolve(plan, store, &plan.order).into_values() {
            if let Resolved::Fresh { fingerprint, .. } = r {
                keep.insert(fingerprint);
            }
        }
    }
    let mut freed = 0u64;
    let mut removed = 0usize;
    for (kind, fp, path) in store.artifacts() {
        if keep.contains(&fp) {
            continue;
        }
        let size = tree_size(&path);
        println!("{} {kind}/{fp} ({})", if dry_run { "would remove" } else { "removed" }, human(size));
        if !dry_run {
            std::fs::remove_dir_all(&path).map_err(|e| CliError::Failed(format!("cannot remove {}: {e}", path.display())))?;
        }
        freed += size;
        removed += 1;
    }
    for dir in [store.root.join(".partial"), store.root.join(".checkpoints")] {
        if dir.exists() {
            freed += tree_size(&dir);
            if !dry_run {
                std::fs::remove_dir_all(&dir).ok();
            }
        }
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
