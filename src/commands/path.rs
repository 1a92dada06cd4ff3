//! `pipeline path STAGE`: the artifact folder of a stage's current fingerprint.

use crate::manifest::Plan;
use crate::resolve::{resolve, Resolved};
use crate::store::Store;
use crate::CliError;

pub fn path(plan: &Plan, store: &Store, stage: &str) -> Result<(), CliError> {
    let i = plan.index(stage).ok_or_else(|| {
        let hint = stage_api::params::nearest(stage, plan.stages.iter().map(|s| s.name.as_str()))
            .map(|s| format!(" (did you mean `{s}`?)"))
            .unwrap_or_default();
        CliError::Usage(format!("no stage named `{stage}`{hint}"))
    })?;
    let selection = plan.select(&[stage.to_string()]).map_err(CliError::Usage)?;
    match resolve(plan, store, &selection).remove(&i) {
        Some(Resolved::Fresh { fingerprint, .. }) => {
            let dir = store.artifact_dir(plan.stages[i].kind.kind(), &fingerprint);
            println!("{}", std::path::absolute(&dir).unwrap_or(dir).display());
            Ok(())
        }
        Some(other) => Err(CliError::Failed(format!("`{stage}` is not built: {}", other.sentence()))),
        None => Err(CliError::Failed(format!("`{stage}` is not built"))),
    }
}
