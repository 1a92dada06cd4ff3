//! Checks a JSON value against one of the schemas in `schemas/` (the JSON Schema keywords those
//! files use: type, const, enum, required, properties, additionalProperties, items, anyOf,
//! minimum), naming the path of the first mismatch.

use serde_json::Value;

/// The schema `schemas/<name>.json`.
pub fn load(name: &str) -> Value {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("schemas").join(format!("{name}.json"));
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))).unwrap()
}

fn type_matches(t: &str, v: &Value) -> bool {
    match t {
        "null" => v.is_null(),
        "boolean" => v.is_boolean(),
        "string" => v.is_string(),
        "integer" => v.is_i64() || v.is_u64(),
        "number" => v.is_number(),
        "array" => v.is_array(),
        "object" => v.is_object(),
        other => panic!("schema type `{other}` is not one this checker knows"),
    }
}

/// `Err(path: why)` at the first place `v` breaks `schema`.
pub fn check(schema: &Value, v: &Value, path: &str) -> Result<(), String> {
    let fail = |why: String| Err(format!("{}: {why}", if path.is_empty() { "(root)" } else { path }));
    if let Some(t) = schema.get("type") {
        let types: Vec<&str> = match t {
            Value::String(s) => vec![s.as_str()],
            Value::Array(a) => a.iter().filter_map(Value::as_str).collect(),
            _ => panic!("bad `type` in schema"),
        };
        if !types.iter().any(|t| type_matches(t, v)) {
            return fail(format!("expected {types:?}, got {v}"));
        }
    }
    if let Some(c) = schema.get("const") {
        if c != v {
            return fail(format!("expected {c}, got {v}"));
        }
    }
    if let Some(Value::Array(options)) = schema.get("enum") {
        if !options.contains(v) {
            return fail(format!("{v} is not one of {options:?}"));
        }
    }
    if let (Some(min), Some(x)) = (schema.get("minimum").and_then(Value::as_f64), v.as_f64()) {
        if x < min {
            return fail(format!("{x} is below {min}"));
        }
    }
    if let Some(Value::Array(any)) = schema.get("anyOf") {
        if !any.iter().any(|s| check(s, v, path).is_ok()) {
            return fail(format!("{v} matches none of the alternatives"));
        }
    }
    if let Value::Object(map) = v {
        for key in schema.get("required").and_then(Value::as_array).into_iter().flatten() {
            if !map.contains_key(key.as_str().unwrap()) {
                return fail(format!("missing `{}`", key.as_str().unwrap()));
            }
        }
        let props = schema.get("properties").and_then(Value::as_object);
        for (k, x) in map {
            let sub = format!("{path}.{k}");
            match (props.and_then(|p| p.get(k)), schema.get("additionalProperties")) {
                (Some(s), _) => check(s, x, &sub)?,
                (None, Some(Value::Bool(false))) => return fail(format!("unexpected key `{k}`")),
                (None, Some(s @ Value::Object(_))) => check(s, x, &sub)?,
                (None, _) => {}
            }
        }
    }
    if let (Some(items), Value::Array(a)) = (schema.get("items"), v) {
        for (i, x) in a.iter().enumerate() {
            check(items, x, &format!("{path}[{i}]"))?;
        }
    }
    Ok(())
}

/// Panics with the first mismatch between `v` and `schemas/<name>.json`.
pub fn assert_matches(name: &str, v: &Value) {
    if let Err(e) = check(&load(name), v, "") {
        panic!("output does not match schemas/{name}.json at {e}\n{v:#}");
    }
}
