//! Figure 4: frames of a sampled trajectory against the simulation, for a test mug and a test
//! trashcan (one row per evaluation and example, time increasing to the right).

use std::path::PathBuf;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::draw::{bounds, draw_panel, legend, Figure, Panel, INITIAL, SAMPLED, SIMULATED};
use crate::error::ReportError;
use crate::outline;
use crate::rollouts::{self, Shown};

/// Frames shown per trajectory, from frame 0 to the frame where the simulation came to rest.
pub const FRAMES: usize = 5;

/// Seconds between recorded frames.
const FRAME_DT_S: f64 = 1.0 / 6.0;

pub struct Figure4 {
    /// [trajectory][frame]
    pub grid: Vec<Vec<Panel>>,
}

/// Evenly spaced frames from 0 to `last`.
pub fn frames(last: usize) -> Vec<usize> {
    (0..FRAMES).map(|i| ((i * last) as f64 / (FRAMES - 1) as f64).round() as usize).collect()
}

pub fn build(inputs: &[(String, PathBuf)], data: &[PathBuf], examples: usize) -> Result<(Figure4, String), ReportError> {
    let mut chosen: Vec<(&str, Shown)> = Vec::new();
    for (label, dir) in inputs {
        let shown = rollouts::read(dir)?;
        if shown.is_empty() {
            return Err(ReportError::Input(format!("{}: no stored test trajectory (evaluate with qualitative > 0)", dir.display())));
        }
        chosen.extend(shown.into_iter().take(examples).map(|s| (label.as_str(), s)));
    }
    let mut objects: Vec<String> = chosen.iter().map(|(_, s)| s.object_id.clone()).collect();
    objects.sort();
    objects.dedup();
    let hulls = outline::load(data, &objects)?;
    let mut grid = Vec::new();
    let mut described = Vec::new();
    for (label, s) in &chosen {
        let hull = &hulls[&s.object_id];
        let (drawn, kind) = s.drawn();
        let limit = s.truth.len().min(drawn.len()) - 1;
        let last = s.rest_frame().max(FRAMES - 1).min(limit);
        let row = frames(last)
            .into_iter()
            .map(|f| Panel {
                // The first panel of a row names the object; the others only the time.
                title: if f == 0 {
                    format!("{label} · {} · t = 0 s", s.object_id)
                } else {
                    format!("t = {:.2} s", f as f64 * FRAME_DT_S)
                },
                shapes: vec![
                    (outline::place(hull, s.scale, s.truth[0]), INITIAL),
                    (outline::place(hull, s.scale, s.truth[f]), SIMULATED),
                    (outline::place(hull, s.scale, drawn[f]), SAMPLED),
                ],
            })
            .collect();
        grid.push(row);
        described.push(format!("{label}: {} (sim {}, {kind})", s.object_id, s.sim_id));
    }
    let caption = format!(
        "# Figure 4\n\nFrames of the model's trajectory against the simulation, seen from above (x to \
         the right, z down the page), time increasing to the right up to the frame where the \
         simulation comes to rest. Dark grey: initial state; light grey: simulated state at that \
         time; red: model state at that time from the same initial conditions. Rows: {}.\n",
        described.join("; ")
    );
    Ok((Figure4 { grid }, caption))
}

impl Figure for Figure4 {
    fn size(&self) -> (u32, u32) {
        (260 * FRAMES as u32, 260 * self.grid.len() as u32 + 30)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (top, body) = root.split_vertically(30);
        legend(&top, &[("initial", INITIAL), ("simulated", SIMULATED), ("model", SAMPLED)])?;
        let cells = body.split_evenly((self.grid.len(), FRAMES));
        for (r, row) in self.grid.iter().enumerate() {
            // One scale per trajectory, so that its motion can be followed across the row.
            let view = bounds(row.iter());
            for (c, panel) in row.iter().enumerate() {
                draw_panel(&cells[r * FRAMES + c], panel, view)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_run_from_start_to_rest() {
        assert_eq!(frames(20), vec![0, 5, 10, 15, 20]);
        assert_eq!(frames(4), vec![0, 1, 2, 3, 4]);
        assert_eq!(frames(10), vec![0, 3, 5, 8, 10]);
    }
}
