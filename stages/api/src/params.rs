//! Parameter normalisation: raw manifest values → the stage's typed struct (defaults applied,
//! unknown keys and wrong types named, ranges checked) → the canonical record that is fingerprinted.

use serde::{de::DeserializeOwned, Serialize};
use serde_json::{Map, Value};

/// A stage's typed parameters. `Default` gives the value of every parameter not written in the
/// manifest; `validate` checks ranges and cross-field constraints.
pub trait Params: Serialize + DeserializeOwned + Default {
    /// Keys the canonical form leaves out while they hold their default (so that adding one keeps
    /// the bytes of every record written before it existed); still valid in a manifest.
    const OMITTED_AT_DEFAULT: &'static [&'static str] = &[];

    fn validate(&self) -> Result<(), ParamError> {
        Ok(())
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    #[error("unknown parameter `{key}`{}", suggestion.as_ref().map(|s| format!(" (did you mean `{s}`?)")).unwrap_or_default())]
    UnknownKey { key: String, suggestion: Option<String> },
    #[error("parameter `{key}`: {reason}")]
    WrongType { key: String, reason: String },
    #[error("parameter `{key}` = {value} is out of its valid range {range}")]
    OutOfRange { key: String, value: String, range: String },
    #[error("parameter `{key}`: {reason}")]
    Invalid { key: String, reason: String },
}

impl ParamError {
    /// The parameter the error is about (used to find its line in the manifest).
    pub fn key(&self) -> &str {
        match self {
            ParamError::UnknownKey { key, .. }
            | ParamError::WrongType { key, .. }
            | ParamError::OutOfRange { key, .. }
            | ParamError::Invalid { key, .. } => key,
        }
    }
}

/// Checks `lo <= value <= hi` (inclusive), naming the parameter and the range on failure.
pub fn check_range<T: PartialOrd + std::fmt::Display>(key: &str, value: T, lo: T, hi: T) -> Result<(), ParamError> {
    if value >= lo && value <= hi {
        Ok(())
    } else {
        Err(ParamError::OutOfRange { key: key.into(), value: value.to_string(), range: format!("[{lo}, {hi}]") })
    }
}

/// Checks that a `[lo, hi]` pair is a non-empty interval inside `[min, max]`.
pub fn check_interval(key: &str, v: [f64; 2], min: f64, max: f64) -> Result<(), ParamError> {
    if !(v[0].is_finite() && v[1].is_finite()) || v[0] > v[1] || v[0] < min || v[1] > max {
        return Err(ParamError::OutOfRange {
            key: key.into(),
            value: format!("[{}, {}]", v[0], v[1]),
            range: format!("a non-empty interval within [{min}, {max}]"),
        });
    }
    Ok(())
}

/// Normalises raw parameters into the complete canonical record of `P`.
///
/// Each raw key is checked on its own against the defaults, so that an error names the key at
/// fault: unknown keys get the nearest valid key suggested, wrong types say what was expected.
pub fn normalize_params<P: Params>(raw: &Map<String, Value>) -> Result<Value, ParamError> {
    let defaults = match serde_json::to_value(P::default()).expect("parameter defaults serialise") {
        Value::Object(m) => m,
        _ => panic!("parameter structs must serialise to a map"),
    };
    for (key, value) in raw {
        if !defaults.contains_key(key) && !P::OMITTED_AT_DEFAULT.contains(&key.as_str()) {
            let known = defaults.keys().map(String::as_str).chain(P::OMITTED_AT_DEFAULT.iter().copied());
            let suggestion = nearest(key, known);
            return Err(ParamError::UnknownKey { key: key.clone(), suggestion });
        }
        let mut probe = defaults.clone();
        probe.insert(key.clone(), value.clone());
        if let Err(e) = serde_json::from_value::<P>(Value::Object(probe)) {
            return Err(ParamError::WrongType { key: key.clone(), reason: strip_position(&e.to_string()) });
        }
    }
    let mut merged = defaults;
    for (key, value) in raw {
        merged.insert(key.clone(), value.clone());
    }
    let typed: P = serde_json::from_value(Value::Object(merged))
        .map_err(|e| ParamError::WrongType { key: "(combination)".into(), reason: e.to_string() })?;
    typed.validate()?;
    Ok(canonical(serde_json::to_value(&typed).expect("parameters serialise")))
}

/// Folds -0.0 into 0.0 everywhere so equal values hash equally. (serde_json's map is a BTreeMap,
/// so key order is already canonical.)
pub fn canonical(v: Value) -> Value {
    match v {
        Value::Number(n) if n.as_f64() == Some(0.0) && n.is_f64() => Value::from(0.0),
        Value::Array(a) => Value::Array(a.into_iter().map(canonical).collect()),
        Value::Object(m) => Value::Object(m.into_iter().map(|(k, v)| (k, canonical(v))).collect()),
        other => other,
    }
}

fn strip_position(msg: &str) -> String {
    msg.split(" at line ").next().unwrap_or(msg).to_string()
}

/// The candidate closest to `word` by edit distance, if it is close enough to be a plausible typo.
pub fn nearest<'a>(word: &str, candidates: impl Iterator<Item = &'a str>) -> Option<String> {
    candidates
        .map(|c| (edit_distance(word, c), c))
        .filter(|(d, c)| *d <= (c.len().max(word.len()) / 3).max(2))
        .min()
        .map(|(_, c)| c.to_string())
}

/// Levenshtein distance over chars.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Serialize, Deserialize)]
    #[serde(default, deny_unknown_fields)]
    struct P {
        steps: u64,
        rate: f64,
    }
    impl Default for P {
        fn default() -> Self {
            P { steps: 10, rate: 0.5 }
        }
    }
    impl Params for P {
        fn validate(&self) -> Result<(), ParamError> {
            check_range("rate", self.rate, 0.0, 1.0)
        }
    }

    fn raw(v: Value) -> Map<String, Value> {
        v.as_object().unwrap().clone()
    }

    /// `P` with a key added later, left out of the canonical form at its default.
    #[derive(Serialize, Deserialize)]
    #[serde(default, deny_unknown_fields)]
    struct Later {
        steps: u64,
        #[serde(skip_serializing_if = "is_true")]
        residual: bool,
    }
    fn is_true(b: &bool) -> bool {
        *b
    }
    impl Default for Later {
        fn default() -> Self {
            Later { steps: 10, residual: true }
        }
    }
    impl Params for Later {
        const OMITTED_AT_DEFAULT: &'static [&'static str] = &["residual"];
    }

    #[test]
    fn a_key_omitted_at_its_default_is_valid_and_only_its_other_values_are_recorded() {
        let before = normalize_params::<Later>(&raw(serde_json::json!({}))).unwrap();
        assert_eq!(before, serde_json::json!({"steps": 10}), "the record of a manifest that never names it");
        assert_eq!(normalize_params::<Later>(&raw(serde_json::json!({"residual": true}))).unwrap(), before);
        let off = normalize_params::<Later>(&raw(serde_json::json!({"residual": false}))).unwrap();
        assert_eq!(off, serde_json::json!({"steps": 10, "residual": false}));
        let e = normalize_params::<Later>(&raw(serde_json::json!({"residul": false}))).unwrap_err();
        assert_eq!(e, ParamError::UnknownKey { key: "residul".into(), suggestion: Some("residual".into()) });
        let e = normalize_params::<Later>(&raw(serde_json::json!({"residual": 3}))).unwrap_err();
        assert_eq!(e.key(), "residual");
    }

    #[test]
    fn defaults_fill_and_restating_a_default_changes_nothing() {
        let a = normalize_params::<P>(&raw(serde_json::json!({}))).unwrap();
        let b = normalize_params::<P>(&raw(serde_json::json!({"steps": 10}))).unwrap();
        assert_eq!(a, b);
        assert_eq!(a, serde_json::json!({"steps": 10, "rate": 0.5}));
    }

    #[test]
    fn unknown_key_suggests_nearest() {
        let e = normalize_params::<P>(&raw(serde_json::json!({"stpes": 3}))).unwrap_err();
        assert_eq!(e, ParamError::UnknownKey { key: "stpes".into(), suggestion: Some("steps".into()) });
    }

    #[test]
    fn wrong_type_names_the_key() {
        let e = normalize_params::<P>(&raw(serde_json::json!({"steps": "many"}))).unwrap_err();
        assert_eq!(e.key(), "steps");
        assert!(e.to_string().contains("invalid type"), "{e}");
    }

    #[test]
    fn out_of_range_names_range() {
        let e = normalize_params::<P>(&raw(serde_json::json!({"rate": 2.0}))).unwrap_err();
        assert_eq!(e.to_string(), "parameter `rate` = 2 is out of its valid range [0, 1]");
    }

    #[test]
    fn negative_zero_folds() {
        assert_eq!(canonical(serde_json::json!(-0.0)), serde_json::json!(0.0));
    }
}
