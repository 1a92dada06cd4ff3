//! `trajectories.svg` and `trajectories.png`: the first few trajectories of a dataset seen from
//! above, with a tick per frame showing the object's heading.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use stage_api::schema::Trajectories;

use crate::error::SimError;

const SIZE: (u32, u32) = (900, 800);

/// One trajectory to draw: label and per-frame (x, z, yaw).
pub struct Track {
    pub label: String,
    pub frames: Vec<(f64, f64, f64)>,
}

/// The first `n` simulations of a trajectories table.
pub fn tracks(traj: &Trajectories, n: usize) -> Result<Vec<Track>, SimError> {
    let (ids, obj) = (&traj.sim_id, &traj.object_id);
    let (x, z, yaw) = (&traj.x, &traj.z, &traj.yaw);
    let mut out: Vec<Track> = Vec::new();
    for r in 0..ids.len() {
        if r == 0 || ids[r] != ids[r - 1] {
            if out.len() == n {
                break;
            }
            out.push(Track { label: format!("sim {} · {}", ids[r], obj[r]), frames: Vec::new() });
        }
        out.last_mut().expect("pushed above").frames.push((x[r], z[r], yaw[r]));
    }
    Ok(out)
}

/// Writes `<stem>.svg` and `<stem>.png` into `dir`.
pub fn write_plots(dir: &Path, stem: &str, title: &str, tracks: &[Track]) -> Result<(), SimError> {
    stage_plot::register_fonts();
    let svg = dir.join(format!("{stem}.svg"));
    draw(SVGBackend::new(&svg, SIZE).into_drawing_area(), title, tracks)?;
    let png = dir.join(format!("{stem}.png"));
    draw(BitMapBackend::new(&png, SIZE).into_drawing_area(), title, tracks)?;
    Ok(())
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, title: &str, tracks: &[Track]) -> Result<(), SimError> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| SimError::Plot(e.to_string());
    root.fill(&WHITE).map_err(e)?;
    // Equal scales on both axes, with some room around the paths.
    let (mut lo, mut hi) = ([0.0f64, 0.0], [0.0f64, 0.0]);
    for t in tracks {
        for &(x, z, _) in &t.frames {
            lo = [lo[0].min(x), lo[1].min(z)];
            hi = [hi[0].max(x), hi[1].max(z)];
        }
    }
    let half = (0.5 * (hi[0] - lo[0]).max(hi[1] - lo[1]) * 1.1).max(0.5);
    let c = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
    let tick = half / 40.0;
    // Seen from above with y up, z points down the page when x points right.
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d((c[0] - half)..(c[0] + half), (c[1] + half)..(c[1] - half))
        .map_err(e)?;
    chart.configure_mesh().x_desc("x (m)").y_desc("z (m)").label_style(("sans-serif", 14)).draw().map_err(e)?;
    for (i, t) in tracks.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        chart
            .draw_series(LineSeries::new(t.frames.iter().map(|&(x, z, _)| (x, z)), color.stroke_width(2)))
            .map_err(e)?
            .label(t.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
        // Heading: the body's x axis after a yaw θ about +y is (cos θ, −sin θ) in (x, z).
        chart
            .draw_series(
                t.frames.iter().map(|&(x, z, yaw)| {
                    PathElement::new(vec![(x, z), (x + tick * yaw.cos(), z - tick * yaw.sin())], color.stroke_width(1))
                }),
            )
            .map_err(e)?;
        if let Some(&(x, z, _)) = t.frames.last() {
            chart.draw_series(std::iter::once(Circle::new((x, z), 4, color.filled()))).map_err(e)?;
        }
    }
    stage_plot::boxed_legend(&mut chart, SeriesLabelPosition::MiddleRight, 13).map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}
