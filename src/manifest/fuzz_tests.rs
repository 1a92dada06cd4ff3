//! Property tests over mutated manifests, `--set` values and sweeps: whatever the bytes,
//! validation ends quickly in a plan or an error, never a panic; and every mutation that makes a
//! manifest, an override or a sweep invalid by construction is refused.

use std::path::Path;
use std::time::{Duration, Instant};

use proptest::prelude::*;

use super::plan::parse_with;
use crate::commands::sweep::{combination_count, parse_axis, MAX_COMBINATIONS};

const BASE: &str = "\
seed: 7
defaults:
  probe: {value: 1}
stages:
  - name: probe/a
    params: {value: 1, sleep_ms: 0}
  - name: \"probe/m-{x}\"
    matrix: {x: [p, q]}
    inputs: {up: probe/a}
    params: {value: 2}
  - name: probe/c
    inputs: {up: [probe/m-p, probe/m-q]}
    params: {value: 3, table: true}
profiles:
  smoke:
    probe: {sleep_ms: 0}
  other:
    probe/c: {value: 4}
expectations:
  default:
    - {cell: probe/c probe value, value: 3, abs: 0.5}
";

/// Characters that matter to YAML and to the manifest, and some that do not.
const ALPHABET: &[u8] = b"{}[]:,-'\"#&*!|>%@`\n \t0123456789.eE+abcxyz/_\\\xc3\xa9";

fn timed(text: &str) -> (bool, Duration) {
    timed_with(text, &[])
}

fn timed_with(text: &str, sets: &[String]) -> (bool, Duration) {
    let start = Instant::now();
    let ok = parse_with(Path::new("m.yaml"), text, "default", sets).is_ok();
    (ok, start.elapsed())
}

/// Scopes and keys an override may start with: real ones, near misses and nonsense.
const SCOPES: &[&str] = &[
    "probe.value",
    "probe/a.value",
    "probe/m-p.sleep_ms",
    "probe/c.table",
    "probe.threads",
    "probe.valeu",
    "prob.value",
    "probe",
    "probe/zz.value",
    "",
];

#[test]
fn the_base_manifest_is_valid() {
    assert!(timed(BASE).0);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10_000, failure_persistence: None, ..ProptestConfig::default() })]

    /// Any byte inserted, deleted or replaced, a few times over: a plan or an error, in time.
    #[test]
    fn random_mutations_never_panic_or_hang(edits in prop::collection::vec((0usize..10_000, 0usize..3, 0usize..ALPHABET.len()), 1..6)) {
        let mut bytes = BASE.as_bytes().to_vec();
        for (at, op, ch) in edits {
            let at = at % (bytes.len() + 1);
            match op {
                0 => bytes.insert(at, ALPHABET[ch]),
                1 if at < bytes.len() => { bytes.remove(at); }
                _ if at < bytes.len() => bytes[at] = ALPHABET[ch],
                _ => {}
            }
        }
        let Ok(text) = String::from_utf8(bytes) else { return Ok(()) };
        let (_, took) = timed(&text);
        prop_assert!(took < Duration::from_secs(5), "took {took:?}");
        // Every error of the YAML parser names its line, those it gives no position included.
        if let Err(e) = parse_with(Path::new("m.yaml"), &text, "default", &[]) {
            prop_assert!(e.line.is_some() || !e.message.starts_with("YAML syntax error"), "{e}:\n{text}");
        }
    }

    /// Mutations that make the manifest invalid are refused, wherever they land.
    #[test]
    fn invalid_mutations_are_refused(kind in 0usize..8, which in 0usize..3) {
        // `which` moves the unknown keys of case 0 between the stages.
        let stage = ["probe/a", "\"probe/m-{x}\"", "probe/c"][which];
        let at = format!("  - name: {stage}\n");
        let text = match kind {
            0 => BASE.replace(&at, &format!("{at}    params: {{valeu: 1}}\n    parms: {{}}\n")),
            1 => BASE.replace("params: {value: 1, sleep_ms: 0}", "params: {value: 1, threads: 0}"),
            2 => BASE.replace("inputs: {up: probe/a}", "inputs: {up: probe/zz}"),
            3 => BASE.replace("value: 3, abs", "value: .nan, abs"),
            4 => BASE.replace("  smoke:\n", "  smoke:\n    prob: {value: 1}\n"),
            5 => BASE.replace("seed: 7\n", "seed: 7\nseed: 8\n"),
            6 => BASE.replace("matrix: {x: [p, q]}", &format!("matrix: {{{}}}", (0..5).map(|k| format!("k{k}: [0,1,2,3,4,5,6,7,8,9]")).collect::<Vec<_>>().join(", "))),
            _ => format!("{BASE}---\nseed: 1\n"),
        };
        prop_assume!(text != BASE);
        let (ok, took) = timed(&text);
        prop_assert!(!ok, "accepted:\n{text}");
        prop_assert!(took < Duration::from_secs(5));
    }

    /// Any value after any scope, as `--set` gives it: a plan or an error, in time.
    #[test]
    fn random_overrides_never_panic_or_hang(scope in 0usize..SCOPES.len(), value in prop::collection::vec(0usize..ALPHABET.len(), 0..24)) {
        let bytes: Vec<u8> = value.iter().map(|&c| ALPHABET[c]).collect();
        let Ok(value) = String::from_utf8(bytes) else { return Ok(()) };
        let set = format!("{}={value}", SCOPES[scope]);
        let (_, took) = timed_with(BASE, std::slice::from_ref(&set));
        prop_assert!(took < Duration::from_secs(5), "{set}: took {took:?}");
    }

    /// Overrides that cannot be right are refused, whatever the stage they reach.
    #[test]
    fn invalid_overrides_are_refused(kind in 0usize..7, which in 0usize..3) {
        let scope = ["probe", "probe/a", "probe/m-q"][which];
        let set = match kind {
            0 => format!("{scope}.value=.nan"),
            1 => format!("{scope}.sleep_ms=-.inf"),
            2 => format!("{scope}.threads=0"),
            3 => format!("{scope}.valeu=1"),
            4 => format!("{scope}.value="),
            5 => format!("{scope}.value=[1"),
            _ => format!("{scope}..value=1"),
        };
        let (ok, took) = timed_with(BASE, std::slice::from_ref(&set));
        prop_assert!(!ok, "accepted --set {set}");
        prop_assert!(took < Duration::from_secs(5));
    }

    /// Any `--sweep` text: parsed or refused, and counted without being built, never past the
    /// limit.
    #[test]
    fn random_sweeps_are_counted_before_they_are_built(specs in prop::collection::vec((0usize..SCOPES.len(), 0usize..300, prop::collection::vec(0usize..ALPHABET.len(), 0..6)), 1..5)) {
        let start = Instant::now();
        let mut axes = Vec::new();
        for (scope, n, extra) in &specs {
            let extra: Vec<u8> = extra.iter().map(|&c| ALPHABET[c]).collect();
            let Ok(extra) = String::from_utf8(extra) else { return Ok(()) };
            let values: Vec<String> = (0..*n).map(|i| i.to_string()).collect();
            if let Ok(a) = parse_axis(&format!("{}={}{extra}", SCOPES[*scope], values.join(","))) {
                axes.push(a);
            }
        }
        let product = axes.iter().try_fold(1usize, |n, a| n.checked_mul(a.values.len()));
        match combination_count(&axes) {
            Ok(n) => prop_assert!(Some(n) == product && n <= MAX_COMBINATIONS),
            Err(_) => prop_assert!(product.is_none_or(|n| n > MAX_COMBINATIONS)),
        }
        prop_assert!(start.elapsed() < Duration::from_secs(5));
    }
}

proptest! {
    // Each case parses a manifest that may expand aliases up to the parser's limit: fewer cases.
    #![proptest_config(ProptestConfig { cases: 300, failure_persistence: None, ..ProptestConfig::default() })]

    /// Chains of anchors, each aliasing the one before several times (the parser expands them up
    /// to a limit), perhaps an alias to no anchor: any error names its line.
    #[test]
    fn alias_chains_name_their_line(depth in 1usize..12, width in 1usize..12, unknown in any::<bool>()) {
        // In a stage's parameters, which the raw manifest holds as YAML values, aliases expanded.
        let mut chain = String::from("  - name: probe/z\n    params:\n      a0: &a0 [1, 2, 3]\n");
        for k in 1..depth {
            chain.push_str(&format!("      a{k}: &a{k} [{}]\n", vec![format!("*a{}", k - 1); width].join(", ")));
        }
        if unknown {
            chain.push_str("      b: *nowhere\n");
        }
        let text = BASE.replace("stages:\n", &format!("stages:\n{chain}"));
        let start = Instant::now();
        let e = parse_with(Path::new("m.yaml"), &text, "default", &[]).err().expect("probe/z has unknown parameters");
        prop_assert!(e.line.is_some(), "{e}:\n{text}");
        prop_assert!(start.elapsed() < Duration::from_secs(5));
    }
}
