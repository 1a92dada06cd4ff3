//! `--set SCOPE.KEY=VALUE` on the command line: one parameter of every stage of a kind
//! (`train.steps=5000`) or of one stage and its replicates (`train/cylinders-gru.steps=5000`),
//! laid over the manifest and profile as a last layer. Nested keys are dotted
//! (`shapes.cylinder.radius=[0.1,0.2]`); values are YAML (`1e-5`, `true`, `[1, 2]`, `text`).

use serde_json::{Map, Value};
use super::plan::nearest;

/// One parsed `--set`.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// A stage kind, or a stage name as the manifest expands it (without `@N`).
    pub scope: String,
    /// The parameter and, for nested ones, the keys inside it.
    pub path: Vec<String>,
    pub value: Value,
    /// As given, for messages and provenance.
    pub text: String,
}

impl Override {
    pub fn is_kind(&self) -> bool {
        !self.scope.contains('/')
    }
    /// The top-level parameter it sets.
    pub fn key(&self) -> &str {
        &self.path[0]
    }
}

/// Parses `text` against the known kinds and stage names. The scope is the longest known kind or
/// stage name followed by `.` (stage names may themselves hold dots).
pub fn parse<'a>(text: &str, kinds: &[&'a str], stages: &[&'a str]) -> Result<Override, String> {
    let usage = || format!("`--set {text}`: expected SCOPE.KEY=VALUE, e.g. `train.steps=5000` or `train/cylinders-gru.steps=5000`");
    let (lhs, rhs) = text.split_once('=').ok_or_else(usage)?;
    let scope = kinds
        .iter()
        .chain(stages)
        .filter(|s| lhs.len() > s.len() + 1 && lhs.starts_with(**s) && lhs.as_bytes()[s.len()] == b'.')
        .max_by_key(|s| s.len())
        .copied();
    let Some(scope) = scope else {
        let first = lhs.rsplit_once('.').map(|(s, _)| s).unwrap_or(lhs);
        let hint = nearest(first, kinds.iter().chain(stages).copied()).map(|s| format!("; did you mean `{s}`?")).unwrap_or_default();
        return Err(format!("`--set {text}`: `{first}` is neither a stage kind nor a stage{hint}"));
    };
    let path: Vec<String> = lhs[scope.len() + 1..].split('.').map(str::to_string).collect();
    if path.iter().any(String::is_empty) {
        return Err(usage());
    }
    let yaml: serde_yaml::Value =
        serde_yaml::from_str(rhs).map_err(|e| format!("`--set {text}`: the value is not YAML: {e}"))?;
    let value = serde_json::to_value(yaml).map_err(|e| format!("`--set {text}`: the value cannot be a parameter: {e}"))?;
    // An empty value is YAML's null: say so rather than set a parameter to null by accident.
    if rhs.trim().is_empty() {
        return Err(format!("`--set {text}`: no value after `=` (write `null` to unset a parameter)"));
    }
    Ok(Override { scope: scope.to_string(), path, value, text: text.to_string() })
}

/// Sets the override's value in `params`, creating nested maps as needed.
pub fn apply(o: &Override, params: &mut Map<String, Value>) -> Result<(), String> {
    let mut map = params;
    for (i, key) in o.path.iter().enumerate() {
        if i + 1 == o.path.len() {
            map.insert(key.clone(), o.value.clone());
            return Ok(());
        }
        let entry = map.entry(key.clone()).or_insert_with(|| Value::Object(Map::new()));
        map = entry.as_object_mut().ok_or_else(|| {
            format!("`--set {}`: `{}` is not a mapping, so it has no key `{}`", o.text, o.path[..=i].join("."), o.path[i + 1])
        })?;
    }
    unreachable!("paths are not empty")
}

#[cfg(test)]
mod tests {
    use super::*;

    const KINDS: [&str; 2] = ["train", "shapes"];
    const STAGES: [&str; 2] = ["train/cylinders-gru", "train/a.b"];

    #[test]
    fn scopes_keys_and_values_are_read() {
        let o = parse("train.steps=5000", &KINDS, &STAGES).unwrap();
        assert_eq!((o.scope.as_str(), o.path.clone(), o.value.clone(), o.is_kind()), ("train", vec!["steps".to_string()], Value::from(5000), true));
        let o = parse("train/cylinders-gru.lr_end=1e-5", &KINDS, &STAGES).unwrap();
        assert_eq!((o.scope.as_str(), o.value.as_f64(), o.is_kind()), ("train/cylinders-gru", Some(1e-5), false));
        // The longest scope wins: a stage name with a dot.
        let o = parse("train/a.b.heading_frame=true", &KINDS, &STAGES).unwrap();
        assert_eq!((o.scope.as_str(), o.key(), o.value.clone()), ("train/a.b", "heading_frame", Value::Bool(true)));
        let o = parse("shapes.cylinder.radius=[0.1, 0.2]", &KINDS, &STAGES).unwrap();
        assert_eq!(o.path, vec!["cylinder", "radius"]);
        let mut m = serde_json::json!({"cylinder": {"height": [1, 2]}}).as_object().unwrap().clone();
        apply(&o, &mut m).unwrap();
        assert_eq!(Value::Object(m), serde_json::json!({"cylinder": {"height": [1, 2], "radius": [0.1, 0.2]}}));
    }

    #[test]
    fn bad_overrides_say_what_was_expected() {
        assert!(parse("train.steps", &KINDS, &STAGES).unwrap_err().contains("SCOPE.KEY=VALUE"));
        assert!(parse("trian.steps=3", &KINDS, &STAGES).unwrap_err().contains("did you mean `train`?"));
        assert!(parse("train.steps=", &KINDS, &STAGES).unwrap_err().contains("no value"));
        assert!(parse("train..steps=1", &KINDS, &STAGES).is_err());
        let o = parse("train.steps.inner=1", &KINDS, &STAGES).unwrap();
        let mut m = serde_json::json!({"steps": 5}).as_object().unwrap().clone();
        assert!(apply(&o, &mut m).unwrap_err().contains("`steps` is not a mapping"));
    }
}
