//! The robust solid for meshes that are not closed: voxel centres are kept where the generalized
//! winding number (the sum of signed solid angles of all triangles, over 4π) exceeds one half.

use rayon::prelude::*;
use stage_api::mass::Moments;

use crate::error::MeshProblem;
use crate::mass::Solid;
use crate::mesh::TriMesh;
use crate::vec3::{self, Vec3};

/// Voxel grids larger than this are refused rather than left to run for hours.
pub const MAX_VOXELS: u64 = 1 << 24;

/// Winding-number terms (voxels × triangles) allowed for one mesh: minutes of work, not hours.
pub const MAX_TERMS: u64 = 40_000_000_000;

/// How close to ½ a winding number counts as "on the surface".
const ON_SURFACE: f64 = 1e-6;

/// Generalized winding number of `mesh` at `p`: 1 inside a closed outward surface, 0 outside,
/// and a smooth value in between near holes, which is what makes the inside/outside test robust.
pub fn winding_number(mesh: &TriMesh, p: Vec3) -> f64 {
    let mut total = 0.0;
    for &t in &mesh.triangles {
        total += solid_angle(mesh.corners(t).map(|c| vec3::sub(c, p)));
    }
    total / (4.0 * std::f64::consts::PI)
}

/// Signed solid angle of a triangle seen from the origin (Van Oosterom & Strackee, 1983).
#[inline]
fn solid_angle([a, b, c]: [Vec3; 3]) -> f64 {
    let (la, lb, lc) = (vec3::norm(a), vec3::norm(b), vec3::norm(c));
    let num = vec3::dot(a, vec3::cross(b, c));
    let den = la * lb * lc + vec3::dot(a, b) * lc + vec3::dot(b, c) * la + vec3::dot(c, a) * lb;
    2.0 * num.atan2(den)
}

/// Mass properties of the solid `mesh` encloses, from a voxel grid of cell size `voxel_size`
/// (m) filled by winding number. The absolute value is used so a surface that is inside out as
/// a whole still counts as solid. Each voxel contributes its own inertia (h²/12 per axis).
pub fn voxel_solid(mesh: &TriMesh, voxel_size: f64) -> Result<Solid, MeshProblem> {
    let h = voxel_size;
    let b = mesh.aabb();
    // ceil(extent/h) + 2 cells, centred on the box: a face lying on a whole number of cells from
    // the centre then falls between voxel centres, never on one (where the winding number is ½).
    // (The relative tolerance absorbs single-precision noise in file coordinates.)
    let n: Vec<usize> = (0..3).map(|k| ((b.max[k] - b.min[k]) / h * (1.0 - 1e-6)).ceil() as usize + 2).collect();
    // Saturating: a huge box (a file in millimetres read as metres, or a stray vertex) must fail
    // the limit, not wrap past it.
    let cells = n.iter().fold(1u64, |acc, &k| acc.saturating_mul(k as u64));
    if cells > MAX_VOXELS {
        return Err(MeshProblem::VoxelGridTooLarge { cells, limit: MAX_VOXELS, voxel_size });
    }
    let terms = cells.saturating_mul(mesh.triangles.len() as u64);
    if terms > MAX_TERMS {
        return Err(MeshProblem::VoxelWorkTooLarge { cells, triangles: mesh.triangles.len(), voxel_size });
    }
    let origin: Vec3 = std::array::from_fn(|k| b.centre()[k] - 0.5 * (n[k] as f64 - 1.0) * h);
    let mut total = fill(mesh, origin, [n[0], n[1], n[2]], h);
    if total.volume == 0.0 {
        return Err(MeshProblem::NoVolume { voxel_size });
    }
    let cell = h * h * h;
    let count = total.volume;
    total.volume *= cell;
    total.first = vec3::scale(total.first, cell);
    for a in 0..3 {
        for c in 0..3 {
            total.second[a][c] *= cell;
        }
        total.second[a][a] += count * cell * h * h / 12.0;
    }
    Ok(Solid::from_moments(&total, origin))
}

/// Sums of weight, weight·d and weight·d dᵀ (d = centre − origin, m; a whole voxel weighs 1)
/// over an `n` grid of voxel centres `origin + (i, j, k)·h`.
fn fill(mesh: &TriMesh, origin: Vec3, n: [usize; 3], h: f64) -> Moments {
    let centre_of = |i: usize, j: usize, k: usize| [origin[0] + i as f64 * h, origin[1] + j as f64 * h, origin[2] + k as f64 * h];

    // One slice (fixed x index) per task; each returns its own sums so the total is added up in
    // slice order and does not depend on scheduling.
    let slices: Vec<Moments> = (0..n[0])
        .into_par_iter()
        .map(|i| {
            let mut m = Moments::default();
            for j in 0..n[1] {
                for k in 0..n[2] {
                    let p = centre_of(i, j, k);
                    let w = winding_number(mesh, p).abs();
                    // A centre on the surface itself (w = ½, e.g. on a flat face that lies on
                    // the grid) is half inside; counting it fully or not at all would bias
                    // boxes by a whole layer.
                    let weight = if w > 0.5 + ON_SURFACE {
                        1.0
                    } else if w >= 0.5 - ON_SURFACE {
                        0.5
                    } else {
                        continue;
                    };
                    // Moments about the grid origin, for accuracy.
                    let d = vec3::sub(p, origin);
                    m.volume += weight;
                    for a in 0..3 {
                        m.first[a] += weight * d[a];
                        for c in 0..3 {
                            m.second[a][c] += weight * d[a] * d[c];
                        }
                    }
                }
            }
            m
        })
        .collect();
    let mut total = Moments::default();
    for s in &slices {
        total.volume += s.volume;
        for a in 0..3 {
            total.first[a] += s.first[a];
            for c in 0..3 {
                total.second[a][c] += s.second[a][c];
            }
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generators::cuboid::cuboid;

    #[test]
    fn winding_number_is_one_inside_and_zero_outside() {
        let m = cuboid([1.0, 1.0, 1.0]);
        assert!((winding_number(&m, [0.1, 0.4, -0.2]) - 1.0).abs() < 1e-9);
        assert!(winding_number(&m, [2.0, 0.4, 0.0]).abs() < 1e-9);
    }

    #[test]
    fn a_kilometre_wide_mesh_fails_the_grid_limit_instead_of_wrapping_past_it() {
        // 1e5 m at 5 mm voxels: 2e7 cells per axis, 8e21 in all, beyond u64.
        let m = TriMesh::new(vec![[0.0; 3], [1e5, 0.0, 0.0], [0.0, 1e5, 0.0], [0.0, 0.0, 1e5]], vec![[0, 1, 2], [0, 2, 3]]);
        match voxel_solid(&m, 0.005) {
            Err(MeshProblem::VoxelGridTooLarge { cells, .. }) => assert_eq!(cells, u64::MAX),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn voxel_box_matches_the_exact_box() {
        // A box whose sides are whole multiples of the voxel size is voxelised exactly.
        let m = cuboid([0.4, 0.2, 0.3]);
        let s = voxel_solid(&m, 0.05).unwrap();
        assert!((s.volume - 0.024).abs() < 1e-9, "{}", s.volume);
        assert!((s.centre_of_mass[1] - 0.1).abs() < 1e-9);
        assert!((s.second_moments[0][0] - 0.024 * 0.16 / 12.0).abs() < 1e-9);
    }

    #[test]
    fn a_face_through_voxel_centres_counts_half() {
        // Box x ∈ [−0.2, 0.2], y ∈ [0, 0.2], z ∈ [−0.15, 0.15] on a grid whose centres lie on its
        // x faces (x = −0.2 + 0.05 i); y and z faces fall between centres.
        let m = cuboid([0.4, 0.2, 0.3]);
        let sums = fill(&m, [-0.25, -0.025, -0.175], [11, 6, 8], 0.05);
        // 7 full columns plus two half ones, times 4 × 6 cells: the box's 0.4 m exactly.
        assert_eq!(sums.volume, 8.0 * 24.0);
    }

    #[test]
    fn open_surface_without_volume_is_refused() {
        let mut m = cuboid([1.0, 1.0, 1.0]);
        m.triangles.truncate(2);
        assert!(matches!(voxel_solid(&m, 0.1), Err(MeshProblem::NoVolume { .. })));
    }
}
