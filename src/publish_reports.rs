//! Copies the report stages' tables and figures into `reports/` and writes its index page, which
//! shows every table, links every figure, and says where they came from.

use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

use crate::manifest::Plan;
use crate::provenance::RunRecord;
use crate::store::{record::git_commit, record::rfc3339, ArtifactManifest, Store, MANIFEST_FILE};

pub fn publish(
    plan: &Plan,
    store: &Store,
    built: &BTreeMap<usize, ArtifactManifest>,
    reports: &[usize],
    dest: &Path,
) -> std::io::Result<()> {
    std::fs::create_dir_all(dest)?;
    let (generated, commit) = (rfc3339(std::time::SystemTime::now()), git_commit(&plan.dir));
    let mut index = String::new();
    writeln!(index, "# Reproduced results\n").unwrap();
    writeln!(index, "Profile `{}`, generated {generated} from commit `{commit}`. Each table gives our value beside the paper's.\n", plan.profile)
        .unwrap();
    for &i in reports {
        let m = &built[&i];
        let src = store.artifact_dir(plan.stages[i].kind.kind(), &m.fingerprint);
        let mut files: Vec<&String> = m.files.keys().filter(|f| *f != MANIFEST_FILE && !f.ends_with(".log")).collect();
        files.sort();
        for f in &files {
            let to = dest.join(f);
            if let Some(parent) = to.parent() {
                std::fs::create_dir_all(parent)?;
            }
            std::fs::copy(src.join(f), &to)?;
        }
        for f in &files {
            if f.ends_with(".md") {
                let text = std::fs::read_to_string(src.join(f))?;
                writeln!(index, "{}\n", text.trim_end()).unwrap();
                let stem = f.trim_end_matches(".md");
                writeln!(index, "Data: [{stem}.csv]({stem}.csv), [{stem}.json]({stem}.json)\n").unwrap();
            }
        }
        for f in &files {
            if f.ends_with(".png") {
                let stem = f.trim_end_matches(".png");
                writeln!(index, "![{stem}]({f})\n\n[{stem}.svg]({stem}.svg)\n").unwrap();
            }
        }
    }
    let record = RunRecord::of_run(plan, built, commit, generated);
    // Each stage's own build time and thread count, from its artifact; their sum is the compute
    // the reports cost (stages run side by side, so a run's wall time is shorter).
    let took: BTreeMap<&str, (f64, usize)> =
        built.iter().map(|(&i, m)| (plan.stages[i].name.as_str(), (m.provenance.duration_s, m.provenance.threads))).collect();
    let thread_seconds: f64 = took.values().map(|(d, t)| d * *t as f64).sum();
    writeln!(
        index,
        "## Provenance\n\nEvery stage of this run: its fingerprint (code, parameters, inputs), the digest of its \
         outputs' bytes (also in [provenance.json](provenance.json); `pipeline check` compares a store with it), and \
         how long it took to build. Building them all took {} of thread time ({:.1} core-hours).\n\n\
         | stage | fingerprint | content digest | built on | took | threads |\n|---|---|---|---|---:|---:|",
        crate::scheduler::seconds(thread_seconds),
        thread_seconds / 3600.0
    )
    .unwrap();
    for s in &record.stages {
        let (d, t) = took.get(s.stage.as_str()).copied().unwrap_or((0.0, 0));
        writeln!(index, "| `{}` | `{}` | `{}` | {} | {} | {t} |", s.stage, s.fingerprint, s.content_digest, s.cpu, crate::scheduler::seconds(d)).unwrap();
    }
    record.write(dest)?;
    std::fs::write(dest.join("README.md"), index)
}
