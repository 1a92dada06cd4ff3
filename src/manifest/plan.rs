//! Validation: the raw manifest with a profile applied becomes a `Plan` — typed, complete
//! parameters per stage, resolved inputs, a checked acyclic graph — or a `ManifestError` that says
//! where and what.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use serde_json::{Map, Value};
use stage_api::{ParamError, Stage};

use super::error::{Cause, ManifestError};
use super::executor::{self, ExecutorSettings};
use super::expand::{expand, params_map, ExpandedStage};
use super::expectations::{self, Expectation};
use super::limits;
use super::locate;
use super::overrides::{self, Override, OverrideError};
use super::raw::RawManifest;
use super::replicate::{replicate, Unit};
use crate::registry;

/// The nearest of `candidates` to `word`, for "did you mean" hints; none for a word too long to
/// be a typo of a name (an edit distance over 100 000 characters takes seconds).
pub fn nearest<'a>(word: &str, candidates: impl Iterator<Item = &'a str>) -> Option<String> {
    if word.chars().count() > 200 {
        return None;
    }
    stage_api::params::nearest(word, candidates)
}

/// The profile used when none is named.
pub const DEFAULT_PROFILE: &str = "default";

pub struct PlannedStage {
    pub name: String,
    pub kind: &'static dyn Stage,
    /// Complete canonical parameters (defaults, manifest, profile applied and normalised).
    pub params: Value,
    /// Slot → indices of the stages filling it, in manifest order.
    pub inputs: BTreeMap<String, Vec<usize>>,
    pub seed: u64,
}

#[derive(Clone)]
pub struct PlannedExpectation {
    pub expectation: Expectation,
    pub note: Option<String>,
    /// Whether its failure fails `check` (else it is only reported).
    pub required: bool,
}

pub struct Plan {
    /// Folder of the manifest; relative paths are relative to it.
    pub dir: PathBuf,
    pub profile: String,
    /// Every profile the manifest declares (plus `default`).
    pub profiles: Vec<String>,
    /// Stages in manifest order.
    pub stages: Vec<PlannedStage>,
    /// Indices of `stages` in an order where inputs come first.
    pub order: Vec<usize>,
    pub expectations: Vec<PlannedExpectation>,
    /// The command line's `--set` overrides (empty: the manifest and profile alone).
    pub overrides: Vec<Override>,
    /// The profile's `executor` entry (local when it has none).
    pub executor: ExecutorSettings,
    /// The compute device of model stages (`--device`), part of their fingerprints.
    pub device: String,
}

/// A target (of `run`, `path`, `sweep` …) that names no stage.
#[derive(Debug, thiserror::Error)]
#[error("no stage matches `{target}`{}", suggestion.as_ref().map(|s| format!(" (did you mean `{s}`?)")).unwrap_or_default())]
pub struct TargetError {
    pub target: String,
    /// The nearest stage name, if one is near.
    pub suggestion: Option<String>,
}

impl Plan {
    /// The `--set` overrides that reach stage `name` of kind `kind`, as given.
    pub fn overrides_of(&self, name: &str, kind: &str) -> Vec<String> {
        let base = name.split('@').next().unwrap_or(name);
        self.overrides.iter().filter(|o| o.scope == kind || o.scope == base).map(|o| o.text.clone()).collect()
    }

    pub fn index(&self, name: &str) -> Option<usize> {
        self.stages.iter().position(|s| s.name == name)
    }

    /// The stages that `targets` name themselves: `all`, a full name (with its replicates), a
    /// kind, or a name prefix such as `train/` or `train/cylinders-`.
    pub fn matched(&self, targets: &[String]) -> Result<BTreeSet<usize>, TargetError> {
        let mut wanted = BTreeSet::new();
        for t in targets {
            let matched: Vec<usize> = if t == "all" {
                (0..self.stages.len()).collect()
            } else {
                let t_kind = format!("{}/", t.trim_end_matches('/'));
                self.stages
                    .iter()
                    .enumerate()
                    .filter(|(_, s)| {
                        s.name == *t
                            || s.name.strip_prefix(t.as_str()).is_some_and(|r| r.starts_with('@'))
                            || s.name.starts_with(&t_kind)
                            || (t.ends_with(['/', '-']) && s.name.starts_with(t.as_str()))
                    })
                    .map(|(i, _)| i)
                    .collect()
            };
            if matched.is_empty() {
                let suggestion = nearest(t, self.stages.iter().map(|s| s.name.as_str()));
                return Err(TargetError { target: t.clone(), suggestion });
            }
            wanted.extend(matched);
        }
        Ok(wanted)
    }

    /// The stages that `targets` name, with everything they need, in dependency order.
    pub fn select(&self, targets: &[String]) -> Result<Vec<usize>, TargetError> {
        let mut closure = BTreeSet::new();
        let mut todo: Vec<usize> = self.matched(targets)?.into_iter().collect();
        while let Some(i) = todo.pop() {
            if closure.insert(i) {
                todo.extend(self.stages[i].inputs.values().flatten().copied());
            }
        }
        Ok(self.order.iter().copied().filter(|i| closure.contains(i)).collect())
    }
}

/// Reads and validates the manifest under `profile`.
pub fn load(file: &Path, profile: &str) -> Result<Plan, ManifestError> {
    load_with(file, profile, &[])
}

/// Reads and validates the manifest under `profile` with `--set` overrides laid over it.
pub fn load_with(file: &Path, profile: &str, overrides: &[String]) -> Result<Plan, ManifestError> {
    let bytes = crate::regular_file::read(file, crate::regular_file::MANIFEST_LIMIT)
        .map_err(|e| ManifestError::caused(file, None, "", Cause::Unreadable(e)))?;
    let text = String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let line = e.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count() + 1;
        ManifestError::new(file, Some(line), format!("not UTF-8 text (byte {at})"))
    })?;
    parse_with(file, &text, profile, overrides)
}

/// Validates manifest `text` (read from `file`) under `profile`.
#[cfg(test)]
pub fn parse(file: &Path, text: &str, profile: &str) -> Result<Plan, ManifestError> {
    parse_with(file, text, profile, &[])
}

/// Validates manifest `text` under `profile`, with `--set` overrides (`SCOPE.KEY=VALUE`) as the
/// last layer: every stage of a kind first, then named stages, each in the order given. Every
/// other profile is validated too (without the overrides), so a broken overlay is found whichever
/// profile a command names.
pub fn parse_with(file: &Path, text: &str, profile: &str, overrides: &[String]) -> Result<Plan, ManifestError> {
    let plan = parse_profile(file, text, profile, overrides)?;
    for other in plan.profiles.iter().filter(|p| *p != profile) {
        parse_profile(file, text, other, &[]).map_err(|e| e.within(&format!("profile `{other}`")))?;
    }
    Ok(plan)
}

/// The manifest's text and where it came from: what every validation step reports against.
struct Source<'a> {
    file: &'a Path,
    text: &'a str,
}

impl Source<'_> {
    fn err(&self, line: Option<usize>, message: String) -> ManifestError {
        ManifestError::new(self.file, line, message)
    }

    /// An error that `cause` says, found in `context` (empty when the cause says where).
    fn caused(&self, line: Option<usize>, context: String, cause: impl Into<Cause>) -> ManifestError {
        ManifestError::caused(self.file, line, context, cause)
    }
}

fn parse_profile(file: &Path, text: &str, profile: &str, overrides: &[String]) -> Result<Plan, ManifestError> {
    let src = Source { file, text };
    let raw = read_raw(&src)?;
    let profiles = profile_names(&src, &raw, profile)?;
    let (expanded, absent) = in_profile(&src, expand_stages(&src, &raw)?, profile, &profiles)?;
    let names: BTreeSet<String> = expanded.iter().map(|s| s.name.clone()).collect();
    let kinds = stage_kinds(&src, &expanded)?;
    let (overlay, executor) = overlay_of(&src, &raw, profile, &names)?;
    let parsed = parse_overrides(&src, overrides, &names)?;
    let units = merge_params(&src, &raw, (profile, &overlay), &expanded, &kinds, &parsed)?;
    let units = replicate(units, &absent)
        .map_err(|(o, e)| src.caused(locate::stage_line(src.text, &expanded[o].written_name), String::new(), e))?;
    let index: BTreeMap<&str, usize> = units.iter().enumerate().map(|(i, u)| (u.name.as_str(), i)).collect();
    let stages = plan_stages(&src, &raw, &overlay, &expanded, &units, &index, &parsed)?;
    let order = topological_order(&stages).map_err(|cycle| {
        let line = locate::stage_line(text, &expanded[units[cycle[0]].origin].written_name);
        let names: Vec<&str> = cycle.iter().map(|&i| stages[i].name.as_str()).collect();
        src.err(line, format!("the stages form a cycle: {} → {}", names.join(" → "), names[0]))
    })?;
    let expectations = plan_expectations(&src, &raw, &profiles, profile, &index)?;
    Ok(Plan {
        dir: file.parent().map(Path::to_path_buf).filter(|p| !p.as_os_str().is_empty()).unwrap_or_else(|| PathBuf::from(".")),
        profile: profile.into(),
        profiles,
        stages,
        order,
        expectations,
        overrides: parsed,
        executor,
        device: "cpu".into(),
    })
}

/// The text within its limits, parsed into the raw mirror of the manifest.
fn read_raw(src: &Source) -> Result<RawManifest, ManifestError> {
    let (file, text) = (src.file, src.text);
    limits::check_text(text).map_err(|(line, m)| src.err(line, m))?;
    let raw: RawManifest = serde_yaml::from_str(text).map_err(|e| yaml_error(file, text, &e))?;
    let doc: serde_yaml::Value = serde_yaml::from_str(text).map_err(|e| yaml_error(file, text, &e))?;
    limits::check_values(text, &doc).map_err(|(line, m)| src.err(line, m))?;
    if raw.stages.is_empty() {
        return Err(src.err(None, "the manifest declares no stages".into()));
    }
    Ok(raw)
}

/// Every profile the manifest declares, plus `default`; `profile` must be one of them.
fn profile_names(src: &Source, raw: &RawManifest, profile: &str) -> Result<Vec<String>, ManifestError> {
    for p in raw.profiles.keys() {
        if let Some(bad) = unsafe_name(p) {
            return Err(src.err(locate::section_key_line(src.text, "profiles", p), format!("profile name `{p}`: {bad}")));
        }
    }
    let mut profiles: Vec<String> = raw.profiles.keys().cloned().collect();
    if !profiles.iter().any(|p| p == DEFAULT_PROFILE) {
        profiles.push(DEFAULT_PROFILE.into());
        profiles.sort();
    }
    if !profiles.iter().any(|p| p == profile) {
        let hint = nearest(profile, profiles.iter().map(String::as_str)).map(|s| format!("; did you mean `{s}`?")).unwrap_or_default();
        return Err(src.err(None, format!("unknown profile `{profile}` (the manifest declares: {}){hint}", profiles.join(", "))));
    }
    Ok(profiles)
}

/// The stages of `profile`: those whose `only:` names it or whose `except:` does not (a stage with
/// neither is in every profile), and the stages left out that a kept report still lists. Every
/// name in an `only:` or `except:` list must be a declared profile, and a stage kept may not read
/// one left out, except where its kind groups the replicates of that slot into rows (a report's
/// evaluations): there the row of a stage left out is dropped, so one table declares the rows of
/// every profile and each profile's table has the rows it trains.
fn in_profile(
    src: &Source,
    expanded: Vec<ExpandedStage>,
    profile: &str,
    profiles: &[String],
) -> Result<(Vec<ExpandedStage>, BTreeSet<String>), ManifestError> {
    for s in &expanded {
        let Some((key, names)) = s.membership.named() else { continue };
        for p in names {
            if !profiles.iter().any(|q| q == p) {
                let line = locate::stage_line(src.text, &s.written_name);
                return Err(src.err(
                    line,
                    format!(
                        "stage `{}`: `{key}` names profile `{p}`, which the manifest does not declare ({})",
                        s.name,
                        profiles.join(", ")
                    ),
                ));
            }
        }
    }
    let belongs = |s: &ExpandedStage| s.membership.includes(profile);
    let left_out: BTreeMap<&str, &ExpandedStage> = expanded.iter().filter(|s| !belongs(s)).map(|s| (s.name.as_str(), s)).collect();
    let mut absent = BTreeSet::new();
    for s in expanded.iter().filter(|s| belongs(s)) {
        let groups = registry::offers(s.name.split('/').next().unwrap_or_default()).groups_replicates;
        for (slot, names) in &s.inputs {
            for name in names {
                let Some(other) = left_out.get(name.as_str()) else { continue };
                if groups == Some(slot.as_str()) {
                    absent.insert(name.clone());
                    continue;
                }
                let line = locate::stage_line(src.text, &s.written_name);
                let having: Vec<&str> = profiles.iter().filter(|p| other.membership.includes(p)).map(String::as_str).collect();
                // A stage every profile leaves out is a mistake of its own declaration, not of
                // the reader's: say so rather than ask for the same (empty) membership.
                let message = if having.is_empty() {
                    format!(
                        "stage `{}` reads `{name}`, which no profile has (its `{}` leaves out every one): name a profile that builds it",
                        s.name,
                        other.membership.named().map_or("only", |(key, _)| key)
                    )
                } else {
                    format!(
                        "stage `{}` reads `{name}`, which only the profile(s) {} have: give `{}` the same `only` or `except`, or neither",
                        s.name,
                        having.join(", "),
                        s.name
                    )
                };
                return Err(src.err(line, message));
            }
        }
    }
    Ok((expanded.into_iter().filter(belongs).collect(), absent))
}

/// The stages with their matrices expanded, each name declared once.
fn expand_stages(src: &Source, raw: &RawManifest) -> Result<Vec<ExpandedStage>, ManifestError> {
    let mut expanded: Vec<ExpandedStage> = Vec::new();
    for s in &raw.stages {
        let line = locate::stage_line(src.text, &s.name);
        expanded.extend(expand(s).map_err(|e| src.caused(line, String::new(), e))?);
    }
    let mut seen = BTreeSet::new();
    for s in &expanded {
        if !seen.insert(s.name.clone()) {
            let lines = locate::stage_lines(src.text, &s.written_name);
            let first = lines.first().map(|l| format!(" (first declared at line {l})")).unwrap_or_default();
            return Err(src.err(lines.get(1).or(lines.first()).copied(), format!("duplicate stage name `{}`{first}", s.name)));
        }
    }
    Ok(expanded)
}

/// Each stage's kind, from the `KIND/` of its name, which must be a registered kind and a safe name.
fn stage_kinds(src: &Source, expanded: &[ExpandedStage]) -> Result<Vec<&'static dyn Stage>, ManifestError> {
    expanded
        .iter()
        .map(|s| {
            let line = locate::stage_line(src.text, &s.written_name);
            let (kind, rest) = s.name.split_once('/').ok_or_else(|| {
                src.err(line, format!("stage name `{}` must be `KIND/NAME` (kinds: {})", s.name, registry::kind_names().join(", ")))
            })?;
            if rest.is_empty() {
                return Err(src.err(line, format!("stage name `{}` has an empty name after `{kind}/`", s.name)));
            }
            if rest.contains('@') {
                return Err(src.err(line, format!("stage name `{}`: `@` is reserved for replicates (`NAME@1` is made by `seeds`)", s.name)));
            }
            if let Some(bad) = unsafe_name(rest) {
                return Err(src.err(line, format!("stage name `{}`: {bad}", s.name)));
            }
            registry::kind(kind).ok_or_else(|| {
                let hint = nearest(kind, registry::kind_names().into_iter()).map(|k| format!("; did you mean `{k}`?")).unwrap_or_default();
                src.err(line, format!("unknown stage kind `{kind}` in `{}` (kinds: {}){hint}", s.name, registry::kind_names().join(", ")))
            })
        })
        .collect()
}

/// The selected profile's overlay (without its `executor` entry) and its executor settings,
/// after checking that `defaults` and every profile's overlay name known kinds or stages.
fn overlay_of(
    src: &Source,
    raw: &RawManifest,
    profile: &str,
    names: &BTreeSet<String>,
) -> Result<(BTreeMap<String, serde_yaml::Mapping>, ExecutorSettings), ManifestError> {
    let text = src.text;
    for k in raw.defaults.keys() {
        if registry::kind(k).is_none() {
            let hint = nearest(k, registry::kind_names().into_iter()).map(|s| format!("; did you mean `{s}`?")).unwrap_or_default();
            return Err(src.err(locate::section_key_line(text, "defaults", k), format!("`defaults` names unknown stage kind `{k}`{hint}")));
        }
    }
    let mut overlay = raw.profiles.get(profile).cloned().unwrap_or_default();
    let executor = match overlay.remove(executor::KEY) {
        Some(m) => executor::parse(&m)
            .map_err(|e| src.caused(locate::section_key_line(text, "profiles", executor::KEY), format!("profile `{profile}`"), e))?,
        None => ExecutorSettings::default(),
    };
    for (p, entries) in &raw.profiles {
        for key in entries.keys().filter(|k| *k != executor::KEY) {
            if registry::kind(key).is_none() && !names.contains(key) {
                let candidates = registry::kind_names().into_iter().chain(names.iter().map(String::as_str));
                let hint = nearest(key, candidates).map(|s| format!("; did you mean `{s}`?")).unwrap_or_default();
                return Err(src.err(
                    locate::section_key_line(text, "profiles", key),
                    format!("profile `{p}` sets parameters of `{key}`, which is neither a stage kind nor a stage{hint}"),
                ));
            }
        }
    }
    Ok((overlay, executor))
}

/// The command line's `--set` overrides, against the kinds and the expanded stage names; kind-wide
/// ones first.
fn parse_overrides(src: &Source, overrides: &[String], names: &BTreeSet<String>) -> Result<Vec<Override>, ManifestError> {
    let kind_names = registry::kind_names();
    let stage_names: Vec<&str> = names.iter().map(String::as_str).collect();
    let mut parsed: Vec<Override> = overrides
        .iter()
        .map(|o| overrides::parse(o, &kind_names, &stage_names))
        .collect::<Result<_, _>>()
        .map_err(|e| src.caused(None, String::new(), e))?;
    parsed.sort_by_key(|o| !o.is_kind());
    for o in parsed.iter().filter(|o| o.is_kind()) {
        if registry::kind(&o.scope).is_none() {
            return Err(src.caused(None, String::new(), OverrideError::UnknownKind { text: o.text.clone(), kind: o.scope.clone() }));
        }
    }
    Ok(parsed)
}

/// Each stage's raw parameters, layered: kind defaults < stage < profile kind overlay < profile
/// stage overlay < `--set` (replicates are expanded after).
fn merge_params(
    src: &Source,
    raw: &RawManifest,
    (profile, overlay): (&str, &BTreeMap<String, serde_yaml::Mapping>),
    expanded: &[ExpandedStage],
    kinds: &[&'static dyn Stage],
    parsed: &[Override],
) -> Result<Vec<Unit>, ManifestError> {
    let mut units = Vec::new();
    for (i, s) in expanded.iter().enumerate() {
        let kind = kinds[i];
        let mut merged = Map::new();
        let layers = [raw.defaults.get(kind.kind()).cloned(), None, overlay.get(kind.kind()).cloned(), overlay.get(&s.name).cloned()];
        for (li, layer) in layers.iter().enumerate() {
            let m = if li == 1 {
                s.params.clone()
            } else {
                match layer {
                    None => continue,
                    Some(m) => params_map(&serde_yaml::Value::Mapping(m.clone()))
                        .map_err(|e| src.caused(None, format!("stage `{}`", s.name), e))?,
                }
            };
            merged.extend(m);
        }
        for o in parsed.iter().filter(|o| o.scope == kind.kind() || o.scope == s.name) {
            overrides::apply(o, &mut merged).map_err(|e| src.caused(None, String::new(), e))?;
        }
        units.push(Unit { name: s.name.clone(), origin: i, kind, inputs: s.inputs.clone(), params: merged });
    }
    check_shadowed(src, "defaults", &|kind| format!("`defaults.{kind}`"), &raw.defaults, &units)?;
    let kind_overlay: BTreeMap<String, serde_yaml::Mapping> =
        overlay.iter().filter(|(k, _)| registry::kind(k).is_some()).map(|(k, m)| (k.clone(), m.clone())).collect();
    check_shadowed(src, "profiles", &|kind| format!("profile `{profile}`: `{kind}`"), &kind_overlay, &units)?;
    Ok(units)
}

/// Checks every value a kind-wide layer (`defaults`, a profile's overlay of a kind) sets that a
/// stage then replaces, which the stages' own validation never sees: it is checked in the first
/// stage that replaces it, as if that stage had kept it (or alone, for a kind without stages).
/// What counts is what is wrong with the value itself (an unknown key, a wrong type, out of
/// range); a condition on its combination with a stage's other values (`rows: []`, documented in
/// `defaults` and set by every report) is checked in the stages that use it.
/// `section` is the layer's top-level key; `named` names its entry for a kind in messages.
fn check_shadowed(
    src: &Source,
    section: &str,
    named: &dyn Fn(&str) -> String,
    layer: &BTreeMap<String, serde_yaml::Mapping>,
    units: &[Unit],
) -> Result<(), ManifestError> {
    for (kind_name, mapping) in layer {
        let Some(kind) = registry::kind(kind_name) else { continue };
        let context = named(kind_name);
        let values = params_map(&serde_yaml::Value::Mapping(mapping.clone())).map_err(|e| src.caused(None, context.clone(), e))?;
        let of_kind: Vec<&Unit> = units.iter().filter(|u| u.kind.kind() == kind.kind()).collect();
        for (key, value) in &values {
            let replaced_in = of_kind.iter().find(|u| u.params.get(key) != Some(value));
            if !of_kind.is_empty() && replaced_in.is_none() {
                // Every stage of the kind uses it as it is: their own validation checks it.
                continue;
            }
            let line = locate::section_key_line(src.text, section, key).or_else(|| locate::section_key_line(src.text, section, kind_name));
            let why = |e: String| src.err(line, format!("{context}: {e} (checked although stages replace it)"));
            if key == super::replicate::SEEDS {
                match super::replicate::seeds_count(kind.kind(), kind_name, value.clone()) {
                    Ok(_) => continue,
                    Err(super::replicate::SeedsError::NotSeeded { .. }) => {
                        return Err(why(format!("`{key}` is not a parameter of {kind_name} stages")))
                    }
                    Err(super::replicate::SeedsError::OutOfRange { got, .. }) => {
                        return Err(why(format!("`{key}` must be a whole number from 1 to 100, got {got}")))
                    }
                }
            }
            let mut params = replaced_in.map(|u| u.params.clone()).unwrap_or_default();
            params.remove(super::replicate::SEEDS);
            params.insert(key.clone(), value.clone());
            match kind.params(&params) {
                Err(e @ (ParamError::UnknownKey { .. } | ParamError::WrongType { .. } | ParamError::OutOfRange { .. }))
                    if e.key() == key =>
                {
                    return Err(why(e.to_string()));
                }
                _ => {}
            }
        }
    }
    Ok(())
}

/// The planned stages: inputs resolved to stage indices and checked against the kinds' slots,
/// parameters normalised by their kind, seeds derived from the manifest's.
fn plan_stages(
    src: &Source,
    raw: &RawManifest,
    overlay: &BTreeMap<String, serde_yaml::Mapping>,
    expanded: &[ExpandedStage],
    units: &[Unit],
    index: &BTreeMap<&str, usize>,
    parsed: &[Override],
) -> Result<Vec<PlannedStage>, ManifestError> {
    let text = src.text;
    let mut stages = Vec::new();
    for u in units {
        let (kind, s) = (u.kind, &expanded[u.origin]);
        let mut inputs = BTreeMap::new();
        for (slot, names) in &u.inputs {
            let line = locate::key_line(text, &s.written_name, slot);
            let spec = kind.inputs().iter().find(|x| x.name == slot).ok_or_else(|| {
                let valid: Vec<&str> = kind.inputs().iter().map(|x| x.name).collect();
                let hint = nearest(slot, valid.iter().copied()).map(|v| format!("; did you mean `{v}`?")).unwrap_or_default();
                src.err(
                    line,
                    format!(
                        "stage `{}`: kind `{}` has no input `{slot}` (inputs: {}){hint}",
                        u.name,
                        kind.kind(),
                        if valid.is_empty() { "none".into() } else { valid.join(", ") }
                    ),
                )
            })?;
            if !spec.many && names.len() != 1 {
                return Err(src.err(line, format!("stage `{}`: input `{slot}` takes exactly one stage, got {}", u.name, names.len())));
            }
            let mut idx = Vec::new();
            for n in names {
                let j = *index.get(n.as_str()).ok_or_else(|| {
                    let hint = nearest(n, index.keys().copied()).map(|v| format!("; did you mean `{v}`?")).unwrap_or_default();
                    src.err(line, format!("stage `{}`: input `{slot}` refers to unknown stage `{n}`{hint}", u.name))
                })?;
                let up_kind = units[j].kind.kind();
                if !spec.kinds.is_empty() && !spec.kinds.contains(&up_kind) {
                    return Err(src.err(
                        line,
                        format!(
                            "stage `{}`: input `{slot}` takes stages of kind {}, but `{n}` is a `{up_kind}` stage",
                            u.name,
                            spec.kinds.join(" or ")
                        ),
                    ));
                }
                idx.push(j);
            }
            inputs.insert(slot.clone(), idx);
        }
        // A single-stage slot is what the stage works on (a dataset, a model): it must be filled.
        if let Some(missing) = kind.inputs().iter().find(|x| !x.many && !u.inputs.contains_key(x.name)) {
            let given: Vec<&str> = kind.inputs().iter().map(|x| x.name).collect();
            return Err(src.err(
                locate::stage_line(text, &s.written_name),
                format!(
                    "stage `{}`: input `{}` is missing ({}; kind `{}` takes: {})",
                    u.name,
                    missing.name,
                    missing.about,
                    kind.kind(),
                    given.join(", ")
                ),
            ));
        }
        let params = kind.params(&u.params).map_err(|e| {
            let from_cli = parsed.iter().find(|o| o.key() == e.key() && (o.scope == kind.kind() || u.name.starts_with(&o.scope)));
            if let Some(o) = from_cli {
                return src.caused(None, String::new(), OverrideError::Refused { text: o.text.clone(), stage: u.name.clone(), source: e });
            }
            let line = locate::key_line(text, &s.written_name, e.key())
                .filter(|_| s.params.contains_key(e.key()))
                .or_else(|| {
                    locate::section_key_line(text, "profiles", e.key()).filter(|_| overlay.values().any(|m| m.contains_key(e.key())))
                })
                .or_else(|| locate::section_key_line(text, "defaults", e.key()))
                .or_else(|| locate::stage_line(text, &s.written_name));
            src.caused(line, String::new(), Cause::Param { stage: u.name.clone(), source: e })
        })?;
        if let Some(slot) =
            registry::required_lists(kind.kind(), &params).into_iter().find(|slot| inputs.get(*slot).is_none_or(Vec::is_empty))
        {
            let about = kind.inputs().iter().find(|x| x.name == slot).map_or("", |x| x.about);
            return Err(src.err(
                locate::key_line(text, &s.written_name, slot),
                format!("stage `{}`: input `{slot}` names no stage ({about}; a `{}` stage needs at least one)", u.name, kind.kind()),
            ));
        }
        stages.push(PlannedStage { name: u.name.clone(), kind, params, inputs, seed: stage_api::rng::derive_seed(raw.seed, &u.name) });
    }
    Ok(stages)
}

/// Every profile's expectations checked (known profile, valid shape, known stages); the selected
/// profile's returned.
fn plan_expectations(
    src: &Source,
    raw: &RawManifest,
    profiles: &[String],
    profile: &str,
    index: &BTreeMap<&str, usize>,
) -> Result<Vec<PlannedExpectation>, ManifestError> {
    let text = src.text;
    let mut planned = Vec::new();
    for (p, list) in &raw.expectations {
        if !profiles.contains(p) {
            return Err(src.err(locate::section_key_line(text, "expectations", p), format!("expectations for unknown profile `{p}`")));
        }
        for e in list {
            let ex = expectations::validate(e)
                .map_err(|m| src.caused(locate::section_key_line(text, "expectations", p), format!("expectation under `{p}`"), m))?;
            // A profile's expectations read its own stages (`only:` may leave some out of
            // others); each profile is planned, and so checked, in turn.
            for c in ex.cells().into_iter().filter(|_| p == profile) {
                if !index.contains_key(c.stage.as_str()) {
                    return Err(src.err(
                        locate::section_key_line(text, "expectations", p),
                        format!("expectation under `{p}` reads unknown stage `{}`", c.stage),
                    ));
                }
            }
            if p == profile {
                planned.push(PlannedExpectation { expectation: ex, note: e.note.clone(), required: e.required.unwrap_or(true) });
            }
        }
    }
    Ok(planned)
}

/// Why a name cannot become part of a path in the store (profiles and stage names do), if it
/// cannot: letters, digits, `_`, `-`, `+` and `.` only, not starting with `.`, at most 120 long.
fn unsafe_name(name: &str) -> Option<String> {
    if name.is_empty() {
        return Some("empty".into());
    }
    if name.chars().count() > 120 {
        return Some(format!("{} characters; at most 120", name.chars().count()));
    }
    if name.starts_with('.') {
        return Some("must not start with `.`".into());
    }
    if let Some(c) = name.chars().find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '+' | '.'))) {
        let hint = if matches!(c, '{' | '}') { " (a matrix placeholder left unexpanded?)" } else { "" };
        return Some(format!("character `{c}` is not allowed (letters, digits, `_`, `-`, `+`, `.`){hint}"));
    }
    None
}

/// Depth-first topological order; on a cycle, returns the stages on it in order.
fn topological_order(stages: &[PlannedStage]) -> Result<Vec<usize>, Vec<usize>> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        Active,
        Done,
    }
    fn visit(i: usize, stages: &[PlannedStage], mark: &mut [Mark], stack: &mut Vec<usize>, out: &mut Vec<usize>) -> Result<(), Vec<usize>> {
        match mark[i] {
            Mark::Done => return Ok(()),
            Mark::Active => {
                let start = stack.iter().position(|&s| s == i).unwrap();
                return Err(stack[start..].to_vec());
            }
            Mark::New => {}
        }
        mark[i] = Mark::Active;
        stack.push(i);
        for &j in stages[i].inputs.values().flatten() {
            visit(j, stages, mark, stack, out)?;
        }
        stack.pop();
        mark[i] = Mark::Done;
        out.push(i);
        Ok(())
    }
    let mut mark = vec![Mark::New; stages.len()];
    let mut out = Vec::new();
    for i in 0..stages.len() {
        visit(i, stages, &mut mark, &mut Vec::new(), &mut out)?;
    }
    Ok(out)
}

/// A serde_yaml error with its position, and for unknown keys the nearest valid key.
fn yaml_error(file: &Path, text: &str, e: &serde_yaml::Error) -> ManifestError {
    let msg = e.to_string();
    let mut message = msg.split(" at line ").next().unwrap_or(&msg).to_string();
    let (line, column) = match e.location() {
        Some(l) => (Some(l.line()), Some(l.column())),
        None => (
            Some(limits::unlocated_line(text, &message, |t| serde_yaml::from_str::<serde_yaml::Value>(t).err().map(|e| e.to_string()))),
            None,
        ),
    };
    if let (Some(key), Some(l), Some(c)) = (message.split("duplicate key `").nth(1).and_then(|r| r.split('`').next()), line, column) {
        // The parser points at the first of the two; name the second too.
        let at = |i: usize, t: &str| t.len() - t.trim_start().len() == c - 1 && t.trim_start().starts_with(&format!("{key}:")) && i + 1 > l;
        let again = text.lines().enumerate().find(|(i, t)| at(*i, t)).map(|(i, _)| i + 1);
        let both = match again {
            Some(second) => format!("lines {l} and {second}"),
            None => format!("line {l}"),
        };
        let within = message.split(": duplicate key").next().unwrap_or("").to_string();
        return ManifestError {
            file: file.into(),
            line,
            column,
            message: format!("duplicate key `{key}` in `{within}` ({both}): the second would silently replace the first"),
            cause: None,
        };
    }
    if !message.contains("unknown field") && !message.contains("invalid type") && !message.contains("missing field") {
        message = format!("YAML syntax error: {message}");
    }
    if let Some(rest) = message.split("unknown field `").nth(1) {
        let field = rest.split('`').next().unwrap_or("");
        let expected: Vec<&str> = rest.split('`').skip(1).enumerate().filter(|(i, _)| i % 2 == 1).map(|(_, s)| s).collect();
        if let Some(s) = nearest(field, expected.iter().copied()) {
            message.push_str(&format!(" (did you mean `{s}`?)"));
        }
    }
    ManifestError { file: file.into(), line, column, message, cause: None }
}

#[cfg(test)]
mod only_tests {
    use super::*;

    const MANIFEST: &str = "\
stages:
  - name: probe/a
    params: {value: 1}
  - name: probe/study
    only: [studies]
    inputs: {up: probe/a}
    params: {value: 2}
  - name: probe/report
    only: [studies]
    inputs: {up: probe/study}
    params: {value: 3}
profiles:
  studies: {}
expectations:
  studies:
    - {cell: probe/report probe value, value: 3, abs: 0.5}
";

    fn names(plan: &Plan) -> Vec<&str> {
        plan.stages.iter().map(|s| s.name.as_str()).collect()
    }

    #[test]
    fn a_stage_with_only_exists_in_those_profiles_alone_with_their_expectations() {
        let default = parse(Path::new("m.yaml"), MANIFEST, "default").unwrap();
        assert_eq!(names(&default), ["probe/a"]);
        assert!(default.expectations.is_empty());
        let studies = parse(Path::new("m.yaml"), MANIFEST, "studies").unwrap();
        assert_eq!(names(&studies), ["probe/a", "probe/study", "probe/report"]);
        assert_eq!(studies.expectations.len(), 1);
    }

    #[test]
    fn a_stage_may_not_read_one_its_profile_leaves_out_nor_name_an_unknown_profile() {
        let reads = MANIFEST.replace("  - name: probe/report\n    only: [studies]\n", "  - name: probe/report\n");
        let e = parse(Path::new("m.yaml"), &reads, "studies").err().expect("refused").to_string();
        assert!(e.contains("m.yaml:8") && e.contains("`probe/report` reads `probe/study`, which only the profile(s) studies have"), "{e}");
        let unknown = MANIFEST.replace("only: [studies]\n    inputs: {up: probe/a}", "only: [studys]\n    inputs: {up: probe/a}");
        let e = parse(Path::new("m.yaml"), &unknown, "default").err().expect("refused").to_string();
        assert!(e.contains("m.yaml:4") && e.contains("`only` names profile `studys`"), "{e}");
        // An expectation of a profile may not read a stage that profile leaves out.
        let stray = MANIFEST.replace("expectations:\n  studies:", "expectations:\n  default:");
        let e = parse(Path::new("m.yaml"), &stray, "default").err().expect("refused").to_string();
        assert!(e.contains("expectation under `default` reads unknown stage `probe/report`"), "{e}");
    }

    #[test]
    fn a_stage_with_except_exists_in_every_profile_but_those_it_names() {
        let except = MANIFEST.replace("only: [studies]\n    inputs: {up: probe/a}", "except: [default]\n    inputs: {up: probe/a}");
        let except = except.replace("profiles:\n  studies: {}\n", "profiles:\n  studies: {}\n  ci: {}\n");
        let default = parse(Path::new("m.yaml"), &except, "default").unwrap();
        assert_eq!(names(&default), ["probe/a"]);
        let ci = parse(Path::new("m.yaml"), &except, "ci").unwrap();
        assert_eq!(names(&ci), ["probe/a", "probe/study"]);
        // The report that reads it is only in `studies`; there both are kept.
        let studies = parse(Path::new("m.yaml"), &except, "studies").unwrap();
        assert_eq!(names(&studies), ["probe/a", "probe/study", "probe/report"]);
        // A report in every profile but `default` may not read a stage that only `studies` has,
        // and the error names the profiles that have it.
        let wider = MANIFEST.replace("  - name: probe/report\n    only: [studies]\n", "  - name: probe/report\n    except: [default]\n");
        let wider = wider.replace("profiles:\n  studies: {}\n", "profiles:\n  studies: {}\n  ci: {}\n");
        let e = parse(Path::new("m.yaml"), &wider, "ci").err().expect("refused").to_string();
        assert!(e.contains("m.yaml:8") && e.contains("reads `probe/study`, which only the profile(s) studies have"), "{e}");
        let unknown = except.replace("except: [default]", "except: [defualt]");
        let e = parse(Path::new("m.yaml"), &unknown, "ci").err().expect("refused").to_string();
        assert!(e.contains("m.yaml:4") && e.contains("`except` names profile `defualt`"), "{e}");
        let both = except.replace("except: [default]", "only: [ci]\n    except: [default]");
        let e = crate::error_chain::chain(&parse(Path::new("m.yaml"), &both, "ci").err().expect("refused"));
        assert!(e.starts_with("m.yaml:4: stage `probe/study` gives both `only` and `except`"), "{e}");
    }

    /// A report's row whose evaluation the profile leaves out is dropped: its evaluations slot
    /// counts no replicates for it, and nothing else may read a stage left out.
    const ROWS: &str = "\
stages:
  - {name: shapes/s}
  - {name: simulate/s, inputs: {shapes: shapes/s}}
  - {name: train/a, inputs: {data: simulate/s}}
  - name: train/b
    except: [default]
    inputs: {data: simulate/s}
    params: {seeds: 2}
  - {name: evaluate/a, inputs: {model: train/a, data: simulate/s}}
  - name: evaluate/b
    except: [default]
    inputs: {model: train/b, data: simulate/s}
  - name: report/t
    inputs: {evaluations: [evaluate/a, evaluate/b]}
    params: {table: table1, rows: [a, b]}
profiles:
  studies: {}
";

    #[test]
    fn a_report_drops_the_rows_its_profile_does_not_train() {
        let report = |plan: &Plan| {
            let t = plan.stages.iter().find(|s| s.name == "report/t").expect("the report is kept");
            let read: Vec<&str> = t.inputs["evaluations"].iter().map(|&i| plan.stages[i].name.as_str()).collect();
            (read.iter().map(|s| s.to_string()).collect::<Vec<_>>(), t.params["replicates"].clone())
        };
        let default = parse(Path::new("m.yaml"), ROWS, "default").unwrap();
        assert!(!names(&default).iter().any(|n| n.ends_with("/b")), "{:?}", names(&default));
        assert_eq!(report(&default), (vec!["evaluate/a".to_string()], serde_json::json!([1, 0])));
        let studies = parse(Path::new("m.yaml"), ROWS, "studies").unwrap();
        assert_eq!(report(&studies), (vec!["evaluate/a".into(), "evaluate/b".into(), "evaluate/b@1".into()], serde_json::json!([1, 2])));
        // Any other slot still refuses a stage its profile leaves out.
        let reads = ROWS.replace("inputs: {model: train/a,", "inputs: {model: train/b,");
        let e = parse(Path::new("m.yaml"), &reads, "default").err().expect("refused").to_string();
        assert!(e.contains("`evaluate/a` reads `train/b`, which only the profile(s) studies have"), "{e}");
        // A stage that leaves out every profile is named as such.
        let nowhere = reads.replace("  - name: train/b\n    except: [default]", "  - name: train/b\n    except: [default, studies]");
        assert_ne!(nowhere, reads);
        let e = parse(Path::new("m.yaml"), &nowhere, "default").err().expect("refused").to_string();
        assert!(e.contains("`evaluate/a` reads `train/b`, which no profile has (its `except` leaves out every one)"), "{e}");
    }
}
