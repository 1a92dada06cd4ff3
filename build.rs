//! Digests the source of every stage crate, so that a stage's fingerprint changes whenever the code
//! that produces it changes (no hand-bumped version numbers); digests each crate's locked
//! dependency closure with the compiler, target and features, so that a dependency upgrade or a
//! `cuda` build changes it too; and records dependency versions for provenance.

use std::path::Path;

/// The crates whose source is digested, as (env name, folder, package in Cargo.lock): every
/// folder under `stages/` (a new stage crate is picked up without an edit here), and the runner's
/// own `probe` kind. The registry combines them per stage kind.
fn crates() -> Vec<(String, std::path::PathBuf, String)> {
    let mut out = vec![("PROBE".to_string(), Path::new("src/probe").to_path_buf(), "pipeline".to_string())];
    let mut dirs: Vec<_> = std::fs::read_dir("stages").expect("stages/ is readable").flatten().map(|e| e.path()).collect();
    dirs.sort();
    for dir in dirs {
        let Ok(toml) = std::fs::read_to_string(dir.join("Cargo.toml")) else { continue };
        let package = toml
            .lines()
            .find_map(|l| l.trim().strip_prefix("name = ").map(|v| v.trim_matches('"').to_string()))
            .expect("a stage crate's Cargo.toml names its package");
        let env = dir.file_name().unwrap().to_string_lossy().to_uppercase().replace('-', "_");
        out.push((env, dir, package));
    }
    out
}

/// Dependencies whose versions are written into every provenance record.
const TRACKED: [&str; 9] = ["rapier3d", "parry3d", "candle-core", "candle-nn", "polars", "arrow", "parquet", "plotters", "safetensors"];

fn main() {
    let lock = std::fs::read_to_string("Cargo.lock").unwrap_or_default();
    let packages = lock_packages(&lock);
    let toolchain = toolchain();
    println!("cargo:rerun-if-changed=stages");
    for (name, dir, package) in crates() {
        let mut h = blake3::Hasher::new();
        let root = dir.as_path();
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
        println!("cargo:rerun-if-changed={}", dir.display());
        println!("cargo:rustc-env=CODE_DIGEST_{name}={}", h.finalize().to_hex());
        let mut d = blake3::Hasher::new();
        d.update(toolchain.as_bytes());
        for p in closure(&packages, &package) {
            d.update(p.as_bytes());
            d.update(&[0]);
        }
        println!("cargo:rustc-env=DEPS_DIGEST_{name}={}", d.finalize().to_hex());
    }
    println!("cargo:rerun-if-changed=Cargo.lock");
    println!("cargo:rerun-if-env-changed=RUSTC");
    println!("cargo:rustc-env=TOOLCHAIN={toolchain}");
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

/// The compiler, the target and its enabled features, and this build's cargo features: what
/// besides source and dependencies decides the machine code.
fn toolchain() -> String {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let version = std::process::Command::new(rustc)
        .arg("--version")
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|| "rustc (unknown)".into());
    let env = |k: &str| std::env::var(k).unwrap_or_default();
    let mut features: Vec<String> =
        std::env::vars().filter_map(|(k, _)| k.strip_prefix("CARGO_FEATURE_").map(|f| f.to_lowercase())).collect();
    // `probe` adds the tests' stage kind and changes no other kind's machine code, so a test
    // build computes the fingerprints a user's build does.
    features.retain(|f| f != "probe");
    features.sort();
    format!(
        "{version}; target {} ({}); profile {}; features [{}]",
        env("TARGET"),
        env("CARGO_CFG_TARGET_FEATURE"),
        env("PROFILE"),
        features.join(", ")
    )
}

/// A locked package: `name version source`, and its dependencies as Cargo.lock writes them
/// (`name`, or `name version` where several versions are locked).
struct Locked {
    id: String,
    name: String,
    version: String,
    deps: Vec<String>,
}

/// The `[[package]]` entries of a Cargo.lock (a flat, line-based format: no TOML parser needed).
fn lock_packages(lock: &str) -> Vec<Locked> {
    let mut out: Vec<Locked> = Vec::new();
    let mut in_deps = false;
    for line in lock.lines() {
        let line = line.trim();
        if line == "[[package]]" {
            out.push(Locked { id: String::new(), name: String::new(), version: String::new(), deps: Vec::new() });
            in_deps = false;
            continue;
        }
        let Some(p) = out.last_mut() else { continue };
        let value = |l: &str| l.split_once(" = ").map(|(_, v)| v.trim_matches('"').to_string()).unwrap_or_default();
        if in_deps {
            if line.starts_with(']') {
                in_deps = false;
            } else {
                p.deps.push(line.trim_end_matches(',').trim_matches('"').to_string());
            }
        } else if line.starts_with("name = ") {
            p.name = value(line);
        } else if line.starts_with("version = ") {
            p.version = value(line);
        } else if line.starts_with("source = ") || line.starts_with("checksum = ") {
            p.id.push_str(&value(line));
            p.id.push(' ');
        } else if line.starts_with("dependencies = [") {
            in_deps = !line.ends_with(']');
        }
    }
    for p in &mut out {
        p.id = format!("{} {} {}", p.name, p.version, p.id.trim());
    }
    out
}

/// Every package `root` depends on, directly or not (itself excluded), by id, sorted.
fn closure(packages: &[Locked], root: &str) -> Vec<String> {
    let find = |dep: &str| -> Option<usize> {
        let mut parts = dep.split(' ');
        let name = parts.next()?;
        let version = parts.next();
        packages.iter().position(|p| p.name == name && version.is_none_or(|v| p.version == v))
    };
    let mut seen = std::collections::BTreeSet::new();
    let mut todo: Vec<usize> = packages.iter().position(|p| p.name == root).into_iter().collect();
    while let Some(i) = todo.pop() {
        for d in &packages[i].deps {
            if let Some(j) = find(d) {
                if seen.insert(j) {
                    todo.push(j);
                }
            }
        }
    }
    let mut ids: Vec<String> = seen.into_iter().filter(|&j| packages[j].name != root).map(|j| packages[j].id.clone()).collect();
    ids.sort();
    ids
}
