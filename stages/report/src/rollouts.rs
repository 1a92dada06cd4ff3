//! The stored rollouts of an evaluation (`rollouts.parquet`): truth, mean and samples of the
//! trajectories kept for figures.

use std::collections::BTreeMap;
use std::path::Path;

use stage_api::schema::evaluation::Rollouts;
use stage_api::Table;

use crate::aggregate::evaluation_file;
use crate::error::ReportError;

pub use stage_api::schema::evaluation::ROLLOUTS;

/// Ground-plane pose: m, m, rad.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    pub x: f64,
    pub z: f64,
    pub yaw: f64,
}

/// Everything stored for one trajectory, frames in order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Shown {
    pub sim_id: i64,
    pub object_id: String,
    pub scale: [f64; 3],
    pub truth: Vec<Pose>,
    pub mean: Vec<Pose>,
    /// By sample index.
    pub samples: Vec<Vec<Pose>>,
}

impl Shown {
    /// The sampled trajectory to draw (the first sample), or the mean if none was sampled, and
    /// which it is.
    pub fn drawn(&self) -> (&[Pose], &'static str) {
        match self.samples.first() {
            Some(s) => (s, "sampled"),
            None => (&self.mean, "mean"),
        }
    }

    /// The first frame from which the simulated object no longer moves.
    pub fn rest_frame(&self) -> usize {
        let last = *self.truth.last().expect("a stored trajectory has frames");
        let moving = self.truth.iter().rposition(|p| *p != last);
        moving.map(|i| i + 1).unwrap_or(0)
    }
}

/// The stored trajectories with truth and a rollout, ascending by sim_id.
pub fn read(dir: &Path) -> Result<Vec<Shown>, ReportError> {
    let path = evaluation_file(dir, ROLLOUTS)?;
    let t = Rollouts::from_table(&Table::read_parquet(&path)?)?;
    let (sim, obj, source, sample, frame) = (&t.sim_id, &t.object_id, &t.source, &t.sample, &t.frame);
    let (x, z, yaw) = (&t.x, &t.z, &t.yaw);
    let (sx, sy, sz) = (&t.scale_x, &t.scale_y, &t.scale_z);
    // (sim, source, sample) → frames
    let mut series: BTreeMap<(i64, String, i64), Vec<(i64, Pose)>> = BTreeMap::new();
    let mut meta: BTreeMap<i64, (String, [f64; 3])> = BTreeMap::new();
    for i in 0..t.rows() {
        meta.entry(sim[i]).or_insert_with(|| (obj[i].clone(), [sx[i], sy[i], sz[i]]));
        series.entry((sim[i], source[i].clone(), sample[i])).or_default().push((frame[i], Pose { x: x[i], z: z[i], yaw: yaw[i] }));
    }
    let mut out: BTreeMap<i64, Shown> = BTreeMap::new();
    for ((s, src, _), mut frames) in series {
        frames.sort_by_key(|f| f.0);
        let poses: Vec<Pose> = frames.into_iter().map(|f| f.1).collect();
        let (object_id, scale) = meta[&s].clone();
        let shown = out.entry(s).or_insert_with(|| Shown { sim_id: s, object_id, scale, ..Shown::default() });
        match src.as_str() {
            "truth" => shown.truth = poses,
            "mean" => shown.mean = poses,
            "sample" => shown.samples.push(poses),
            _ => {}
        }
    }
    Ok(out.into_values().filter(|s| !s.truth.is_empty() && !s.mean.is_empty()).collect())
}
