//! Replicates: a stage whose parameters say `seeds: N` becomes N stages — the first keeps its
//! name, the others are `NAME@1` … `NAME@(N-1)`, each with a seed of its own — and every stage
//! that reads one of them through a single-stage input is replicated alongside it (replicate r
//! reading replicate r). A many-stage input lists every replicate instead, and a report learns
//! from its `replicates` parameter how many of its evaluations belong to each row.
//!
//! The first replicate keeps the stage's name, seed and parameters (`seeds` itself is not a
//! parameter of any stage), so raising N trains only the new replicates.

use std::collections::{BTreeMap, BTreeSet};

use serde_json::{Map, Value};
use stage_api::Stage;

/// The parameter that asks for replicates.
pub const SEEDS: &str = "seeds";
/// The report parameter that groups its `evaluations` into rows.
pub const REPLICATES: &str = "replicates";

/// One stage before its inputs are resolved: name, kind, input names, merged raw parameters.
#[derive(Clone)]
pub struct Unit {
    pub name: String,
    /// Index of the expanded stage it came from (for locating errors in the file).
    pub origin: usize,
    pub kind: &'static dyn Stage,
    pub inputs: BTreeMap<String, Vec<String>>,
    pub params: Map<String, Value>,
}

/// The name of replicate `r` of `base`.
pub fn replicate_name(base: &str, r: usize) -> String {
    if r == 0 {
        base.to_string()
    } else {
        format!("{base}@{r}")
    }
}

/// A `seeds` parameter the stage cannot take.
#[derive(Debug, thiserror::Error)]
pub enum SeedsError {
    #[error("stage `{stage}`: `{SEEDS}` is only for {} stages", crate::registry::kinds_offering(|c| c.replicable).join(", "))]
    NotSeeded { stage: String },
    #[error("stage `{stage}`: `{SEEDS}` must be a whole number from 1 to 100, got {got}")]
    OutOfRange { stage: String, got: Value },
}

/// Why the stages cannot be replicated as asked.
#[derive(Debug, thiserror::Error)]
pub enum ReplicateError {
    #[error(transparent)]
    Seeds(#[from] SeedsError),
    #[error("stage `{stage}` reads stages with {n} and {m} replicates")]
    Mismatch { stage: String, n: usize, m: usize },
    #[error("stage `{stage}`: input `{slot}` lists replicated stages, which only a report's `evaluations` can group")]
    Grouped { stage: String, slot: String },
}

/// The replicate count a stage asks for with `seeds` (removed from its parameters).
fn take_seeds(u: &mut Unit) -> Result<Option<usize>, SeedsError> {
    let Some(v) = u.params.remove(SEEDS) else { return Ok(None) };
    seeds_count(u.kind.kind(), &u.name, v).map(Some)
}

/// The replicate count `seeds: v` asks of a stage of `kind` named `stage` (or of a layer of
/// parameters, such as `defaults.train`).
pub fn seeds_count(kind: &str, stage: &str, v: Value) -> Result<usize, SeedsError> {
    if !crate::registry::offers(kind).replicable {
        return Err(SeedsError::NotSeeded { stage: stage.to_string() });
    }
    match v.as_u64() {
        Some(n @ 1..=100) => Ok(n as usize),
        _ => Err(SeedsError::OutOfRange { stage: stage.to_string(), got: v }),
    }
}

/// Expands `units` (in manifest order) into their replicates. `absent` are stages the profile
/// leaves out that a grouping slot still lists: each counts as a row of no replicates. An error
/// names the unit it is about.
pub fn replicate(mut units: Vec<Unit>, absent: &BTreeSet<String>) -> Result<Vec<Unit>, (usize, ReplicateError)> {
    let mut count: BTreeMap<String, usize> = absent.iter().map(|name| (name.clone(), 0)).collect();
    let mut asked = Vec::with_capacity(units.len());
    for u in units.iter_mut() {
        asked.push(take_seeds(u).map_err(|e| (u.origin, e.into()))?);
    }
    // Counts follow single-stage inputs; resolve them in dependency order by repeated passes
    // (a cycle or unknown name is left for the plan to report).
    let index: BTreeMap<String, usize> = units.iter().enumerate().map(|(i, u)| (u.name.clone(), i)).collect();
    for _ in 0..=units.len() {
        let mut changed = false;
        for (i, u) in units.iter().enumerate() {
            if count.contains_key(&u.name) {
                continue;
            }
            let mut n = asked[i].unwrap_or(1);
            let mut ready = true;
            for slot in u.kind.inputs().iter().filter(|s| !s.many) {
                for up in u.inputs.get(slot.name).into_iter().flatten() {
                    match (index.contains_key(up), count.get(up)) {
                        (true, None) => ready = false,
                        (_, Some(&m)) if m > 1 && n > 1 && m != n => {
                            return Err((u.origin, ReplicateError::Mismatch { stage: u.name.clone(), n, m }));
                        }
                        (_, Some(&m)) => n = n.max(m),
                        (false, None) => {}
                    }
                }
            }
            if ready {
                count.insert(u.name.clone(), n);
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    let n_of = |name: &str| count.get(name).copied().unwrap_or(1);
    let mut out = Vec::new();
    for u in &units {
        let n = n_of(&u.name);
        for r in 0..n {
            let mut v = u.clone();
            v.name = replicate_name(&u.name, r);
            for spec in u.kind.inputs() {
                let Some(names) = v.inputs.get_mut(spec.name) else { continue };
                if spec.many {
                    let counts: Vec<usize> = names.iter().map(|s| n_of(s)).collect();
                    let groups = crate::registry::offers(u.kind.kind()).groups_replicates == Some(spec.name);
                    if counts.iter().any(|&c| c > 1) && !groups {
                        return Err((u.origin, ReplicateError::Grouped { stage: u.name.clone(), slot: spec.name.to_string() }));
                    }
                    if groups {
                        v.params.insert(REPLICATES.into(), Value::from(counts.clone()));
                    }
                    *names = names.iter().flat_map(|s| (0..n_of(s)).map(move |k| replicate_name(s, k))).collect();
                } else {
                    *names = names.iter().map(|s| if n_of(s) > 1 { replicate_name(s, r) } else { s.clone() }).collect();
                }
            }
            out.push(v);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit(name: &str, inputs: &[(&str, &[&str])], params: serde_json::Value) -> Unit {
        let kind = crate::registry::kind(name.split('/').next().unwrap()).unwrap();
        Unit {
            name: name.into(),
            origin: 0,
            kind,
            inputs: inputs.iter().map(|(s, n)| (s.to_string(), n.iter().map(|x| x.to_string()).collect())).collect(),
            params: params.as_object().unwrap().clone(),
        }
    }

    fn names(us: &[Unit]) -> Vec<&str> {
        us.iter().map(|u| u.name.as_str()).collect()
    }

    #[test]
    fn seeds_replicate_a_stage_and_what_reads_it() {
        let units = vec![
            unit("train/m", &[("data", &["simulate/d"])], serde_json::json!({"seeds": 3, "steps": 5})),
            unit("evaluate/m", &[("model", &["train/m"]), ("data", &["simulate/d"])], serde_json::json!({})),
            unit("report/t", &[("evaluations", &["evaluate/m", "evaluate/x"])], serde_json::json!({})),
        ];
        let out = replicate(units, &BTreeSet::new()).unwrap();
        assert_eq!(names(&out), ["train/m", "train/m@1", "train/m@2", "evaluate/m", "evaluate/m@1", "evaluate/m@2", "report/t"]);
        assert!(out.iter().all(|u| !u.params.contains_key(SEEDS)), "`seeds` is no stage's parameter");
        assert_eq!(out[1].params["steps"], 5);
        assert_eq!(out[5].inputs["model"], ["train/m@2"]);
        assert_eq!(out[5].inputs["data"], ["simulate/d"]);
        assert_eq!(out[6].inputs["evaluations"], ["evaluate/m", "evaluate/m@1", "evaluate/m@2", "evaluate/x"]);
        assert_eq!(out[6].params[REPLICATES], serde_json::json!([3, 1]));
    }

    #[test]
    fn seeds_are_checked() {
        for bad in [serde_json::json!({"seeds": 0}), serde_json::json!({"seeds": 2.5}), serde_json::json!({"seeds": "three"})] {
            let e = replicate(vec![unit("train/m", &[], bad.clone())], &BTreeSet::new()).err().unwrap().1;
            assert!(matches!(e, ReplicateError::Seeds(SeedsError::OutOfRange { .. })), "{bad}: {e}");
            assert!(e.to_string().contains("whole number"), "{bad}: {e}");
        }
        let e = replicate(vec![unit("simulate/d", &[], serde_json::json!({"seeds": 2}))], &BTreeSet::new()).err().unwrap().1;
        assert_eq!(e.to_string(), "stage `simulate/d`: `seeds` is only for train stages");
    }
}
