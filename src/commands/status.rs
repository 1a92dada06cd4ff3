//! `pipeline status`: every stage, fresh or stale and why, without running anything.

use std::collections::BTreeMap;

use serde_json::{json, Value};

use crate::manifest::Plan;
use crate::resolve::{resolve, Resolved};
use crate::store::Store;
use crate::CliError;

/// The `schema` field of `status --json`; raised when a field changes meaning or goes.
pub const JSON_SCHEMA: &str = "pipeline-status/1";

pub fn status(plan: &Plan, store: &Store, json: bool) -> Result<(), CliError> {
    let resolved = resolve(plan, store, &plan.order);
    if json {
        println!("{}", serde_json::to_string_pretty(&as_json(plan, &resolved)).expect("JSON serialises"));
        return Ok(());
    }
    // Jobs of a Slurm run still queued or running in this store, if any were submitted.
    let queued = crate::slurm::queued_states(store);
    let mut stale = 0;
    for &i in &plan.order {
        let r = &resolved[&i];
        let word = match r {
            Resolved::Fresh { .. } => "fresh",
            _ => {
                stale += 1;
                "stale"
            }
        };
        let name = &plan.stages[i].name;
        let job = queued.get(name).map(|j| format!(" ({j})")).unwrap_or_default();
        match r {
            Resolved::Fresh { .. } => println!("{word:<6} {name}"),
            other => println!("{word:<6} {name}: {}{job}", other.sentence()),
        }
    }
    println!("profile `{}`: {} fresh, {stale} stale", plan.profile, plan.stages.len() - stale);
    Ok(())
}

/// `status --json`: `{schema, profile, overrides, fresh, stale, stages: [{name, kind, state,
/// fingerprint, reason, waits_on}]}` in dependency order; `state` is `fresh`, `stale`, `blocked`
/// (waits on stages that will be rebuilt, so its fingerprint is not known) or `unreadable`.
fn as_json(plan: &Plan, resolved: &BTreeMap<usize, Resolved>) -> Value {
    let stages: Vec<Value> = plan
        .order
        .iter()
        .map(|&i| {
            let s = &plan.stages[i];
            let r = &resolved[&i];
            let (state, fingerprint, waits_on): (&str, Option<&str>, Vec<&str>) = match r {
                Resolved::Fresh { fingerprint, .. } => ("fresh", Some(fingerprint), vec![]),
                Resolved::Stale { .. } | Resolved::Damaged { .. } => ("stale", None, vec![]),
                Resolved::Blocked { waits_on } => ("blocked", None, waits_on.iter().map(String::as_str).collect()),
                Resolved::Unreadable { .. } => ("unreadable", None, vec![]),
            };
            let reason = (state != "fresh").then(|| r.sentence());
            json!({"name": s.name, "kind": s.kind.kind(), "state": state, "fingerprint": fingerprint, "reason": reason, "waits_on": waits_on})
        })
        .collect();
    let fresh = stages.iter().filter(|s| s["state"] == "fresh").count();
    json!({
        "schema": JSON_SCHEMA,
        "profile": plan.profile,
        "overrides": plan.overrides.iter().map(|o| o.text.clone()).collect::<Vec<_>>(),
        "fresh": fresh,
        "stale": stages.len() - fresh,
        "stages": stages,
    })
}
