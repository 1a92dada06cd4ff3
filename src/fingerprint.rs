//! Fingerprints: blake3 over a canonical record of what determines a stage's outputs — kind, code
//! digest, parameters, seed, and the content digests of its inputs — and the one-sentence reason a
//! stage is stale, found by comparing records.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use serde_json::Value;

/// Everything a stage's outputs depend on. Never paths, clocks or host facts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FingerprintRecord {
    pub kind: String,
    /// Digest of the source of the crates that implement the kind.
    pub code: String,
    /// Digest of what that source is built with: the locked dependency closure of its crates,
    /// the compiler, target and cargo features (`registry::Registration::deps_digest`).
    pub deps: String,
    /// The compute device, for kinds whose results depend on it (`Stage::uses_device`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub device: Option<String>,
    pub params: Value,
    pub seed: u64,
    /// Slot → content digests of the input artifacts, in order.
    pub inputs: BTreeMap<String, Vec<String>>,
    /// Path as given → content digest, for files read from outside the store.
    #[serde(default)]
    pub external: BTreeMap<String, String>,
}

impl FingerprintRecord {
    /// The fingerprint: blake3 of the canonical JSON (serde_json maps are sorted by key).
    pub fn fingerprint(&self) -> String {
        let bytes = serde_json::to_vec(self).expect("records serialise");
        blake3::hash(&bytes).to_hex()[..32].to_string()
    }
}

/// Why a stage must run, in one sentence.
#[derive(Debug, Clone, PartialEq)]
pub enum StaleReason {
    NeverBuilt,
    CodeChanged,
    DependenciesChanged,
    DeviceChanged {
        from: String,
        to: String,
    },
    SeedChanged,
    ParamChanged {
        key: String,
        from: String,
        to: String,
    },
    ParamsChanged {
        keys: Vec<String>,
    },
    InputChanged {
        slot: String,
    },
    ExternalChanged {
        path: String,
    },
    /// The previous artifact is gone from the store (e.g. removed by `gc`).
    ArtifactMissing,
    /// The artifact is there, but its files are not what its record says.
    Damaged {
        reason: String,
    },
    Forced,
}

impl StaleReason {
    pub fn sentence(&self) -> String {
        match self {
            StaleReason::NeverBuilt => "never built".into(),
            StaleReason::CodeChanged => "its code changed".into(),
            StaleReason::DependenciesChanged => "its dependencies, compiler or build features changed".into(),
            StaleReason::DeviceChanged { from, to } => format!("its device changed from {from} to {to}"),
            StaleReason::SeedChanged => "its seed changed".into(),
            StaleReason::ParamChanged { key, from, to } => format!("parameter `{key}` changed from {from} to {to}"),
            StaleReason::ParamsChanged { keys } => {
                format!("parameters {} changed", keys.iter().map(|k| format!("`{k}`")).collect::<Vec<_>>().join(", "))
            }
            StaleReason::InputChanged { slot } => format!("the contents of input `{slot}` changed"),
            StaleReason::ExternalChanged { path } => format!("the contents of `{path}` changed"),
            StaleReason::ArtifactMissing => "its last artifact is no longer in the store".into(),
            StaleReason::Damaged { reason } => format!("{reason}; rebuilding it"),
            StaleReason::Forced => "forced".into(),
        }
    }
}

/// A value as shown in a stale reason: at most 60 characters (cut on a character, never inside
/// one).
fn short(v: &Value) -> String {
    let s = v.to_string();
    if s.chars().count() > 60 {
        format!("{}…", s.chars().take(57).collect::<String>())
    } else {
        s
    }
}

/// The reason the current record differs from the one last built under this stage name.
pub fn reason(previous: Option<&FingerprintRecord>, current: &FingerprintRecord) -> StaleReason {
    let Some(prev) = previous else { return StaleReason::NeverBuilt };
    if prev.kind != current.kind || prev.code != current.code {
        return StaleReason::CodeChanged;
    }
    if prev.deps != current.deps {
        return StaleReason::DependenciesChanged;
    }
    if prev.device != current.device {
        let show = |d: &Option<String>| d.clone().unwrap_or_else(|| "none".into());
        return StaleReason::DeviceChanged { from: show(&prev.device), to: show(&current.device) };
    }
    if prev.params != current.params {
        let empty = serde_json::Map::new();
        let (a, b) = (prev.params.as_object().unwrap_or(&empty), current.params.as_object().unwrap_or(&empty));
        let keys: Vec<String> = a
            .keys()
            .chain(b.keys())
            .filter(|k| a.get(*k) != b.get(*k))
            .cloned()
            .collect::<std::collections::BTreeSet<_>>()
            .into_iter()
            .collect();
        if let [key] = keys.as_slice() {
            let show = |v: Option<&Value>| v.map(short).unwrap_or_else(|| "(unset)".into());
            return StaleReason::ParamChanged { key: key.clone(), from: show(a.get(key)), to: show(b.get(key)) };
        }
        return StaleReason::ParamsChanged { keys };
    }
    if prev.seed != current.seed {
        return StaleReason::SeedChanged;
    }
    for (slot, digests) in &current.inputs {
        if prev.inputs.get(slot) != Some(digests) {
            return StaleReason::InputChanged { slot: slot.clone() };
        }
    }
    for (path, digest) in &current.external {
        if prev.external.get(path) != Some(digest) {
            return StaleReason::ExternalChanged { path: path.clone() };
        }
    }
    StaleReason::ArtifactMissing
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn record(params: Value) -> FingerprintRecord {
        FingerprintRecord {
            kind: "train".into(),
            code: "c".into(),
            deps: "d".into(),
            device: Some("cpu".into()),
            params,
            seed: 1,
            inputs: BTreeMap::new(),
            external: BTreeMap::new(),
        }
    }

    #[test]
    fn one_changed_parameter_is_named_with_both_values() {
        let r = reason(Some(&record(json!({"steps": 2000, "lr": 1}))), &record(json!({"steps": 4000, "lr": 1})));
        assert_eq!(r.sentence(), "parameter `steps` changed from 2000 to 4000");
    }

    #[test]
    fn long_non_ascii_values_are_cut_on_a_character() {
        let long = "é".repeat(80);
        let r = reason(Some(&record(json!({"label": "a"}))), &record(json!({"label": long})));
        let sentence = r.sentence();
        assert!(sentence.ends_with("…"), "{sentence}");
        assert!(sentence.contains(&"é".repeat(56)), "{sentence}");
    }

    #[test]
    fn fingerprint_depends_on_every_field() {
        let base = record(json!({"steps": 1}));
        let mut other = base.clone();
        other.seed = 2;
        assert_ne!(base.fingerprint(), other.fingerprint());
        let mut other = base.clone();
        other.inputs.insert("data".into(), vec!["x".into()]);
        assert_ne!(base.fingerprint(), other.fingerprint());
        let mut other = base.clone();
        other.deps = "e".into();
        assert_ne!(base.fingerprint(), other.fingerprint());
        let mut other = base.clone();
        other.device = Some("cuda:0".into());
        assert_ne!(base.fingerprint(), other.fingerprint());
        assert_eq!(base.fingerprint(), base.clone().fingerprint());
    }

    #[test]
    fn a_dependency_or_device_change_is_named() {
        let base = record(json!({}));
        let mut other = base.clone();
        other.deps = "e".into();
        assert_eq!(reason(Some(&base), &other).sentence(), "its dependencies, compiler or build features changed");
        let mut other = base.clone();
        other.device = Some("cuda:0".into());
        assert_eq!(reason(Some(&base), &other).sentence(), "its device changed from cpu to cuda:0");
    }
}
