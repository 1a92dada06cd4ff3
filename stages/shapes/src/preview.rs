//! `preview.svg` and `preview.png`: side and top views of up to a dozen objects at a common
//! scale, coloured by split, so a person can see what was generated.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::ShapeError;
use crate::object::ShapeObject;
use crate::raster::{render, Image, SIDE, TOP};

/// Most objects shown.
pub const MAX_SHOWN: usize = 12;
const COLUMNS: usize = 4;
/// Pixels of one view (square).
const VIEW: usize = 104;
const CELL_W: usize = 2 * VIEW + 24;
const CELL_H: usize = VIEW + 40;
const TITLE_H: usize = 44;
/// Brightness levels; quantising keeps the SVG to a few rectangles per row.
const LEVELS: f32 = 8.0;
use stage_plot::FONT;

/// Which objects are shown: up to [`MAX_SHOWN`], evenly spread over the list.
pub fn shown(n: usize) -> Vec<usize> {
    let k = n.min(MAX_SHOWN);
    (0..k).map(|i| i * n / k).collect()
}

fn split_colour(split: &str) -> RGBColor {
    match split {
        "train" => RGBColor(31, 119, 180),
        "val" => RGBColor(44, 160, 44),
        "test" => RGBColor(230, 110, 10),
        _ => RGBColor(110, 110, 110),
    }
}

struct Cell {
    side: Image,
    top: Image,
    colour: RGBColor,
    lines: [String; 2],
}

/// Writes both preview files into `dir`.
pub fn write_previews(dir: &Path, title: &str, objects: &[ShapeObject], splits: &[&str]) -> Result<(), ShapeError> {
    stage_plot::register_fonts();
    let picks = shown(objects.len());
    // One scale for all views, so sizes can be compared across objects.
    let largest = picks
        .iter()
        .map(|&i| {
            let e = objects[i].bounds.extent();
            e[0].max(e[1]).max(e[2])
        })
        .fold(0.0, f64::max);
    let mpp = largest * 1.08 / VIEW as f64;
    let cells: Vec<Cell> = picks
        .iter()
        .map(|&i| {
            let o = &objects[i];
            let b = o.bounds;
            let c = b.centre();
            let v = VIEW as f64;
            // Side view: every object's base on the same row near the bottom of its view.
            let side_centre = [c[0], b.min[1], c[2]];
            let side = render(&o.mesh, &SIDE, side_centre, (v / 2.0, v - 3.0), mpp, VIEW, VIEW);
            let top = render(&o.mesh, &TOP, c, (v / 2.0, v / 2.0), mpp, VIEW, VIEW);
            let volume =
                if o.solid.volume < 1e-3 { format!("{:.0} cm³", o.solid.volume * 1e6) } else { format!("{:.2} L", o.solid.volume * 1e3) };
            let e = b.extent();
            Cell {
                side,
                top,
                colour: split_colour(splits[i]),
                lines: [
                    format!("{} ({})", o.id, splits[i]),
                    format!("{volume}, {:.0}×{:.0}×{:.0} mm, {}", e[0] * 1e3, e[1] * 1e3, e[2] * 1e3, o.method.name()),
                ],
            }
        })
        .collect();
    let rows = cells.len().div_ceil(COLUMNS).max(1);
    let size = ((COLUMNS * CELL_W) as u32, (TITLE_H + rows * CELL_H) as u32);
    let subtitle = format!(
        "side (x right, y up) and top (x right, z down) views; 1 px = {:.1} mm; blue train, green val, orange test, grey any",
        mpp * 1e3
    );

    let svg = dir.join("preview.svg");
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        draw(&root, title, &subtitle, &cells).map_err(|reason| ShapeError::Preview { path: svg.clone(), reason })?;
    }
    let png = dir.join("preview.png");
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        draw(&root, title, &subtitle, &cells).map_err(|reason| ShapeError::Preview { path: png.clone(), reason })?;
    }
    Ok(())
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, title: &str, subtitle: &str, cells: &[Cell]) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    root.draw(&Text::new(title.to_string(), (8, 6), (FONT, 17).into_font().color(&BLACK))).map_err(e)?;
    root.draw(&Text::new(subtitle.to_string(), (8, 26), (FONT, 11).into_font().color(&RGBColor(90, 90, 90)))).map_err(e)?;
    for (k, cell) in cells.iter().enumerate() {
        let x0 = (k % COLUMNS * CELL_W + 8) as i32;
        let y0 = (TITLE_H + k / COLUMNS * CELL_H) as i32;
        for (v, img) in [&cell.side, &cell.top].into_iter().enumerate() {
            let vx = x0 + (v * (VIEW + 8)) as i32;
            root.draw(&Rectangle::new([(vx, y0), (vx + VIEW as i32, y0 + VIEW as i32)], RGBColor(245, 245, 245).filled())).map_err(e)?;
            draw_image(root, img, (vx, y0), cell.colour).map_err(e)?;
        }
        for (l, line) in cell.lines.iter().enumerate() {
            let pos = (x0, y0 + VIEW as i32 + 4 + 14 * l as i32);
            root.draw(&Text::new(line.clone(), pos, (FONT, 11).into_font().color(&BLACK))).map_err(e)?;
        }
    }
    root.present().map_err(e)?;
    Ok(())
}

/// Draws an image as rectangles of equal quantised brightness: runs along each row, merged
/// with identical runs in the rows below (flat faces seen edge-on become single rectangles).
fn draw_image<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    img: &Image,
    (ox, oy): (i32, i32),
    colour: RGBColor,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let level = |s: Option<f32>| s.map(|s| (s * (LEVELS - 1.0)).round() as u8);
    let paint = |(x0, x1, l): (usize, usize, u8), (y0, y1): (usize, usize)| {
        let s = l as f64 / (LEVELS as f64 - 1.0);
        let c = |v: u8| ((v as f64) * (0.35 + 0.65 * s) + 70.0 * s).min(255.0) as u8;
        let rgb = RGBColor(c(colour.0), c(colour.1), c(colour.2));
        root.draw(&Rectangle::new([(ox + x0 as i32, oy + y0 as i32), (ox + x1 as i32, oy + y1 as i32)], rgb.filled()))
    };
    // Open rectangles: (run, first row).
    let mut open: Vec<((usize, usize, u8), usize)> = Vec::new();
    for y in 0..=img.height {
        let mut runs = Vec::new();
        let mut x = 0;
        while y < img.height && x < img.width {
            let l = level(img.at(x, y));
            let start = x;
            while x < img.width && level(img.at(x, y)) == l {
                x += 1;
            }
            if let Some(l) = l {
                runs.push((start, x, l));
            }
        }
        let mut still_open = Vec::with_capacity(runs.len());
        for (run, first) in open.drain(..) {
            if runs.contains(&run) {
                still_open.push((run, first));
            } else {
                paint(run, (first, y))?;
            }
        }
        for run in runs {
            if !still_open.iter().any(|(r, _)| *r == run) {
                still_open.push((run, y));
            }
        }
        open = still_open;
    }
    Ok(())
}
