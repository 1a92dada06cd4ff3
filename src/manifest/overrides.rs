//! `--set SCOPE.KEY=VALUE` on the command line: one parameter of every stage of a kind
//! (`train.steps=5000`) or of one stage and its replicates (`train/cylinders-gru.steps=5000`),
//! laid over the manifest and profile as a last layer. Nested keys are dotted
//! (`shapes.cylinder.radius=[0.1,0.2]`); values are YAML (`1e-5`, `true`, `[1, 2]`, `text`).

use super::plan::nearest;
use serde_json::{Map, Value};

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

/// Why a `--set` was refused; each names the override as given (`text`).
#[derive(Debug, thiserror::Error)]
pub enum OverrideError {
    /// No `=`, or an empty key (`train..steps=1`).
    #[error("`--set {text}`: expected SCOPE.KEY=VALUE, e.g. `train.steps=5000` or `train/cylinders-gru.steps=5000`")]
    Syntax { text: String },
    /// What comes before the key is neither a kind nor a stage.
    #[error("`--set {text}`: `{scope}` is neither a stage kind nor a stage{}", did_you_mean(suggestion))]
    UnknownScope { text: String, scope: String, suggestion: Option<String> },
    #[error("`--set {text}`: unknown stage kind `{kind}`")]
    UnknownKind { text: String, kind: String },
    #[error("`--set {text}`: the value is not YAML")]
    NotYaml {
        text: String,
        #[source]
        source: serde_yaml::Error,
    },
    /// YAML that JSON cannot hold (a mapping with non-string keys, say).
    #[error("`--set {text}`: the value cannot be a parameter")]
    NotAParameter {
        text: String,
        #[source]
        source: serde_json::Error,
    },
    #[error("`--set {text}`: no value after `=` (write `null` to unset a parameter)")]
    NoValue { text: String },
    /// `.nan` or `.inf` (which a parameter would read as `null`), at `at` inside the value.
    #[error("`--set {text}`: {} is not a finite number (`.nan` and `.inf` are not accepted)", if at.is_empty() { "the value".to_string() } else { format!("`{at}`") })]
    NotFinite { text: String, at: String },
    /// A dotted key goes through a parameter that holds a value, not keys.
    #[error("`--set {text}`: `{parent}` is not a mapping, so it has no key `{key}`")]
    NotAMapping { text: String, parent: String, key: String },
    /// The stage's kind refused the parameters the override made.
    #[error("`--set {text}`: stage `{stage}`")]
    Refused {
        text: String,
        stage: String,
        #[source]
        source: stage_api::ParamError,
    },
}

/// `; did you mean `x`?` when there is a near name.
fn did_you_mean(suggestion: &Option<String>) -> String {
    suggestion.as_ref().map(|s| format!("; did you mean `{s}`?")).unwrap_or_default()
}

/// Parses `text` against the known kinds and stage names. The scope is the longest known kind or
/// stage name followed by `.` (stage names may themselves hold dots).
pub fn parse<'a>(text: &str, kinds: &[&'a str], stages: &[&'a str]) -> Result<Override, OverrideError> {
    let syntax = || OverrideError::Syntax { text: text.to_string() };
    let (lhs, rhs) = text.split_once('=').ok_or_else(syntax)?;
    let scope = kinds
        .iter()
        .chain(stages)
        .filter(|s| lhs.len() > s.len() + 1 && lhs.starts_with(**s) && lhs.as_bytes()[s.len()] == b'.')
        .max_by_key(|s| s.len())
        .copied();
    let Some(scope) = scope else {
        let first = lhs.rsplit_once('.').map(|(s, _)| s).unwrap_or(lhs);
        let suggestion = nearest(first, kinds.iter().chain(stages).copied());
        return Err(OverrideError::UnknownScope { text: text.to_string(), scope: first.to_string(), suggestion });
    };
    let path: Vec<String> = lhs[scope.len() + 1..].split('.').map(str::to_string).collect();
    if path.iter().any(String::is_empty) {
        return Err(syntax());
    }
    let yaml: serde_yaml::Value = serde_yaml::from_str(rhs).map_err(|source| OverrideError::NotYaml { text: text.to_string(), source })?;
    // JSON has no NaN or infinity: they would become `null`, "use the default".
    if let Some(at) = super::limits::first_non_finite(&yaml, "") {
        return Err(OverrideError::NotFinite { text: text.to_string(), at });
    }
    let value = serde_json::to_value(yaml).map_err(|source| OverrideError::NotAParameter { text: text.to_string(), source })?;
    // An empty value is YAML's null: say so rather than set a parameter to null by accident.
    if rhs.trim().is_empty() {
        return Err(OverrideError::NoValue { text: text.to_string() });
    }
    Ok(Override { scope: scope.to_string(), path, value, text: text.to_string() })
}

/// Sets the override's value in `params`, creating nested maps as needed.
pub fn apply(o: &Override, params: &mut Map<String, Value>) -> Result<(), OverrideError> {
    let mut map = params;
    for (i, key) in o.path.iter().enumerate() {
        if i + 1 == o.path.len() {
            map.insert(key.clone(), o.value.clone());
            return Ok(());
        }
        let entry = map.entry(key.clone()).or_insert_with(|| Value::Object(Map::new()));
        map = entry.as_object_mut().ok_or_else(|| OverrideError::NotAMapping {
            text: o.text.clone(),
            parent: o.path[..=i].join("."),
            key: o.path[i + 1].clone(),
        })?;
    }
    unreachable!("paths are not empty")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error_chain::chain;

    const KINDS: [&str; 2] = ["train", "shapes"];
    const STAGES: [&str; 2] = ["train/cylinders-gru", "train/a.b"];

    #[test]
    fn scopes_keys_and_values_are_read() {
        let o = parse("train.steps=5000", &KINDS, &STAGES).unwrap();
        assert_eq!(
            (o.scope.as_str(), o.path.clone(), o.value.clone(), o.is_kind()),
            ("train", vec!["steps".to_string()], Value::from(5000), true)
        );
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
        let text = |e: OverrideError| chain(&e);
        assert!(matches!(parse("train.steps", &KINDS, &STAGES), Err(OverrideError::Syntax { text }) if text == "train.steps"));
        assert!(text(parse("train.steps", &KINDS, &STAGES).unwrap_err()).contains("SCOPE.KEY=VALUE"));
        assert!(matches!(parse("train..steps=1", &KINDS, &STAGES), Err(OverrideError::Syntax { .. })));
        let e = parse("trian.steps=3", &KINDS, &STAGES).unwrap_err();
        assert!(matches!(&e, OverrideError::UnknownScope { scope, suggestion: Some(s), .. } if scope == "trian" && s == "train"), "{e:?}");
        assert_eq!(text(e), "`--set trian.steps=3`: `trian` is neither a stage kind nor a stage; did you mean `train`?");
        assert!(matches!(parse("train.steps=", &KINDS, &STAGES), Err(OverrideError::NoValue { .. })));
        assert_eq!(
            text(parse("train.lr=.nan", &KINDS, &STAGES).unwrap_err()),
            "`--set train.lr=.nan`: the value is not a finite number (`.nan` and `.inf` are not accepted)"
        );
        assert_eq!(
            text(parse("shapes.cylinder.radius=[0.1, -.inf]", &KINDS, &STAGES).unwrap_err()),
            "`--set shapes.cylinder.radius=[0.1, -.inf]`: `1` is not a finite number (`.nan` and `.inf` are not accepted)"
        );
        let o = parse("train.steps.inner=1", &KINDS, &STAGES).unwrap();
        let mut m = serde_json::json!({"steps": 5}).as_object().unwrap().clone();
        let e = apply(&o, &mut m).unwrap_err();
        assert!(matches!(&e, OverrideError::NotAMapping { parent, key, .. } if parent == "steps" && key == "inner"), "{e:?}");
        assert_eq!(text(e), "`--set train.steps.inner=1`: `steps` is not a mapping, so it has no key `inner`");
    }

    #[test]
    fn a_value_that_is_not_yaml_keeps_the_parser_s_reason() {
        let e = parse("train.steps=[1", &KINDS, &STAGES).unwrap_err();
        let OverrideError::NotYaml { source, .. } = &e else { panic!("not YAML: {e:?}") };
        let said = source.to_string();
        assert!(!said.is_empty());
        // The reason is printed once, after the override it is about.
        assert_eq!(chain(&e), format!("`--set train.steps=[1`: the value is not YAML: {said}"));
    }
}
