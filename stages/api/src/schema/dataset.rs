//! The two tables a `simulate` (or `combine`) stage adds to its shapes: one row per simulation and
//! one per recorded frame, with the reader that joins them into recorded simulations.

use std::collections::BTreeMap;
use std::path::Path;

use crate::columns;
use crate::state::State;
use crate::table::TableError;

columns! {
    /// `simulations.parquet`: one row per simulation, in `sim_id` order.
    pub struct Simulations / SimulationRow in "simulations.parquet" {
        sim_id: i64,
        object_id: String,
        split: String,
        /// Per-axis scale applied to the canonical object.
        scale_x: f64, scale_y: f64, scale_z: f64,
        /// kg.
        mass: f64,
        /// kg·m².
        inertia_yy: f64,
        /// N·s.
        impulse_x: f64, impulse_z: f64,
        /// Where the impulse was applied (m, world).
        contact_x: f64, contact_y: f64, contact_z: f64,
        /// Speed (m/s) and yaw rate (rad/s) right after the impulse.
        v0: f64, omega0: f64,
        frames: i64,
        /// s.
        duration: f64,
        /// The frame after which the simulation was perturbed, −1 if it was not.
        perturbed_frame: i64,
        perturb_dvx: f64, perturb_dvz: f64, perturb_domega: f64,
        /// Draws rejected because the object fell over or never came to rest.
        redraws_fell: i64, redraws_stuck: i64,
    }
}

columns! {
    /// `trajectories.parquet`: one row per recorded frame, grouped by `sim_id`, frames in order.
    pub struct Trajectories / FrameRow in "trajectories.parquet" {
        sim_id: i64,
        object_id: String,
        split: String,
        /// 0 = right after the impulse.
        frame: i64,
        /// Physics step.
        step: i64,
        /// s.
        t: f64,
        /// Centre of mass (m) and unwrapped yaw (rad).
        x: f64, z: f64, yaw: f64,
        /// m/s, m/s, rad/s.
        vx: f64, vz: f64, omega: f64,
        /// The full pose, for rendering: height (m) and orientation quaternion.
        y: f64, qx: f64, qy: f64, qz: f64, qw: f64,
    }
}

impl SimulationRow {
    pub fn scale(&self) -> [f64; 3] {
        [self.scale_x, self.scale_y, self.scale_z]
    }
}

impl FrameRow {
    /// A frame of planar motion upright (height 0, identity orientation), its physics step its
    /// frame number: for datasets built by hand.
    pub fn planar(sim_id: i64, object_id: &str, split: &str, frame: i64, t: f64, s: State) -> FrameRow {
        let [vx, vz, omega, x, z, yaw] = s;
        FrameRow {
            sim_id,
            object_id: object_id.into(),
            split: split.into(),
            frame,
            step: frame,
            t,
            x,
            z,
            yaw,
            vx,
            vz,
            omega,
            qw: 1.0,
            ..FrameRow::default()
        }
    }
}

impl Trajectories {
    pub fn state(&self, r: usize) -> State {
        [self.vx[r], self.vz[r], self.omega[r], self.x[r], self.z[r], self.yaw[r]]
    }
}

/// One simulation with its recorded frames.
#[derive(Debug, Clone, PartialEq)]
pub struct Recorded {
    pub simulation: SimulationRow,
    /// Frames 0, 1, 2, … of the recording.
    pub states: Vec<State>,
    /// Their times (s).
    pub times: Vec<f64>,
}

/// The simulations of `dir` whose split `keep` accepts, in `sim_id` order, each with its frames.
/// Every such simulation must have frames 0, 1, 2, … without gaps, recorded under its own
/// object and split, and every recorded frame must belong to a simulation of the table.
pub fn read_recorded(dir: &Path, keep: impl Fn(&str) -> bool) -> Result<Vec<Recorded>, TableError> {
    let sims = Simulations::read(dir)?;
    let t = Trajectories::read(dir)?;
    let invalid = |file: &str, reason: String| TableError::Invalid { path: dir.join(file), reason };
    let mut rows: BTreeMap<i64, Vec<usize>> = BTreeMap::new();
    for r in 0..t.rows() {
        if keep(&t.split[r]) {
            rows.entry(t.sim_id[r]).or_default().push(r);
        }
    }
    let mut out = Vec::with_capacity(rows.len());
    for i in 0..sims.rows() {
        if !keep(&sims.split[i]) {
            continue;
        }
        let s = sims.row(i);
        let mut rs = rows.remove(&s.sim_id).ok_or_else(|| invalid(Trajectories::FILE, format!("simulation {} has no frames", s.sim_id)))?;
        rs.sort_by_key(|&r| t.frame[r]);
        if rs.iter().enumerate().any(|(k, &r)| t.frame[r] != k as i64) {
            let reason = format!("simulation {} does not have frames 0, 1, 2, ... without gaps", s.sim_id);
            return Err(invalid(Trajectories::FILE, reason));
        }
        if let Some(&r) = rs.iter().find(|&&r| t.object_id[r] != s.object_id || t.split[r] != s.split) {
            let reason = format!(
                "simulation {} is of `{}` ({}) here but of `{}` ({}) in {}",
                s.sim_id,
                t.object_id[r],
                t.split[r],
                s.object_id,
                s.split,
                Simulations::FILE
            );
            return Err(invalid(Trajectories::FILE, reason));
        }
        out.push(Recorded { states: rs.iter().map(|&r| t.state(r)).collect(), times: rs.iter().map(|&r| t.t[r]).collect(), simulation: s });
    }
    if let Some(sim) = rows.keys().next() {
        return Err(invalid(Trajectories::FILE, format!("simulation {sim} is not in {}", Simulations::FILE)));
    }
    out.sort_by_key(|r| r.simulation.sim_id);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::Table;

    fn sim(sim_id: i64, split: &str) -> SimulationRow {
        SimulationRow {
            sim_id,
            object_id: "cyl/000".into(),
            split: split.into(),
            scale_x: 1.0,
            scale_y: 2.0,
            scale_z: 3.0,
            ..SimulationRow::default()
        }
    }

    /// Simulations 3 (train, 2 frames) and 1 (test, 3 frames), their frames written out of order.
    fn dataset(dir: &Path) {
        [sim(3, "train"), sim(1, "test")].into_iter().collect::<Simulations>().write(dir).unwrap();
        let frame = |s: i64, split: &str, f: i64| FrameRow::planar(s, "cyl/000", split, f, f as f64 / 6.0, [f as f64; 6]);
        [frame(1, "test", 2), frame(3, "train", 1), frame(1, "test", 0), frame(3, "train", 0), frame(1, "test", 1)]
            .into_iter()
            .collect::<Trajectories>()
            .write(dir)
            .unwrap();
    }

    #[test]
    fn a_table_round_trips_through_its_file_and_a_missing_column_names_file_and_column() {
        let dir = std::env::temp_dir().join(format!("schema-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let sims: Simulations = [sim(0, "train"), sim(1, "val")].into_iter().collect();
        sims.write(&dir).unwrap();
        assert_eq!(Simulations::read(&dir).unwrap(), sims);
        assert_eq!(Simulations::read(&dir).unwrap().row(1).scale(), [1.0, 2.0, 3.0]);
        // The same columns but `frames` written as a float, then without `frames`.
        let mut t = sims.to_table();
        for c in &mut t.columns {
            if c.name == "frames" {
                c.data = crate::ColumnData::F64(vec![1.0, 2.0]);
            }
        }
        t.write_parquet(&dir.join(Simulations::FILE)).unwrap();
        let e = Simulations::from_table(&Table::read_parquet(&dir.join(Simulations::FILE)).unwrap()).unwrap_err().to_string();
        assert!(e.contains("simulations.parquet") && e.contains("`frames`") && e.contains("i64"), "{e}");
        t.columns.retain(|c| c.name != "frames");
        t.write_parquet(&dir.join(Simulations::FILE)).unwrap();
        let e = Simulations::read(&dir).unwrap_err().to_string();
        assert!(e.contains("simulations.parquet") && e.contains("`frames` is missing"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn recorded_simulations_come_sorted_with_their_frames_in_order() {
        let dir = std::env::temp_dir().join(format!("schema-recorded-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dataset(&dir);
        let all = read_recorded(&dir, |_| true).unwrap();
        assert_eq!(all.iter().map(|r| r.simulation.sim_id).collect::<Vec<_>>(), [1, 3]);
        assert_eq!(all[0].states.iter().map(|s| s[0]).collect::<Vec<_>>(), [0.0, 1.0, 2.0]);
        assert_eq!(all[1].times, [0.0, 1.0 / 6.0]);
        let train = read_recorded(&dir, |s| s == "train").unwrap();
        assert_eq!(train.len(), 1);
        assert_eq!(train[0].simulation.split, "train");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn gaps_strangers_and_simulations_without_frames_are_errors_naming_the_file() {
        let dir = std::env::temp_dir().join(format!("schema-broken-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dataset(&dir);
        let t = Trajectories::read(&dir).unwrap();
        let err = |t: Trajectories| {
            t.write(&dir).unwrap();
            read_recorded(&dir, |_| true).unwrap_err().to_string()
        };
        // Frame 1 of simulation 1 dropped.
        let e = err(t.select(&[0, 1, 2, 3]));
        assert!(e.contains("trajectories.parquet") && e.contains("simulation 1") && e.contains("gaps"), "{e}");
        // A frame of a simulation the simulations table does not have.
        let mut stranger = t.clone();
        stranger.push(FrameRow::planar(9, "cyl/000", "test", 0, 0.0, [0.0; 6]));
        assert!(err(stranger).contains("simulation 9 is not in simulations.parquet"));
        // Simulation 3's frames removed.
        let e = err(t.select(&[0, 2, 4]));
        assert!(e.contains("simulation 3 has no frames"), "{e}");
        // Simulation 1 recorded under another object.
        let mut other = t.clone();
        other.object_id[0] = "mug/001".into();
        assert!(err(other).contains("is of `mug/001`"));
        std::fs::remove_dir_all(&dir).ok();
    }
}
