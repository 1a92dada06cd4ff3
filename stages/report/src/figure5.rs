//! Figure 5: mean position and rotation error against time as the most likely trajectory is
//! rolled out, each on a linear and a log axis; with the error at the last step beside the
//! original script's.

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

/// Mean error per step of one model, over its replicates, with the replicates' spread.
pub struct Series {
    /// The report row.
    pub row: String,
    pub seeds: usize,
    pub steps: Vec<i64>,
    pub pos_cm: Vec<f64>,
    pub rot_deg: Vec<f64>,
    /// Sample standard deviation over replicates at each step (empty with one replicate).
    pub pos_sd: Vec<f64>,
    pub rot_sd: Vec<f64>,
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

/// Per step: (mean, sample sd) over the replicates' curves, as a table cell aggregates them
/// (NaN where there is none).
fn mean_sd(curves: &[Vec<f64>], step: usize) -> (f64, f64) {
    let values: Vec<Option<f64>> = curves.iter().map(|c| c.get(step).copied()).collect();
    let c = ReportCell::over("", "", &values, None);
    (c.ours.unwrap_or(f64::NAN), c.sd.unwrap_or(f64::NAN))
}

pub fn build(inputs: &[(String, Vec<PathBuf>)]) -> Result<(Figure5, ReportTable, String), ReportError> {
    let mut series = Vec::new();
    let mut cells = Vec::new();
    let mut counts = Vec::new();
    let p = &paper().figure5;
    for (row, (label, dirs)) in inputs.iter().enumerate() {
        let mut keys = Vec::new();
        let (mut pos, mut rot) = (Vec::new(), Vec::new());
        for dir in dirs {
            let steps = means_by(&evaluation_file(dir, PER_STEP)?, "step", &["pos_cm", "rot_deg"])?;
            let last =
                steps.last().ok_or_else(|| ReportError::Input(format!("{}: no per-step errors (a no-RNN model?)", dir.display())))?;
            if keys.is_empty() {
                counts.push(format!("{label} {}", last.count));
                keys = steps.iter().map(|k| k.key).collect();
            }
            pos.push(steps.iter().map(|k| k.means[0].unwrap_or(f64::NAN)).collect::<Vec<f64>>());
            rot.push(steps.iter().map(|k| k.means[1].unwrap_or(f64::NAN)).collect::<Vec<f64>>());
        }
        let (pos_m, pos_sd): (Vec<f64>, Vec<f64>) = (0..keys.len()).map(|i| mean_sd(&pos, i)).unzip();
        let (rot_m, rot_sd): (Vec<f64>, Vec<f64>) = (0..keys.len()).map(|i| mean_sd(&rot, i)).unzip();
        let n = *keys.last().expect("non-empty");
        // The paper's values stand beside its model, the first row; other rows (our baseline)
        // have none.
        let at_paper_step = n == PAPER_LAST_STEP && row == 0;
        let mean = |v: &[f64]| Some(v.iter().sum::<f64>() / v.len() as f64);
        let over = |column: String, per: &[Vec<f64>], pick: &dyn Fn(&[f64]) -> Option<f64>, paper: Option<f64>| {
            let values: Vec<Option<f64>> = per.iter().map(|c| pick(c)).collect();
            ReportCell::over(label, &column, &values, paper)
        };
        cells.push(over(
            format!("step_{n}_pos_cm"),
            &pos,
            &|c| c.last().copied(),
            at_paper_step.then_some(p.last_step_pos_cm_from_original_script),
        ));
        cells.push(over(
            format!("step_{n}_rot_deg"),
            &rot,
            &|c| c.last().copied(),
            at_paper_step.then_some(p.last_step_rot_deg_from_original_script),
        ));
        // Does the curve level out? The error at the last step over the error ten steps before
        // (1 = flat; the bar for "levels out" is 1.15).
        if keys.len() > 10 {
            let ratio = |c: &[f64]| Some(c[c.len() - 1] / c[c.len() - 11]);
            cells.push(over(format!("step_{n}_over_{}_pos", keys[keys.len() - 11]), &pos, &ratio, None));
            cells.push(over(format!("step_{n}_over_{}_rot", keys[keys.len() - 11]), &rot, &ratio, None));
        }
        cells.push(over("mean_pos_cm".into(), &pos, &mean, None));
        cells.push(over("mean_rot_deg".into(), &rot, &mean, None));
        let band = dirs.len() > 1;
        series.push(Series {
            row: label.clone(),
            seeds: dirs.len(),
            steps: keys.clone(),
            pos_cm: pos_m,
            rot_deg: rot_m,
            pos_sd: if band { pos_sd } else { Vec::new() },
            rot_sd: if band { rot_sd } else { Vec::new() },
        });
    }
    let note = format!(
        "Mean error of the mean rollout from frame 0 at every step (time = step / 6 s) against the \
         simulation padded with its rest state. The paper gives only the curve; its values at step \
         {PAPER_LAST_STEP} are those the original plotting script ends with (the × in the figure); \
         step_N_over_M_*: the error at step N over the error at step M = N − 10 (1 = level); mean_* \
         is the mean over steps 0..N. Rotation errors are of the unwrapped yaw, so they pass 360° \
         when a model's count of turns is off. Where a row has several seeds, its curve is their mean and \
         its band ± their sample standard deviation. Every curve's values per step: [figure5_curve.csv](figure5_curve.csv). \
         Test trajectories: {}. Paper's claim: {}.",
        counts.join(", "),
        p.claim
    );
    Ok((Figure5 { series }, ReportTable { name: "figure5".into(), title: p.title.clone(), cells }, note))
}

impl Series {
    /// Seconds at each step.
    pub fn t_s(&self) -> Vec<f64> {
        self.steps.iter().map(|&k| k as f64 * FRAME_DT_S).collect()
    }

    /// The legend's label: the row, and what the band is over when there is one.
    pub fn legend(&self) -> String {
        if self.seeds > 1 {
            format!("{} (mean ± sd, {} seeds)", self.row, self.seeds)
        } else {
            self.row.clone()
        }
    }
}

/// The name of the per-step curve data beside the figure.
pub const CURVE_FILE: &str = "figure5_curve.csv";

impl Figure5 {
    /// Every curve's values per step, one line per (row, step): the mean over seeds and, with
    /// several seeds, their sample standard deviation (empty otherwise).
    pub fn curve_csv(&self) -> String {
        let mut out = String::from("row,step,t_s,pos_cm,pos_cm_sd,rot_deg,rot_deg_sd,seeds\n");
        let cell = |v: &[f64], i: usize| v.get(i).filter(|x| x.is_finite()).map(|x| x.to_string()).unwrap_or_default();
        for s in &self.series {
            let t_s = s.t_s();
            for (i, step) in s.steps.iter().enumerate() {
                out += &format!(
                    "{},{step},{},{},{},{},{},{}\n",
                    s.row,
                    t_s[i],
                    cell(&s.pos_cm, i),
                    cell(&s.pos_sd, i),
                    cell(&s.rot_deg, i),
                    cell(&s.rot_sd, i),
                    s.seeds
                );
            }
        }
        out
    }
}

fn top(v: impl Iterator<Item = f64>, paper: f64) -> f64 {
    v.filter(|x| x.is_finite()).fold(paper, f64::max) * 1.1
}

/// Decades a log axis spans at most below its top.
const LOG_DECADES: f64 = 4.0;

/// The least value of a log axis: a little below the smallest positive mean (errors start at 0
/// at step 0, which a log axis cannot show), but no more than `LOG_DECADES` below the top, so
/// that a rounding-size error at the first step does not squeeze every curve into the top.
fn bottom(v: impl Iterator<Item = f64>, paper: f64, top: f64) -> f64 {
    let least = v.filter(|x| x.is_finite() && *x > 0.0).fold(paper, f64::min) * 0.7;
    least.max(top * 10f64.powf(-LOG_DECADES))
}

/// An axis label with three significant digits at most and no trailing zeros (0.1, 25, 3000).
fn tick(v: &f64) -> String {
    if *v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Which quantity a panel plots.
#[derive(Clone, Copy)]
enum Quantity {
    Position,
    Rotation,
}

impl Figure5 {
    /// One panel: every series' mean curve (with its ± sd band) and the paper's value at its last
    /// step; on a log axis with `log`, so that curves an order of magnitude apart are all read.
    fn panel<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>, quantity: Quantity, log: bool) -> Result<(), String> {
        let p = &paper().figure5;
        let rot = matches!(quantity, Quantity::Rotation);
        let (paper_value, y_desc) = if rot {
            (p.last_step_rot_deg_from_original_script, "Rotation error (deg)")
        } else {
            (p.last_step_pos_cm_from_original_script, "Position error (cm)")
        };
        let pick = |s: &Series| if rot { s.rot_deg.clone() } else { s.pos_cm.clone() };
        let spread = |s: &Series| if rot { s.rot_sd.clone() } else { s.pos_sd.clone() };
        let upper = |s: &Series| -> Vec<f64> {
            let sd = spread(s);
            pick(s).iter().enumerate().map(|(i, m)| m + sd.get(i).copied().filter(|x| x.is_finite()).unwrap_or(0.0)).collect()
        };
        let t_max = self.series.iter().flat_map(|s| s.t_s().last().copied()).fold(PAPER_LAST_STEP as f64 * FRAME_DT_S, f64::max);
        let y_max = top(self.series.iter().flat_map(upper), paper_value);
        let caption = format!("{} ({} axis)", if rot { "Rotation" } else { "Position" }, if log { "log" } else { "linear" });
        let mut builder = ChartBuilder::on(area);
        builder.caption(caption, (FONT, 14)).margin(8).x_label_area_size(36).y_label_area_size(56);
        if log {
            let y_min = bottom(self.series.iter().flat_map(pick), paper_value, y_max);
            let chart = builder.build_cartesian_2d(0f64..t_max, (y_min..y_max).log_scale()).msg()?;
            // Curves rise from the lower left on a log axis: the legend goes where they end high.
            self.curves(chart, y_desc, paper_value, rot, SeriesLabelPosition::LowerRight, |v| v >= y_min)
        } else {
            let chart = builder.build_cartesian_2d(0f64..t_max, 0f64..y_max).msg()?;
            self.curves(chart, y_desc, paper_value, rot, SeriesLabelPosition::UpperLeft, |_| true)
        }
    }

    /// Draws the series and the paper's value on `chart`; `shown` keeps a value off an axis that
    /// cannot show it (zero on a log axis).
    fn curves<'a, DB: DrawingBackend + 'a, Y>(
        &self,
        mut chart: ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, Y>>,
        y_desc: &str,
        paper_value: f64,
        rot: bool,
        legend_at: SeriesLabelPosition,
        shown: impl Fn(f64) -> bool + Copy,
    ) -> Result<(), String>
    where
        Y: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
    {
        chart
            .configure_mesh()
            .x_desc("Time (s)")
            .y_desc(y_desc)
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .label_style((FONT, 12))
            .axis_desc_style((FONT, 13))
            .draw()
            .msg()?;
        let pick = |s: &Series| if rot { s.rot_deg.clone() } else { s.pos_cm.clone() };
        let spread = |s: &Series| if rot { s.rot_sd.clone() } else { s.pos_sd.clone() };
        for (k, s) in self.series.iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            let t_s = s.t_s();
            let sd = spread(s);
            let m = pick(s);
            if !sd.is_empty() {
                // The band: mean ± sd over replicates, as one polygon (upper edge out, lower back).
                let ok = |i: &usize| m[*i].is_finite() && sd[*i].is_finite() && shown(m[*i]) && shown(m[*i] - sd[*i]);
                let mut band: Vec<(f64, f64)> = (0..m.len()).filter(ok).map(|i| (t_s[i], m[i] + sd[i])).collect();
                band.extend((0..m.len()).rev().filter(ok).map(|i| (t_s[i], (m[i] - sd[i]).max(0.0))));
                if band.len() > 2 {
                    chart.draw_series(std::iter::once(Polygon::new(band, colour.mix(0.2).filled()))).msg()?;
                }
            }
            let points: Vec<(f64, f64)> = t_s.iter().copied().zip(m).filter(|p| p.1.is_finite() && shown(p.1)).collect();
            chart
                .draw_series(LineSeries::new(points, colour.stroke_width(2)))
                .msg()?
                .label(s.legend())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
        }
        let at = (PAPER_LAST_STEP as f64 * FRAME_DT_S, paper_value);
        chart
            .draw_series(std::iter::once(Cross::new(at, 6, BLACK.stroke_width(2))))
            .msg()?
            .label(format!("paper's LSTM-3 at step {PAPER_LAST_STEP} (its plotting script's last value)"))
            .legend(|(x, y)| Cross::new((x + 10, y), 5, BLACK.stroke_width(2)));
        stage_plot::boxed_legend(&mut chart, legend_at, 11).msg()
    }
}

impl Figure for Figure5 {
    fn size(&self) -> (u32, u32) {
        (1200, 820)
    }

    /// Position above rotation; each on a linear axis (left) and a log axis (right), where a model
    /// an order of magnitude below another is still read.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let root = root.titled("Roll-out error over time", (FONT, 20)).msg()?;
        let panels = root.split_evenly((2, 2));
        self.panel(&panels[0], Quantity::Position, false)?;
        self.panel(&panels[1], Quantity::Position, true)?;
        self.panel(&panels[2], Quantity::Rotation, false)?;
        self.panel(&panels[3], Quantity::Rotation, true)?;
        Ok(())
    }
}
