//! Matrix expansion: one raw stage with `matrix: {cell: [rnn, gru]}` becomes one stage per
//! combination, `{cell}` replaced in its name, inputs and parameters. A matrix value may also be a
//! mapping (`{name: lstm1, model: lstm, layers: 1}`): `{cell}` is then its `name` and
//! `{cell.model}` one of its fields.

use std::collections::BTreeMap;

use serde_yaml::Value;

use super::raw::RawStage;

/// Why a stage's matrix or parameters cannot be expanded.
#[derive(Debug, thiserror::Error)]
pub enum MatrixError {
    #[error("the matrix of `{stage}` expands to more than {MAX_COMBINATIONS} stages ({sizes})")]
    TooLarge { stage: String, sizes: String },
    #[error("matrix key `{key}` has no values")]
    NoValues { key: String },
    #[error("stage `{stage}` has a matrix but its name uses none of its keys")]
    NameUsesNoKey { stage: String },
    #[error("stage `{stage}` gives both `only` and `except`: name the profiles it belongs to, or those it is left out of")]
    OnlyAndExcept { stage: String },
    #[error(transparent)]
    Params(#[from] ParamsError),
}

/// A `params` (or defaults, or profile) block that is not a mapping of parameters.
#[derive(Debug, thiserror::Error)]
pub enum ParamsError {
    #[error("`params` must be a mapping")]
    NotAMapping,
    #[error("parameters cannot be read")]
    Unreadable(#[source] serde_json::Error),
}

/// A YAML mapping of parameters as JSON (`null` is no parameters).
pub fn params_map(v: &Value) -> Result<serde_json::Map<String, serde_json::Value>, ParamsError> {
    match serde_json::to_value(v).map_err(ParamsError::Unreadable)? {
        serde_json::Value::Object(m) => Ok(m),
        serde_json::Value::Null => Ok(serde_json::Map::new()),
        _ => Err(ParamsError::NotAMapping),
    }
}

/// A stage after matrix expansion, parameters still raw.
#[derive(Debug, Clone)]
pub struct ExpandedStage {
    pub name: String,
    /// The name as written (with placeholders), for locating it in the file.
    pub written_name: String,
    pub inputs: BTreeMap<String, Vec<String>>,
    pub params: serde_json::Map<String, serde_json::Value>,
    /// The profiles it belongs to (`only:` or `except:`).
    pub membership: Membership,
}

/// The profiles a stage belongs to, as its `only:` or `except:` names them.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Membership {
    Every,
    Only(Vec<String>),
    Except(Vec<String>),
}

impl Membership {
    /// From a stage's `only` and `except`; `None` when it gives both.
    pub fn of(only: &Option<Vec<String>>, except: &Option<Vec<String>>) -> Option<Membership> {
        match (only, except) {
            (None, None) => Some(Membership::Every),
            (Some(o), None) => Some(Membership::Only(o.clone())),
            (None, Some(e)) => Some(Membership::Except(e.clone())),
            (Some(_), Some(_)) => None,
        }
    }

    pub fn includes(&self, profile: &str) -> bool {
        match self {
            Membership::Every => true,
            Membership::Only(names) => names.iter().any(|p| p == profile),
            Membership::Except(names) => !names.iter().any(|p| p == profile),
        }
    }

    /// The profile names it gives, with the key that gives them (`only` or `except`).
    pub fn named(&self) -> Option<(&'static str, &[String])> {
        match self {
            Membership::Every => None,
            Membership::Only(names) => Some(("only", names)),
            Membership::Except(names) => Some(("except", names)),
        }
    }
}

/// Expands a raw stage into its combinations (a stage without matrix gives itself).
/// Most stages one matrix may expand to (the report's largest has four).
pub const MAX_COMBINATIONS: usize = 10_000;

pub fn expand(stage: &RawStage) -> Result<Vec<ExpandedStage>, MatrixError> {
    let membership = Membership::of(&stage.only, &stage.except).ok_or_else(|| MatrixError::OnlyAndExcept { stage: stage.name.clone() })?;
    // Counted before anything is built: 7 keys of 10 values would be 10^7 stages.
    let count = stage.matrix.values().try_fold(1usize, |n, v| n.checked_mul(v.len()).filter(|&n| n <= MAX_COMBINATIONS));
    if count.is_none() {
        let sizes: Vec<String> = stage.matrix.iter().map(|(k, v)| format!("{k}: {}", v.len())).collect();
        return Err(MatrixError::TooLarge { stage: stage.name.clone(), sizes: sizes.join(" × ") });
    }
    let mut combos: Vec<BTreeMap<String, Value>> = vec![BTreeMap::new()];
    for (key, values) in &stage.matrix {
        if values.is_empty() {
            return Err(MatrixError::NoValues { key: key.clone() });
        }
        combos = combos
            .into_iter()
            .flat_map(|c| {
                values.iter().map(move |v| {
                    let mut c = c.clone();
                    c.insert(key.clone(), v.clone());
                    c
                })
            })
            .collect();
    }
    let mut out = Vec::new();
    for combo in combos {
        let name = substitute_str(&stage.name, &combo);
        if !stage.matrix.is_empty() && name == stage.name {
            return Err(MatrixError::NameUsesNoKey { stage: stage.name.clone() });
        }
        let inputs = stage
            .inputs
            .iter()
            .map(|(slot, names)| (slot.clone(), names.names().iter().map(|n| substitute_str(n, &combo)).collect()))
            .collect();
        let params = substitute(&Value::Mapping(stage.params.clone()), &combo);
        let params = params_map(&params)?;
        out.push(ExpandedStage { name, written_name: stage.name.clone(), inputs, params, membership: membership.clone() });
    }
    Ok(out)
}

fn placeholder_text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Number(n) => n.to_string(),
        Value::Bool(b) => b.to_string(),
        other => serde_yaml::to_string(other).unwrap_or_default().trim().to_string(),
    }
}

/// Every placeholder of a combination with the value it stands for: `{k}` (a mapping's `name`)
/// and, for mappings, `{k.field}`.
fn placeholders(combo: &BTreeMap<String, Value>) -> Vec<(String, Value)> {
    let mut out = Vec::new();
    for (k, v) in combo {
        if let Value::Mapping(m) = v {
            for (field, fv) in m {
                if let Value::String(f) = field {
                    out.push((format!("{{{k}.{f}}}"), fv.clone()));
                }
            }
            out.push((format!("{{{k}}}"), m.get("name").cloned().unwrap_or(Value::Null)));
        } else {
            out.push((format!("{{{k}}}"), v.clone()));
        }
    }
    out
}

fn substitute_str(s: &str, combo: &BTreeMap<String, Value>) -> String {
    let mut s = s.to_string();
    for (p, v) in placeholders(combo) {
        s = s.replace(&p, &placeholder_text(&v));
    }
    s
}

fn substitute(v: &Value, combo: &BTreeMap<String, Value>) -> Value {
    match v {
        Value::String(s) => {
            // A string that is exactly one placeholder takes the matrix value with its type.
            for (p, val) in placeholders(combo) {
                if *s == p {
                    return val;
                }
            }
            Value::String(substitute_str(s, combo))
        }
        Value::Sequence(items) => Value::Sequence(items.iter().map(|i| substitute(i, combo)).collect()),
        Value::Mapping(m) => Value::Mapping(m.iter().map(|(k, v)| (k.clone(), substitute(v, combo))).collect()),
        other => other.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matrix_makes_one_stage_per_value_with_typed_substitution() {
        let raw: RawStage = serde_yaml::from_str(
            "name: train/cyl-{cell}\nmatrix: {cell: [rnn, gru], layers: [1, 3]}\ninputs: {data: simulate/cyl}\nparams: {model: '{cell}', layers: '{layers}', tag: 'x-{cell}'}",
        )
        .unwrap();
        let out = expand(&raw).unwrap();
        assert_eq!(out.len(), 4);
        assert_eq!(out[0].name, "train/cyl-rnn");
        assert_eq!(out[0].params["layers"], serde_json::json!(1));
        assert_eq!(out[0].params["tag"], serde_json::json!("x-rnn"));
        assert_eq!(out[3].params["model"], serde_json::json!("gru"));
        assert_eq!(out[3].inputs["data"], vec!["simulate/cyl".to_string()]);
    }

    #[test]
    fn mapping_values_give_name_and_fields() {
        let raw: RawStage = serde_yaml::from_str(
            "name: train/c-{cell}\nmatrix:\n  cell:\n    - {name: lstm1, model: lstm, layers: 1}\n    - {name: gru, model: gru, layers: 1}\nparams: {model: '{cell.model}', layers: '{cell.layers}'}",
        )
        .unwrap();
        let out = expand(&raw).unwrap();
        assert_eq!(out[0].name, "train/c-lstm1");
        assert_eq!(out[0].params["model"], serde_json::json!("lstm"));
        assert_eq!(out[0].params["layers"], serde_json::json!(1));
        assert_eq!(out[1].name, "train/c-gru");
    }
}
