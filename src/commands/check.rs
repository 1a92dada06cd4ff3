//! `pipeline check`: every expectation of the profile against the regenerated tables — expected,
//! got, tolerance, pass or fail — and exit 1 on any failure.

use std::collections::BTreeMap;

use stage_api::ReportTable;

use crate::manifest::expectations::{CellRef, Expectation};
use crate::manifest::Plan;
use crate::resolve::{resolve, Resolved};
use crate::store::Store;
use crate::CliError;

pub fn check(plan: &Plan, store: &Store) -> Result<(), CliError> {
    if plan.expectations.is_empty() {
        return Err(CliError::Failed(format!("profile `{}` declares no expectations", plan.profile)));
    }
    let tables = load_tables(plan, store);
    let rows: Vec<[String; 5]> = plan
        .expectations
        .iter()
        .map(|pe| {
            let (expected, got, tol, pass) = evaluate(&pe.expectation, &tables);
            let what = match &pe.expectation {
                Expectation::Near { cell, .. } | Expectation::Bound { cell, .. } => cell.to_string(),
                Expectation::Order { cells } => format!("order of {}", cells.iter().map(|c| format!("{} {}", c.row, c.column)).collect::<Vec<_>>().join(" < ")),
            };
            let what = match &pe.note {
                Some(n) => format!("{what} ({n})"),
                None => what,
            };
            [what, expected, got, tol, if pass { "pass".into() } else { "FAIL".into() }]
        })
        .collect();
    let header = ["expectation", "expected", "got", "tolerance", "result"].map(String::from);
    let widths: Vec<usize> = (0..5).map(|c| rows.iter().chain([&header]).map(|r| r[c].chars().count()).max().unwrap_or(0)).collect();
    let print = |r: &[String; 5]| {
        let cells: Vec<String> = r.iter().zip(&widths).map(|(s, w)| format!("{s:<w$}")).collect();
        println!("{}", cells.join("  ").trim_end());
    };
    print(&header);
    for r in &rows {
        print(r);
    }
    let failed = rows.iter().filter(|r| r[4] == "FAIL").count();
    println!("{} passed, {failed} failed", rows.len() - failed);
    if failed > 0 {
        Err(CliError::Failed(format!("{failed} expectation(s) of profile `{}` failed", plan.profile)))
    } else {
        Ok(())
    }
}

/// Stage name → the tables in its current artifact (none if the stage is not built).
fn load_tables(plan: &Plan, store: &Store) -> BTreeMap<String, Vec<ReportTable>> {
    let mut out = BTreeMap::new();
    for (i, r) in resolve(plan, store, &plan.order) {
        if let Resolved::Fresh { fingerprint, manifest } = r {
            let dir = store.artifact_dir(plan.stages[i].kind.kind(), &fingerprint);
            let tables = manifest
                .files
                .keys()
                .filter(|f| f.ends_with(".json"))
                .filter_map(|f| std::fs::read_to_string(dir.join(f)).ok())
                .filter_map(|t| serde_json::from_str::<ReportTable>(&t).ok())
                .collect();
            out.insert(plan.stages[i].name.clone(), tables);
        }
    }
    out
}

fn lookup(cell: &CellRef, tables: &BTreeMap<String, Vec<ReportTable>>) -> Result<f64, String> {
    let ts = tables.get(&cell.stage).ok_or_else(|| format!("`{}` is not built", cell.stage))?;
    let c = ts.iter().find_map(|t| t.cell(&cell.row, &cell.column)).ok_or_else(|| format!("no cell {} {}", cell.row, cell.column))?;
    c.ours.ok_or_else(|| "no value".into())
}

fn fmt(v: f64) -> String {
    if v.abs() >= 100.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.4}")
    }
}

/// (expected, got, tolerance, pass) as printed.
fn evaluate(e: &Expectation, tables: &BTreeMap<String, Vec<ReportTable>>) -> (String, String, String, bool) {
    match e {
        Expectation::Near { cell, value, abs, rel } => {
            let tol = abs.unwrap_or(0.0).max(rel.unwrap_or(0.0) * value.abs());
            let tol_text = match (abs, rel) {
                (Some(a), Some(r)) => format!("±max({a}, {}%)", r * 100.0),
                (Some(a), None) => format!("±{a}"),
                (None, Some(r)) => format!("±{}%", r * 100.0),
                (None, None) => "±0".into(),
            };
            match lookup(cell, tables) {
                Ok(got) => (fmt(*value), fmt(got), tol_text, (got - value).abs() <= tol),
                Err(m) => (fmt(*value), m, tol_text, false),
            }
        }
        Expectation::Bound { cell, min, max } => {
            let expected = match (min, max) {
                (Some(a), Some(b)) => format!("in [{a}, {b}]"),
                (Some(a), None) => format!("≥ {a}"),
                (None, Some(b)) => format!("≤ {b}"),
                (None, None) => "anything".into(),
            };
            match lookup(cell, tables) {
                Ok(got) => (expected, fmt(got), "-".into(), min.is_none_or(|m| got >= m) && max.is_none_or(|m| got <= m)),
                Err(m) => (expected, m, "-".into(), false),
            }
        }
        Expectation::Order { cells } => {
            let got: Result<Vec<f64>, String> = cells.iter().map(|c| lookup(c, tables)).collect();
            match got {
                Ok(vs) => {
                    let pass = vs.windows(2).all(|w| w[0] < w[1]);
                    ("ascending".into(), vs.iter().map(|v| fmt(*v)).collect::<Vec<_>>().join(" < "), "-".into(), pass)
                }
                Err(m) => ("ascending".into(), m, "-".into(), false),
            }
        }
    }
}
