//! `pipeline check`: every expectation of the profile against the regenerated tables — expected,
//! got, tolerance, pass or fail — and exit 1 on any failure; then every stage of the store against
//! the committed `reports/provenance.json`.

use std::collections::BTreeMap;
use std::path::Path;

use serde_json::{json, Value};
use stage_api::{ReportCell, ReportTable};

use crate::manifest::expectations::{CellRef, Expectation};
use crate::manifest::plan::PlannedExpectation;
use crate::manifest::Plan;
use crate::provenance::{compare, Agreement, RunRecord};
use crate::resolve::{resolve, Resolved};
use crate::stats::welch_less;
use crate::store::Store;
use crate::CliError;

/// The `schema` field of `check --json`; raised when a field changes meaning or goes.
pub const JSON_SCHEMA: &str = "pipeline-check/1";

/// With `json`, prints one object `{schema, profile, expectations, provenance}` (each half as
/// `check_expectations` and `check_provenance` describe) instead of the tables; the exit status
/// is the same.
pub fn check(plan: &Plan, store: &Store, reports: &Path, strict: bool, json: bool, md: bool) -> Result<(), CliError> {
    // The record is read and the stages resolved once, for both halves of the check.
    let record = RunRecord::read(reports)?;
    let resolved = resolve(plan, store, &plan.order);
    let out = Out { json, md };
    // A profile without expectations can still be checked against its provenance record.
    let recorded = record.as_ref().is_some_and(|r| r.profile == plan.profile);
    let (expectations, expectations_json) = if plan.expectations.is_empty() && recorded {
        out.line(format!("profile `{}` declares no expectations", plan.profile));
        (Ok(()), Value::Null)
    } else {
        check_expectations(plan, store, &resolved, &out)
    };
    let (provenance, provenance_json) =
        check_provenance(plan, store, &resolved, record, &reports.join(crate::provenance::FILE), strict, &out);
    if json {
        let all = json!({"schema": JSON_SCHEMA, "profile": plan.profile, "expectations": expectations_json, "provenance": provenance_json});
        println!("{}", serde_json::to_string_pretty(&all).expect("JSON serialises"));
    }
    expectations.and(provenance)
}

/// Where the human-readable lines go: stdout, or nowhere when the output is JSON; `md` writes
/// the expectations as a Markdown table (a CI job summary) and lists only the stages that part
/// from the record.
struct Out {
    json: bool,
    md: bool,
}

impl Out {
    fn line(&self, s: impl AsRef<str>) {
        if !self.json {
            println!("{}", s.as_ref());
        }
    }
}

/// Every stage recorded in `path` (read into `record`) against the store: identical, or where
/// the bytes part. Differences are warnings, errors with `strict`.
/// JSON: `null` when nothing was compared, else `{record, commit, generated, identical, total,
/// stages: [{stage, agreement, detail}]}` with `agreement` the word printed in the table.
fn check_provenance(
    plan: &Plan,
    store: &Store,
    resolved: &BTreeMap<usize, Resolved>,
    record: Option<RunRecord>,
    path: &Path,
    strict: bool,
    out: &Out,
) -> (Result<(), CliError>, Value) {
    let record = match record {
        Some(r) => r,
        None if strict => return (Err(CliError::Failed(format!("--strict: no {} to compare with", path.display()))), Value::Null),
        None => {
            out.line(format!("\nprovenance: no {}; nothing to compare", path.display()));
            return (Ok(()), Value::Null);
        }
    };
    if record.profile != plan.profile {
        out.line(format!("\nprovenance: {} records profile `{}`, not `{}`; not compared", path.display(), record.profile, plan.profile));
        let r = if strict { Err(CliError::Failed(format!("--strict: {} is of another profile", path.display()))) } else { Ok(()) };
        return (r, Value::Null);
    }
    out.line(format!("\nprovenance against {} (commit {}, {}):", path.display(), record.commit, record.generated));
    let agreements = compare(&record, plan, store, resolved);
    let width = agreements.iter().map(|(_, a)| a.word().len()).max().unwrap_or(0);
    let mut stages = Vec::new();
    for (stage, a) in &agreements {
        let detail = match a {
            Agreement::Identical => String::new(),
            Agreement::DifferentBytes { recorded, actual } => format!("recorded {recorded}, here {actual}"),
            Agreement::OtherFingerprint { recorded, actual } => {
                format!("recorded {recorded}, here {actual}: code, parameters or inputs differ")
            }
            Agreement::NotBuilt(why) => why.clone(),
        };
        let shown = if detail.is_empty() { String::new() } else { format!(" ({detail})") };
        if !out.md {
            out.line(format!("{:<width$}  {stage}{shown}", a.word()));
        } else if *a != Agreement::Identical {
            out.line(format!("- {} `{stage}`{shown}", a.word()));
        }
        stages.push(json!({"stage": stage, "agreement": a.word(), "detail": detail}));
    }
    let identical = agreements.iter().filter(|(_, a)| *a == Agreement::Identical).count();
    let parted = agreements.iter().find(|(_, a)| matches!(a, Agreement::DifferentBytes { .. }));
    out.line(format!("{identical} of {} stage(s) identical to the record", agreements.len()));
    if let Some((stage, _)) = parted {
        out.line(format!("warning: the first stage whose bytes part from the record with the same fingerprint is `{stage}`"));
    }
    let summary = json!({
        "record": path.display().to_string(), "commit": record.commit, "generated": record.generated,
        "identical": identical, "total": agreements.len(), "stages": stages,
    });
    // A record a reviewer can trust is one run of one committed tree: the bytes alone do not
    // show that, so a dirty commit or entries kept from other runs are named here too.
    let kept = record.kept_stages();
    if record.is_dirty() {
        out.line(format!("warning: {} was made from an uncommitted tree (commit {})", path.display(), record.commit));
    }
    if !kept.is_empty() {
        out.line(format!("warning: {} keeps {} stage(s) from other runs (the first: `{}`)", path.display(), kept.len(), kept[0]));
    }
    if strict {
        let mut problems = Vec::new();
        if identical < agreements.len() {
            problems.push(format!("{} stage(s) are not identical to it", agreements.len() - identical));
        }
        problems.extend(record.trust_problems());
        if !problems.is_empty() {
            return (Err(CliError::Failed(format!("--strict: {}: {}", path.display(), problems.join("; ")))), summary);
        }
    }
    (Ok(()), summary)
}

/// One expectation judged: its columns as `check` prints them, and whether it fails the check.
pub(crate) struct Judged {
    /// The expectation, with its note: "order of A < B (the report: …)".
    pub what: String,
    pub expected: String,
    pub got: String,
    pub tolerance: String,
    /// The verdict, with "FAIL: " before a required one that is not met and " (not required)"
    /// after one that is not.
    pub result: String,
    pub pass: bool,
    pub required: bool,
    /// The JSON row of `check --json`.
    pub json: Value,
}

/// Every expectation of `expectations` on `tables`, in order. The orderings' Holm families are
/// the tables' orderings among `expectations`.
pub(crate) fn judge(expectations: &[PlannedExpectation], tables: &BTreeMap<String, Vec<ReportTable>>) -> Vec<Judged> {
    let adjusted = holm_by_table(expectations, tables);
    expectations
        .iter()
        .zip(&adjusted)
        .map(|(pe, adjusted)| {
            let v = evaluate(&pe.expectation, tables, adjusted);
            let what = match &pe.expectation {
                Expectation::Near { cell, .. } | Expectation::Bound { cell, .. } => cell.to_string(),
                Expectation::Order { cells, .. } => {
                    format!("order of {}", cells.iter().map(|c| format!("{} {}", c.row, c.column)).collect::<Vec<_>>().join(" < "))
                }
            };
            let json = json!({
                "expectation": what, "note": pe.note, "required": pe.required, "expected": v.expected,
                "got": v.got, "tolerance": v.tolerance, "result": v.verdict, "pass": v.pass,
            });
            let what = match &pe.note {
                Some(n) => format!("{what} ({n})"),
                None => what,
            };
            let result = match (v.pass, pe.required) {
                (true, _) => v.verdict,
                (false, true) => format!("FAIL: {}", v.verdict),
                (false, false) => format!("{} (not required)", v.verdict),
            };
            Judged { what, expected: v.expected, got: v.got, tolerance: v.tolerance, result, pass: v.pass, required: pe.required, json }
        })
        .collect()
}

/// The judged expectations as a Markdown table (header, rule, a row each) and the closing count:
/// what `check --format md` prints and the expectations file of a reports folder holds.
pub(crate) fn markdown(judged: &[Judged]) -> (Vec<String>, String) {
    let row = |r: [&str; 5]| format!("| {} |", r.map(|s| s.replace('|', "\\|")).join(" | "));
    let mut lines = vec![row(["expectation", "expected", "got", "tolerance", "result"]), "|---|---|---|---|---|".to_string()];
    lines.extend(judged.iter().map(|j| row([&j.what, &j.expected, &j.got, &j.tolerance, &j.result])));
    (lines, Tally::of(judged).to_string())
}

/// How many judged expectations passed, failed (required and not met), and were not required
/// and not met.
struct Tally {
    passed: usize,
    failed: usize,
    reported: usize,
}

impl Tally {
    fn of(judged: &[Judged]) -> Tally {
        let failed = judged.iter().filter(|j| !j.pass && j.required).count();
        let reported = judged.iter().filter(|j| !j.pass && !j.required).count();
        Tally { passed: judged.len() - failed - reported, failed, reported }
    }
}

/// "3 passed, 0 failed", with the unmet expectations that are not required counted apart.
impl std::fmt::Display for Tally {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let Tally { passed, failed, reported } = self;
        write!(f, "{passed} passed, {failed} failed")?;
        if *reported > 0 {
            write!(f, ", {reported} not required and not met")?;
        }
        Ok(())
    }
}

/// JSON: `{passed, failed, not_required_unmet, rows: [{expectation, note, required, expected, got,
/// tolerance, result, pass}]}`.
fn check_expectations(plan: &Plan, store: &Store, resolved: &BTreeMap<usize, Resolved>, out: &Out) -> (Result<(), CliError>, Value) {
    if plan.expectations.is_empty() {
        return (Err(CliError::Failed(format!("profile `{}` declares no expectations", plan.profile))), Value::Null);
    }
    let tables = load_tables(plan, store, resolved);
    let judged = judge(&plan.expectations, &tables);
    let tally = Tally::of(&judged);
    if out.md {
        out.line(format!("### `pipeline check --profile {}`\n", plan.profile));
        let (lines, _) = markdown(&judged);
        for l in lines {
            out.line(l);
        }
        out.line("");
    } else {
        let header = ["expectation", "expected", "got", "tolerance", "result"];
        let rows: Vec<[&str; 5]> = judged.iter().map(|j| [j.what.as_str(), &j.expected, &j.got, &j.tolerance, &j.result]).collect();
        let widths: Vec<usize> = (0..5).map(|c| rows.iter().chain([&header]).map(|r| r[c].chars().count()).max().unwrap_or(0)).collect();
        for r in std::iter::once(&header).chain(&rows) {
            let cells: Vec<String> = r.iter().zip(&widths).map(|(s, w)| format!("{s:<w$}")).collect();
            out.line(cells.join("  ").trim_end());
        }
    }
    out.line(tally.to_string());
    let listed: Vec<Value> = judged.iter().map(|j| j.json.clone()).collect();
    let summary = json!({"passed": tally.passed, "failed": tally.failed, "not_required_unmet": tally.reported, "rows": listed});
    let failed = tally.failed;
    let result =
        if failed > 0 { Err(CliError::Failed(format!("{failed} expectation(s) of profile `{}` failed", plan.profile))) } else { Ok(()) };
    (result, summary)
}

/// Stage name → the tables in its current artifact (none if the stage is not built).
pub(crate) fn load_tables(plan: &Plan, store: &Store, resolved: &BTreeMap<usize, Resolved>) -> BTreeMap<String, Vec<ReportTable>> {
    let mut out = BTreeMap::new();
    for (&i, r) in resolved {
        if let Resolved::Fresh { fingerprint, manifest } = r {
            let dir = store.artifact_dir(plan.stages[i].kind.kind(), fingerprint);
            let tables = manifest
                .files
                .keys()
                .filter(|f| f.ends_with(".json"))
                .filter_map(|f| crate::regular_file::read_to_string_no_follow(&dir.join(f), crate::regular_file::RECORD_LIMIT).ok())
                .filter_map(|t| serde_json::from_str::<ReportTable>(&t).ok())
                .collect();
            out.insert(plan.stages[i].name.clone(), tables);
        }
    }
    out
}

/// Why a cell an expectation reads has no value to compare; the text fills the table's `got`
/// column, beside the cell's name, so it does not repeat it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub(crate) enum LookupError {
    #[error("`{stage}` is not built")]
    NotBuilt { stage: String },
    /// The stage's tables have no such row and column.
    #[error("no cell {} {}", cell.row, cell.column)]
    NoCell { cell: CellRef },
    /// The cell is there, but its value could not be computed.
    #[error("no value")]
    NoValue { cell: CellRef },
}

/// The cell a reference names: its mean and its replicates.
pub(crate) fn lookup<'a>(cell: &CellRef, tables: &'a BTreeMap<String, Vec<ReportTable>>) -> Result<&'a ReportCell, LookupError> {
    let ts = tables.get(&cell.stage).ok_or_else(|| LookupError::NotBuilt { stage: cell.stage.clone() })?;
    let c = ts.iter().find_map(|t| t.cell(&cell.row, &cell.column)).ok_or_else(|| LookupError::NoCell { cell: cell.clone() })?;
    if c.ours.is_none() {
        return Err(LookupError::NoValue { cell: cell.clone() });
    }
    Ok(c)
}

/// The replicates of a cell (a table written before replicates has its one value).
fn values(c: &ReportCell) -> Vec<f64> {
    if c.replicates.is_empty() {
        c.ours.into_iter().collect()
    } else {
        c.replicates.clone()
    }
}

fn fmt(v: f64) -> String {
    if v.abs() >= 100.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.4}")
    }
}

/// "38.8000 ± 2.1000 (n = 3)", or the value alone for one replicate: the mean and spread the
/// report stage stored in the cell.
pub(crate) fn fmt_cell(c: &ReportCell) -> String {
    let m = c.ours.unwrap_or(f64::NAN);
    match c.sd {
        Some(sd) => format!("{} ± {} (n = {})", fmt(m), fmt(sd), c.n()),
        None => fmt(m),
    }
}

/// One expectation's row: what was expected, what we got, the tolerance, the verdict.
struct Verdict {
    expected: String,
    got: String,
    tolerance: String,
    verdict: String,
    pass: bool,
}

/// The one-sided Welch p of each neighbouring pair of an ordering (1 where it cannot be tested).
fn pair_p_values(cells: &[CellRef], tables: &BTreeMap<String, Vec<ReportTable>>) -> Option<Vec<f64>> {
    let got: Vec<&ReportCell> = cells.iter().map(|c| lookup(c, tables)).collect::<Result<_, _>>().ok()?;
    Some(got.windows(2).map(|w| welch_less(&values(w[0]), &values(w[1])).unwrap_or(1.0)).collect())
}

/// Holm–Bonferroni adjusted p of every ordered pair, per expectation (empty for the others): a
/// table's orderings are one family of claims, so that the chance of any false claim about a
/// table is at most its α.
fn holm_by_table(expectations: &[PlannedExpectation], tables: &BTreeMap<String, Vec<ReportTable>>) -> Vec<Vec<f64>> {
    let raw: Vec<Vec<f64>> = expectations
        .iter()
        .map(|pe| match &pe.expectation {
            Expectation::Order { cells, .. } => pair_p_values(cells, tables).unwrap_or_default(),
            _ => Vec::new(),
        })
        .collect();
    let family = |pe: &PlannedExpectation| match &pe.expectation {
        Expectation::Order { cells, .. } => cells.first().map(|c| c.stage.clone()),
        _ => None,
    };
    let mut adjusted: Vec<Vec<f64>> = raw.iter().map(|r| vec![1.0; r.len()]).collect();
    let families: std::collections::BTreeSet<String> = expectations.iter().filter_map(family).collect();
    for f in families {
        let members: Vec<(usize, usize)> = expectations
            .iter()
            .enumerate()
            .filter(|(_, pe)| family(pe).as_ref() == Some(&f))
            .flat_map(|(i, _)| (0..raw[i].len()).map(move |k| (i, k)))
            .collect();
        let ps: Vec<f64> = members.iter().map(|&(i, k)| raw[i][k]).collect();
        for (&(i, k), a) in members.iter().zip(crate::stats::holm(&ps)) {
            adjusted[i][k] = a;
        }
    }
    adjusted
}

/// `adjusted`: for an ordering, the Holm-adjusted p of each neighbouring pair within its table's
/// family (see `holm_by_table`); a pair holds when that is below α.
fn evaluate(e: &Expectation, tables: &BTreeMap<String, Vec<ReportTable>>, adjusted: &[f64]) -> Verdict {
    let missing = |expected: String, tolerance: String, why: String| Verdict {
        expected,
        got: why,
        tolerance,
        verdict: "missing".into(),
        pass: false,
    };
    let plain = |expected: String, got: &ReportCell, tolerance: String, pass: bool| Verdict {
        expected,
        got: fmt_cell(got),
        tolerance,
        verdict: if pass { "pass".into() } else { "outside".into() },
        pass,
    };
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
                Ok(c) => plain(fmt(*value), c, tol_text, (c.ours.unwrap_or(f64::NAN) - value).abs() <= tol),
                Err(m) => missing(fmt(*value), tol_text, m.to_string()),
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
                Ok(c) => {
                    let got = c.ours.unwrap_or(f64::NAN);
                    plain(expected, c, "-".into(), min.is_none_or(|m| got >= m) && max.is_none_or(|m| got <= m))
                }
                Err(m) => missing(expected, "-".into(), m.to_string()),
            }
        }
        Expectation::Order { cells, alpha } => {
            let expected = "ascending".to_string();
            let tolerance = format!("Welch, α = {alpha}");
            let got: Result<Vec<&ReportCell>, LookupError> = cells.iter().map(|c| lookup(c, tables)).collect();
            let got = match got {
                Ok(g) => g,
                Err(m) => return missing(expected, tolerance, m.to_string()),
            };
            // Each neighbouring pair must be resolved as ordered; the verdict is the worst pair's.
            let mut verdicts = Vec::new();
            let mut pass = true;
            for (k, w) in got.windows(2).enumerate() {
                let (a, b) = (values(w[0]), values(w[1]));
                let holm = adjusted.get(k).copied().unwrap_or(1.0);
                let v = match welch_less(&a, &b) {
                    Some(p) if holm < *alpha => format!("holds (p = {}, Holm {})", fmt_p(p), fmt_p(holm)),
                    Some(p) if 1.0 - p < *alpha => {
                        pass = false;
                        format!("contradicted (p = {})", fmt_p(p))
                    }
                    Some(p) => {
                        pass = false;
                        format!("not resolved at n = {}/{} (p = {}, Holm {})", a.len(), b.len(), fmt_p(p), fmt_p(holm))
                    }
                    None => {
                        pass = false;
                        format!("not resolved at n = {}/{}", a.len(), b.len())
                    }
                };
                verdicts.push(v);
            }
            Verdict {
                expected,
                got: got.iter().map(|c| fmt_cell(c)).collect::<Vec<_>>().join(" < "),
                tolerance,
                verdict: verdicts.join("; "),
                pass,
            }
        }
    }
}

fn fmt_p(p: f64) -> String {
    if p < 1e-4 {
        format!("{p:.1e}")
    } else {
        format!("{p:.4}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manifest::expectations::parse_cell;

    #[test]
    fn a_missing_cell_says_whether_the_stage_the_cell_or_its_value_is_missing() {
        let cell = |row: &str, ours: Option<f64>| ReportCell { row: row.into(), column: "pos_cm".into(), ours, ..ReportCell::default() };
        let table = ReportTable { name: "table1".into(), title: "t".into(), cells: vec![cell("gru", Some(2.5)), cell("rnn", None)] };
        let tables = BTreeMap::from([("report/t".to_string(), vec![table])]);
        assert_eq!(lookup(&parse_cell("report/t gru pos_cm").unwrap(), &tables).unwrap().ours, Some(2.5));
        let e = lookup(&parse_cell("report/u gru pos_cm").unwrap(), &tables).unwrap_err();
        assert_eq!((e.to_string(), e), ("`report/u` is not built".into(), LookupError::NotBuilt { stage: "report/u".into() }));
        let lstm = parse_cell("report/t lstm pos_cm").unwrap();
        let e = lookup(&lstm, &tables).unwrap_err();
        assert_eq!((e.to_string(), e), ("no cell lstm pos_cm".into(), LookupError::NoCell { cell: lstm }));
        let rnn = parse_cell("report/t rnn pos_cm").unwrap();
        assert_eq!(lookup(&rnn, &tables).unwrap_err(), LookupError::NoValue { cell: rnn });
    }
}
