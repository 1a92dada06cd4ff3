//! A serde mirror of `experiments.yaml`, exactly as written (no defaults applied, nothing checked
//! beyond the YAML shape).

use std::collections::BTreeMap;

use serde::Deserialize;
use serde_yaml::{Mapping, Value};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawManifest {
    /// Root of every random stream; each stage's seed is derived from it and the stage name.
    #[serde(default)]
    pub seed: u64,
    /// Parameter values per stage kind, applied before each stage's own.
    #[serde(default)]
    pub defaults: BTreeMap<String, Mapping>,
    pub stages: Vec<RawStage>,
    /// Profile → (stage kind, or full stage name) → parameter values laid over the stages.
    #[serde(default)]
    pub profiles: BTreeMap<String, BTreeMap<String, Mapping>>,
    /// Profile → expectations that `pipeline check` verifies.
    #[serde(default)]
    pub expectations: BTreeMap<String, Vec<super::expectations::RawExpectation>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawStage {
    /// `kind/name`, e.g. `train/cylinders-lstm3`; with a matrix, `{key}` placeholders.
    pub name: String,
    /// Input slot → the stage (or list of stages) whose outputs fill it.
    #[serde(default)]
    pub inputs: BTreeMap<String, OneOrMany>,
    #[serde(default)]
    pub params: Mapping,
    /// Key → values; one stage per combination, with `{key}` replaced in name, inputs and params.
    #[serde(default)]
    pub matrix: BTreeMap<String, Vec<Value>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum OneOrMany {
    One(String),
    Many(Vec<String>),
}

impl OneOrMany {
    pub fn names(&self) -> Vec<String> {
        match self {
            OneOrMany::One(s) => vec![s.clone()],
            OneOrMany::Many(v) => v.clone(),
        }
    }
}
