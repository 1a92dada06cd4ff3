//! Shared drawing pieces: the embedded font, the report's colours, rendering one figure to both
//! SVG and PNG, and a panel of object footprints seen from above.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::ReportError;

/// Initial state.
pub const INITIAL: RGBColor = RGBColor(70, 70, 70);
/// Simulated state.
pub const SIMULATED: RGBColor = RGBColor(190, 190, 190);
/// Model-sampled state.
pub const SAMPLED: RGBColor = RGBColor(215, 25, 28);

pub use stage_plot::{register_fonts, FONT};

/// Turns any displayable drawing error into a message.
pub trait OrMessage<T> {
    fn msg(self) -> Result<T, String>;
}

impl<T, E: std::fmt::Display> OrMessage<T> for Result<T, E> {
    fn msg(self) -> Result<T, String> {
        self.map_err(|e| e.to_string())
    }
}

/// Something that can be drawn on any backend.
pub trait Figure {
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

fn fail(path: &Path) -> impl Fn(String) -> ReportError + '_ {
    move |reason| ReportError::Draw { path: path.to_path_buf(), reason }
}

/// Writes `<name>.svg` and `<name>.png` into `dir`.
pub fn render(fig: &impl Figure, dir: &Path, name: &str) -> Result<(), ReportError> {
    register_fonts();
    let svg = dir.join(format!("{name}.svg"));
    {
        let root = SVGBackend::new(&svg, fig.size()).into_drawing_area();
        root.fill(&WHITE).msg().map_err(fail(&svg))?;
        fig.draw(&root).map_err(fail(&svg))?;
        root.present().msg().map_err(fail(&svg))?;
    }
    let png = dir.join(format!("{name}.png"));
    let root = BitMapBackend::new(&png, fig.size()).into_drawing_area();
    root.fill(&WHITE).msg().map_err(fail(&png))?;
    fig.draw(&root).map_err(fail(&png))?;
    root.present().msg().map_err(fail(&png))
}

/// A closed outline in plot coordinates.
pub type Outline = Vec<(f64, f64)>;

/// Outlines drawn in order (later ones on top), each filled with its colour.
pub struct Panel {
    pub title: String,
    pub shapes: Vec<(Outline, RGBColor)>,
}

/// Bounds of the outlines of several panels, so that they share one scale.
pub fn bounds<'a>(panels: impl Iterator<Item = &'a Panel>) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for p in panels {
        for (o, _) in &p.shapes {
            for &(x, y) in o {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
    }
    if !x0.is_finite() {
        return ((-1.0, 1.0), (-1.0, 1.0));
    }
    ((x0, x1), (y0, y1))
}

/// Widens the bounds by a margin and to the aspect ratio of `pixels`, so a metre is as long
/// across as it is up.
fn fit(((x0, x1), (y0, y1)): ((f64, f64), (f64, f64)), pixels: (u32, u32)) -> ((f64, f64), (f64, f64)) {
    let (w, h) = ((x1 - x0).max(0.1) * 1.15, (y1 - y0).max(0.1) * 1.15);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let aspect = pixels.0.max(1) as f64 / pixels.1.max(1) as f64;
    let (w, h) = if w / h > aspect { (w, w / aspect) } else { (h * aspect, h) };
    ((cx - 0.5 * w, cx + 0.5 * w), (cy - 0.5 * h, cy + 0.5 * h))
}

/// Draws a panel of footprints with axes in metres over the given bounds.
pub fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &Panel, view: ((f64, f64), (f64, f64))) -> Result<(), String> {
    let (label_x, label_y) = (28u32, 44u32);
    let (w, h) = area.dim_in_pixel();
    let plot = (w.saturating_sub(label_y + 10), h.saturating_sub(label_x + 30));
    let ((x0, x1), (y0, y1)) = fit(view, plot);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, (FONT, 15))
        .margin(5)
        .x_label_area_size(label_x)
        .y_label_area_size(label_y)
        .build_cartesian_2d(x0..x1, y0..y1)
        .msg()?;
    chart
        .configure_mesh()
        .x_labels(4)
        .y_labels(4)
        .light_line_style(WHITE)
        .label_style((FONT, 11))
        .x_desc("x (m)")
        .y_desc("−z (m)")
        .axis_desc_style((FONT, 11))
        .draw()
        .msg()?;
    for (outline, colour) in &panel.shapes {
        chart.draw_series(std::iter::once(Polygon::new(outline.clone(), colour.mix(0.75).filled()))).msg()?;
        let mut closed = outline.clone();
        closed.extend(outline.first().copied());
        chart.draw_series(std::iter::once(PathElement::new(closed, colour.stroke_width(1)))).msg()?;
    }
    Ok(())
}

/// A row of legend entries (colour swatch and name) across the top of `area`.
pub fn legend<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, entries: &[(&str, RGBColor)]) -> Result<(), String> {
    let mut x = 10i32;
    for (name, colour) in entries {
        area.draw(&Rectangle::new([(x, 8), (x + 14, 22)], colour.filled())).msg()?;
        area.draw(&Text::new(name.to_string(), (x + 20, 8), (FONT, 14))).msg()?;
        x += 30 + 9 * name.len() as i32;
    }
    Ok(())
}
