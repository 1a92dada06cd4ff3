//! The stage kinds this binary knows, and the digest of the code behind each.

use stage_api::Stage;

/// Every stage kind with the crates its code comes from.
pub fn kinds() -> Vec<&'static dyn Stage> {
    vec![
        &stage_shapes::ShapesStage,
        &stage_simulate::SimulateStage,
        &stage_simulate::CombineStage,
        &stage_model::TrainStage,
        &stage_evaluate::EvaluateStage,
        &stage_evaluate::AnomalyStage,
        &stage_report::ReportStage,
        &stage_baseline::BaselineStage,
        &crate::probe::ProbeStage,
    ]
}

/// Looks up a kind by name.
pub fn kind(name: &str) -> Option<&'static dyn Stage> {
    kinds().into_iter().find(|k| k.kind() == name)
}

/// Digest of the source code that produces a kind's outputs: the shared API crate plus the
/// kind's own crate(s), digested at build time.
pub fn code_digest(kind: &str) -> String {
    let parts: &[&str] = match kind {
        "shapes" => &[env!("CODE_DIGEST_API"), env!("CODE_DIGEST_SHAPES")],
        "simulate" | "combine" => &[env!("CODE_DIGEST_API"), env!("CODE_DIGEST_SIMULATE")],
        "train" => &[env!("CODE_DIGEST_API"), env!("CODE_DIGEST_MODEL")],
        "evaluate" | "anomaly" => {
            &[env!("CODE_DIGEST_API"), env!("CODE_DIGEST_MODEL"), env!("CODE_DIGEST_BASELINE"), env!("CODE_DIGEST_EVALUATE")]
        }
        "report" => &[env!("CODE_DIGEST_API"), env!("CODE_DIGEST_REPORT")],
        "baseline" => &[env!("CODE_DIGEST_API"), env!("CODE_DIGEST_BASELINE")],
        _ => &[env!("CODE_DIGEST_API"), env!("CODE_DIGEST_PROBE")],
    };
    let mut h = blake3::Hasher::new();
    for p in parts {
        h.update(p.as_bytes());
    }
    h.finalize().to_hex()[..16].to_string()
}

/// A one-line list of the kinds, for error messages.
pub fn kind_names() -> Vec<&'static str> {
    kinds().iter().map(|k| k.kind()).collect()
}
