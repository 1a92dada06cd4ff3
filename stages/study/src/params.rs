//! Parameters of the `study` stage.

use serde::{Deserialize, Serialize};
use stage_api::params::check_range;
use stage_api::{ParamError, Params};

/// What a study reads of each row's evaluations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Measure {
    /// Errors at one rollout step (`horizon`), and whether rollouts stop: a table and a forest plot.
    Horizon,
    /// The error at every step of the long rollout, as Figure 5 draws it: a table of its last step,
    /// its rise over the last ten and its mean, the curves, and their data.
    Curve,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StudyParams {
    /// The table's and the figure's title.
    pub title: String,
    /// What the rows are and how they differ, opening the table's note and the figure's caption.
    pub caption: String,
    /// The row label of each `evaluations` input, in the same order.
    pub rows: Vec<String>,
    /// `horizon` (errors at one step) or `curve` (the error at every step, as Figure 5).
    pub measure: Measure,
    /// `measure: horizon`: the rollout step at which the errors are read (one of the evaluations'
    /// `horizons`).
    pub horizon: i64,
    /// How many of the `evaluations` inputs belong to each row (replicates of one model trained
    /// with different seeds), in order; empty = one each. Set by the runner from `seeds`.
    pub replicates: Vec<usize>,
}

impl Default for StudyParams {
    fn default() -> Self {
        StudyParams {
            title: String::new(),
            caption: String::new(),
            rows: Vec::new(),
            measure: Measure::Horizon,
            horizon: 25,
            replicates: Vec::new(),
        }
    }
}

impl StudyParams {
    /// The evaluation inputs grouped into rows, as a report groups them.
    pub fn rows_of<T: Clone>(&self, evaluations: &[T]) -> Result<Vec<(String, Vec<T>)>, String> {
        let grouping = stage_report::ReportParams { rows: self.rows.clone(), replicates: self.replicates.clone(), ..Default::default() };
        grouping.rows_of(evaluations)
    }
}

impl Params for StudyParams {
    fn validate(&self) -> Result<(), ParamError> {
        for (key, text) in [("title", &self.title), ("caption", &self.caption)] {
            if text.trim().is_empty() {
                return Err(ParamError::Invalid { key: key.into(), reason: "say what the study shows (a sentence)".into() });
            }
        }
        // The row checks are a report's: labels usable in a cell address, none twice.
        stage_report::ReportParams { rows: self.rows.clone(), ..Default::default() }.validate()?;
        check_range("horizon", self.horizon, 1, 1000)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use stage_api::normalize_params;

    fn norm(v: serde_json::Value) -> Result<serde_json::Value, ParamError> {
        normalize_params::<StudyParams>(v.as_object().unwrap())
    }

    #[test]
    fn a_study_says_what_it_shows_and_names_its_rows() {
        let ok = serde_json::json!({"title": "T", "caption": "C", "rows": ["a", "b"]});
        assert_eq!(norm(ok.clone()).unwrap()["horizon"], 25);
        assert_eq!(norm(ok.clone()).unwrap()["measure"], "horizon");
        let mut curve = ok.clone();
        curve["measure"] = "curve".into();
        assert!(norm(curve.clone()).is_ok());
        curve["measure"] = "curves".into();
        assert_eq!(norm(curve).unwrap_err().key(), "measure");
        let mut no_title = ok.clone();
        no_title["title"] = " ".into();
        assert_eq!(norm(no_title).unwrap_err().key(), "title");
        let mut no_caption = ok.clone();
        no_caption.as_object_mut().unwrap().remove("caption");
        assert_eq!(norm(no_caption).unwrap_err().key(), "caption");
        let mut twice = ok.clone();
        twice["rows"] = serde_json::json!(["a", "a"]);
        assert_eq!(norm(twice).unwrap_err().key(), "rows");
        let mut zero = ok;
        zero["horizon"] = 0.into();
        assert_eq!(norm(zero).unwrap_err().key(), "horizon");
        assert_eq!(norm(serde_json::json!({"title": "T", "caption": "C", "rows": ["a"], "table": "x"})).unwrap_err().key(), "table");
    }
}
