//! `pipeline history` (the store's run journal) and `pipeline diff` (what differs between two
//! runs, or two report folders: the parameters and code behind every stage whose fingerprint
//! changed, and every table cell that moved, with both values).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use serde_json::{json, Value};
use stage_api::ReportTable;

use crate::error_chain::chain;
use crate::scheduler::seconds;
use crate::store::journal::{self, RunEntry};
use crate::store::verify::verify;
use crate::store::Store;
use crate::CliError;

/// The `schema` field of `diff --json`.
pub const DIFF_SCHEMA: &str = "pipeline-diff/1";

/// The journal's entries, each line it skipped warned about on stderr.
fn read_journal(store: &Store) -> Result<Vec<RunEntry>, CliError> {
    let path = store.root.join(journal::FILE);
    let j = journal::read(store).map_err(CliError::io(format!("cannot read the run journal {}", path.display())))?;
    for w in j.warnings(store) {
        eprintln!("{w}");
    }
    Ok(j.entries)
}

pub fn history(store: &Store, stage: Option<&str>, json: bool) -> Result<(), CliError> {
    let runs = read_journal(store)?;
    let shown: Vec<&RunEntry> = match stage {
        None => runs.iter().collect(),
        Some(s) => runs.iter().filter(|r| r.stages.contains_key(s)).collect(),
    };
    if json {
        println!("{}", serde_json::to_string_pretty(&shown).expect("JSON serialises"));
        return Ok(());
    }
    if runs.is_empty() {
        println!("no runs recorded in {}", store.root.join(journal::FILE).display());
        return Ok(());
    }
    match stage {
        None => {
            println!(
                "{:>4}  {:<20}  {:>8}  {:<8}  {:<7}  {:>4}  {:>6}  what",
                "run", "started", "took", "profile", "outcome", "ran", "failed"
            );
            for r in &shown {
                let sets: Vec<String> = r.overrides.iter().map(|o| format!("--set {o}")).collect();
                println!(
                    "{:>4}  {:<20}  {:>8}  {:<8}  {:<7}  {:>4}  {:>6}  {}",
                    r.run,
                    r.started,
                    seconds(r.duration_s),
                    r.profile,
                    r.outcome,
                    r.ran.len(),
                    r.failed.len(),
                    [r.targets.join(" ")].into_iter().chain(sets).collect::<Vec<_>>().join(" ")
                );
            }
        }
        Some(s) => {
            println!("{:>4}  {:<20}  {:<8}  {:<32}  change", "run", "started", "profile", "fingerprint");
            let mut last: BTreeMap<&str, &str> = BTreeMap::new();
            for r in &shown {
                let fp = r.stages[s].as_str();
                let change = match last.insert(r.profile.as_str(), fp) {
                    None => "first",
                    Some(prev) if prev == fp => "same",
                    Some(_) => "changed",
                };
                let built = if r.ran.iter().any(|n| n == s) { "built" } else { "cached" };
                println!("{:>4}  {:<20}  {:<8}  {fp:<32}  {change} ({built})", r.run, r.started, r.profile);
            }
        }
    }
    Ok(())
}

/// One side of a diff: a journal run or a folder of report tables.
enum Side {
    /// Boxed: a run's entry is large beside a path.
    Run(Box<RunEntry>),
    Folder(PathBuf),
}

fn side(store: &Store, runs: &[RunEntry], arg: &str) -> Result<Side, CliError> {
    if Path::new(arg).is_dir() {
        return Ok(Side::Folder(PathBuf::from(arg)));
    }
    let n: i64 = arg.parse().map_err(|_| {
        CliError::Usage(format!("`{arg}` is neither a run number (see `pipeline history`; -1 = the last) nor a folder of reports"))
    })?;
    let found = if n < 0 {
        runs.len().checked_sub(n.unsigned_abs() as usize).and_then(|i| runs.get(i))
    } else {
        runs.iter().find(|r| r.run as i64 == n)
    };
    found
        .map(|r| Side::Run(Box::new(r.clone())))
        .ok_or_else(|| CliError::Usage(format!("no run {arg} in {} ({} recorded)", store.root.join(journal::FILE).display(), runs.len())))
}

/// Parameters flattened to dotted keys.
fn flatten(prefix: &str, v: &Value, out: &mut BTreeMap<String, Value>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                flatten(&if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") }, x, out);
            }
        }
        other => {
            out.insert(prefix.to_string(), other.clone());
        }
    }
}

/// What differs between two artifacts of one stage, in words.
fn stage_changes(store: &Store, kind: &str, a: &str, b: &str) -> Vec<String> {
    let (Some(ma), Some(mb)) = (store.complete(kind, a), store.complete(kind, b)) else {
        return vec!["an artifact is no longer in the store (collected?)".into()];
    };
    let (ra, rb) = (&ma.record, &mb.record);
    let mut out = Vec::new();
    if ra.code != rb.code {
        out.push("its code changed".into());
    }
    if ra.seed != rb.seed {
        out.push("its seed changed".into());
    }
    let (mut pa, mut pb) = (BTreeMap::new(), BTreeMap::new());
    flatten("", &ra.params, &mut pa);
    flatten("", &rb.params, &mut pb);
    for k in pa.keys().chain(pb.keys()).collect::<BTreeSet<_>>() {
        let (x, y) = (pa.get(k), pb.get(k));
        if x != y {
            let show = |v: Option<&Value>| v.map_or("(unset)".to_string(), Value::to_string);
            out.push(format!("parameter `{k}`: {} → {}", show(x), show(y)));
        }
    }
    for slot in ra.inputs.keys().chain(rb.inputs.keys()).collect::<BTreeSet<_>>() {
        if ra.inputs.get(slot) != rb.inputs.get(slot) {
            out.push(format!("the contents of input `{slot}` changed"));
        }
    }
    if ra.external != rb.external {
        out.push("an outside input changed".into());
    }
    out
}

/// The report tables (`ReportTable` JSON files) in a folder; JSON files that are not tables
/// (`provenance.json`) are passed over. A file that cannot be read is warned about and left out;
/// a folder that cannot be listed is an error.
fn tables_in(dir: &Path) -> Result<Vec<ReportTable>, CliError> {
    let entries = std::fs::read_dir(dir).map_err(CliError::io(format!("cannot list the report folder {}", dir.display())))?;
    let mut files: Vec<PathBuf> =
        entries.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.extension().is_some_and(|x| x == "json")).collect();
    files.sort();
    let mut out = Vec::new();
    for f in files {
        match crate::regular_file::read_to_string(&f, crate::regular_file::RECORD_LIMIT) {
            Ok(t) => out.extend(serde_json::from_str::<ReportTable>(&t).ok()),
            Err(e) => eprintln!("warning: left out {}: {e}", f.display()),
        }
    }
    Ok(out)
}

fn tables_of(store: &Store, s: &Side) -> Result<BTreeMap<String, ReportTable>, CliError> {
    let mut out = BTreeMap::new();
    match s {
        Side::Folder(dir) => {
            for t in tables_in(dir)? {
                out.insert(t.name.clone(), t);
            }
        }
        Side::Run(r) => {
            // Any stage may write report tables (the report stages do); each is keyed by its
            // stage so two stages' tables of one name stay apart.
            for (stage, fp) in &r.stages {
                let Some(kind) = r.kinds.get(stage) else { continue };
                // Collected since: nothing to compare.
                let Some(manifest) = store.complete(kind, fp) else { continue };
                let dir = store.artifact_dir(kind, fp);
                // Tables are read only from an artifact that is what its record says.
                if let Err(damage) = verify(&dir, &manifest) {
                    eprintln!("warning: the tables of `{stage}` (run {}) are left out: its artifact is damaged: {}", r.run, chain(&damage));
                    continue;
                }
                for t in tables_in(&dir)? {
                    out.insert(format!("{stage} {}", t.name), t);
                }
            }
        }
    }
    Ok(out)
}

fn fmt(v: Option<f64>) -> String {
    v.map_or("—".into(), |x| format!("{x:.6}").trim_end_matches('0').trim_end_matches('.').to_string())
}

pub fn diff(store: &Store, a: &str, b: &str, json: bool) -> Result<(), CliError> {
    let runs = read_journal(store)?;
    let (sa, sb) = (side(store, &runs, a)?, side(store, &runs, b)?);
    let mut stages = Vec::new();
    if let (Side::Run(ra), Side::Run(rb)) = (&sa, &sb) {
        for name in ra.stages.keys().chain(rb.stages.keys()).collect::<BTreeSet<_>>() {
            let changes = match (ra.stages.get(name), rb.stages.get(name)) {
                (Some(x), Some(y)) if x == y => continue,
                (Some(x), Some(y)) => stage_changes(store, &ra.kinds[name], x, y),
                (Some(_), None) => vec![format!("built in run {} only", ra.run)],
                (None, _) => vec![format!("built in run {} only", rb.run)],
            };
            stages.push((name.clone(), changes));
        }
    }
    let (ta, tb) = (tables_of(store, &sa)?, tables_of(store, &sb)?);
    let mut cells = Vec::new();
    for (name, t) in &ta {
        let Some(u) = tb.get(name) else { continue };
        for c in &t.cells {
            let other = u.cell(&c.row, &c.column).and_then(|d| d.ours);
            if c.ours.map(f64::to_bits) != other.map(f64::to_bits) {
                cells.push((name.clone(), c.row.clone(), c.column.clone(), c.ours, other));
            }
        }
        for d in &u.cells {
            if t.cell(&d.row, &d.column).is_none() {
                cells.push((name.clone(), d.row.clone(), d.column.clone(), None, d.ours));
            }
        }
    }
    if json {
        let j = json!({
            "schema": DIFF_SCHEMA,
            "a": a,
            "b": b,
            "stages": stages.iter().map(|(s, c)| json!({"stage": s, "changes": c})).collect::<Vec<_>>(),
            "cells": cells.iter().map(|(t, r, c, x, y)| json!({"table": t, "row": r, "column": c, "a": x, "b": y})).collect::<Vec<_>>(),
        });
        println!("{}", serde_json::to_string_pretty(&j).expect("JSON serialises"));
        return Ok(());
    }
    if matches!((&sa, &sb), (Side::Run(_), Side::Run(_))) {
        println!("stages whose fingerprint differs: {}", stages.len());
        for (s, changes) in &stages {
            println!("  {s}: {}", changes.join("; "));
        }
    }
    println!("cells that moved: {}", cells.len());
    let width = cells.iter().map(|(t, r, c, ..)| t.len() + r.len() + c.len() + 2).max().unwrap_or(0);
    for (t, r, c, x, y) in &cells {
        let delta = match (x, y) {
            (Some(x), Some(y)) => format!(" ({:+.4})", y - x),
            _ => String::new(),
        };
        println!("  {:<width$}  {} → {}{delta}", format!("{t} {r} {c}"), fmt(*x), fmt(*y));
    }
    Ok(())
}
