//! The budget study (`table: budget`): one model trained for several numbers of optimiser steps
//! (each row label is its step count), its errors at 25 steps against the steps on log-log axes,
//! a power law fitted to every seed's value with its 95 % confidence band, and the steps at which
//! the fit reaches 1, 1.5 and 3 times the paper's value.

use std::path::PathBuf;

use plotters::coord::Shift;
use plotters::prelude::*;
use stage_api::student::t_quantile;
use stage_api::{ReportCell, ReportTable};

use crate::draw::{Figure, OrMessage, FONT};
use crate::error::ReportError;
use crate::horizon_cells::{cells, count_list, MULTI, SINGLE};
use crate::paper::paper;

/// The report's budget in optimiser steps: about 3 million training windows, 64 per step.
pub const REPORT_STEPS: f64 = 3.0e6 / 64.0;
/// Multiples of the paper's value whose steps the fit predicts.
pub const TARGETS: [(f64, &str); 3] = [(1.0, "1x"), (1.5, "1.5x"), (3.0, "3x")];
/// The fitted measures: Table 1's columns at 25 steps (the paper's values are its LSTM-3's).
pub const MEASURES: [(&str, &str); 4] = [
    ("multi_25_pos_cm", "Multi-25 position (cm)"),
    ("multi_25_rot_deg", "Multi-25 rotation (deg)"),
    ("single_25_pos_cm", "Single-25 position (cm)"),
    ("single_25_rot_deg", "Single-25 rotation (deg)"),
];

/// error = prefactor · steps^exponent, fitted by least squares on (ln steps, ln error).
#[derive(Debug, Clone, PartialEq)]
pub struct PowerLaw {
    pub prefactor: f64,
    pub exponent: f64,
    /// Points fitted.
    pub n: usize,
    mean_ln_steps: f64,
    /// Σ (ln steps − mean)².
    sxx: f64,
    /// Residual standard deviation on the log scale.
    residual_sd: f64,
}

impl PowerLaw {
    /// The fit to (steps, error) points with positive values; `None` without three points at two
    /// distinct step counts at least (no residual spread to make a band from).
    pub fn fit(points: &[(f64, f64)]) -> Option<PowerLaw> {
        let logs: Vec<(f64, f64)> = points.iter().filter(|(s, e)| *s > 0.0 && *e > 0.0).map(|(s, e)| (s.ln(), e.ln())).collect();
        let n = logs.len();
        if n < 3 {
            return None;
        }
        let mx = logs.iter().map(|p| p.0).sum::<f64>() / n as f64;
        let my = logs.iter().map(|p| p.1).sum::<f64>() / n as f64;
        let sxx: f64 = logs.iter().map(|p| (p.0 - mx).powi(2)).sum();
        if sxx <= 0.0 {
            return None;
        }
        let sxy: f64 = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
        let exponent = sxy / sxx;
        let intercept = my - exponent * mx;
        let ssr: f64 = logs.iter().map(|p| (p.1 - intercept - exponent * p.0).powi(2)).sum();
        let residual_sd = (ssr / (n - 2) as f64).sqrt();
        Some(PowerLaw { prefactor: intercept.exp(), exponent, n, mean_ln_steps: mx, sxx, residual_sd })
    }

    /// The fitted error at `steps`.
    pub fn at(&self, steps: f64) -> f64 {
        self.prefactor * steps.powf(self.exponent)
    }

    /// The 95 % confidence band of the fitted (median) error at `steps`: (low, high).
    pub fn band(&self, steps: f64) -> (f64, f64) {
        let t = t_quantile(0.975, (self.n - 2) as f64);
        let half = t * self.residual_sd * (1.0 / self.n as f64 + (steps.ln() - self.mean_ln_steps).powi(2) / self.sxx).sqrt();
        let centre = self.at(steps).ln();
        ((centre - half).exp(), (centre + half).exp())
    }

    /// The steps at which the fit reaches `error` (`None` unless the error falls with steps).
    pub fn steps_for(&self, error: f64) -> Option<f64> {
        (self.exponent < 0.0 && error > 0.0).then(|| ((error / self.prefactor).ln() / self.exponent).exp())
    }

    /// The range of steps, from `from` (the fewest trained) on, over which the band reaches down
    /// to `error`: from where its lower edge first does to where its upper edge first does
    /// (`from` itself where the lower edge is already there; `None` where an edge never gets
    /// there within 10^12 steps).
    pub fn steps_band_for(&self, error: f64, from: f64) -> (Option<f64>, Option<f64>) {
        let reach = |edge: &dyn Fn(f64) -> f64| -> Option<f64> {
            // The first steps (log-bisection on a grid from `from` to 10^12) at which the edge is at
            // most `error`; the band widens away from the data, so an edge need not be monotone.
            let (a, b) = (from.max(1.0).log10(), 12.0);
            let grid: Vec<f64> = (0..=240).map(|i| 10f64.powf(a + (b - a) * i as f64 / 240.0)).collect();
            let k = grid.iter().position(|&s| edge(s) <= error)?;
            if k == 0 {
                return Some(from);
            }
            let (mut lo, mut hi) = (grid[k - 1].ln(), grid[k].ln());
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if edge(mid.exp()) <= error {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            Some(hi.exp())
        };
        (reach(&|s| self.band(s).0), reach(&|s| self.band(s).1))
    }
}

/// The steps of a row label (`"5000"`).
fn steps_of(label: &str) -> Result<f64, ReportError> {
    label
        .parse::<f64>()
        .ok()
        .filter(|s| *s >= 1.0)
        .ok_or_else(|| ReportError::Input(format!("budget: row label `{label}` is not a number of training steps")))
}

/// The cells of one replicate: each row's measures at 25 steps.
pub fn build(inputs: &[(String, PathBuf)]) -> Result<(ReportTable, String), ReportError> {
    for (row, _) in inputs {
        steps_of(row)?;
    }
    let (mut all, counts) = cells("budget", inputs, &[&MULTI[..], &SINGLE[..]], &[25])?;
    for c in &mut all {
        c.paper = paper().value("table1", "lstm3", &c.column);
    }
    let note = format!(
        "The faithful LSTM-3 on Cylinders (Table 1's model, every parameter as in the default \
         profile but the training steps, which each row's label gives). multi_25: error of the mean \
         rollout's state at 25 steps; single_25: teacher-forced one-step error over 25 steps; the \
         paper's values are its Table 1 LSTM-3. Test trajectories: {}.",
        count_list(&counts)
    );
    Ok((
        ReportTable { name: "budget".into(), title: "Training budget: the faithful LSTM-3 against its training steps".into(), cells: all },
        note,
    ))
}

/// One measure's points and fit, for the table's fit rows and the figure.
pub struct Curve {
    pub column: &'static str,
    pub title: &'static str,
    pub paper: Option<f64>,
    /// (steps, mean, sd) per row.
    pub rows: Vec<(f64, f64, Option<f64>)>,
    /// (steps, value) per replicate.
    pub points: Vec<(f64, f64)>,
    pub fit: Option<PowerLaw>,
}

pub struct BudgetFigure {
    pub curves: Vec<Curve>,
}

/// The fits of `table` (the replicates' cells of [`build`]), added to it as rows: `exponent`,
/// `prefactor`, the fit `at_report_budget`, and `steps_for_<k>` (with `_low`/`_high`, the band's
/// range) for each multiple k of the paper's value.
pub fn with_fits(mut table: ReportTable) -> Result<(ReportTable, BudgetFigure), ReportError> {
    let mut curves = Vec::new();
    for (column, title) in MEASURES {
        let mine: Vec<&ReportCell> = table.cells.iter().filter(|c| c.column == column).collect();
        let mut rows = Vec::new();
        let mut points = Vec::new();
        for c in &mine {
            let steps = steps_of(&c.row)?;
            if let Some(m) = c.ours {
                rows.push((steps, m, c.sd));
            }
            points.extend(c.replicates.iter().map(|&v| (steps, v)));
        }
        let paper_value = mine.first().and_then(|c| c.paper);
        curves.push(Curve { column, title, paper: paper_value, rows, points: points.clone(), fit: PowerLaw::fit(&points) });
    }
    let mut extra = Vec::new();
    for c in &curves {
        let f = c.fit.as_ref();
        let mut put = |row: String, v: Option<f64>, paper: Option<f64>| extra.push(ReportCell::single(&row, c.column, v, paper));
        put("exponent".into(), f.map(|f| f.exponent), None);
        put("prefactor".into(), f.map(|f| f.prefactor), None);
        put("at_report_budget".into(), f.map(|f| f.at(REPORT_STEPS)), c.paper);
        for (k, name) in TARGETS {
            let target = c.paper.map(|p| k * p);
            let at = f.zip(target).and_then(|(f, t)| f.steps_for(t));
            let fewest = c.rows.iter().map(|r| r.0).fold(f64::INFINITY, f64::min);
            let (low, high) = f.zip(target).map(|(f, t)| f.steps_band_for(t, fewest)).unwrap_or((None, None));
            put(format!("steps_for_{name}"), at, None);
            put(format!("steps_for_{name}_low"), low, None);
            put(format!("steps_for_{name}_high"), high, None);
        }
    }
    table.cells.extend(extra);
    Ok((table, BudgetFigure { curves }))
}

/// The note's account of the fit rows.
pub const FIT_NOTE: &str = "Fit rows: a power law error = prefactor · steps^exponent, fitted by least \
    squares to every seed's value on log-log axes; at_report_budget: the fit at the report's budget \
    (about 46 900 steps: 3 M windows of 64); steps_for_k: the steps at which the fit reaches k times \
    the paper's value, and _low/_high the range of steps, from the fewest trained on, over which the \
    fit's 95 % confidence band comes down to that value: from where its lower edge reaches it (the \
    fewest trained if it already does) to where its upper edge does (empty where an edge does not). Extrapolated far beyond the \
    steps trained, these are estimates of order only.";

/// Log ticks as plain numbers at 1, 2 and 5 times a power of ten (others left blank, so that a
/// decade's nine ticks do not overlap): 2000, 50000, 0.1.
fn tick(v: &f64) -> String {
    let mantissa = v / 10f64.powf(v.log10().floor());
    if ![1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-6 * m) {
        return String::new();
    }
    if *v >= 1000.0 {
        format!("{:.0}", v)
    } else if *v >= 1.0 {
        format!("{:.3}", v).trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{:.2e}", v)
    }
}

const MEAN: RGBColor = RGBColor(44, 123, 182);
const PAPER: RGBColor = RGBColor(215, 25, 28);

impl BudgetFigure {
    fn panel<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>, c: &Curve) -> Result<(), String> {
        let steps_lo = c.rows.iter().map(|r| r.0).fold(f64::INFINITY, f64::min).min(REPORT_STEPS) / 1.5;
        let steps_hi = REPORT_STEPS * 2.0;
        let xs: Vec<f64> = (0..=60).map(|i| (steps_lo.ln() + (steps_hi / steps_lo).ln() * i as f64 / 60.0).exp()).collect();
        let mut ys: Vec<f64> = c.points.iter().map(|p| p.1).collect();
        ys.extend(c.paper);
        if let Some(f) = &c.fit {
            ys.extend(xs.iter().flat_map(|&s| {
                let (lo, hi) = f.band(s);
                [lo, hi]
            }));
        }
        ys.retain(|v| v.is_finite() && *v > 0.0);
        let y_lo = ys.iter().copied().fold(f64::INFINITY, f64::min) / 1.3;
        let y_hi = ys.iter().copied().fold(0.0, f64::max) * 1.3;
        let (y_lo, y_hi) = if y_lo.is_finite() && y_hi > y_lo { (y_lo, y_hi) } else { (0.1, 10.0) };
        let mut chart = ChartBuilder::on(area)
            .caption(c.title, (FONT, 14))
            .margin(8)
            .x_label_area_size(36)
            .y_label_area_size(60)
            .build_cartesian_2d((steps_lo..steps_hi).log_scale(), (y_lo..y_hi).log_scale())
            .msg()?;
        chart
            .configure_mesh()
            .x_desc("Training steps (log)")
            .y_desc("Error (log)")
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .label_style((FONT, 11))
            .axis_desc_style((FONT, 12))
            .draw()
            .msg()?;
        if let Some(f) = &c.fit {
            let mut band: Vec<(f64, f64)> = xs.iter().map(|&s| (s, f.band(s).1.min(y_hi))).collect();
            band.extend(xs.iter().rev().map(|&s| (s, f.band(s).0.max(y_lo))));
            chart.draw_series(std::iter::once(Polygon::new(band, MEAN.mix(0.15).filled()))).msg()?;
            chart
                .draw_series(LineSeries::new(xs.iter().map(|&s| (s, f.at(s))).filter(|p| p.1 > y_lo && p.1 < y_hi), MEAN.stroke_width(2)))
                .msg()?
                .label(format!("fit: steps^{:.2}, 95 % band", f.exponent))
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], MEAN.stroke_width(2)));
        }
        chart
            .draw_series(c.points.iter().map(|&p| Circle::new(p, 3, BLACK.mix(0.5).filled())))
            .msg()?
            .label("one seed")
            .legend(|(x, y)| Circle::new((x + 10, y), 3, BLACK.mix(0.5).filled()));
        // Mean ± sd over seeds: a bar through the mean, with a dot at it.
        chart
            .draw_series(c.rows.iter().filter(|r| r.1 > 0.0).map(|&(s, m, sd)| {
                let sd = sd.unwrap_or(0.0);
                PathElement::new(vec![(s, (m - sd).max(y_lo)), (s, (m + sd).min(y_hi))], BLACK.stroke_width(2))
            }))
            .msg()?;
        chart
            .draw_series(c.rows.iter().filter(|r| r.1 > 0.0).map(|&(s, m, _)| Circle::new((s, m), 5, BLACK.filled())))
            .msg()?
            .label("mean ± sd over seeds")
            .legend(|(x, y)| Circle::new((x + 10, y), 5, BLACK.filled()));
        if let Some(p) = c.paper {
            chart
                .draw_series(DashedLineSeries::new([(steps_lo, p), (steps_hi, p)], 8, 5, PAPER.stroke_width(2)))
                .msg()?
                .label("paper's LSTM-3")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], PAPER.stroke_width(2)));
        }
        chart
            .draw_series(DashedLineSeries::new([(REPORT_STEPS, y_lo), (REPORT_STEPS, y_hi)], 4, 4, BLACK.stroke_width(1)))
            .msg()?
            .label("the report's budget (≈ 46 900 steps)")
            .legend(|(x, y)| PathElement::new(vec![(x + 10, y - 6), (x + 10, y + 6)], BLACK.stroke_width(1)));
        stage_plot::boxed_legend(&mut chart, SeriesLabelPosition::LowerLeft, 10).msg()
    }
}

impl Figure for BudgetFigure {
    fn size(&self) -> (u32, u32) {
        (1200, 860)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let root = root.titled("The faithful LSTM-3's error against its training budget (Cylinders)", (FONT, 20)).msg()?;
        for (area, c) in root.split_evenly((2, 2)).iter().zip(&self.curves) {
            self.panel(area, c)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_exact_power_law_is_recovered_with_a_narrow_band() {
        // error = 200 · steps^-0.5, with ±1 % noise alternating so the band has a width.
        let points: Vec<(f64, f64)> = [2500.0, 5000.0, 10000.0, 20000.0]
            .iter()
            .flat_map(|&s| [0.99, 1.01, 1.0].map(|k| (s, k * 200.0 * f64::powf(s, -0.5))))
            .collect();
        let f = PowerLaw::fit(&points).unwrap();
        assert!((f.exponent + 0.5).abs() < 0.01, "{f:?}");
        assert!((f.prefactor / 200.0 - 1.0).abs() < 0.1, "{f:?}");
        let target = 200.0 * 40000f64.powf(-0.5);
        let s = f.steps_for(target).unwrap();
        assert!((s / 40000.0 - 1.0).abs() < 0.05, "{s}");
        let (lo, hi) = f.band(10000.0);
        assert!(lo < f.at(10000.0) && f.at(10000.0) < hi && hi / lo < 1.05, "{lo} {hi}");
        // The band widens away from the data, and brackets the predicted steps.
        let (w_in, w_out) = (f.band(7000.0), f.band(200000.0));
        assert!(w_out.1 / w_out.0 > w_in.1 / w_in.0);
        let (early, late) = f.steps_band_for(target, 2500.0);
        assert!(early.unwrap() < s && s < late.unwrap(), "{early:?} {s} {late:?}");
        // A value the band already reaches at the fewest steps trained starts there.
        let (early, _) = f.steps_band_for(f.band(2500.0).0 * 1.01, 2500.0);
        assert_eq!(early, Some(2500.0));
    }

    #[test]
    fn a_flat_or_thin_fit_predicts_nothing() {
        assert!(PowerLaw::fit(&[(2500.0, 1.0), (5000.0, 0.5)]).is_none(), "two points leave no residual");
        assert!(PowerLaw::fit(&[(2500.0, 1.0), (2500.0, 0.9), (2500.0, 1.1)]).is_none(), "one step count");
        let rising = PowerLaw::fit(&[(1000.0, 1.0), (2000.0, 2.0), (4000.0, 4.1)]).unwrap();
        assert!(rising.exponent > 0.0 && rising.steps_for(0.5).is_none());
    }

    #[test]
    fn row_labels_must_be_step_counts() {
        assert_eq!(steps_of("5000").unwrap(), 5000.0);
        assert!(steps_of("lstm3").is_err() && steps_of("0").is_err());
    }
}
