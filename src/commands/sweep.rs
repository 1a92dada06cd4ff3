//! `pipeline sweep`: runs the same targets once per combination of swept parameter values (the
//! cartesian product, each combination a layer of `--set` overrides, so each its own artifacts),
//! then tabulates chosen report cells side by side, one row per combination.

use std::path::Path;

use serde_json::{json, Value};
use stage_api::ReportCell;

use crate::commands::check::{fmt_cell, load_tables, lookup};
use crate::commands::run;
use crate::manifest::expectations::{parse_cell, CellRef};
use crate::manifest::Plan;
use crate::resolve::resolve;
use crate::store::Store;
use crate::CliError;

/// One swept key and its values, as given: `train.steps=1000,2500`.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub key: String,
    pub values: Vec<String>,
}

/// A `--sweep` that is not `KEY=V1,V2,…`; each names the axis as given (`spec`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AxisError {
    /// No `=`, or nothing before it.
    #[error("--sweep `{spec}`: expected KEY=V1,V2,…")]
    Syntax { spec: String },
    /// The value at `position` (from 0) is empty, as in `a=1,,2` or `a=1,`.
    #[error("--sweep `{spec}`: expected KEY=V1,V2,… with no empty value")]
    EmptyValue { spec: String, position: usize },
    /// More combinations than a matrix may expand to; `sizes` as `a: 1000 × b: 1000`.
    #[error("the sweep has more than {MAX_COMBINATIONS} combinations ({sizes})")]
    TooLarge { sizes: String },
}

/// Most combinations a sweep runs: the limit of a stage's matrix, for the same reason (each
/// combination is planned, held and run).
pub const MAX_COMBINATIONS: usize = crate::manifest::expand::MAX_COMBINATIONS;

/// The number of combinations of `axes`, counted without building them; an error past
/// [`MAX_COMBINATIONS`].
pub fn combination_count(axes: &[Axis]) -> Result<usize, AxisError> {
    axes.iter().try_fold(1usize, |n, a| n.checked_mul(a.values.len()).filter(|&n| n <= MAX_COMBINATIONS)).ok_or_else(|| {
        let sizes: Vec<String> = axes.iter().map(|a| format!("{}: {}", a.key, a.values.len())).collect();
        AxisError::TooLarge { sizes: sizes.join(" × ") }
    })
}

/// Parses `KEY=V1,V2,…`. Commas inside brackets or braces belong to a value (`[0.1,0.2]`).
pub fn parse_axis(spec: &str) -> Result<Axis, AxisError> {
    let syntax = || AxisError::Syntax { spec: spec.to_string() };
    let (key, rest) = spec.split_once('=').ok_or_else(syntax)?;
    if key.trim().is_empty() {
        return Err(syntax());
    }
    let (mut values, mut depth, mut current) = (Vec::new(), 0i32, String::new());
    for ch in rest.chars() {
        match ch {
            '[' | '{' => depth += 1,
            ']' | '}' => depth -= 1,
            ',' if depth == 0 => {
                values.push(std::mem::take(&mut current).trim().to_string());
                continue;
            }
            _ => {}
        }
        current.push(ch);
    }
    values.push(current.trim().to_string());
    if let Some(position) = values.iter().position(String::is_empty) {
        return Err(AxisError::EmptyValue { spec: spec.to_string(), position });
    }
    Ok(Axis { key: key.trim().to_string(), values })
}

/// Every combination of the axes' values, the first axis slowest: one `KEY=VALUE` list each.
pub fn combinations(axes: &[Axis]) -> Vec<Vec<String>> {
    axes.iter().fold(vec![Vec::new()], |acc, axis| {
        acc.iter().flat_map(|done| axis.values.iter().map(move |v| [done.clone(), vec![format!("{}={v}", axis.key)]].concat())).collect()
    })
}

pub struct SweepOptions<'a> {
    pub manifest: &'a Path,
    pub profile: &'a crate::cli::ProfileArg,
    pub axes: Vec<Axis>,
    pub cells: Vec<String>,
    pub targets: &'a [String],
    pub jobs: usize,
    pub json: bool,
}

/// Counts the combinations, then plans every one (so a bad key or value fails before anything
/// runs), runs each, then prints the table.
pub fn sweep(store: &Store, o: SweepOptions) -> Result<(), CliError> {
    combination_count(&o.axes)?;
    let combos = combinations(&o.axes);
    let mut plans: Vec<(Vec<String>, Plan)> = Vec::new();
    let mut cells = Vec::new();
    for combo in &combos {
        let sets: Vec<String> = o.profile.set.iter().cloned().chain(combo.iter().cloned()).collect();
        plans.push((combo.clone(), super::plan_with(o.manifest, o.profile, &sets)?));
        // The cells are checked on the first plan, before the others are made.
        if plans.len() == 1 {
            cells = chosen_cells(&plans[0].1, &o.cells, o.targets)?;
        }
    }
    for (i, (combo, plan)) in plans.iter().enumerate() {
        if !o.json {
            println!("sweep {} of {}: {}", i + 1, plans.len(), combo.join(" "));
        }
        let opts = run::Options {
            jobs: o.jobs,
            force: false,
            force_upstream: false,
            dry_run: false,
            json: false,
            device: o.profile.device.clone(),
            reports: None,
            wait: true,
            only: false,
            quiet: o.json,
        };
        run::run(plan, store, o.targets, opts)?;
    }
    let rows: Vec<(Vec<String>, Vec<Option<ReportCell>>)> = plans
        .iter()
        .map(|(combo, plan)| {
            let tables = load_tables(plan, store, &resolve(plan, store, &plan.order));
            (combo.clone(), cells.iter().map(|c| lookup(c, &tables).ok().cloned()).collect())
        })
        .collect();
    if o.json {
        let out = json!({
            "schema": "pipeline-sweep/1",
            "profile": o.profile.profile,
            "keys": o.axes.iter().map(|a| a.key.clone()).collect::<Vec<_>>(),
            "cells": cells.iter().map(ToString::to_string).collect::<Vec<_>>(),
            "rows": rows.iter().map(|(combo, vals)| json!({
                "set": combo,
                "values": vals.iter().map(|v| v.as_ref().map_or(Value::Null, |c| json!({"mean": c.ours, "sd": c.sd, "replicates": c.replicates}))).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
        });
        println!("{}", serde_json::to_string_pretty(&out).expect("JSON serialises"));
    } else {
        print!("{}", markdown(&o.axes, &cells, &rows));
    }
    Ok(())
}

/// The cells to tabulate: those given, else those the profile's expectations read (each once).
fn chosen_cells(plan: &Plan, given: &[String], targets: &[String]) -> Result<Vec<CellRef>, CliError> {
    let cells: Vec<CellRef> = if given.is_empty() {
        let mut seen = Vec::new();
        for e in &plan.expectations {
            for c in e.expectation.cells() {
                if !seen.contains(c) {
                    seen.push(c.clone());
                }
            }
        }
        seen
    } else {
        given.iter().map(|s| parse_cell(s)).collect::<Result<_, _>>()?
    };
    let selected = plan.select(targets)?;
    let names: Vec<&str> = selected.iter().map(|&i| plan.stages[i].name.as_str()).collect();
    let kept: Vec<CellRef> = cells.into_iter().filter(|c| names.contains(&c.stage.as_str())).collect();
    if kept.is_empty() {
        return Err(CliError::Usage(
            "no cell to tabulate: name one with --cell \"STAGE ROW COLUMN\" whose report stage the targets build".into(),
        ));
    }
    Ok(kept)
}

fn markdown(axes: &[Axis], cells: &[CellRef], rows: &[(Vec<String>, Vec<Option<ReportCell>>)]) -> String {
    let mut head: Vec<String> = axes.iter().map(|a| a.key.clone()).collect();
    head.extend(cells.iter().map(ToString::to_string));
    let mut out = format!("\n| {} |\n|{}\n", head.join(" | "), "---|".repeat(head.len()));
    for (combo, vals) in rows {
        let mut line: Vec<String> = combo.iter().map(|kv| kv.split_once('=').map_or(kv.clone(), |(_, v)| v.to_string())).collect();
        line.extend(vals.iter().map(|v| v.as_ref().map_or("—".to_string(), fmt_cell)));
        out.push_str(&format!("| {} |\n", line.join(" | ")));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_split_at_top_level_commas_only() {
        let a = parse_axis("shapes.cylinder.radius=[0.1,0.2],[0.2, 0.3]").unwrap();
        assert_eq!(a.key, "shapes.cylinder.radius");
        assert_eq!(a.values, vec!["[0.1,0.2]", "[0.2, 0.3]"]);
    }

    #[test]
    fn bad_axes_name_the_spec_and_the_empty_value() {
        assert_eq!(parse_axis("train.steps"), Err(AxisError::Syntax { spec: "train.steps".into() }));
        assert_eq!(parse_axis(" =1,2"), Err(AxisError::Syntax { spec: " =1,2".into() }));
        let e = parse_axis("train.steps=1,,2").unwrap_err();
        assert_eq!(e, AxisError::EmptyValue { spec: "train.steps=1,,2".into(), position: 1 });
        assert_eq!(e.to_string(), "--sweep `train.steps=1,,2`: expected KEY=V1,V2,… with no empty value");
        assert_eq!(parse_axis("a=1,"), Err(AxisError::EmptyValue { spec: "a=1,".into(), position: 1 }));
    }

    #[test]
    fn more_combinations_than_a_matrix_may_have_are_refused_before_any_is_built() {
        let axis = |k: &str, n: usize| Axis { key: k.into(), values: (0..n).map(|i| i.to_string()).collect() };
        assert_eq!(combination_count(&[axis("a", 100), axis("b", 100)]), Ok(10_000));
        let e = combination_count(&[axis("a", 1000), axis("b", 1000)]).unwrap_err();
        assert_eq!(e.to_string(), "the sweep has more than 10000 combinations (a: 1000 × b: 1000)");
        // No overflow, however many axes.
        assert!(combination_count(&vec![axis("a", 1 << 20); 8]).is_err());
    }

    #[test]
    fn combinations_are_the_cartesian_product_first_axis_slowest() {
        let axes = [
            Axis { key: "a".into(), values: vec!["1".into(), "2".into()] },
            Axis { key: "b".into(), values: vec!["x".into(), "y".into(), "z".into()] },
        ];
        let c = combinations(&axes);
        assert_eq!(c.len(), 6);
        assert_eq!(c[0], vec!["a=1", "b=x"]);
        assert_eq!(c[5], vec!["a=2", "b=z"]);
    }
}
