//! `pipeline status`: every stage, fresh or stale and why, without running anything.

use crate::manifest::Plan;
use crate::resolve::{resolve, Resolved};
use crate::store::Store;
use crate::CliError;

pub fn status(plan: &Plan, store: &Store) -> Result<(), CliError> {
    let resolved = resolve(plan, store, &plan.order);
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
        match r {
            Resolved::Fresh { .. } => println!("{word:<6} {name}"),
            other => println!("{word:<6} {name}: {}", other.sentence()),
        }
    }
    println!("profile `{}`: {} fresh, {stale} stale", plan.profile, plan.stages.len() - stale);
    Ok(())
}
