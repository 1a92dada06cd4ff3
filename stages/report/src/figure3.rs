//! Figure 3: for test objects of each family (a cube and a cylinder, as the paper), the initial,
//! simulated final and sampled final footprints seen from above, one column per model.

use std::path::PathBuf;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::draw::{bounds, draw_panel, legend, Figure, Panel, INITIAL, SAMPLED, SIMULATED};
use crate::error::ReportError;
use crate::outline;
use crate::rollouts::{self, Shown};

pub struct Figure3 {
    /// [example][model]
    pub grid: Vec<Vec<Panel>>,
}

/// The trajectories stored by every one of `all`, lowest sim_ids first.
fn common(all: &[&Vec<Shown>], examples: usize) -> Vec<i64> {
    let first = all.first().map(|s| s.iter().map(|t| t.sim_id).collect::<Vec<_>>()).unwrap_or_default();
    first.into_iter().filter(|id| all.iter().all(|s| s.iter().any(|t| t.sim_id == *id))).take(examples).collect()
}

/// The object family of an evaluation: the part of its stored objects' ids before the `/`.
fn family(shown: &[Shown]) -> String {
    shown.first().map(|s| s.object_id.split('/').next().unwrap_or_default().to_string()).unwrap_or_default()
}

pub fn build(inputs: &[(String, PathBuf)], data: &[PathBuf], examples: usize) -> Result<(Figure3, String), ReportError> {
    let all: Vec<Vec<Shown>> = inputs.iter().map(|(_, d)| rollouts::read(d)).collect::<Result<_, _>>()?;
    // The evaluations of each family, in the order the families first appear; each family's
    // models are the columns (row labels are unique, so a family's own may carry its name), and
    // every family shows as many.
    let mut families: Vec<(String, Vec<usize>)> = Vec::new();
    for (i, shown) in all.iter().enumerate() {
        let f = family(shown);
        match families.iter_mut().find(|(g, _)| *g == f) {
            Some((_, members)) => members.push(i),
            None => families.push((f, vec![i])),
        }
    }
    let labels = |members: &[usize]| members.iter().map(|&i| inputs[i].0.clone()).collect::<Vec<_>>();
    let width = families.first().map(|(_, m)| m.len()).unwrap_or(0);
    if let Some((f, m)) = families.iter().find(|(_, m)| m.len() != width) {
        return Err(ReportError::Input(format!(
            "figure3: family `{f}` shows {} models ({:?}), another {width}: every family needs as many columns",
            m.len(),
            labels(m)
        )));
    }
    let columns: Vec<String> = families.iter().map(|(f, m)| format!("{f}: {}", labels(m).join(", "))).collect();
    let mut rows: Vec<(usize, i64)> = Vec::new();
    for (f, members) in &families {
        let shown: Vec<&Vec<Shown>> = members.iter().map(|&i| &all[i]).collect();
        let ids = common(&shown, examples);
        if ids.is_empty() {
            return Err(ReportError::Input(format!(
                "figure3: the evaluations of `{f}` share no stored test trajectory (evaluate with qualitative > 0 on the same dataset)"
            )));
        }
        rows.extend(ids.into_iter().map(|id| (members[0], id)));
    }
    let members_of = |first: usize| &families.iter().find(|(_, m)| m[0] == first).expect("a family's first member").1;
    let mut objects = Vec::new();
    for &(first, id) in &rows {
        for &i in members_of(first) {
            objects.extend(all[i].iter().filter(|s| s.sim_id == id).map(|s| s.object_id.clone()));
        }
    }
    objects.sort();
    objects.dedup();
    let hulls = outline::load(data, &objects)?;
    let mut grid = Vec::new();
    let mut kinds = Vec::new();
    let mut described = Vec::new();
    for &(first, id) in &rows {
        let mut row = Vec::new();
        for &i in members_of(first) {
            let s = all[i].iter().find(|s| s.sim_id == id).expect("common trajectories are stored by all");
            let hull = &hulls[&s.object_id];
            let (drawn, kind) = s.drawn();
            kinds.push(kind);
            let shapes = vec![
                (outline::place(hull, s.scale, s.truth[0]), INITIAL),
                (outline::place(hull, s.scale, *s.truth.last().expect("frames")), SIMULATED),
                (outline::place(hull, s.scale, *drawn.last().expect("frames")), SAMPLED),
            ];
            row.push(Panel { title: format!("{} · {} (sim {id})", inputs[i].0, s.object_id), shapes });
        }
        described.push(format!("{} (sim {id})", all[first].iter().find(|s| s.sim_id == id).map(|s| s.object_id.as_str()).unwrap_or("?")));
        grid.push(row);
    }
    let what = if kinds.contains(&"mean") { "sampled (or, for a model that samples none, mean)" } else { "sampled" };
    let caption = format!(
        "# Figure 3\n\nTest objects {} seen from above (x to the right, z down the page). Dark grey: \
         initial state; light grey: simulated final state; red: {what} final state of the model from \
         the same initial conditions, at the end of a rollout at least as long as the simulation. \
         Columns: {}. Examples: of each family, the {examples} test simulation(s) of lowest sim_id \
         among those every model's evaluation kept (its first test trajectories), whatever the \
         models' errors on them.\n",
        described.join(", "),
        columns.join("; ")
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
