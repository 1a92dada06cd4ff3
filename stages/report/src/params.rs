//! Parameters of the `report` stage.

use serde::{Deserialize, Serialize};
use stage_api::params::check_range;
use stage_api::{ParamError, Params};

/// The table or figure to regenerate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Target {
    Table1,
    Table2,
    Table3,
    Table4,
    Figure3,
    Figure4,
    Figure5,
    /// One change beyond the report at a time (`ablation.rs`).
    Ablation,
    #[serde(rename = "first_step")]
    FirstStep,
    /// One model at several training budgets, with a fitted power law (`budget.rs`).
    Budget,
}

impl Target {
    /// The output file stem, e.g. `table1`.
    pub fn name(self) -> &'static str {
        match self {
            Target::Table1 => "table1",
            Target::Table2 => "table2",
            Target::Table3 => "table3",
            Target::Table4 => "table4",
            Target::Figure3 => "figure3",
            Target::Figure4 => "figure4",
            Target::Figure5 => "figure5",
            Target::Ablation => "ablation",
            Target::FirstStep => "first_step",
            Target::Budget => "budget",
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReportParams {
    /// `table1` … `table4`, `figure3`, `figure4`, `figure5`, `ablation`, `first_step` or `budget` (row labels: training steps).
    pub table: Target,
    /// The row label of each `evaluations` input, in the same order (e.g. `[rnn, gru, lstm1,
    /// lstm3]`); labels that match the paper's rows get the paper's values beside ours.
    pub rows: Vec<String>,
    /// Figures 3 and 4: how many test trajectories to draw per evaluation.
    pub examples: usize,
    /// How many of the `evaluations` inputs belong to each row (replicates of one model trained
    /// with different seeds), in order; empty = one each. Set by the runner from `seeds`.
    pub replicates: Vec<usize>,
}

impl ReportParams {
    /// The evaluation inputs grouped into rows: (label, its replicates' folders). A row of no
    /// replicates (its stage is not in the run's profile) is left out.
    pub fn rows_of<T: Clone>(&self, evaluations: &[T]) -> Result<Vec<(String, Vec<T>)>, String> {
        let counts: Vec<usize> = if self.replicates.is_empty() { vec![1; self.rows.len()] } else { self.replicates.clone() };
        if counts.len() != self.rows.len() {
            return Err(format!("{} replicate counts for {} row labels", counts.len(), self.rows.len()));
        }
        let total: usize = counts.iter().sum();
        if evaluations.len() != total {
            return Err(format!(
                "{} evaluations for {} row labels ({}) with {total} replicates in all",
                evaluations.len(),
                self.rows.len(),
                self.rows.join(", ")
            ));
        }
        let mut at = 0;
        Ok(self
            .rows
            .iter()
            .zip(&counts)
            .map(|(label, &n)| {
                at += n;
                (label.clone(), evaluations[at - n..at].to_vec())
            })
            .filter(|(_, replicates)| !replicates.is_empty())
            .collect())
    }
}

impl Default for ReportParams {
    fn default() -> Self {
        ReportParams { table: Target::Table1, rows: Vec::new(), examples: 2, replicates: Vec::new() }
    }
}

impl Params for ReportParams {
    fn validate(&self) -> Result<(), ParamError> {
        if self.rows.is_empty() {
            return Err(ParamError::Invalid { key: "rows".into(), reason: "name the row of each evaluation input".into() });
        }
        let mut seen: Vec<&str> = Vec::new();
        for r in &self.rows {
            if r.is_empty() || r.contains([',', '|', '\n', '"']) {
                return Err(ParamError::Invalid { key: "rows".into(), reason: format!("`{r}` is not a usable row label") });
            }
            if seen.contains(&r.as_str()) {
                return Err(ParamError::Invalid { key: "rows".into(), reason: format!("`{r}` appears twice") });
            }
            seen.push(r);
        }
        check_range("examples", self.examples, 1, 8)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use stage_api::normalize_params;

    fn norm(v: serde_json::Value) -> Result<serde_json::Value, ParamError> {
        normalize_params::<ReportParams>(v.as_object().unwrap())
    }

    #[test]
    fn table_names_and_row_checks() {
        let v = norm(serde_json::json!({"table": "figure5", "rows": ["lstm3"]})).unwrap();
        assert_eq!(v["table"], "figure5");
        assert_eq!(v["examples"], 2);
        assert_eq!(norm(serde_json::json!({"table": "table9", "rows": ["a"]})).unwrap_err().key(), "table");
        assert!(norm(serde_json::json!({"table": "table1"})).is_err());
        assert!(norm(serde_json::json!({"table": "table1", "rows": ["a", "a"]})).is_err());
        assert!(norm(serde_json::json!({"table": "table1", "rows": ["a,b"]})).is_err());
        assert!(norm(serde_json::json!({"table": "table4", "rows": ["a", "b"]})).is_ok(), "a model and a baseline");
    }

    #[test]
    fn rows_take_their_replicates_in_order_and_a_row_of_none_is_left_out() {
        let labels = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        let p = ReportParams { rows: labels(&["a", "absent", "b"]), replicates: vec![2, 0, 1], ..ReportParams::default() };
        let rows = p.rows_of(&["a0", "a1", "b0"]).unwrap();
        assert_eq!(rows, vec![("a".to_string(), vec!["a0", "a1"]), ("b".to_string(), vec!["b0"])]);
        let e = p.rows_of(&["a0", "a1"]).unwrap_err();
        assert!(e.contains("2 evaluations for 3 row labels"), "{e}");
    }
}
