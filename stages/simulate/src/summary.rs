//! Dataset statistics (`summary.json`), computed from the written tables so that simulated and
//! combined datasets are summarised alike.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use stage_api::schema::{Simulations, Trajectories};

use crate::error::SimError;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    pub min: f64,
    pub median: f64,
    pub max: f64,
}

impl Stats {
    /// NaN everywhere for an empty sample.
    pub fn of(values: &[f64]) -> Stats {
        if values.is_empty() {
            return Stats { min: f64::NAN, median: f64::NAN, max: f64::NAN };
        }
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) };
        Stats { min: v[0], median, max: v[n - 1] }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Discards {
    pub count: u64,
    /// Of all attempts (kept simulations plus discards).
    pub fraction: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub simulations: u64,
    pub objects: u64,
    /// Simulations per split.
    pub splits: BTreeMap<String, u64>,
    /// Simulations with a kick (`perturbed_frame` ≥ 0).
    pub perturbed: u64,
    /// Recorded frames per simulation.
    pub frames: Stats,
    /// Time of the last frame (s).
    pub duration_s: Stats,
    /// Speed right after the impulse (m/s).
    pub initial_speed_mps: Stats,
    /// Yaw rate right after the impulse (rad/s), signed and absolute.
    pub initial_spin_radps: Stats,
    pub abs_initial_spin_radps: Stats,
    /// Angle between the impulse and the line from its point to the centre of mass (degrees).
    pub impulse_angle_deg: Stats,
    /// Distance of the last frame from the start in the plane (m).
    pub final_displacement_m: Stats,
    /// Unwrapped yaw of the last frame (degrees), signed and absolute.
    pub total_rotation_deg: Stats,
    pub abs_total_rotation_deg: Stats,
    pub attempts: u64,
    pub fell_over: Discards,
    pub never_at_rest: Discards,
    /// Objects with discarded attempts: object id → [fell over, never at rest].
    pub discards_by_object: BTreeMap<String, [u64; 2]>,
    /// Objects of the shapes input left out because they cannot stand upright
    /// (`on_unstable: skip`): object id → why. Absent when none was.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub skipped_unstable: BTreeMap<String, String>,
}

impl Summary {
    pub fn from_tables(traj: &Trajectories, sims: &Simulations) -> Result<Summary, SimError> {
        let n = sims.rows();
        let mut splits = BTreeMap::new();
        for s in &sims.split {
            *splits.entry(s.clone()).or_insert(0u64) += 1;
        }
        let objects: std::collections::BTreeSet<&String> = sims.object_id.iter().collect();
        let frames: Vec<f64> = sims.frames.iter().map(|&f| f as f64).collect();
        let omega0 = &sims.omega0;
        let (fells, stucks) = (&sims.redraws_fell, &sims.redraws_stuck);
        let fell: u64 = fells.iter().map(|&v| v as u64).sum();
        let stuck: u64 = stucks.iter().map(|&v| v as u64).sum();
        let mut discards_by_object: BTreeMap<String, [u64; 2]> = BTreeMap::new();
        for (i, id) in sims.object_id.iter().enumerate() {
            if fells[i] > 0 || stucks[i] > 0 {
                let e = discards_by_object.entry(id.clone()).or_default();
                e[0] += fells[i] as u64;
                e[1] += stucks[i] as u64;
            }
        }
        let attempts = n as u64 + fell + stuck;
        let frac = |c: u64| if attempts == 0 { 0.0 } else { c as f64 / attempts as f64 };

        // The centre of mass starts above the origin.
        let (jx, jz, cx, cz) = (&sims.impulse_x, &sims.impulse_z, &sims.contact_x, &sims.contact_z);
        let angles: Vec<f64> = (0..n)
            .map(|i| {
                let (dot, cross) = (-cx[i] * jx[i] - cz[i] * jz[i], -cx[i] * jz[i] + cz[i] * jx[i]);
                cross.abs().atan2(dot).to_degrees()
            })
            .collect();

        // The last row of each simulation (rows are grouped by sim_id, frames in order).
        let (ids, x, z, yaw) = (&traj.sim_id, &traj.x, &traj.z, &traj.yaw);
        let (mut disp, mut rot) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for r in 0..ids.len() {
            if r + 1 == ids.len() || ids[r + 1] != ids[r] {
                disp.push(x[r].hypot(z[r]));
                rot.push(yaw[r].to_degrees());
            }
        }
        Ok(Summary {
            simulations: n as u64,
            objects: objects.len() as u64,
            splits,
            perturbed: sims.perturbed_frame.iter().filter(|&&f| f >= 0).count() as u64,
            frames: Stats::of(&frames),
            duration_s: Stats::of(&sims.duration),
            initial_speed_mps: Stats::of(&sims.v0),
            initial_spin_radps: Stats::of(omega0),
            abs_initial_spin_radps: Stats::of(&omega0.iter().map(|w| w.abs()).collect::<Vec<_>>()),
            impulse_angle_deg: Stats::of(&angles),
            final_displacement_m: Stats::of(&disp),
            total_rotation_deg: Stats::of(&rot),
            abs_total_rotation_deg: Stats::of(&rot.iter().map(|r| r.abs()).collect::<Vec<_>>()),
            attempts,
            fell_over: Discards { count: fell, fraction: frac(fell) },
            never_at_rest: Discards { count: stuck, fraction: frac(stuck) },
            discards_by_object,
            skipped_unstable: BTreeMap::new(),
        })
    }

    /// Human-readable lines for the stage log.
    pub fn lines(&self) -> Vec<String> {
        let s = |name: &str, st: &Stats, unit: &str| {
            format!("  {name:<26} min {:>9.3}  median {:>9.3}  max {:>9.3} {unit}", st.min, st.median, st.max)
        };
        let splits: Vec<String> = self.splits.iter().map(|(k, v)| format!("{k} {v}")).collect();
        vec![
            format!(
                "{} simulations of {} objects ({}); {} perturbed",
                self.simulations,
                self.objects,
                splits.join(", "),
                self.perturbed
            ),
            s("frames per simulation", &self.frames, ""),
            s("duration", &self.duration_s, "s"),
            s("initial speed", &self.initial_speed_mps, "m/s"),
            s("|initial spin|", &self.abs_initial_spin_radps, "rad/s"),
            s("impulse off centre line", &self.impulse_angle_deg, "deg"),
            s("final displacement", &self.final_displacement_m, "m"),
            s("total rotation", &self.total_rotation_deg, "deg"),
            s("|total rotation|", &self.abs_total_rotation_deg, "deg"),
            format!(
                "  discarded: fell over {} ({:.2} %), never at rest {} ({:.2} %) of {} attempts",
                self.fell_over.count,
                100.0 * self.fell_over.fraction,
                self.never_at_rest.count,
                100.0 * self.never_at_rest.fraction,
                self.attempts
            ),
        ]
        .into_iter()
        .chain(self.discards_by_object.iter().map(|(id, [f, s])| format!("    {id}: fell over {f}, never at rest {s}")))
        .chain((!self.skipped_unstable.is_empty()).then(|| {
            format!("  skipped as unable to stand upright: {} objects", self.skipped_unstable.len())
        }))
        .chain(self.skipped_unstable.iter().map(|(id, why)| format!("    {id}: {why}")))
        .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_even_and_odd_samples() {
        assert_eq!(Stats::of(&[3.0, 1.0, 2.0]), Stats { min: 1.0, median: 2.0, max: 3.0 });
        assert_eq!(Stats::of(&[4.0, 1.0, 2.0, 3.0]).median, 2.5);
        assert!(Stats::of(&[]).median.is_nan());
    }
}
