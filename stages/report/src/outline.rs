//! An object's outline seen from above: the convex hull of its mesh vertices projected on the
//! ground plane, scaled, turned by its yaw and moved to its position.

use std::collections::BTreeMap;
use std::path::PathBuf;

use stage_api::geometry::convex_hull;
use stage_api::schema::MeshVertices;

use crate::draw::Outline;
use crate::error::ReportError;
use crate::rollouts::Pose;

/// Canonical (x, z) outline of an object, counter-clockwise in (x, z).
pub type Hull = Vec<[f64; 2]>;

/// Hulls of the named objects, looked up in the meshes of every dataset folder given.
pub fn load(data_dirs: &[PathBuf], objects: &[String]) -> Result<BTreeMap<String, Hull>, ReportError> {
    let mut points: BTreeMap<String, Vec<[f64; 2]>> = BTreeMap::new();
    for dir in data_dirs {
        let t = MeshVertices::read(dir)?;
        for i in 0..t.rows() {
            if objects.contains(&t.object_id[i]) {
                points.entry(t.object_id[i].clone()).or_default().push([t.x[i], t.z[i]]);
            }
        }
    }
    if let Some(missing) = objects.iter().find(|o| !points.contains_key(*o)) {
        let dirs: Vec<String> = data_dirs.iter().map(|d| d.display().to_string()).collect();
        return Err(ReportError::Input(format!(
            "no mesh for object `{missing}` in the `data` inputs [{}]: give the dataset the evaluation used",
            dirs.join(", ")
        )));
    }
    Ok(points.into_iter().map(|(k, p)| (k, convex_hull(p, 0.0))).collect())
}

/// The hull at a pose, in plot coordinates (x, −z): the view from above with x to the right.
/// Yaw turns about +y: (x, z) → (x cos θ + z sin θ, −x sin θ + z cos θ).
pub fn place(hull: &Hull, scale: [f64; 3], pose: Pose) -> Outline {
    let (s, c) = pose.yaw.sin_cos();
    hull.iter()
        .map(|&[x, z]| {
            let (x, z) = (x * scale[0], z * scale[2]);
            let (wx, wz) = (pose.x + c * x + s * z, pose.z - s * x + c * z);
            (wx, -wz)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn placing_scales_turns_and_moves() {
        let hull = vec![[1.0, 0.0]];
        // Scale x by 2, a quarter turn about +y takes +x to −z, then move by (3, 4).
        let o = place(&hull, [2.0, 1.0, 1.0], Pose { x: 3.0, z: 4.0, yaw: std::f64::consts::FRAC_PI_2 });
        assert!((o[0].0 - 3.0).abs() < 1e-12 && (o[0].1 - -(4.0 - 2.0)).abs() < 1e-12, "{o:?}");
    }
}
