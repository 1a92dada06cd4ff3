//! The study's figure: a forest plot, one line per row, each seed's value as a grey dot and the
//! mean ± sd as a black dot on a bar, one panel per measure. An axis whose values span more than
//! a factor of 20 is logarithmic, so that one unstable row does not flatten the others.

use plotters::coord::Shift;
use plotters::prelude::*;
use stage_api::ReportTable;
use stage_report::draw::{Figure, OrMessage, FONT};

/// One measure of every row.
pub struct Panel {
    pub title: String,
    /// Per row, top to bottom: the mean, its sd, and each seed's value.
    pub rows: Vec<(Option<f64>, Option<f64>, Vec<f64>)>,
}

pub struct Forest {
    pub title: String,
    pub rows: Vec<String>,
    pub panels: Vec<Panel>,
}

/// The ratio of largest to smallest value past which an axis is logarithmic.
const LOG_RATIO: f64 = 20.0;

impl Forest {
    /// The forest of `columns` (column, panel title) of `table`, rows in `rows`' order.
    pub fn of(table: &ReportTable, title: &str, rows: &[String], columns: &[(String, String)]) -> Forest {
        let panels = columns
            .iter()
            .map(|(column, panel_title)| Panel {
                title: panel_title.clone(),
                rows: rows
                    .iter()
                    .map(|r| table.cell(r, column).map_or((None, None, Vec::new()), |c| (c.ours, c.sd, c.replicates.clone())))
                    .collect(),
            })
            .collect();
        Forest { title: title.into(), rows: rows.to_vec(), panels }
    }
}

/// How values map onto an axis: as they are, or by their logarithm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scale {
    Linear,
    Log,
}

impl Scale {
    /// Linear unless the positive values span more than [`LOG_RATIO`].
    pub fn for_values(values: &[f64]) -> Scale {
        let positive: Vec<f64> = values.iter().copied().filter(|v| v.is_finite() && *v > 0.0).collect();
        let lo = positive.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = positive.iter().copied().fold(0.0, f64::max);
        if lo.is_finite() && hi / lo > LOG_RATIO {
            Scale::Log
        } else {
            Scale::Linear
        }
    }

    fn at(self, v: f64) -> f64 {
        match self {
            Scale::Linear => v,
            Scale::Log => v.log10(),
        }
    }

    fn value(self, x: f64) -> f64 {
        match self {
            Scale::Linear => x,
            Scale::Log => 10f64.powf(x),
        }
    }

    /// The axis range (in axis units) that holds `values` with a margin.
    pub fn range(self, values: &[f64]) -> (f64, f64) {
        let shown: Vec<f64> = values.iter().copied().filter(|v| v.is_finite() && (self == Scale::Linear || *v > 0.0)).collect();
        let hi = shown.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let lo = shown.iter().copied().fold(f64::INFINITY, f64::min);
        if !hi.is_finite() {
            return (0.0, 1.0);
        }
        match self {
            Scale::Linear => (lo.min(0.0), if hi > 0.0 { hi * 1.08 } else { 1.0 }),
            Scale::Log => (lo.log10() - 0.1, hi.log10() + 0.1),
        }
    }
}

/// Three significant digits, no trailing zeros.
fn label(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return "0".into();
    }
    let decimals = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

impl Forest {
    fn panel<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>, p: &Panel, labels: bool) -> Result<(), String> {
        let mut values: Vec<f64> = p.rows.iter().flat_map(|(_, _, seeds)| seeds.iter().copied()).collect();
        for (m, sd, _) in &p.rows {
            if let Some(m) = m {
                values.push(m + sd.unwrap_or(0.0));
                values.push(m - sd.unwrap_or(0.0));
            }
        }
        let scale = Scale::for_values(&values);
        let (x0, x1) = scale.range(&values);
        let n = self.rows.len();
        // Row i sits at height n − 1 − i, so the first row is on top.
        let y_of = |i: usize| (n - 1 - i) as f64;
        let desc = match scale {
            Scale::Linear => p.title.clone(),
            Scale::Log => format!("{} (log scale)", p.title),
        };
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(if labels { 150 } else { 10 })
            .build_cartesian_2d(x0..x1, -0.6..(n as f64 - 0.4))
            .msg()?;
        let row_label = |y: &f64| {
            let k = y.round();
            if labels && (y - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < n {
                self.rows[n - 1 - k as usize].clone()
            } else {
                String::new()
            }
        };
        let x_label = |x: &f64| label(scale.value(*x));
        chart
            .configure_mesh()
            .disable_y_mesh()
            .y_labels(2 * n + 1)
            .y_label_formatter(&row_label)
            .x_label_formatter(&x_label)
            .x_desc(desc)
            .label_style((FONT, 12))
            .axis_desc_style((FONT, 13))
            .draw()
            .msg()?;
        let grey = RGBColor(140, 140, 140);
        for (i, (m, sd, seeds)) in p.rows.iter().enumerate() {
            let y = y_of(i);
            let shown = |v: f64| v.is_finite() && (scale == Scale::Linear || v > 0.0);
            chart
                .draw_series(seeds.iter().filter(|v| shown(**v)).map(|&v| Circle::new((scale.at(v), y + 0.18), 3, grey.filled())))
                .msg()?;
            let Some(m) = m.filter(|m| shown(*m)) else { continue };
            if let Some(sd) = sd {
                let lo = if scale == Scale::Log && m - sd <= 0.0 { x0 } else { scale.at(m - sd).max(x0) };
                let hi = scale.at(m + sd).min(x1);
                chart.draw_series(std::iter::once(PathElement::new(vec![(lo, y), (hi, y)], BLACK.stroke_width(2)))).msg()?;
            }
            chart.draw_series(std::iter::once(Circle::new((scale.at(m), y), 5, BLACK.filled()))).msg()?;
        }
        Ok(())
    }
}

impl Figure for Forest {
    fn size(&self) -> (u32, u32) {
        let panels = self.panels.len().max(1) as u32;
        (360 * panels + 150, 120 + 34 * self.rows.len() as u32)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let root = root.titled(&self.title, (FONT, 18)).msg()?;
        let width = root.dim_in_pixel().0;
        let k = self.panels.len().max(1) as u32;
        // The first panel carries the row labels: it is wider by their column.
        let first = (width - 150) / k + 150;
        let mut breaks = vec![first as i32];
        for j in 1..k.saturating_sub(1) {
            breaks.push((first + j * (width - first) / (k - 1)) as i32);
        }
        let areas = root.split_by_breakpoints(breaks, Vec::<i32>::new());
        for (j, (area, p)) in areas.iter().zip(&self.panels).enumerate() {
            self.panel(area, p, j == 0)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_axis_turns_logarithmic_only_past_a_factor_of_twenty() {
        assert_eq!(Scale::for_values(&[4.0, 7.0, 9.5]), Scale::Linear);
        assert_eq!(Scale::for_values(&[4.0, 7.0, 124.7]), Scale::Log);
        assert_eq!(Scale::for_values(&[0.0, -1.0, 3.0]), Scale::Linear, "non-positive values do not count");
        assert_eq!(Scale::for_values(&[]), Scale::Linear);
        let (lo, hi) = Scale::Log.range(&[1.0, 100.0]);
        assert!((lo + 0.1).abs() < 1e-12 && (hi - 2.1).abs() < 1e-12);
        assert_eq!(Scale::Linear.range(&[2.0, 5.0]), (0.0, 5.0 * 1.08));
        assert!((Scale::Log.value(Scale::Log.at(42.0)) - 42.0).abs() < 1e-9);
    }

    #[test]
    fn labels_keep_three_significant_digits() {
        assert_eq!(label(4.096), "4.1");
        assert_eq!(label(124.7), "125");
        assert_eq!(label(0.01487), "0.0149");
        assert_eq!(label(20.0), "20");
        assert_eq!(label(0.0), "0");
    }
}
