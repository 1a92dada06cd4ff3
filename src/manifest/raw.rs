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
    #[serde(default, deserialize_with = "unique_map")]
    pub defaults: BTreeMap<String, Mapping>,
    pub stages: Vec<RawStage>,
    /// Profile → (stage kind, or full stage name) → parameter values laid over the stages.
    #[serde(default, deserialize_with = "unique_nested")]
    pub profiles: BTreeMap<String, BTreeMap<String, Mapping>>,
    /// Profile → expectations that `pipeline check` verifies.
    #[serde(default, deserialize_with = "unique_map")]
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
    /// The profiles the stage belongs to (say `[smoke, studies]` for a study too costly for
    /// `default`); absent, every profile.
    #[serde(default)]
    pub only: Option<Vec<String>>,
    /// The profiles it is left out of (say `[default]` for a stage every other profile builds);
    /// absent, none. A stage gives `only` or `except`, not both.
    #[serde(default)]
    pub except: Option<Vec<String>>,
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

/// A mapping whose keys must be distinct (serde's maps would keep the last of two silently).
struct Unique<V>(BTreeMap<String, V>);

impl<'de, V: Deserialize<'de>> Deserialize<'de> for Unique<V> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visit<V>(std::marker::PhantomData<V>);
        impl<'de, V: Deserialize<'de>> serde::de::Visitor<'de> for Visit<V> {
            type Value = Unique<V>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a mapping")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let mut out = BTreeMap::new();
                while let Some(key) = map.next_key::<String>()? {
                    if out.contains_key(&key) {
                        return Err(serde::de::Error::custom(format!("duplicate key `{key}`")));
                    }
                    let value = map.next_value()?;
                    out.insert(key, value);
                }
                Ok(Unique(out))
            }
        }
        d.deserialize_map(Visit(std::marker::PhantomData))
    }
}

fn unique_map<'de, D: serde::Deserializer<'de>, V: Deserialize<'de>>(d: D) -> Result<BTreeMap<String, V>, D::Error> {
    Ok(Unique::deserialize(d)?.0)
}

fn unique_nested<'de, D: serde::Deserializer<'de>, V: Deserialize<'de>>(d: D) -> Result<BTreeMap<String, BTreeMap<String, V>>, D::Error> {
    Ok(Unique::<Unique<V>>::deserialize(d)?.0.into_iter().map(|(k, v)| (k, v.0)).collect())
}
