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

pub fn parse(value: &serde_yaml::Mapping) -> Result<ExecutorSettings, String> {
    serde_yaml::from_value(serde_yaml::Value::Mapping(value.clone())).map_err(|e| format!("`executor`: {e}"))
}
