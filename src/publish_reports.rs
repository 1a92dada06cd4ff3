//! Copies the report stages' tables and figures into `reports/` and writes its index page, which
//! shows every table, links every figure, and says where they came from.

use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

use crate::manifest::Plan;
use crate::provenance::RunRecord;
use crate::store::{record::git_commit, record::rfc3339, CompletionRecord, Store, COMPLETION_FILE};

/// How long the run that wrote the reports took on the wall clock, and how much of it it built.
pub struct RunWall {
    pub seconds: f64,
    pub ran: usize,
    pub cached: usize,
    pub jobs: usize,
    /// The run's number in the store's journal, if it could be appended there.
    pub journal_run: Option<usize>,
}

pub fn publish(
    plan: &Plan,
    store: &Store,
    built: &BTreeMap<usize, CompletionRecord>,
    reports: &[usize],
    dest: &Path,
    wall: Option<&RunWall>,
) -> std::io::Result<()> {
    std::fs::create_dir_all(dest)?;
    let (generated, commit) = (rfc3339(std::time::SystemTime::now()), git_commit(&plan.dir));
    let mut record = RunRecord::of_run(plan, built, commit.clone(), generated.clone());
    // A run of some of the reports keeps the record of the others, which it leaves in place.
    if let Ok(Some(earlier)) = RunRecord::read(dest) {
        record.keep_unbuilt(plan, earlier);
    }
    let mut index = String::new();
    writeln!(index, "# Reproduced results\n").unwrap();
    writeln!(
        index,
        "Profile `{}`, generated {generated} from commit `{commit}`. Each table gives our value beside the paper's.\n",
        plan.profile
    )
    .unwrap();
    if let Some(w) = wall {
        // The run's own wall time, not a sum of stage times: what a user waits for `run all`.
        writeln!(
            index,
            "This run built {} stage(s) and found {} already built, in {} of wall time, {} job(s) side by side on {} ({} CPU(s)).\n",
            w.ran,
            w.cached,
            crate::scheduler::seconds(w.seconds),
            w.jobs,
            crate::store::record::cpu_model(),
            std::thread::available_parallelism().map_or(1, |n| n.get()),
        )
        .unwrap();
        if let (true, Some(run)) = (w.cached > 0, w.journal_run) {
            for line in earlier_builds(store, &record, run) {
                writeln!(index, "{line}\n").unwrap();
            }
        }
    }
    if commit.ends_with(crate::store::record::DIRTY_SUFFIX) {
        writeln!(
            index,
            "*Made from a tree with uncommitted changes: no commit reproduces this record, and `pipeline check --strict` refuses it.*\n"
        )
        .unwrap();
    }
    let publishing: Vec<usize> =
        plan.order.iter().copied().filter(|i| crate::registry::offers(plan.stages[*i].kind.kind()).publishes_reports).collect();
    // The headline first: each built report's JSON tables, in the index's order.
    let mut tables = Vec::new();
    for &i in publishing.iter().filter(|i| reports.contains(i)) {
        let m = &built[&i];
        let src = store.artifact_dir(plan.stages[i].kind.kind(), &m.fingerprint);
        for f in m.files.keys().filter(|f| f.ends_with(".json") && *f != COMPLETION_FILE) {
            let text = crate::regular_file::read_to_string(&src.join(f), crate::regular_file::RECORD_LIMIT)?;
            // A JSON file that is not a table (a figure's data, say) is not in the headline.
            if let Ok(t) = serde_json::from_str::<stage_api::ReportTable>(&text) {
                tables.push(t);
            }
        }
    }
    if let Some(headline) = crate::headline::section(&tables) {
        index.push_str(&headline);
    }
    for &i in &publishing {
        let name = plan.stages[i].name.as_str();
        if reports.contains(&i) {
            let m = &built[&i];
            let src = store.artifact_dir(plan.stages[i].kind.kind(), &m.fingerprint);
            let mut files: Vec<&String> = m.files.keys().filter(|f| *f != COMPLETION_FILE && !f.ends_with(".log")).collect();
            files.sort();
            for f in &files {
                let to = dest.join(f);
                if let Some(parent) = to.parent() {
                    std::fs::create_dir_all(parent)?;
                }
                // A FIFO would block the copy and a link would be written through: either is
                // replaced by the file.
                if std::fs::symlink_metadata(&to).is_ok_and(|m| !m.is_file() && !m.is_dir()) {
                    std::fs::remove_file(&to)?;
                }
                std::fs::copy(src.join(f), &to)?;
            }
            let produced = |f: &str| files.iter().any(|g| g.as_str() == f);
            for f in files.iter().filter(|f| f.ends_with(".md")) {
                section(
                    &mut index,
                    &crate::regular_file::read_to_string(&src.join(f), crate::regular_file::RECORD_LIMIT)?,
                    f.trim_end_matches(".md"),
                    None,
                    &produced,
                );
            }
            for f in files.iter().filter(|f| f.ends_with(".png")) {
                figure(&mut index, f.trim_end_matches(".png"), &produced);
            }
        } else if let Some(from) = record.stages.iter().find(|s| s.stage == name).and_then(|s| s.kept_from.as_deref()) {
            // Kept from an earlier run: its files are those already here, named by its `table`.
            let stem = crate::commands::expectations_file::table_stem(plan, i);
            let Ok(text) = crate::regular_file::read_to_string(&dest.join(format!("{stem}.md")), crate::regular_file::RECORD_LIMIT) else {
                continue;
            };
            let here = |f: &str| dest.join(f).is_file();
            section(&mut index, &text, stem, Some((name, from)), &here);
            if here(&format!("{stem}.png")) {
                figure(&mut index, stem, &here);
            }
        }
    }
    // The expectations judged on the tables just published, so that the verdicts a reader quotes
    // are in the record's own folder.
    if crate::commands::expectations_file::write(plan, &record, dest)? {
        writeln!(
            index,
            "## Expectations\n\nWhat `pipeline check` says of these tables, each verdict with its p values: [{0}]({0}).\n",
            crate::commands::expectations_file::FILE
        )
        .unwrap();
    }
    // Each stage's own build time and thread count, from its artifact; their sum is the compute
    // the reports cost (stages run side by side, so a run's wall time is shorter).
    let took: BTreeMap<&str, (f64, usize)> =
        built.iter().map(|(&i, m)| (plan.stages[i].name.as_str(), (m.provenance.duration_s, m.provenance.threads))).collect();
    let thread_seconds: f64 = took.values().map(|(d, t)| d * *t as f64).sum();
    writeln!(
        index,
        "## Provenance\n\nEvery stage of this run (and of the reports it kept from an earlier one): its fingerprint (code, parameters, inputs), the digest of its \
         outputs' bytes (also in [provenance.json](provenance.json); `pipeline check` compares a store with it), and \
         how long it took to build. Building them all took {} of thread time ({:.1} core-hours).\n\n\
         | stage | fingerprint | content digest | built on | took | threads |\n|---|---|---|---|---:|---:|",
        crate::scheduler::seconds(thread_seconds),
        thread_seconds / 3600.0
    )
    .unwrap();
    for s in &record.stages {
        let (d, t) = took.get(s.stage.as_str()).copied().unwrap_or((0.0, 0));
        let took = match &s.kept_from {
            Some(c) => format!("kept from `{}`", c.chars().take(12).collect::<String>()),
            None => crate::scheduler::seconds(d),
        };
        writeln!(index, "| `{}` | `{}` | `{}` | {} | {took} | {t} |", s.stage, s.fingerprint, s.content_digest, s.cpu).unwrap();
    }
    record.write(dest)?;
    crate::regular_file::write_replacing(&dest.join("README.md"), index)
}

/// For the stages of `record` this run found already built: which earlier runs of the store built
/// them (the journal's last run that ran each one at its recorded fingerprint), one sentence per
/// run, with that run's own wall time, so that a record published from a finished store still says
/// what building it cost. Stages no journal entry accounts for are counted on their own.
fn earlier_builds(store: &Store, record: &RunRecord, this_run: usize) -> Vec<String> {
    let Ok(journal) = crate::store::journal::read(store) else { return Vec::new() };
    let Some(this) = journal.entries.iter().find(|e| e.run == this_run) else { return Vec::new() };
    let earlier: Vec<_> = journal.entries.iter().filter(|e| e.run < this_run).collect();
    let mut by_run: BTreeMap<usize, usize> = BTreeMap::new();
    let mut unaccounted = 0;
    for s in record.stages.iter().filter(|s| s.kept_from.is_none() && !this.ran.contains(&s.stage)) {
        let builder = earlier.iter().rev().find(|e| e.ran.contains(&s.stage) && e.stages.get(&s.stage) == Some(&s.fingerprint));
        match builder {
            Some(e) => *by_run.entry(e.run).or_default() += 1,
            None => unaccounted += 1,
        }
    }
    let mut lines: Vec<String> = by_run
        .iter()
        .filter_map(|(run, n)| earlier.iter().find(|e| e.run == *run).map(|e| (n, e)))
        .map(|(n, e)| {
            format!(
                "{n} of the stage(s) it found were built by run {} of this store (`pipeline history`), started {} with profile `{}`: it built {} stage(s) and found {} already built, in {} of wall time.",
                e.run,
                e.started,
                e.profile,
                e.ran.len(),
                e.stages.len().saturating_sub(e.ran.len()),
                crate::scheduler::seconds(e.duration_s),
            )
        })
        .collect();
    match (unaccounted, lines.is_empty()) {
        (0, _) => {}
        (n, true) => lines.push(format!("The store's journal does not say which run built the {n} stage(s) it found.")),
        (n, false) => lines.push(format!("The store's journal does not say which run built the other {n}.")),
    }
    lines
}

/// One report's table in the index, with its data files, and where it came from if it was kept.
/// `exists` says which of the report's files there are: a figure may have no table data.
fn section(index: &mut String, text: &str, stem: &str, kept: Option<(&str, &str)>, exists: &dyn Fn(&str) -> bool) {
    writeln!(index, "{}\n", text.trim_end()).unwrap();
    if let Some((stage, from)) = kept {
        writeln!(index, "*`{stage}` was not rebuilt by this run: it is kept, with its record, from the run of commit `{from}`.*\n")
            .unwrap();
    }
    if let Some(line) = data_line(stem, exists) {
        writeln!(index, "{line}\n").unwrap();
    }
}

/// "Data: …" with a link to each of the report's CSV and JSON files that exists, or `None` when
/// it has neither, so that the index never links a file the report did not write.
fn data_line(stem: &str, exists: &dyn Fn(&str) -> bool) -> Option<String> {
    let links: Vec<String> =
        ["csv", "json"].iter().map(|ext| format!("{stem}.{ext}")).filter(|f| exists(f)).map(|f| format!("[{f}]({f})")).collect();
    (!links.is_empty()).then(|| format!("Data: {}", links.join(", ")))
}

fn figure(index: &mut String, stem: &str, exists: &dyn Fn(&str) -> bool) {
    writeln!(index, "![{stem}]({stem}.png)\n").unwrap();
    if exists(&format!("{stem}.svg")) {
        writeln!(index, "[{stem}.svg]({stem}.svg)\n").unwrap();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_data_line_links_only_files_the_report_wrote() {
        let table = |f: &str| ["table1.md", "table1.csv", "table1.json"].contains(&f);
        assert_eq!(data_line("table1", &table).as_deref(), Some("Data: [table1.csv](table1.csv), [table1.json](table1.json)"));
        let only_csv = |f: &str| f == "figure5.csv";
        assert_eq!(data_line("figure5", &only_csv).as_deref(), Some("Data: [figure5.csv](figure5.csv)"));
        let figure = |f: &str| ["figure3.md", "figure3.png", "figure3.svg"].contains(&f);
        assert_eq!(data_line("figure3", &figure), None);
    }

    #[test]
    fn a_figure_without_data_gets_no_data_line() {
        let files = |f: &str| ["figure3.md", "figure3.png", "figure3.svg"].contains(&f);
        let mut index = String::new();
        section(&mut index, "# Figure 3\n\ncaption", "figure3", None, &files);
        figure(&mut index, "figure3", &files);
        assert!(!index.contains("Data:"), "{index}");
        assert!(index.contains("[figure3.svg](figure3.svg)"), "{index}");
        let no_svg = |f: &str| f == "figure3.png";
        let mut index = String::new();
        figure(&mut index, "figure3", &no_svg);
        assert_eq!(index, "![figure3](figure3.png)\n\n");
    }
}
