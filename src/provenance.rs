//! `reports/provenance.json`: every stage of the run that wrote `reports/`, with its fingerprint
//! and the content digest of its outputs, and the comparison `check` makes between that record
//! and a store (the proof that a rerun elsewhere produced the same bytes).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::manifest::Plan;
use crate::resolve::Resolved;
use crate::store::digest::{combined, file_digest};
use crate::store::publish::is_run_log;
use crate::store::{CompletionRecord, Store, COMPLETION_FILE};

/// Its name inside the reports folder.
pub const FILE: &str = "provenance.json";

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct RunRecord {
    pub profile: String,
    pub commit: String,
    pub generated: String,
    /// In the plan's order (inputs before the stages that read them).
    pub stages: Vec<StageRecord>,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct StageRecord {
    pub stage: String,
    pub fingerprint: String,
    /// The digest over every output but logs, as the store's `manifest.json` has it.
    pub content_digest: String,
    /// CPU model of the machine that built it (informative, never compared).
    pub cpu: String,
    /// The commit of an earlier run this entry was kept from, where a later run that rebuilt
    /// only some of the reports wrote the record (`RunRecord::keep_unbuilt`); absent when the
    /// stage is the record's own run's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kept_from: Option<String>,
}

/// A provenance record that exists but cannot be used; each names its file.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("{}", path.display())]
    Unreadable {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}", path.display())]
    Invalid {
        path: PathBuf,
        #[source]
        source: serde_json::Error,
    },
}

impl RunRecord {
    /// The record of the stages `built` in a run of `plan`.
    pub fn of_run(plan: &Plan, built: &BTreeMap<usize, CompletionRecord>, commit: String, generated: String) -> Self {
        let stages = plan
            .order
            .iter()
            .filter_map(|i| built.get(i).map(|m| (i, m)))
            .map(|(&i, m)| StageRecord {
                stage: plan.stages[i].name.clone(),
                fingerprint: m.fingerprint.clone(),
                content_digest: m.content_digest.clone(),
                cpu: m.provenance.cpu.clone(),
                kept_from: None,
            })
            .collect();
        RunRecord { profile: plan.profile.clone(), commit, generated, stages }
    }

    /// Adds the entries of `earlier` (a record of the same profile that this run's reports
    /// replace) for the stages of `plan` this run did not build, each marked with the commit it
    /// was kept from, so a run that rebuilds only some of the reports leaves the others' record
    /// in place instead of dropping it. Entries of stages the plan no longer has are dropped; the
    /// result is in the plan's order.
    pub fn keep_unbuilt(&mut self, plan: &Plan, earlier: RunRecord) {
        if earlier.profile != self.profile {
            return;
        }
        let position: BTreeMap<&str, usize> = plan.order.iter().enumerate().map(|(k, &i)| (plan.stages[i].name.as_str(), k)).collect();
        let built: std::collections::BTreeSet<String> = self.stages.iter().map(|s| s.stage.clone()).collect();
        for mut s in earlier.stages {
            if built.contains(&s.stage) || !position.contains_key(s.stage.as_str()) {
                continue;
            }
            s.kept_from.get_or_insert_with(|| earlier.commit.clone());
            self.stages.push(s);
        }
        self.stages.sort_by_key(|s| position.get(s.stage.as_str()).copied().unwrap_or(usize::MAX));
    }

    /// Whether the record was made from a tree with uncommitted changes, which no commit
    /// reproduces.
    pub fn is_dirty(&self) -> bool {
        self.commit.ends_with(crate::store::record::DIRTY_SUFFIX)
    }

    /// The stages the record keeps from other runs (`keep_unbuilt`), in its order.
    pub fn kept_stages(&self) -> Vec<&str> {
        self.stages.iter().filter(|s| s.kept_from.is_some()).map(|s| s.stage.as_str()).collect()
    }

    /// Why the record is not one run of one committed tree, one clause each (empty if it is):
    /// what `check --strict` and `check --record-only` refuse besides stages that differ.
    pub fn trust_problems(&self) -> Vec<String> {
        let mut problems = Vec::new();
        if self.is_dirty() {
            problems.push("it was made from an uncommitted tree".to_string());
        }
        let kept = self.kept_stages().len();
        if kept > 0 {
            problems.push(format!("it keeps {kept} stage(s) from other runs"));
        }
        problems
    }

    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        let mut text = serde_json::to_string_pretty(self).expect("records serialise");
        text.push('\n');
        crate::regular_file::write_replacing(&dir.join(FILE), text)
    }

    /// The record in `dir`, `None` if there is none; an unreadable one is an error naming it.
    pub fn read(dir: &Path) -> Result<Option<Self>, RecordError> {
        let path = dir.join(FILE);
        match crate::regular_file::read_to_string(&path, crate::regular_file::RECORD_LIMIT) {
            Ok(text) => serde_json::from_str(&text).map(Some).map_err(|source| RecordError::Invalid { path, source }),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(source) => Err(RecordError::Unreadable { path, source }),
        }
    }
}

/// How a store's artifact of a stage stands against the record.
#[derive(Debug, Clone, PartialEq)]
pub enum Agreement {
    /// Same fingerprint, and the outputs' bytes hash to the recorded digest.
    Identical,
    /// Same fingerprint (code, parameters, inputs), different output bytes.
    DifferentBytes { recorded: String, actual: String },
    /// The stage's fingerprint is not the recorded one: code, parameters or inputs differ.
    OtherFingerprint { recorded: String, actual: String },
    /// The stage is not built in the store, or no longer in the manifest: why.
    NotBuilt(String),
}

impl Agreement {
    pub fn word(&self) -> &'static str {
        match self {
            Agreement::Identical => "identical",
            Agreement::DifferentBytes { .. } => "same fingerprint, different bytes",
            Agreement::OtherFingerprint { .. } => "other fingerprint",
            Agreement::NotBuilt(_) => "not built",
        }
    }
}

/// The digest of an artifact's outputs as they are on disk now (not as its manifest says).
pub fn actual_content_digest(dir: &Path, manifest: &CompletionRecord) -> std::io::Result<String> {
    let mut content = BTreeMap::new();
    for rel in manifest.files.keys().filter(|f| *f != COMPLETION_FILE && !is_run_log(f)) {
        content.insert(rel.clone(), file_digest(&dir.join(rel))?);
    }
    Ok(combined(&content))
}

/// Each recorded stage, in the record's order, against `store` under `plan` (its stages
/// `resolved` there).
pub fn compare(record: &RunRecord, plan: &Plan, store: &Store, resolved: &BTreeMap<usize, Resolved>) -> Vec<(String, Agreement)> {
    let by_name: BTreeMap<&str, usize> = plan.stages.iter().enumerate().map(|(i, s)| (s.name.as_str(), i)).collect();
    record
        .stages
        .iter()
        .map(|r| {
            let agreement = match by_name.get(r.stage.as_str()).and_then(|i| resolved.get(i).map(|res| (i, res))) {
                // A damaged artifact is compared too: its bytes are what part from the record.
                Some((&i, Resolved::Fresh { fingerprint, manifest } | Resolved::Damaged { fingerprint, manifest, .. })) => {
                    if *fingerprint != r.fingerprint {
                        Agreement::OtherFingerprint { recorded: r.fingerprint.clone(), actual: fingerprint.clone() }
                    } else {
                        let dir = store.artifact_dir(plan.stages[i].kind.kind(), fingerprint);
                        let actual = actual_content_digest(&dir, manifest).unwrap_or_else(|e| format!("unreadable ({e})"));
                        if actual == r.content_digest {
                            Agreement::Identical
                        } else {
                            Agreement::DifferentBytes { recorded: r.content_digest.clone(), actual }
                        }
                    }
                }
                Some((_, other)) => Agreement::NotBuilt(other.sentence()),
                None => Agreement::NotBuilt("no such stage in the manifest".into()),
            };
            (r.stage.clone(), agreement)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error_chain::chain;

    #[test]
    fn no_record_is_none_and_a_broken_one_names_its_file_and_the_parser_s_reason() {
        let dir = tempfile::tempdir().unwrap();
        assert!(RunRecord::read(dir.path()).unwrap().is_none());
        std::fs::write(dir.path().join(FILE), "{\"profile\": 1}").unwrap();
        let e = RunRecord::read(dir.path()).unwrap_err();
        let RecordError::Invalid { path, source } = &e else { panic!("invalid: {e:?}") };
        assert_eq!(path, &dir.path().join(FILE));
        assert_eq!(chain(&e), format!("{}: {source}", path.display()));
        assert!(chain(&e).contains("invalid type: integer `1`"), "{}", chain(&e));
    }
}
