//! Figure 5: mean position and rotation error against time as the most likely trajectory is
//! rolled out, two panels; with the error at the last step beside the original script's.

use std::path::PathBuf;

use plotters::coord::Shift;
use plotters::prelude::*;
use stage_api::{ReportCell, ReportTable};

use crate::aggregate::{evaluation_file, means_by, PER_STEP};
use crate::draw::{Figure, OrMessage, FONT};
use crate::error::ReportError;
use crate::paper::paper;

/// Seconds between recorded frames: step / 6.
const FRAME_DT_S: f64 = 1.0 / 6.0;
/// The step at which the original plotting script's curve ends.
const PAPER_LAST_STEP: i64 = 40;

/// Mean error per step of one evaluation.
pub struct Series {
    pub label: String,
    pub t_s: Vec<f64>,
    pub pos_cm: Vec<f64>,
    pub rot_deg: Vec<f64>,
}

pub struct Figure5 {
    pub series: Vec<Series>,
}

const COLOURS: [RGBColor; 6] = [
    RGBColor(215, 25, 28),
    RGBColor(44, 123, 182),
    RGBColor(26, 150, 65),
    RGBColor(253, 174, 97),
    RGBColor(94, 60, 153),
    RGBColor(0, 0, 0),
];

pub fn build(inputs: &[(String, PathBuf)]) -> Result<(Figure5, ReportTable, String), ReportError> {
    let mut series = Vec::new();
    let mut cells = Vec::new();
    let mut counts = Vec::new();
    let p = &paper().figure5;
    for (label, dir) in inputs {
        let steps = means_by(&evaluation_file(dir, PER_STEP)?, "step", &["pos_cm", "rot_deg"])?;
        let last = steps
            .last()
            .ok_or_else(|| ReportError::Input(format!("{}: no per-step errors (a no-RNN model?)", dir.display())))?;
        counts.push(format!("{label} {}", last.count));
        let s = Series {
            label: label.clone(),
            t_s: steps.iter().map(|k| k.key as f64 * FRAME_DT_S).collect(),
            pos_cm: steps.iter().map(|k| k.means[0].unwrap_or(f64::NAN)).collect(),
            rot_deg: steps.iter().map(|k| k.means[1].unwrap_or(f64::NAN)).collect(),
        };
        let at_paper_step = last.key == PAPER_LAST_STEP;
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let ours = |v: f64| Some(v).filter(|v| v.is_finite());
        let n = last.key;
        cells.push(ReportCell {
            row: label.clone(),
            column: format!("step_{n}_pos_cm"),
            ours: ours(*s.pos_cm.last().expect("non-empty")),
            paper: at_paper_step.then_some(p.last_step_pos_cm_from_original_script),
        });
        cells.push(ReportCell {
            row: label.clone(),
            column: format!("step_{n}_rot_deg"),
            ours: ours(*s.rot_deg.last().expect("non-empty")),
            paper: at_paper_step.then_some(p.last_step_rot_deg_from_original_script),
        });
        cells.push(ReportCell {
            row: label.clone(),
            column: "mean_pos_cm".into(),
            ours: ours(mean(&s.pos_cm)),
            paper: None,
        });
        cells.push(ReportCell {
            row: label.clone(),
            column: "mean_rot_deg".into(),
            ours: ours(mean(&s.rot_deg)),
            paper: None,
        });
        series.push(s);
    }
    let note = format!(
        "Mean error of the mean rollout from frame 0 at every step (time = step / 6 s) against the \
         simulation padded with its rest state. The paper gives only the curve; its values at step \
         {PAPER_LAST_STEP} are those the original plotting script ends with; mean_* is the mean over \
         steps 0..N. Test trajectories: {}. Paper's claim: {}.",
        counts.join(", "),
        p.claim
    );
    Ok((Figure5 { series }, ReportTable { name: "figure5".into(), title: p.title.clone(), cells }, note))
}

fn top(v: impl Iterator<Item = f64>, paper: f64) -> f64 {
    v.filter(|x| x.is_finite()).fold(paper, f64::max) * 1.1
}

impl Figure5 {
    fn panel<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>, rot: bool) -> Result<(), String> {
        let p = &paper().figure5;
        let (paper_value, y_desc) = if rot {
            (p.last_step_rot_deg_from_original_script, "Rotation error (deg)")
        } else {
            (p.last_step_pos_cm_from_original_script, "Position error (cm)")
        };
        let pick = |s: &Series| if rot { s.rot_deg.clone() } else { s.pos_cm.clone() };
        let t_max =
            self.series.iter().flat_map(|s| s.t_s.last().copied()).fold(PAPER_LAST_STEP as f64 * FRAME_DT_S, f64::max);
        let y_max = top(self.series.iter().flat_map(pick), paper_value);
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0f64..t_max, 0f64..y_max)
            .msg()?;
        chart
            .configure_mesh()
            .x_desc("Time (s)")
            .y_desc(y_desc)
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 14))
            .draw()
            .msg()?;
        for (k, s) in self.series.iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            let points: Vec<(f64, f64)> = s.t_s.iter().copied().zip(pick(s)).filter(|p| p.1.is_finite()).collect();
            chart
                .draw_series(LineSeries::new(points, colour.stroke_width(2)))
                .msg()?
                .label(s.label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
        }
        let at = (PAPER_LAST_STEP as f64 * FRAME_DT_S, paper_value);
        chart
            .draw_series(std::iter::once(Cross::new(at, 6, BLACK.stroke_width(2))))
            .msg()?
            .label(format!("original script, step {PAPER_LAST_STEP}"))
            .legend(|(x, y)| Cross::new((x + 10, y), 5, BLACK.stroke_width(2)));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font((FONT, 13))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .msg()
    }
}

impl Figure for Figure5 {
    fn size(&self) -> (u32, u32) {
        (800, 760)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let root = root.titled("Roll-out error over time", (FONT, 20)).msg()?;
        let panels = root.split_evenly((2, 1));
        self.panel(&panels[0], false)?;
        self.panel(&panels[1], true)?;
        Ok(())
    }
}
