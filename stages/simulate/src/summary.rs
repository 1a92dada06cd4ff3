//! Dataset statistics (`summary.json`), computed from the written tables so that simulated and
//! combined datasets are summarised alike.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use stage_api::schema::{Simulations, Trajectories};

use crate::error::SimError;
use crate::scene::GRAVITY;

/// A frame is at rest for the rest tail when |v| is below this (m/s) ...
pub const TAIL_SPEED: f64 = 0.05;
/// ... and |ω| below this (rad/s): the rule the original data's rest tail was measured by.
pub const TAIL_OMEGA: f64 = 0.1;
/// Upper ends of the ε bins of the friction law (the last bin is open).
pub const EPS_BINS: [f64; 4] = [0.5, 1.0, 2.0, f64::INFINITY];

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

/// Quantiles (linear interpolation between order statistics) and mean of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quantiles {
    pub q5: f64,
    pub q25: f64,
    pub median: f64,
    pub q75: f64,
    pub q95: f64,
    pub max: f64,
    pub mean: f64,
}

impl Quantiles {
    /// NaN everywhere for an empty sample.
    pub fn of(values: &[f64]) -> Quantiles {
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let q = |p: f64| quantile_sorted(&v, p);
        let mean = if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 };
        Quantiles { q5: q(0.05), q25: q(0.25), median: q(0.5), q75: q(0.75), q95: q(0.95), max: q(1.0), mean }
    }
}

/// The p-quantile of a sorted sample at position p·(n − 1), interpolated linearly.
fn quantile_sorted(v: &[f64], p: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let pos = p * (v.len() - 1) as f64;
    let (lo, frac) = (pos.floor() as usize, pos - pos.floor());
    if lo + 1 >= v.len() {
        v[v.len() - 1]
    } else {
        v[lo] + frac * (v[lo + 1] - v[lo])
    }
}

/// The distributions the original cube data is compared by, one value per simulation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Distributions {
    /// Distance of the last frame from the start in the plane (m).
    pub displacement_m: Quantiles,
    /// |unwrapped yaw| of the last frame (degrees).
    pub abs_rotation_deg: Quantiles,
    /// |yaw rate| right after the impulse (rad/s).
    pub abs_omega0_radps: Quantiles,
    /// Recorded frames per simulation.
    pub frames: Quantiles,
    /// Time (s) from the first frame of the trailing run of frames at rest (|v| < 0.05 m/s and
    /// |ω| < 0.1 rad/s) to the last frame: how long the stopping rule lets a stopped object lie.
    pub rest_tail_s: Quantiles,
}

/// Friction per unit μ over the frame intervals whose ε = v / (|ω| R) falls in one bin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FrictionBin {
    /// The bin is (eps_lo, eps_hi]; eps_hi is null for the open last bin.
    pub eps_lo: f64,
    pub eps_hi: Option<f64>,
    pub intervals: u64,
    /// Mean |Δv| / (Δt μ g): friction force / (μ m g).
    pub force_per_mu: f64,
    /// Mean spin decrease × I / (Δt μ m g R): friction torque / (μ m g R).
    pub torque_per_mu: f64,
}

/// How friction couples slide and spin, measured from the recorded frames.
///
/// Over each interval between consecutive frames in which the object both slides (|v| ≥ 0.05 m/s)
/// and spins (|ω| ≥ 0.1 rad/s) at both ends, with no kick and no sign change of ω, the mean
/// force and torque are the velocity and spin changes over the time between the frames; ε is the
/// ratio of the mean speed to the mean rim speed |ω| R at the two ends. R = √(3 I_yy / m) is the
/// half-diagonal of a uniform cuboid with the body's mass and yaw inertia, so for the cuboids it
/// is their footprint's half-diagonal and torque_per_mu is 1 for friction concentrated at the
/// corners of a box spinning in place.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrictionLaw {
    /// The friction coefficient the values are divided by; null when the dataset's is not one
    /// known value (a combined dataset), and the values are then per unit g.
    pub mu: Option<f64>,
    pub bins: Vec<FrictionBin>,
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
    /// Quantiles of the quantities the original cube data is compared by.
    pub distributions: Distributions,
    /// Friction force and torque per unit μ binned by ε.
    pub friction_law: FrictionLaw,
    /// Objects of the shapes input left out because they cannot stand upright
    /// (`on_unstable: skip`): object id → why. Absent when none was.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub skipped_unstable: BTreeMap<String, String>,
}

impl Summary {
    /// `mu`: the dataset's friction coefficient, when it has one.
    pub fn from_tables(traj: &Trajectories, sims: &Simulations, mu: Option<f64>) -> Result<Summary, SimError> {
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
        let abs_rot: Vec<f64> = rot.iter().map(|r| r.abs()).collect();
        let abs_omega0: Vec<f64> = omega0.iter().map(|w| w.abs()).collect();
        let distributions = Distributions {
            displacement_m: Quantiles::of(&disp),
            abs_rotation_deg: Quantiles::of(&abs_rot),
            abs_omega0_radps: Quantiles::of(&abs_omega0),
            frames: Quantiles::of(&frames),
            rest_tail_s: Quantiles::of(&rest_tails(traj)),
        };
        let friction_law = friction_law(traj, sims, mu)?;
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
            abs_total_rotation_deg: Stats::of(&abs_rot),
            attempts,
            fell_over: Discards { count: fell, fraction: frac(fell) },
            never_at_rest: Discards { count: stuck, fraction: frac(stuck) },
            discards_by_object,
            distributions,
            friction_law,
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
            format!("{} simulations of {} objects ({}); {} perturbed", self.simulations, self.objects, splits.join(", "), self.perturbed),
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
        .chain(self.distribution_lines())
        .chain(self.friction_lines())
        .chain(
            (!self.skipped_unstable.is_empty())
                .then(|| format!("  skipped as unable to stand upright: {} objects", self.skipped_unstable.len())),
        )
        .chain(self.skipped_unstable.iter().map(|(id, why)| format!("    {id}: {why}")))
        .collect()
    }

    fn distribution_lines(&self) -> Vec<String> {
        let d = &self.distributions;
        let q = |name: &str, q: &Quantiles| {
            format!(
                "  {name:<24} q5 {:>8.3} q25 {:>8.3} median {:>8.3} q75 {:>8.3} q95 {:>8.3} max {:>8.3} mean {:>8.3}",
                q.q5, q.q25, q.median, q.q75, q.q95, q.max, q.mean
            )
        };
        vec![
            "  quantiles:".to_string(),
            q("displacement (m)", &d.displacement_m),
            q("|rotation| (deg)", &d.abs_rotation_deg),
            q("|omega0| (rad/s)", &d.abs_omega0_radps),
            q("frames per simulation", &d.frames),
            q("rest tail (s)", &d.rest_tail_s),
        ]
    }

    fn friction_lines(&self) -> Vec<String> {
        let f = &self.friction_law;
        let per = match f.mu {
            Some(mu) => format!("per unit mu (mu = {mu})"),
            None => "per unit g (mixed mu)".to_string(),
        };
        std::iter::once(format!("  friction by eps = v/(|omega| R), {per}:"))
            .chain(f.bins.iter().map(|b| {
                let hi = b.eps_hi.map_or("inf".to_string(), |h| h.to_string());
                format!(
                    "    eps in ({}, {hi}]: force {:.3}  torque {:.3}  ({} intervals)",
                    b.eps_lo, b.force_per_mu, b.torque_per_mu, b.intervals
                )
            }))
            .collect()
    }
}

/// Row ranges of each simulation in the trajectory table (rows are grouped by sim_id).
fn sim_ranges(traj: &Trajectories) -> Vec<std::ops::Range<usize>> {
    let ids = &traj.sim_id;
    let mut out = Vec::new();
    let mut start = 0;
    for r in 0..ids.len() {
        if r + 1 == ids.len() || ids[r + 1] != ids[r] {
            out.push(start..r + 1);
            start = r + 1;
        }
    }
    out
}

fn at_rest(traj: &Trajectories, r: usize) -> bool {
    traj.vx[r].hypot(traj.vz[r]) < TAIL_SPEED && traj.omega[r].abs() < TAIL_OMEGA
}

/// Each simulation's rest tail (s): from the first frame of its trailing run of frames at rest to
/// its last frame; 0 when only the last frame is at rest or none is.
pub fn rest_tails(traj: &Trajectories) -> Vec<f64> {
    sim_ranges(traj)
        .into_iter()
        .map(|rows| {
            let last = rows.end - 1;
            let mut first = last + 1;
            while first > rows.start && at_rest(traj, first - 1) {
                first -= 1;
            }
            if first > last {
                0.0
            } else {
                traj.t[last] - traj.t[first]
            }
        })
        .collect()
}

/// The ε-binned friction law (see `FrictionLaw`).
pub fn friction_law(traj: &Trajectories, sims: &Simulations, mu: Option<f64>) -> Result<FrictionLaw, SimError> {
    let index: BTreeMap<i64, usize> = sims.sim_id.iter().enumerate().map(|(i, &id)| (id, i)).collect();
    let scale = mu.unwrap_or(1.0) * GRAVITY;
    // Per bin: intervals, Σ force, Σ torque.
    let mut acc = [(0u64, 0.0, 0.0); EPS_BINS.len()];
    for rows in sim_ranges(traj) {
        let id = traj.sim_id[rows.start];
        let &s =
            index.get(&id).ok_or_else(|| SimError::Datasets(format!("simulation {id} is in the trajectories but not the simulations")))?;
        let (m, iyy) = (sims.mass[s], sims.inertia_yy[s]);
        let radius = (3.0 * iyy / m).sqrt();
        for r in rows.start..rows.end - 1 {
            let (a, b) = (r, r + 1);
            let dt = traj.t[b] - traj.t[a];
            let (va, vb) = (traj.vx[a].hypot(traj.vz[a]), traj.vx[b].hypot(traj.vz[b]));
            let (wa, wb) = (traj.omega[a], traj.omega[b]);
            let moving = |v: f64, w: f64| v >= TAIL_SPEED && w.abs() >= TAIL_OMEGA;
            if !(dt > 0.0) || traj.frame[a] == sims.perturbed_frame[s] || !moving(va, wa) || !moving(vb, wb) || wa * wb <= 0.0 {
                continue;
            }
            let eps = 0.5 * (va + vb) / (0.5 * (wa.abs() + wb.abs()) * radius);
            let bin = EPS_BINS.iter().position(|&hi| eps <= hi).unwrap_or(EPS_BINS.len() - 1);
            let dv = (traj.vx[b] - traj.vx[a]).hypot(traj.vz[b] - traj.vz[a]);
            let force = dv / (dt * scale);
            let torque = (wa.abs() - wb.abs()) * iyy / (dt * scale * m * radius);
            let e = &mut acc[bin];
            *e = (e.0 + 1, e.1 + force, e.2 + torque);
        }
    }
    let bins = acc
        .iter()
        .enumerate()
        .map(|(k, &(count, f, t))| FrictionBin {
            eps_lo: if k == 0 { 0.0 } else { EPS_BINS[k - 1] },
            eps_hi: EPS_BINS[k].is_finite().then_some(EPS_BINS[k]),
            intervals: count,
            force_per_mu: if count == 0 { f64::NAN } else { f / count as f64 },
            torque_per_mu: if count == 0 { f64::NAN } else { t / count as f64 },
        })
        .collect();
    Ok(FrictionLaw { mu, bins })
}

#[cfg(test)]
mod tests {
    use super::*;
    use stage_api::schema::{FrameRow, SimulationRow};

    /// A cuboid of footprint 0.6 m × 0.8 m and mass 2 kg: I_yy = m (a² + b²) / 12, half-diagonal 0.5 m.
    const M: f64 = 2.0;
    const IYY: f64 = M * (0.36 + 0.64) / 12.0;
    const R: f64 = 0.5;

    fn sim(id: i64, perturbed_frame: i64) -> SimulationRow {
        SimulationRow { sim_id: id, mass: M, inertia_yy: IYY, perturbed_frame, ..SimulationRow::default() }
    }

    /// Frames of a body braked at constant force f μ m g and torque τ μ m g R, moving along (3, 4)/5,
    /// sampled every 1/6 s, then one frame at rest `tail_gap` s later.
    #[allow(clippy::too_many_arguments)] // the oracle is read off its braking parameters, one by one
    fn braked(id: i64, mu: f64, v0: f64, w0: f64, f: f64, tau: f64, frames: usize, tail_gap: f64) -> Vec<FrameRow> {
        let (a, alpha) = (f * mu * GRAVITY, tau * mu * M * GRAVITY * R / IYY);
        let mut out: Vec<FrameRow> = (0..frames)
            .map(|k| {
                let t = k as f64 / 6.0;
                let (v, w) = (v0 - a * t, w0 - alpha * t);
                FrameRow::planar(id, "box", "train", k as i64, t, [0.6 * v, 0.8 * v, w, 0.0, 0.0, 0.0])
            })
            .collect();
        let t = (frames - 1) as f64 / 6.0 + tail_gap;
        out.push(FrameRow::planar(id, "box", "train", frames as i64, t, [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]));
        out
    }

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        let v: Vec<f64> = (0..=100).rev().map(|k| k as f64).collect();
        let q = Quantiles::of(&v);
        assert_eq!((q.q5, q.q25, q.median, q.q75, q.q95, q.max, q.mean), (5.0, 25.0, 50.0, 75.0, 95.0, 100.0, 50.0));
        let q = Quantiles::of(&[4.0, 1.0, 3.0, 2.0]);
        assert!((q.q25 - 1.75).abs() < 1e-12 && (q.median - 2.5).abs() < 1e-12 && (q.q95 - 3.85).abs() < 1e-12);
        assert!(Quantiles::of(&[]).median.is_nan());
    }

    #[test]
    fn rest_tail_starts_at_the_trailing_run_of_frames_at_rest() {
        let row = |id, k: i64, t, v: f64, w| FrameRow::planar(id, "b", "train", k, t, [v, 0.0, w, 0.0, 0.0, 0.0]);
        let traj: Trajectories = [
            // At rest at t = 1/6 (ignored: it moves again), from t = 3/6 on (a creeping spin of
            // 0.09 rad/s counts as rest, 0.2 does not), last frame 0.1 s after the previous.
            row(1, 0, 0.0, 1.0, 0.5),
            row(1, 1, 1.0 / 6.0, 0.01, 0.0),
            row(1, 2, 2.0 / 6.0, 0.03, 0.2),
            row(1, 3, 3.0 / 6.0, 0.049, 0.09),
            row(1, 4, 4.0 / 6.0, 0.0, 0.0),
            row(1, 5, 4.0 / 6.0 + 0.1, 0.0, 0.0),
            // Only the last frame at rest.
            row(2, 0, 0.0, 1.0, 0.0),
            row(2, 1, 0.2, 0.0, 0.0),
            // Never at rest.
            row(3, 0, 0.0, 1.0, 0.0),
        ]
        .into_iter()
        .collect();
        let tails = rest_tails(&traj);
        assert_eq!(tails.len(), 3);
        assert!((tails[0] - (4.0 / 6.0 + 0.1 - 0.5)).abs() < 1e-12, "{tails:?}");
        assert_eq!(&tails[1..], &[0.0, 0.0]);
    }

    #[test]
    fn friction_law_recovers_constant_force_and_torque_per_bin() {
        let mu = 0.1;
        // ε = v / (|ω| R) of 1.59 and 1.85 over the two intervals: both in (1, 2].
        let mut rows = braked(1, mu, 1.5, 2.0, 0.8, 0.4, 3, 0.05);
        // Spinning the other way, ε ≈ 4; its second interval follows a kick and is left out.
        rows.extend(braked(2, mu, 1.0, -0.5, 0.95, -0.1, 3, 0.05));
        let last = rows.len() - 2;
        rows[last].vx += 0.3;
        // Spin-dominated, ε ≈ 0.37; the interval that ends at rest is left out.
        rows.extend(braked(3, mu, 0.5, 3.0, 0.3, 0.9, 2, 0.05));
        let traj: Trajectories = rows.into_iter().collect();
        let sims: Simulations = [sim(1, -1), sim(2, 1), sim(3, -1)].into_iter().collect();
        let law = friction_law(&traj, &sims, Some(mu)).unwrap();
        let b = &law.bins;
        assert_eq!(b.iter().map(|b| b.intervals).collect::<Vec<_>>(), vec![1, 0, 2, 1]);
        assert_eq!((b[2].eps_lo, b[2].eps_hi, b[3].eps_hi), (1.0, Some(2.0), None));
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
        assert!(close(b[0].force_per_mu, 0.3) && close(b[0].torque_per_mu, 0.9), "{:?}", b[0]);
        assert!(b[1].force_per_mu.is_nan());
        assert!(close(b[2].force_per_mu, 0.8) && close(b[2].torque_per_mu, 0.4), "{:?}", b[2]);
        assert!(close(b[3].force_per_mu, 0.95) && close(b[3].torque_per_mu, 0.1), "{:?}", b[3]);
        // Without a known μ the same values come per unit g.
        let per_g = friction_law(&traj, &sims, None).unwrap();
        assert!(close(per_g.bins[2].force_per_mu, 0.08) && per_g.mu.is_none());
    }

    #[test]
    fn median_of_even_and_odd_samples() {
        assert_eq!(Stats::of(&[3.0, 1.0, 2.0]), Stats { min: 1.0, median: 2.0, max: 3.0 });
        assert_eq!(Stats::of(&[4.0, 1.0, 2.0, 3.0]).median, 2.5);
        assert!(Stats::of(&[]).median.is_nan());
    }
}
