//! Surface point clouds: points drawn uniformly by area over a mesh's triangles.

use rand::Rng;

use crate::mesh::TriMesh;
use crate::vec3::{self, Vec3};

/// `n` points uniformly distributed over the surface of `mesh` (area-weighted choice of
/// triangle, then a uniform point inside it), drawn from `rng`.
pub fn sample_surface<R: Rng>(mesh: &TriMesh, n: usize, rng: &mut R) -> Vec<Vec3> {
    let mut cumulative = Vec::with_capacity(mesh.triangles.len());
    let mut total = 0.0;
    for &t in &mesh.triangles {
        let [a, b, c] = mesh.corners(t);
        total += vec3::norm(vec3::triangle_normal(a, b, c));
        cumulative.push(total);
    }
    (0..n)
        .map(|_| {
            let u: f64 = rng.random::<f64>() * total;
            // First triangle whose cumulative area exceeds u; zero-area triangles are never hit.
            let i = cumulative.partition_point(|&c| c <= u).min(cumulative.len() - 1);
            let [a, b, c] = mesh.corners(mesh.triangles[i]);
            let (r1, r2): (f64, f64) = (rng.random(), rng.random());
            // The square-root warp makes the barycentric point uniform over the triangle.
            let s = r1.sqrt();
            let (wa, wb, wc) = (1.0 - s, s * (1.0 - r2), s * r2);
            std::array::from_fn(|k| wa * a[k] + wb * b[k] + wc * c[k])
        })
        .collect()
}

/// Distance from `p` to the closest point of triangle (a, b, c) (Ericson, Real-Time Collision
/// Detection, §5.1.5).
pub fn point_triangle_distance(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> f64 {
    use vec3::{add, dot, scale, sub};
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ap = sub(p, a);
    let (d1, d2) = (dot(ab, ap), dot(ac, ap));
    let closest = if d1 <= 0.0 && d2 <= 0.0 {
        a
    } else {
        let bp = sub(p, b);
        let (d3, d4) = (dot(ab, bp), dot(ac, bp));
        let cp = sub(p, c);
        let (d5, d6) = (dot(ab, cp), dot(ac, cp));
        let vc = d1 * d4 - d3 * d2;
        let vb = d5 * d2 - d1 * d6;
        let va = d3 * d6 - d5 * d4;
        if d3 >= 0.0 && d4 <= d3 {
            b
        } else if d6 >= 0.0 && d5 <= d6 {
            c
        } else if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
            add(a, scale(ab, d1 / (d1 - d3)))
        } else if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
            add(a, scale(ac, d2 / (d2 - d6)))
        } else if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
            add(b, scale(sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6))))
        } else {
            let denom = 1.0 / (va + vb + vc);
            add(a, add(scale(ab, vb * denom), scale(ac, vc * denom)))
        }
    };
    vec3::norm(sub(p, closest))
}

/// Distance from `p` to the surface of `mesh` (brute force over all triangles).
pub fn distance_to_mesh(mesh: &TriMesh, p: Vec3) -> f64 {
    mesh.triangles
        .iter()
        .map(|&t| {
            let [a, b, c] = mesh.corners(t);
            point_triangle_distance(p, a, b, c)
        })
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generators::cuboid::cuboid;

    #[test]
    fn triangle_distance_cases() {
        let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        assert!((point_triangle_distance([0.2, 0.2, 0.5], a, b, c) - 0.5).abs() < 1e-12);
        assert!((point_triangle_distance([-1.0, 0.0, 0.0], a, b, c) - 1.0).abs() < 1e-12);
        assert!((point_triangle_distance([1.0, 1.0, 0.0], a, b, c) - 0.5f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn points_spread_over_faces_by_area() {
        use rand::SeedableRng;
        // A 1 × 1 × 4 box: the four long faces hold 16/18 of the area.
        let m = cuboid([1.0, 4.0, 1.0]);
        let pts = sample_surface(&m, 9000, &mut rand_chacha::ChaCha8Rng::seed_from_u64(3));
        let on_caps = pts.iter().filter(|p| p[1] < 1e-9 || p[1] > 4.0 - 1e-9).count();
        let frac = on_caps as f64 / pts.len() as f64;
        assert!((frac - 2.0 / 18.0).abs() < 0.015, "{frac}");
    }
}
