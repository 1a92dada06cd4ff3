//! The one-line summary a `shapes` stage logs for its family.

use stage_api::schema::{ANY, TEST, TRAIN, VAL};

use crate::object::{Method, ShapeObject};

/// e.g. `mugs: 37 objects (27 train, 3 val, 7 test), volume 1.1e-4–3.0e-4 m³, 37 exact / 0 voxel,
/// 1248–1632 triangles`.
pub fn family_summary(label: &str, objects: &[ShapeObject], splits: &[&str], meshes: usize, skipped: usize) -> String {
    let count = |s: &str| splits.iter().filter(|&&x| x == s).count();
    let mut parts = vec![format!("{} train", count(TRAIN)), format!("{} val", count(VAL)), format!("{} test", count(TEST))];
    if count(ANY) > 0 {
        parts.push(format!("{} any", count(ANY)));
    }
    let volumes = objects.iter().map(|o| o.solid.volume);
    let (vmin, vmax) = volumes.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    let exact = objects.iter().filter(|o| o.method == Method::Exact).count();
    let tris = objects.iter().map(|o| o.mesh.triangles.len());
    let (tmin, tmax) = (tris.clone().min().unwrap_or(0), tris.max().unwrap_or(0));
    let mut line = format!(
        "{label}: {} ({}), volume {vmin:.3e}–{vmax:.3e} m³, {exact} exact / {} voxel, {tmin}–{tmax} triangles",
        count_of(objects.len(), "object"),
        parts.join(", "),
        objects.len() - exact,
    );
    if meshes != objects.len() {
        line += &format!(", from {} in their resting poses", count_of(meshes, "mesh file"));
    }
    if skipped > 0 {
        line += &format!(", {} skipped", count_of(skipped, "mesh file"));
    }
    line
}

/// `1 object`, `37 objects`.
pub fn count_of(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}
