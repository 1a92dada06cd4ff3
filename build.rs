//! Digests the source of every stage crate, so that a stage's fingerprint changes whenever the code
//! that produces it changes (no hand-bumped version numbers), and records dependency versions for
//! provenance.

use std::path::Path;

/// Crates whose source is digested; the registry combines them per stage kind.
const CRATES: [(&str, &str); 8] = [
    ("API", "stages/api"),
    ("SHAPES", "stages/shapes"),
    ("SIMULATE", "stages/simulate"),
    ("MODEL", "stages/model"),
    ("EVALUATE", "stages/evaluate"),
    ("REPORT", "stages/report"),
    ("BASELINE", "stages/baseline"),
    ("PROBE", "src/probe"),
];

/// Dependencies whose versions are written into every provenance record.
const TRACKED: [&str; 9] =
    ["rapier3d", "parry3d", "candle-core", "candle-nn", "polars", "arrow", "parquet", "plotters", "safetensors"];

fn main() {
    for (name, dir) in CRATES {
        let mut h = blake3::Hasher::new();
        let root = Path::new(dir);
        let mut files = Vec::new();
        collect(root, &mut files);
        files.sort();
        for f in &files {
            let rel = f.strip_prefix(root).unwrap().to_string_lossy().replace('\\', "/");
            h.update(rel.as_bytes());
            h.update(&[0]);
            h.update(&std::fs::read(f).unwrap());
            h.update(&[0]);
        }
        println!("cargo:rerun-if-changed={dir}");
        println!("cargo:rustc-env=CODE_DIGEST_{name}={}", h.finalize().to_hex());
    }
    let lock = std::fs::read_to_string("Cargo.lock").unwrap_or_default();
    println!("cargo:rerun-if-changed=Cargo.lock");
    println!("cargo:rustc-env=TRACKED_VERSIONS={}", tracked_versions(&lock));
}

/// Source files of a crate: everything under `src/` plus its Cargo.toml (or, for a plain folder,
/// its files).
fn collect(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let p = e.path();
        let name = e.file_name();
        let name = name.to_string_lossy();
        if p.is_dir() {
            if name != "tests" && name != "benches" && name != "target" && !name.starts_with('.') {
                collect(&p, out);
            }
        } else if name.ends_with(".rs") || name == "Cargo.toml" || name.ends_with(".yaml") {
            out.push(p);
        }
    }
}

fn tracked_versions(lock: &str) -> String {
    let mut found = Vec::new();
    let mut name = None;
    for line in lock.lines() {
        if let Some(n) = line.strip_prefix("name = ") {
            name = Some(n.trim_matches('"').to_string());
        } else if let (Some(v), Some(n)) = (line.strip_prefix("version = "), name.take()) {
            if TRACKED.contains(&n.as_str()) {
                found.push(format!("{n} {}", v.trim_matches('"')));
            }
        }
    }
    found.sort();
    found.dedup();
    found.join(", ")
}
