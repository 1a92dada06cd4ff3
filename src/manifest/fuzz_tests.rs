//! Property tests over mutated manifests: whatever the bytes, validation ends quickly in a plan
//! or an error, never a panic; and every mutation that makes a manifest invalid by construction
//! is refused.

use std::path::Path;
use std::time::{Duration, Instant};

use proptest::prelude::*;

use super::plan::parse_with;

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
    let start = Instant::now();
    let ok = parse_with(Path::new("m.yaml"), text, "default", &[]).is_ok();
    (ok, start.elapsed())
}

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
}
