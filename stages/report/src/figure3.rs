//! Figure 3: for test cylinders, the initial, simulated final and sampled final footprints seen
//! from above, for each recurrent module.

use std::path::PathBuf;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::draw::{bounds, draw_panel, legend, Figure, Panel, INITIAL, SAMPLED, SIMULATED};
use crate::error::ReportError;
use crate::footprint;
use crate::rollouts::{self, Shown};

pub struct Figure3 {
    /// [example][module]
    pub grid: Vec<Vec<Panel>>,
}

/// The trajectories stored by every evaluation, lowest sim_ids first.
fn common(all: &[Vec<Shown>], examples: usize) -> Vec<i64> {
    let first = all.first().map(|s| s.iter().map(|t| t.sim_id).collect::<Vec<_>>()).unwrap_or_default();
    first.into_iter().filter(|id| all.iter().all(|s| s.iter().any(|t| t.sim_id == *id))).take(examples).collect()
}

pub fn build(
    inputs: &[(String, PathBuf)],
    data: &[PathBuf],
    examples: usize,
) -> Result<(Figure3, String), ReportError> {
    let all: Vec<Vec<Shown>> = inputs.iter().map(|(_, d)| rollouts::read(d)).collect::<Result<_, _>>()?;
    let ids = common(&all, examples);
    if ids.is_empty() {
        return Err(ReportError::Input(
            "the evaluations share no stored test trajectory (evaluate with qualitative > 0 on the same dataset)"
                .into(),
        ));
    }
    let mut objects: Vec<String> =
        all.iter().flatten().filter(|s| ids.contains(&s.sim_id)).map(|s| s.object_id.clone()).collect();
    objects.sort();
    objects.dedup();
    let hulls = footprint::load(data, &objects)?;
    let mut grid = Vec::new();
    for id in &ids {
        let mut row = Vec::new();
        for ((label, _), shown) in inputs.iter().zip(&all) {
            let s = shown.iter().find(|s| s.sim_id == *id).expect("common trajectories are stored by all");
            let hull = &hulls[&s.object_id];
            let (drawn, _) = s.drawn();
            let shapes = vec![
                (footprint::place(hull, s.scale, s.truth[0]), INITIAL),
                (footprint::place(hull, s.scale, *s.truth.last().expect("frames")), SIMULATED),
                (footprint::place(hull, s.scale, *drawn.last().expect("frames")), SAMPLED),
            ];
            row.push(Panel { title: format!("{label} · {} (sim {id})", s.object_id), shapes });
        }
        grid.push(row);
    }
    let kinds: Vec<&str> = all.iter().flatten().filter(|s| ids.contains(&s.sim_id)).map(|s| s.drawn().1).collect();
    let what = if kinds.contains(&"mean") { "sampled (or, where none was sampled, mean)" } else { "sampled" };
    let caption = format!(
        "# Figure 3\n\nTest objects {} seen from above (x to the right, z down the page). Dark grey: \
         initial state; light grey: simulated final state; red: {what} final state of the model from \
         the same initial conditions, at the end of a rollout at least as long as the simulation. \
         Columns: {}.\n",
        objects.join(", "),
        inputs.iter().map(|(l, _)| l.as_str()).collect::<Vec<_>>().join(", ")
    );
    Ok((Figure3 { grid }, caption))
}

impl Figure for Figure3 {
    fn size(&self) -> (u32, u32) {
        let cols = self.grid.first().map(Vec::len).unwrap_or(1) as u32;
        (300 * cols, 300 * self.grid.len() as u32 + 30)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (top, body) = root.split_vertically(30);
        legend(&top, &[("initial", INITIAL), ("simulated final", SIMULATED), ("model final", SAMPLED)])?;
        let cols = self.grid.first().map(Vec::len).unwrap_or(1);
        let cells = body.split_evenly((self.grid.len(), cols));
        for (r, row) in self.grid.iter().enumerate() {
            // One scale per example, so the modules can be compared.
            let view = bounds(row.iter());
            for (c, panel) in row.iter().enumerate() {
                draw_panel(&cells[r * cols + c], panel, view)?;
            }
        }
        Ok(())
    }
}
