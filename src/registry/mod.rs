//! The stage kinds this binary knows, each registered once with the crates its code comes from
//! and what it offers the runner; the only place in the runner that names a stage crate or a kind.

use stage_api::Stage;

pub mod tools;

/// A crate whose source and locked dependencies `build.rs` digests.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Crate {
    pub name: &'static str,
    /// blake3 of its source files (`build.rs`).
    pub source: &'static str,
    /// blake3 of its locked dependency closure, the compiler, the target and the build's features.
    pub deps: &'static str,
}

/// `crate_digests!(SHAPES)`: the digests `build.rs` wrote for the folder `stages/shapes`.
macro_rules! digests {
    ($name:ident) => {
        Crate {
            name: stringify!($name),
            source: env!(concat!("CODE_DIGEST_", stringify!($name))),
            deps: env!(concat!("DEPS_DIGEST_", stringify!($name))),
        }
    };
}

const API: Crate = digests!(API);
const SHAPES: Crate = digests!(SHAPES);
const SIMULATE: Crate = digests!(SIMULATE);
const MODEL: Crate = digests!(MODEL);
const EVALUATE: Crate = digests!(EVALUATE);
const REPORT: Crate = digests!(REPORT);
const BASELINE: Crate = digests!(BASELINE);
const PLOT: Crate = digests!(PLOT);
const STUDY: Crate = digests!(STUDY);
#[cfg(any(test, feature = "probe"))]
const PROBE: Crate = digests!(PROBE);

/// What a kind offers the runner and the commands besides running; they ask for a capability,
/// never for a kind by name, so a new kind that has one is served without touching them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Capabilities {
    /// Takes `seeds`: replicated as NAME, NAME@1, … each with its own seed (a random start worth
    /// replicating).
    pub replicable: bool,
    /// The list slot, if any, whose replicated stages it groups into one row each (a table's
    /// `evaluations`); every other slot takes one replicate per replicate of the stage.
    pub groups_replicates: Option<&'static str>,
    /// Its tables and figures are what `run all` publishes into `reports/`.
    pub publishes_reports: bool,
    /// Its artifact is a trained model that `sample` and `score` load (`tools::load_model`).
    pub serves_model: bool,
    /// The input slot of the shapes it simulates, for `bench simulate` (`tools::bench_simulate`).
    pub simulates_from: Option<&'static str>,
}

const PLAIN: Capabilities =
    Capabilities { replicable: false, groups_replicates: None, publishes_reports: false, serves_model: false, simulates_from: None };

/// One stage kind: its implementation, the crates its outputs depend on (`stage-api` is always
/// added) and its capabilities.
#[derive(Clone, Copy)]
pub struct Registration {
    pub stage: &'static dyn Stage,
    pub crates: &'static [Crate],
    pub offers: Capabilities,
}

/// Every stage kind. Adding one is a line here (and its crate under `stages/`, which `build.rs`
/// digests on its own).
pub const REGISTRY: &[Registration] = &[
    Registration { stage: &stage_shapes::ShapesStage, crates: &[SHAPES, PLOT], offers: PLAIN },
    Registration {
        stage: &stage_simulate::SimulateStage,
        crates: &[SIMULATE, PLOT],
        offers: Capabilities { simulates_from: Some("shapes"), ..PLAIN },
    },
    Registration { stage: &stage_simulate::CombineStage, crates: &[SIMULATE, PLOT], offers: PLAIN },
    Registration {
        stage: &stage_model::TrainStage,
        crates: &[MODEL, PLOT, BASELINE],
        offers: Capabilities { replicable: true, serves_model: true, ..PLAIN },
    },
    Registration { stage: &stage_evaluate::EvaluateStage, crates: &[MODEL, PLOT, BASELINE, EVALUATE], offers: PLAIN },
    Registration { stage: &stage_evaluate::AnomalyStage, crates: &[MODEL, PLOT, BASELINE, EVALUATE], offers: PLAIN },
    Registration {
        stage: &stage_report::ReportStage,
        crates: &[REPORT, PLOT],
        offers: Capabilities { groups_replicates: Some("evaluations"), publishes_reports: true, ..PLAIN },
    },
    Registration { stage: &stage_baseline::BaselineStage, crates: &[BASELINE], offers: PLAIN },
    Registration {
        stage: &stage_study::StudyStage,
        crates: &[STUDY, REPORT, PLOT],
        offers: Capabilities { groups_replicates: Some("evaluations"), publishes_reports: true, ..PLAIN },
    },
    // The runner's own test kind: in the tests' builds only (`--features probe`).
    #[cfg(any(test, feature = "probe"))]
    Registration { stage: &crate::probe::ProbeStage, crates: &[PROBE], offers: PLAIN },
];

impl Registration {
    fn crates(&self) -> impl Iterator<Item = &Crate> {
        std::iter::once(&API).chain(self.crates)
    }

    /// Digest of the source that produces the kind's outputs: the kind's name, then the shared
    /// API crate and the kind's own crates. The name makes two kinds of one crate differ.
    pub fn code_digest(&self) -> String {
        let mut h = blake3::Hasher::new();
        h.update(self.stage.kind().as_bytes());
        for c in self.crates() {
            h.update(&[0]);
            h.update(c.source.as_bytes());
        }
        h.finalize().to_hex()[..16].to_string()
    }

    /// Digest of what the kind's code is built from besides its source: every locked dependency
    /// of its crates (name, version, source, checksum), the compiler, target and features.
    pub fn deps_digest(&self) -> String {
        let mut h = blake3::Hasher::new();
        for c in self.crates() {
            h.update(c.deps.as_bytes());
            h.update(&[0]);
        }
        h.finalize().to_hex()[..16].to_string()
    }
}

/// Looks up a kind's registration by name, in `table`.
pub fn find<'a>(table: &'a [Registration], name: &str) -> Option<&'a Registration> {
    table.iter().find(|r| r.stage.kind() == name)
}

/// Looks up a kind by name.
pub fn kind(name: &str) -> Option<&'static dyn Stage> {
    find(REGISTRY, name).map(|r| r.stage)
}

/// The registration of a kind the plan already resolved (so it is registered).
pub fn registration(name: &str) -> &'static Registration {
    find(REGISTRY, name).unwrap_or_else(|| panic!("stage kind `{name}` is not registered"))
}

/// The kinds' names, for error messages.
pub fn kind_names() -> Vec<&'static str> {
    REGISTRY.iter().map(|r| r.stage.kind()).collect()
}

/// What a registered kind offers (nothing, for a name no kind has).
pub fn offers(kind: &str) -> Capabilities {
    find(REGISTRY, kind).map_or(PLAIN, |r| r.offers)
}

/// The names of the kinds that offer what `has` asks, for error messages.
pub fn kinds_offering(has: impl Fn(&Capabilities) -> bool) -> Vec<&'static str> {
    REGISTRY.iter().filter(|r| has(&r.offers)).map(|r| r.stage.kind()).collect()
}

/// The list inputs (`many` slots) of a stage of kind `kind` with normalised parameters `params`
/// that must name at least one stage. A kind's declared slots say only whether a slot takes one
/// stage or a list; an empty list is fine for some (a probe without upstreams, a table that draws
/// no meshes) but leaves these stages nothing to work on, which would otherwise surface only when
/// they run.
pub fn required_lists(kind: &str, params: &serde_json::Value) -> Vec<&'static str> {
    match kind {
        "combine" => vec!["datasets"],
        "study" => vec!["evaluations"],
        "report" => match params.get("table").and_then(serde_json::Value::as_str) {
            // The figures that draw the objects' meshes read them from the evaluated datasets.
            Some("figure3" | "figure4") => vec!["evaluations", "data"],
            _ => vec!["evaluations"],
        },
        _ => Vec::new(),
    }
}

/// What compiled this binary (compiler, target, features), for provenance.
pub const TOOLCHAIN: &str = env!("TOOLCHAIN");

#[cfg(test)]
mod tests {
    use super::*;
    use stage_api::{InputSlot, ParamError, StageContext, StageError};

    #[test]
    fn every_registered_kind_has_its_own_name_and_code_digest() {
        let mut names: Vec<_> = kind_names();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), REGISTRY.len(), "a kind registered twice");
        let mut digests: Vec<_> = REGISTRY.iter().map(Registration::code_digest).collect();
        digests.sort();
        digests.dedup();
        assert_eq!(digests.len(), REGISTRY.len(), "two kinds share a code digest");
        for r in REGISTRY {
            assert_eq!(r.deps_digest().len(), 16);
        }
    }

    #[test]
    fn kinds_of_one_crate_differ_in_code_but_share_dependencies() {
        let (sim, comb) = (registration("simulate"), registration("combine"));
        assert_ne!(sim.code_digest(), comb.code_digest());
        assert_eq!(sim.deps_digest(), comb.deps_digest());
        // The model's dependencies (candle, gemm) are not the shapes stage's.
        assert_ne!(registration("train").deps_digest(), registration("shapes").deps_digest());
    }

    #[test]
    fn capabilities_name_slots_their_kind_has() {
        for r in REGISTRY {
            let slots = r.stage.inputs();
            if let Some(g) = r.offers.groups_replicates {
                assert!(slots.iter().any(|s| s.name == g && s.many), "{}: `{g}` is not a list slot", r.stage.kind());
            }
            if let Some(from) = r.offers.simulates_from {
                assert!(slots.iter().any(|s| s.name == from && !s.many), "{}: `{from}` is not a slot of one stage", r.stage.kind());
            }
        }
        assert_eq!(kinds_offering(|c| c.replicable), ["train"]);
        assert_eq!(kinds_offering(|c| c.publishes_reports), ["report", "study"]);
        assert_eq!(offers("no such kind"), PLAIN);
    }

    struct Toy;
    impl Stage for Toy {
        fn kind(&self) -> &'static str {
            "toy"
        }
        fn about(&self) -> &'static str {
            "a stage kind that exists only in this test"
        }
        fn inputs(&self) -> &'static [InputSlot] {
            &[]
        }
        fn params(&self, _raw: &serde_json::Map<String, serde_json::Value>) -> Result<serde_json::Value, ParamError> {
            Ok(serde_json::json!({}))
        }
        fn run(&self, _ctx: &StageContext) -> Result<(), StageError> {
            Ok(())
        }
    }

    #[test]
    fn required_lists_name_slots_their_kind_has() {
        for r in REGISTRY {
            for table in ["table1", "figure3"] {
                for slot in required_lists(r.stage.kind(), &serde_json::json!({"table": table})) {
                    assert!(r.stage.inputs().iter().any(|s| s.name == slot && s.many), "{} has no list `{slot}`", r.stage.kind());
                }
            }
        }
    }

    #[test]
    fn a_new_kind_is_one_registration_line() {
        let mut table = REGISTRY.to_vec();
        table.push(Registration { stage: &Toy, crates: &[], offers: Capabilities { replicable: true, ..PLAIN } });
        let toy = find(&table, "toy").expect("registered");
        assert_eq!(toy.stage.about(), Toy.about());
        assert!(toy.offers.replicable);
        assert!(table.iter().filter(|r| r.stage.kind() != "toy").all(|r| r.code_digest() != toy.code_digest()), "its own digest");
        assert!(find(REGISTRY, "toy").is_none());
    }
}
