//! Every relative link of the documentation (`README.md`, `docs/`, `reports/`) names a file or folder that exists.

use std::path::{Path, PathBuf};

/// The Markdown files whose links a reader follows: the README, the pages under `docs/`, and every
/// page under `reports/` (the index, the tables and figures, the CI record's folder).
fn documentation(root: &Path) -> Vec<PathBuf> {
    let mut files = vec![root.join("README.md")];
    for dir in ["docs", "reports"] {
        markdown_under(&root.join(dir), &mut files);
    }
    files.sort();
    files
}

fn markdown_under(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            markdown_under(&path, out);
        } else if path.extension().is_some_and(|e| e == "md") {
            out.push(path);
        }
    }
}

/// The targets of the inline links and images (`[text](target)`, `![alt](target)`) and of the
/// reference definitions (`[name]: target`) of a Markdown text, outside code blocks and code
/// spans, where `](` is code rather than a link.
fn link_targets(text: &str) -> Vec<String> {
    let mut targets = Vec::new();
    let mut fence: Option<&str> = None;
    for line in text.lines() {
        let trimmed = line.trim_start();
        if let Some(f) = fence {
            if trimmed.starts_with(f) {
                fence = None;
            }
            continue;
        }
        if let Some(f) = ["```", "~~~"].into_iter().find(|f| trimmed.starts_with(f)) {
            fence = Some(f);
            continue;
        }
        let prose = without_code_spans(line);
        if let Some(target) = reference_definition(&prose) {
            targets.push(target);
        }
        let mut rest = prose.as_str();
        while let Some(at) = rest.find("](") {
            rest = &rest[at + 2..];
            // The target ends at the parenthesis that closes the one opened, so that a path with
            // balanced parentheses in it stays whole.
            let mut depth = 1;
            let end = rest.char_indices().find_map(|(i, c)| {
                match c {
                    '(' => depth += 1,
                    ')' => depth -= 1,
                    _ => {}
                }
                (depth == 0).then_some(i)
            });
            let Some(end) = end else { break };
            targets.push(destination(&rest[..end]));
            rest = &rest[end + 1..];
        }
    }
    targets
}

/// The line with every code span blanked out.
fn without_code_spans(line: &str) -> String {
    let mut out = String::with_capacity(line.len());
    let mut in_code = false;
    for c in line.chars() {
        if c == '`' {
            in_code = !in_code;
            out.push(' ');
        } else {
            out.push(if in_code { ' ' } else { c });
        }
    }
    out
}

/// `[name]: target` at the start of a line (up to three spaces in, as CommonMark allows).
fn reference_definition(line: &str) -> Option<String> {
    let indent = line.len() - line.trim_start_matches(' ').len();
    let line = line.trim_start_matches(' ');
    if indent > 3 || !line.starts_with('[') || line.starts_with("[^") {
        return None;
    }
    let close = line.find("]:")?;
    Some(destination(line[close + 2..].trim()))
}

/// A link's destination without its title (`target "title"`) or angle brackets (`<target>`).
fn destination(raw: &str) -> String {
    let raw = raw.trim();
    if let Some(inner) = raw.strip_prefix('<') {
        return inner.split('>').next().unwrap_or("").to_string();
    }
    raw.split_whitespace().next().unwrap_or("").to_string()
}

/// The path a target names relative to the page (or the repository root, for `/…`), or `None`
/// for a target that is not a local file: a URL, a mail address, or an anchor in the page itself.
fn local_path(target: &str) -> Option<String> {
    let lower = target.to_ascii_lowercase();
    if target.is_empty() || target.starts_with('#') || ["http://", "https://", "mailto:"].iter().any(|s| lower.starts_with(s)) {
        return None;
    }
    let path = target.split(['#', '?']).next().unwrap_or("");
    Some(path.replace("%20", " "))
}

/// Every link of the pages that names a missing file, as `page: target`.
fn broken_links(root: &Path, pages: &[PathBuf]) -> Vec<String> {
    let mut broken = Vec::new();
    for page in pages {
        let text = std::fs::read_to_string(page).unwrap_or_else(|e| panic!("cannot read {}: {e}", page.display()));
        let dir = page.parent().unwrap_or(root);
        for target in link_targets(&text) {
            let Some(path) = local_path(&target) else { continue };
            let resolved = match path.strip_prefix('/') {
                Some(from_root) => root.join(from_root),
                None => dir.join(&path),
            };
            if !resolved.exists() {
                let page = page.strip_prefix(root).unwrap_or(page);
                broken.push(format!("{}: {target}", page.display()));
            }
        }
    }
    broken
}

#[test]
fn every_relative_link_of_the_documentation_resolves() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let pages = documentation(root);
    assert!(pages.iter().any(|p| p.ends_with("reports/README.md")), "the reports' index should be among the pages checked");
    let broken = broken_links(root, &pages);
    assert!(broken.is_empty(), "links to files that do not exist:\n  {}", broken.join("\n  "));
}

#[test]
fn targets_are_read_from_links_images_and_definitions() {
    let text = "See [the index](reports/README.md#provenance) and ![a figure](fig.png \"Figure\").\n\
                [a path](a_(b).md), [angled](<with space.md>)\n\
                [ref]: docs/ref.md\n";
    assert_eq!(link_targets(text), ["reports/README.md#provenance", "fig.png", "a_(b).md", "with space.md", "docs/ref.md"]);
}

#[test]
fn code_is_not_read_for_links() {
    let text = "`x[0](1)` is code\n```\nlet v = a[i](j);\n```\nbut [this](real.md) is a link\n";
    assert_eq!(link_targets(text), ["real.md"]);
}

#[test]
fn urls_and_anchors_are_skipped() {
    assert_eq!(local_path("https://example.org/a.md"), None);
    assert_eq!(local_path("HTTP://example.org"), None);
    assert_eq!(local_path("#provenance"), None);
    assert_eq!(local_path("mailto:someone@example.org"), None);
    assert_eq!(local_path("table1.md#rows").as_deref(), Some("table1.md"));
}

#[test]
fn a_link_to_a_missing_file_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("docs")).unwrap();
    std::fs::write(dir.path().join("docs/there.md"), "# There\n").unwrap();
    let page = dir.path().join("README.md");
    std::fs::write(
        &page,
        "[here](docs/there.md), [folder](docs), [root](/docs/there.md), [web](https://example.org/x.md), [self](#top)\n\
         Data: [figure3.csv](figure3.csv)\n",
    )
    .unwrap();
    assert_eq!(broken_links(dir.path(), &[page]), ["README.md: figure3.csv"]);
}
