//! The loss curve as `loss.svg` and `loss.png` (training loss per step, validation loss where
//! computed), with text drawn in the bundled DejaVu Sans.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use stage_api::StageError;

use crate::history::LossRow;

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, rows: &[LossRow], title: &str) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: &dyn std::fmt::Display| x.to_string();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let pts = |f: &dyn Fn(&LossRow) -> Option<f64>| -> Vec<(f64, f64)> {
        rows.iter().filter_map(|r| f(r).filter(|v| v.is_finite()).map(|v| (r.step as f64, v))).collect()
    };
    let train = pts(&|r| Some(r.loss));
    let val = pts(&|r| r.val_loss);
    let all = train.iter().chain(&val).map(|p| p.1);
    let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    let (lo, hi) = if lo.is_finite() && hi > lo { (lo, hi) } else { (lo.min(0.0) - 1.0, hi.max(0.0) + 1.0) };
    let pad = 0.05 * (hi - lo);
    let xmax = rows.last().map(|r| r.step as f64).unwrap_or(1.0).max(1.0);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0f64..xmax, (lo - pad)..(hi + pad))
        .map_err(|x| e(&x))?;
    chart.configure_mesh().x_desc("step").y_desc("loss").label_style(("sans-serif", 14)).draw().map_err(|x| e(&x))?;
    chart
        .draw_series(LineSeries::new(train, &BLUE))
        .map_err(|x| e(&x))?
        .label("training")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
    chart
        .draw_series(LineSeries::new(val.clone(), RED.stroke_width(2)))
        .map_err(|x| e(&x))?
        .label("validation")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
    chart.draw_series(val.iter().map(|&p| Circle::new(p, 3, RED.filled()))).map_err(|x| e(&x))?;
    stage_plot::boxed_legend(&mut chart, SeriesLabelPosition::MiddleRight, 14).map_err(|x| e(&x))?;
    root.present().map_err(|x| e(&x))?;
    Ok(())
}

/// Writes the curve to `<stem>.svg` and `<stem>.png` in `dir`.
pub fn plot_losses(rows: &[LossRow], title: &str, dir: &Path, stem: &str) -> Result<(), StageError> {
    stage_plot::register_fonts();
    let svg = dir.join(format!("{stem}.svg"));
    draw(SVGBackend::new(&svg, (900, 540)).into_drawing_area(), rows, title)
        .map_err(|m| StageError::failed(format!("{}: {m}", svg.display())))?;
    let png = dir.join(format!("{stem}.png"));
    draw(BitMapBackend::new(&png, (900, 540)).into_drawing_area(), rows, title)
        .map_err(|m| StageError::failed(format!("{}: {m}", png.display())))?;
    Ok(())
}
