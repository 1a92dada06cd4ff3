//! `pipeline check --record-only`: whether a committed provenance record is what this commit's
//! code and manifest compute, without a store, so CI can tell a stale record from a current one.

use std::collections::BTreeMap;
use std::path::Path;

use crate::commands::expectations_file;
use crate::error_chain::chain;
use crate::manifest::Plan;
use crate::provenance::RunRecord;
use crate::resolve::record_for;
use crate::CliError;

/// How one recorded stage stands against the code.
#[derive(Debug, Clone, PartialEq)]
pub enum Standing {
    /// Its fingerprint, recomputed from the recorded digests of its inputs, is the recorded one.
    Current,
    /// This code, these parameters or these inputs give another fingerprint.
    OtherFingerprint { recorded: String, computed: String },
    /// The profile has no stage of that name (the manifest dropped or renamed it).
    NotInManifest,
    /// An input of it is not in the record, so its fingerprint cannot be recomputed.
    InputNotRecorded { input: String },
    /// A file it reads from outside the store cannot be digested.
    Unreadable { message: String },
}

impl Standing {
    fn word(&self) -> &'static str {
        match self {
            Standing::Current => "current",
            Standing::OtherFingerprint { .. } => "other fingerprint",
            Standing::NotInManifest => "not in the manifest",
            Standing::InputNotRecorded { .. } => "input not recorded",
            Standing::Unreadable { .. } => "unreadable input",
        }
    }
}

/// Each recorded stage, in the record's order (inputs first), with its standing. A stage's
/// inputs are taken at the content digests the record gives them: a deterministic rebuild gives
/// those bytes back, so the recomputed fingerprint is the one a rebuild would have.
pub fn standings(plan: &Plan, record: &RunRecord) -> Vec<(String, Standing)> {
    let index: BTreeMap<&str, usize> = plan.stages.iter().enumerate().map(|(i, s)| (s.name.as_str(), i)).collect();
    let digests: BTreeMap<usize, String> =
        record.stages.iter().filter_map(|s| index.get(s.stage.as_str()).map(|&i| (i, s.content_digest.clone()))).collect();
    record
        .stages
        .iter()
        .map(|s| {
            let Some(&i) = index.get(s.stage.as_str()) else { return (s.stage.clone(), Standing::NotInManifest) };
            let standing = match record_for(plan, i, &digests) {
                Err(e) => Standing::Unreadable { message: chain(&e) },
                Ok(None) => {
                    let missing = plan.stages[i].inputs.values().flatten().find(|u| !digests.contains_key(*u));
                    Standing::InputNotRecorded { input: missing.map_or_else(String::new, |&u| plan.stages[u].name.clone()) }
                }
                Ok(Some(r)) => match r.fingerprint() {
                    f if f == s.fingerprint => Standing::Current,
                    computed => Standing::OtherFingerprint { recorded: s.fingerprint.clone(), computed },
                },
            };
            (s.stage.clone(), standing)
        })
        .collect()
}

/// Prints every recorded stage's standing and fails unless all are current, the record names a
/// clean commit, keeps nothing from other runs, and the folder's `expectations.md` is what its
/// tables give (rewritten first with `write_expectations`).
pub fn check(plan: &Plan, reports: &Path, write_expectations: bool) -> Result<(), CliError> {
    let path = reports.join(crate::provenance::FILE);
    let Some(record) = RunRecord::read(reports)? else {
        return Err(CliError::Failed(format!("--record-only: no {} to compare with", path.display())));
    };
    if record.profile != plan.profile {
        return Err(CliError::Failed(format!(
            "--record-only: {} records profile `{}`, not `{}` (give --profile {})",
            path.display(),
            record.profile,
            plan.profile,
            record.profile
        )));
    }
    println!("record {} (commit {}, {}) against this code and manifest:", path.display(), record.commit, record.generated);
    let all = standings(plan, &record);
    let width = all.iter().map(|(_, s)| s.word().len()).max().unwrap_or(0);
    for (stage, s) in &all {
        let detail = match s {
            Standing::Current | Standing::NotInManifest => String::new(),
            Standing::OtherFingerprint { recorded, computed } => {
                format!(" (recorded {recorded}, this code computes {computed}: its code, dependencies or parameters changed, or an input's did)")
            }
            Standing::InputNotRecorded { input } => format!(" (`{input}`)"),
            Standing::Unreadable { message } => format!(" ({message})"),
        };
        println!("{:<width$}  {stage}{detail}", s.word());
    }
    let current = all.iter().filter(|(_, s)| *s == Standing::Current).count();
    println!("{current} of {} recorded stage(s) have the fingerprint this code computes", all.len());
    let mut problems = Vec::new();
    if current < all.len() {
        problems.push(format!("{} stage(s) are stale: rebuild the record with `pipeline run` from an empty store", all.len() - current));
    }
    problems.extend(record.trust_problems());
    let verdicts = reports.join(expectations_file::FILE);
    if write_expectations {
        let wrote = expectations_file::write(plan, &record, reports)
            .map_err(|source| CliError::Io { what: format!("writing {}", verdicts.display()), source })?;
        match wrote {
            true => println!("wrote {}", verdicts.display()),
            false => {
                println!("no expectation of profile `{}` reads only this folder's tables: no {}", plan.profile, expectations_file::FILE)
            }
        }
    }
    match expectations_file::current(plan, &record, reports) {
        Some(true) => println!("{} is what the folder's tables give", verdicts.display()),
        Some(false) => problems.push(format!(
            "{} is missing or is not what the folder's tables give (`pipeline check --record-only --write-expectations` rewrites it)",
            verdicts.display()
        )),
        None => {}
    }
    if all.is_empty() {
        problems.push("it records no stage".to_string());
    }
    match problems.is_empty() {
        true => Ok(()),
        false => Err(CliError::Failed(format!("--record-only: {}: {}", path.display(), problems.join("; ")))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manifest::plan::parse;
    use crate::provenance::StageRecord;

    const CHAIN: &str = "stages:\n  - {name: probe/a, params: {value: 1}}\n  - {name: probe/b, inputs: {up: probe/a}}\n";

    /// The record a run of `text` would write, each stage's outputs standing in with a fixed digest.
    fn record_of(text: &str) -> RunRecord {
        let plan = parse(Path::new("m.yaml"), text, "default").unwrap();
        let digests: BTreeMap<usize, String> = (0..plan.stages.len()).map(|i| (i, format!("d-{}", plan.stages[i].name))).collect();
        let stages = plan
            .order
            .iter()
            .map(|&i| StageRecord {
                stage: plan.stages[i].name.clone(),
                fingerprint: record_for(&plan, i, &digests).unwrap().unwrap().fingerprint(),
                content_digest: digests[&i].clone(),
                cpu: "test".into(),
                kept_from: None,
            })
            .collect();
        RunRecord { profile: "default".into(), commit: "c".into(), generated: "g".into(), stages }
    }

    fn words(text: &str, record: &RunRecord) -> Vec<(String, &'static str)> {
        let plan = parse(Path::new("m.yaml"), text, "default").unwrap();
        standings(&plan, record).into_iter().map(|(s, st)| (s, st.word())).collect()
    }

    #[test]
    fn a_record_is_current_until_a_parameter_it_was_made_with_changes() {
        let record = record_of(CHAIN);
        let current = vec![("probe/a".to_string(), "current"), ("probe/b".to_string(), "current")];
        assert_eq!(words(CHAIN, &record), current);
        // Only the changed stage is stale: its reader is taken at the recorded digest of its input.
        let changed = CHAIN.replace("value: 1", "value: 2");
        assert_eq!(words(&changed, &record), vec![("probe/a".to_string(), "other fingerprint"), ("probe/b".to_string(), "current")]);
    }

    #[test]
    fn a_stage_the_manifest_dropped_or_an_input_the_record_lacks_is_named() {
        let mut record = record_of(CHAIN);
        let renamed = CHAIN.replace("probe/b", "probe/c");
        assert_eq!(words(&renamed, &record)[1], ("probe/b".to_string(), "not in the manifest"));
        record.stages.remove(0);
        let plan = parse(Path::new("m.yaml"), CHAIN, "default").unwrap();
        assert_eq!(standings(&plan, &record), vec![("probe/b".to_string(), Standing::InputNotRecorded { input: "probe/a".into() })]);
    }
}
