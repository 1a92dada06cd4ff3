//! Table 4: real and perturbed trashcan trajectories classified by model likelihood, with the
//! area under the ROC curve.

use std::path::Path;

use serde::Deserialize;
use stage_api::ReportTable;

use crate::error::ReportError;
use crate::long_table::cell;
use crate::paper::paper;

pub use stage_api::schema::evaluation::ANOMALY;

/// The part of an anomaly stage's `anomaly.json` the table shows.
#[derive(Debug, Deserialize)]
pub struct Anomaly {
    pub window_frames: usize,
    pub threshold: f64,
    pub test_balanced_accuracy: f64,
    pub auc: f64,
    pub confusion_pct: ConfusionPct,
    /// The validation split's confusion at the same threshold.
    pub val_confusion_pct: ConfusionPct,
    pub log_likelihood_quantiles: Quantiles,
    pub test: Counts,
}

/// Quantiles (10, 25, 50, 75 and 90 %) of each class's log-likelihoods in each split.
#[derive(Debug, Deserialize)]
pub struct Quantiles {
    pub val_real: [f64; 5],
    pub val_fake: [f64; 5],
    pub test_real: [f64; 5],
    pub test_fake: [f64; 5],
}

#[derive(Debug, Deserialize)]
pub struct ConfusionPct {
    pub real_classified_real_pct: f64,
    pub real_classified_fake_pct: f64,
    pub fake_classified_real_pct: f64,
    pub fake_classified_fake_pct: f64,
}

#[derive(Debug, Deserialize)]
pub struct Counts {
    pub real: usize,
    pub fake: usize,
    pub fake_perturbed_in_window: usize,
}

pub fn read(dir: &Path) -> Result<Anomaly, ReportError> {
    let path = dir.join(ANOMALY);
    if !path.is_file() {
        return Err(ReportError::Input(format!("{} is missing: is {} an `anomaly` artifact?", path.display(), dir.display())));
    }
    let text = std::fs::read_to_string(&path).map_err(|e| ReportError::io(&path, e))?;
    serde_json::from_str(&text).map_err(|e| ReportError::Json { path, reason: e.to_string() })
}

pub fn build(label: &str, dir: &Path) -> Result<(ReportTable, String), ReportError> {
    let a = read(dir)?;
    let c = &a.confusion_pct;
    let t = "table4";
    let cells = vec![
        cell(t, "real", "classified_real_pct", Some(c.real_classified_real_pct)),
        cell(t, "real", "classified_fake_pct", Some(c.real_classified_fake_pct)),
        cell(t, "fake", "classified_real_pct", Some(c.fake_classified_real_pct)),
        cell(t, "fake", "classified_fake_pct", Some(c.fake_classified_fake_pct)),
        cell(t, "all", "balanced_accuracy_pct", Some(100.0 * a.test_balanced_accuracy)),
        cell(t, "all", "auc", Some(a.auc)),
        // Does the threshold transfer? The same classification on the split it was chosen on,
        // and the likelihoods' quartiles on both splits side by side.
        cell(t, "real", "val_classified_real_pct", Some(a.val_confusion_pct.real_classified_real_pct)),
        cell(t, "fake", "val_classified_real_pct", Some(a.val_confusion_pct.fake_classified_real_pct)),
    ];
    let q = &a.log_likelihood_quantiles;
    let mut cells = cells;
    for (row, val, test) in [("real", &q.val_real, &q.test_real), ("fake", &q.val_fake, &q.test_fake)] {
        for (k, name) in [(1, "q25"), (2, "median"), (3, "q75")] {
            cells.push(cell(t, row, &format!("val_ll_{name}"), Some(val[k])));
            cells.push(cell(t, row, &format!("test_ll_{name}"), Some(test[k])));
        }
    }
    let note = format!(
        "{label}: {} real and {} perturbed test trajectories ({} perturbed within the scored window \
         of {} frames), scored by the summed teacher-forced log-likelihood. Classified real when the \
         log-likelihood is at least {:.4}, the threshold that maximises balanced accuracy on the \
         validation split (the original code hard-coded one). Rows: true class; columns: per cent \
         of that class given each label, on the test split, and on the validation split at the same \
         threshold (val_classified_real_pct); val_ll_* and test_ll_*: the quartiles of that class's \
         log-likelihood on each split.",
        a.test.real, a.test.fake, a.test.fake_perturbed_in_window, a.window_frames, a.threshold
    );
    Ok((ReportTable { name: t.into(), title: paper().table4.title.clone(), cells }, note))
}
