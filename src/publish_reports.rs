//! Copies the report stages' tables and figures into `reports/` and writes its index page, which
//! shows every table, links every figure, and says where they came from.

use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

use crate::manifest::Plan;
use crate::store::{record::git_commit, record::rfc3339, ArtifactManifest, Store, MANIFEST_FILE};

pub fn publish(
    plan: &Plan,
    store: &Store,
    built: &BTreeMap<usize, ArtifactManifest>,
    reports: &[usize],
    dest: &Path,
) -> std::io::Result<()> {
    std::fs::create_dir_all(dest)?;
    let mut index = String::new();
    writeln!(index, "# Reproduced results\n").unwrap();
    writeln!(
        index,
        "Profile `{}`, generated {} from commit `{}`. Each table gives our value beside the paper's.\n",
        plan.profile,
        rfc3339(std::time::SystemTime::now()),
        git_commit(&plan.dir)
    )
    .unwrap();
    let mut provenance = String::from("\n## Provenance\n\n| stage | fingerprint |\n|---|---|\n");
    for &i in reports {
        let m = &built[&i];
        let src = store.artifact_dir(plan.stages[i].kind.kind(), &m.fingerprint);
        writeln!(provenance, "| `{}` | `{}` |", plan.stages[i].name, m.fingerprint).unwrap();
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
    for i in 0..plan.stages.len() {
        if let (Some(m), false) = (built.get(&i), reports.contains(&i)) {
            writeln!(provenance, "| `{}` | `{}` |", plan.stages[i].name, m.fingerprint).unwrap();
        }
    }
    index.push_str(&provenance);
    std::fs::write(dest.join("README.md"), index)
}
