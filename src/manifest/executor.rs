//! Where a profile's stages run: `executor:` in a profile (`{kind: slurm, partition: gpu, time:
//! "02:00:00"}`), which `run --executor` and the `--slurm-*` flags override.

use serde::Deserialize;

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum ExecutorKind {
    /// In this process, on this machine's cores.
    #[default]
    Local,
    /// One Slurm job per stage that must run, chained by dependencies.
    Slurm,
}

/// A profile's `executor` entry.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExecutorSettings {
    pub kind: ExecutorKind,
    /// `sbatch --partition`.
    pub partition: Option<String>,
    /// `sbatch --account`.
    pub account: Option<String>,
    /// `sbatch --time` (e.g. `"02:00:00"`).
    pub time: Option<String>,
    /// `sbatch --mem` (e.g. `8G`).
    pub mem: Option<String>,
    /// Further `sbatch` arguments, each as one word (e.g. `["--gres=gpu:1"]`).
    pub args: Vec<String>,
}

/// The key a profile's executor settings sit under, beside its kinds and stages.
pub const KEY: &str = "executor";

/// A profile's `executor` entry that does not read as [`ExecutorSettings`]; the source says which
/// key or value (an unknown key with the valid ones, an unknown `kind`, a value of the wrong type).
#[derive(Debug, thiserror::Error)]
#[error("`{}`", KEY)]
pub struct ExecutorError {
    #[source]
    pub source: serde_yaml::Error,
}

pub fn parse(value: &serde_yaml::Mapping) -> Result<ExecutorSettings, ExecutorError> {
    serde_yaml::from_value(serde_yaml::Value::Mapping(value.clone())).map_err(|source| ExecutorError { source })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error_chain::chain;

    fn parsed(yaml: &str) -> Result<ExecutorSettings, ExecutorError> {
        parse(&serde_yaml::from_str(yaml).unwrap())
    }

    #[test]
    fn settings_are_read_and_bad_ones_name_the_key() {
        let s = parsed("{kind: slurm, partition: gpu, args: [--gres=gpu:1]}").unwrap();
        assert_eq!((s.kind, s.partition.as_deref(), s.args.len()), (ExecutorKind::Slurm, Some("gpu"), 1));
        let e = chain(&parsed("{kind: slurm, partiton: gpu}").unwrap_err());
        assert!(e.starts_with("`executor`: unknown field `partiton`, expected one of"), "{e}");
        let e = chain(&parsed("{kind: slurmm}").unwrap_err());
        assert!(e.starts_with("`executor`: ") && e.contains("unknown variant `slurmm`"), "{e}");
    }
}
