//! `pipeline path STAGE`: the artifact folder of a stage's current fingerprint — and the lookups
//! other commands share to find a stage and its built outputs.

use std::path::PathBuf;

use crate::manifest::Plan;
use crate::resolve::{resolve, Resolved};
use crate::store::Store;
use crate::CliError;

pub fn path(plan: &Plan, store: &Store, stage: &str) -> Result<(), CliError> {
    let dir = built_dir(plan, store, stage)?;
    println!("{}", std::path::absolute(&dir).unwrap_or(dir).display());
    Ok(())
}

/// The index of the stage named `stage`, or a usage error suggesting the nearest name.
pub fn stage_index(plan: &Plan, stage: &str) -> Result<usize, CliError> {
    plan.index(stage).ok_or_else(|| {
        let hint = crate::manifest::plan::nearest(stage, plan.stages.iter().map(|s| s.name.as_str()))
            .map(|s| format!(" (did you mean `{s}`?)"))
            .unwrap_or_default();
        CliError::Usage(format!("no stage named `{stage}`{hint}"))
    })
}

/// The artifact folder of the stage's current fingerprint, its files verified against its
/// record; a failure (exit 1) if it is not built or is damaged.
pub fn built_dir(plan: &Plan, store: &Store, stage: &str) -> Result<PathBuf, CliError> {
    let i = stage_index(plan, stage)?;
    let selection = plan.select(&[stage.to_string()])?;
    match resolve(plan, store, &selection).remove(&i) {
        Some(Resolved::Fresh { fingerprint, .. }) => Ok(store.artifact_dir(plan.stages[i].kind.kind(), &fingerprint)),
        Some(Resolved::Damaged { reason, .. }) => {
            Err(CliError::Failed(format!("the artifact of `{stage}` is damaged: {reason}; `pipeline run {stage}` rebuilds it")))
        }
        Some(other) => Err(CliError::Failed(format!("`{stage}` is not built: {}", other.sentence()))),
        None => Err(CliError::Failed(format!("`{stage}` is not built"))),
    }
}
