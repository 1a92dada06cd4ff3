//! Resolution: the fingerprint each stage has now, given the store, and whether it is fresh — all
//! without running anything. An artifact counts as fresh only once its files match the digests of
//! its completion record, so no command reads a damaged output.

use std::collections::BTreeMap;
use std::path::PathBuf;

use crate::error_chain::chain;
use crate::fingerprint::{reason, FingerprintRecord, StaleReason};
use crate::manifest::Plan;
use crate::registry;
use crate::store::{digest::path_digest, index, verify::verify, CompletionRecord, Store};

pub enum Resolved {
    /// Built with the current fingerprint, and its files are what its record says.
    Fresh { fingerprint: String, manifest: CompletionRecord },
    /// Built with the current fingerprint, but a file is not what its record says (`reason`): a
    /// run rebuilds it. Its dependents are resolved with the recorded content, which a rebuild
    /// of a deterministic stage gives back.
    Damaged { fingerprint: String, manifest: CompletionRecord, reason: String },
    /// Inputs known, but no complete artifact for this fingerprint.
    Stale { reason: StaleReason },
    /// Waits on inputs that are not built yet, so the fingerprint is not known.
    Blocked { waits_on: Vec<String> },
    /// An outside input cannot be read.
    Unreadable { message: String },
}

impl Resolved {
    pub fn sentence(&self) -> String {
        match self {
            Resolved::Fresh { .. } => "fresh".into(),
            Resolved::Damaged { reason, .. } => format!("damaged: {reason}; a run rebuilds it"),
            Resolved::Stale { reason, .. } => reason.sentence(),
            Resolved::Blocked { waits_on } => {
                format!("waits on {}, which will be rebuilt", waits_on.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", "))
            }
            Resolved::Unreadable { message } => message.clone(),
        }
    }
}

/// An outside input (a mesh folder, a recorded file) a stage's parameters name, which cannot be
/// read to digest it; the path is as the parameters give it.
#[derive(Debug, thiserror::Error)]
#[error("cannot read `{}`", path.display())]
pub struct UnreadableInput {
    pub path: PathBuf,
    #[source]
    pub source: std::io::Error,
}

/// The fingerprint record of stage `i`, given the content digests of its inputs.
pub fn record_for(plan: &Plan, i: usize, digests: &BTreeMap<usize, String>) -> Result<Option<FingerprintRecord>, UnreadableInput> {
    let s = &plan.stages[i];
    let mut inputs = BTreeMap::new();
    for (slot, ups) in &s.inputs {
        let mut ds = Vec::new();
        for u in ups {
            match digests.get(u) {
                Some(d) => ds.push(d.clone()),
                None => return Ok(None),
            }
        }
        inputs.insert(slot.clone(), ds);
    }
    let mut external = BTreeMap::new();
    for p in s.kind.external_inputs(&s.params) {
        let full = if p.is_absolute() { p.clone() } else { plan.dir.join(&p) };
        let d = path_digest(&full).map_err(|source| UnreadableInput { path: p.clone(), source })?;
        external.insert(p.to_string_lossy().to_string(), d);
    }
    let registration = registry::registration(s.kind.kind());
    Ok(Some(FingerprintRecord {
        kind: s.kind.kind().into(),
        code: registration.code_digest(),
        deps: registration.deps_digest(),
        device: s.kind.uses_device().then(|| plan.device.clone()),
        params: s.params.clone(),
        seed: s.seed,
        inputs,
        external,
    }))
}

/// Resolves the stages of `selection` (in dependency order).
pub fn resolve(plan: &Plan, store: &Store, selection: &[usize]) -> BTreeMap<usize, Resolved> {
    let mut digests = BTreeMap::new();
    let mut out = BTreeMap::new();
    for &i in selection {
        let s = &plan.stages[i];
        let r = match record_for(plan, i, &digests) {
            Err(e) => Resolved::Unreadable { message: chain(&e) },
            Ok(None) => Resolved::Blocked {
                waits_on: s.inputs.values().flatten().filter(|u| !digests.contains_key(*u)).map(|&u| plan.stages[u].name.clone()).collect(),
            },
            Ok(Some(record)) => {
                let fp = record.fingerprint();
                match store.complete(&record.kind, &fp) {
                    Some(manifest) => {
                        digests.insert(i, manifest.content_digest.clone());
                        match verify(&store.artifact_dir(&record.kind, &fp), &manifest) {
                            Ok(()) => Resolved::Fresh { fingerprint: fp, manifest },
                            Err(damage) => Resolved::Damaged { fingerprint: fp, manifest, reason: chain(&damage) },
                        }
                    }
                    None => {
                        let prev = index::last_built(store, &plan.profile, &s.name);
                        let reason = reason(prev.as_ref().map(|e| &e.record), &record);
                        Resolved::Stale { reason }
                    }
                }
            }
        };
        out.insert(i, r);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manifest::plan::parse;
    use proptest::prelude::*;
    use std::path::Path;

    /// Fingerprints of every stage of a manifest text, inputs standing in with fixed digests.
    fn fingerprints(text: &str) -> Vec<String> {
        let plan = parse(Path::new("m.yaml"), text, "default").unwrap();
        let digests: BTreeMap<usize, String> = (0..plan.stages.len()).map(|i| (i, format!("d-{}", plan.stages[i].name))).collect();
        plan.order.iter().map(|&i| record_for(&plan, i, &digests).unwrap().unwrap().fingerprint()).collect()
    }

    fn manifest(value: i64, sleep: u64, keys_reversed: bool, restate_default: bool) -> String {
        let mut params = vec![format!("value: {value}"), format!("sleep_ms: {sleep}")];
        if restate_default {
            params.push("fail: false".into());
        }
        if keys_reversed {
            params.reverse();
        }
        let a = format!("  - name: probe/a\n    params: {{{}}}\n", params.join(", "));
        let b = "  - name: probe/b\n    inputs: {up: probe/a}\n".to_string();
        if keys_reversed {
            format!("stages:\n{b}{a}seed: 3\n")
        } else {
            format!("seed: 3\nstages:\n{a}{b}")
        }
    }

    proptest! {
        #[test]
        fn reordering_keys_or_restating_a_default_keeps_fingerprints(value in -1000i64..1000, sleep in 0u64..100) {
            let base = fingerprints(&manifest(value, sleep, false, false));
            prop_assert_eq!(&base, &fingerprints(&manifest(value, sleep, true, false)));
            prop_assert_eq!(&base, &fingerprints(&manifest(value, sleep, false, true)));
            prop_assert_eq!(&base, &fingerprints(&manifest(value, sleep, true, true)));
        }

        #[test]
        fn changing_any_parameter_changes_the_fingerprint(value in -1000i64..1000, sleep in 0u64..100, dv in 1i64..50, ds in 1u64..50) {
            let base = fingerprints(&manifest(value, sleep, false, false));
            prop_assert_ne!(&base[0], &fingerprints(&manifest(value + dv, sleep, false, false))[0]);
            prop_assert_ne!(&base[0], &fingerprints(&manifest(value, sleep + ds, false, false))[0]);
        }
    }
}
