//! Matrix expansion: one raw stage with `matrix: {cell: [rnn, gru]}` becomes one stage per
//! combination, `{cell}` replaced in its name, inputs and parameters. A matrix value may also be a
//! mapping (`{name: lstm1, model: lstm, layers: 1}`): `{cell}` is then its `name` and
//! `{cell.model}` one of its fields.

use std::collections::BTreeMap;

use serde_yaml::Value;

use super::raw::RawStage;

/// A stage after matrix expansion, parameters still raw.
#[derive(Debug, Clone)]
pub struct ExpandedStage {
    pub name: String,
    /// The name as written (with placeholders), for locating it in the file.
    pub written_name: String,
    pub inputs: BTreeMap<String, Vec<String>>,
    pub params: serde_json::Map<String, serde_json::Value>,
}

/// Expands a raw stage into its combinations (a stage without matrix gives itself).
/// Most stages one matrix may expand to (the report's largest has four).
pub const MAX_COMBINATIONS: usize = 10_000;

pub fn expand(stage: &RawStage) -> Result<Vec<ExpandedStage>, String> {
    // Counted before anything is built: 7 keys of 10 values would be 10^7 stages.
    let count = stage.matrix.values().try_fold(1usize, |n, v| n.checked_mul(v.len()).filter(|&n| n <= MAX_COMBINATIONS));
    if count.is_none() {
        let sizes: Vec<String> = stage.matrix.iter().map(|(k, v)| format!("{k}: {}", v.len())).collect();
        return Err(format!(
            "the matrix of `{}` expands to more than {MAX_COMBINATIONS} stages ({})",
            stage.name,
            sizes.join(" × ")
        ));
    }
    let mut combos: Vec<BTreeMap<String, Value>> = vec![BTreeMap::new()];
    for (key, values) in &stage.matrix {
        if values.is_empty() {
            return Err(format!("matrix key `{key}` has no values"));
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
            return Err(format!("stage `{}` has a matrix but its name uses none of its keys", stage.name));
        }
        let inputs = stage
            .inputs
            .iter()
            .map(|(slot, names)| (slot.clone(), names.names().iter().map(|n| substitute_str(n, &combo)).collect()))
            .collect();
        let params = substitute(&Value::Mapping(stage.params.clone()), &combo);
        let params = match serde_json::to_value(&params) {
            Ok(serde_json::Value::Object(m)) => m,
            Ok(serde_json::Value::Null) => serde_json::Map::new(),
            Ok(_) => return Err("`params` must be a mapping".into()),
            Err(e) => return Err(format!("parameters cannot be read: {e}")),
        };
        out.push(ExpandedStage { name, written_name: stage.name.clone(), inputs, params });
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
