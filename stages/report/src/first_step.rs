//! The first step of a rollout: for each model, one step predicted from its fresh state (a
//! recurrent model's zero state) at several frames, beside the same step predicted with the state
//! carried from frame 0, from the `first_step` means of each evaluation's summary.

use std::path::PathBuf;

use serde::Deserialize;
use stage_api::schema::SUMMARY;
use stage_api::{ReportCell, ReportTable};

use crate::aggregate::evaluation_file;
use crate::error::ReportError;

/// The part of an evaluation's `summary.json` this table reads.
#[derive(Debug, Deserialize)]
struct Summary {
    #[serde(default)]
    first_step: Vec<FrameMeans>,
}

#[derive(Debug, Deserialize)]
struct FrameMeans {
    frame: usize,
    trajectories: usize,
    fresh_pos_cm: f64,
    fresh_motion_ratio: f64,
    fresh_turn_ratio: f64,
    carried_pos_cm: f64,
    carried_motion_ratio: f64,
    carried_turn_ratio: f64,
}

pub fn build(inputs: &[(String, PathBuf)]) -> Result<(ReportTable, String), ReportError> {
    let mut cells = Vec::new();
    let mut counts = Vec::new();
    for (row, dir) in inputs {
        let path = evaluation_file(dir, SUMMARY)?;
        let text = std::fs::read_to_string(&path).map_err(|e| ReportError::io(&path, e))?;
        let s: Summary = serde_json::from_str(&text).map_err(|e| ReportError::Input(format!("{}: {e}", path.display())))?;
        if s.first_step.is_empty() {
            return Err(ReportError::Input(format!("{} has no first-step means: is it a step model's evaluation?", path.display())));
        }
        let mut put = |column: String, v: f64| cells.push(ReportCell::single(row, &column, Some(v), None));
        for f in &s.first_step {
            let k = f.frame;
            // The rollout's own first step: from the fresh state at frame 0.
            put(format!("from_{k}_fresh_pos_cm"), f.fresh_pos_cm);
            put(format!("from_{k}_fresh_motion"), f.fresh_motion_ratio);
            put(format!("from_{k}_fresh_turn"), f.fresh_turn_ratio);
            if k > 0 {
                put(format!("from_{k}_carried_pos_cm"), f.carried_pos_cm);
                put(format!("from_{k}_carried_motion"), f.carried_motion_ratio);
                put(format!("from_{k}_carried_turn"), f.carried_turn_ratio);
            }
        }
        counts.push(format!("{row} {}", s.first_step[0].trajectories));
    }
    let note = format!(
        "One step predicted from true frame k of each test trajectory (k = 0, 1, 2, 4). fresh: from the \
         model's fresh state, a recurrent model's zero state, as every training window and every rollout \
         starts (from frame 0 it is the rollout's first step); carried: with the state the model built over \
         frames 0..k−1 (teacher forced from frame 0; at k = 0 the same as fresh). _pos_cm: position error of \
         the predicted next state; _motion and _turn: predicted over true distance moved and angle turned in \
         that step, summed over the trajectories (1 = the right amount). A model without memory (the physics \
         baseline) predicts alike from both. Trajectories moving on from frame 0: {}.",
        counts.join(", ")
    );
    Ok((
        ReportTable { name: "first_step".into(), title: "The first step of a rollout: fresh state against carried state".into(), cells },
        note,
    ))
}
