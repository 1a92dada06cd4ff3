//! Mass properties of a solid at unit density: their exact integration over a closed mesh, and how
//! they change under per-axis scaling.

use serde::{Deserialize, Serialize};

/// Volume and second moments of a solid about its centre of mass, at density 1.
///
/// `second_moments[i][j] = ∫ x_i x_j dV` (m⁵), with axes (x, y, z), y up. Keeping second moments
/// rather than the inertia tensor makes per-axis scaling exact: under x_i → s_i x_i,
/// S_ij → s_i s_j (s_x s_y s_z) S_ij.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MassProperties {
    /// m³
    pub volume: f64,
    /// m⁵, symmetric
    pub second_moments: [[f64; 3]; 3],
}

impl MassProperties {
    /// The same solid scaled by `s` along each axis (about its centre of mass).
    pub fn scaled(&self, s: [f64; 3]) -> MassProperties {
        let j = s[0] * s[1] * s[2];
        let mut m = self.second_moments;
        for (i, row) in m.iter_mut().enumerate() {
            for (k, v) in row.iter_mut().enumerate() {
                *v *= s[i] * s[k] * j;
            }
        }
        MassProperties { volume: self.volume * j, second_moments: m }
    }

    /// kg, at `density` kg/m³.
    pub fn mass(&self, density: f64) -> f64 {
        self.volume * density
    }

    /// Inertia tensor about the centre of mass (kg·m²) at `density`: I = ρ (tr(S)·1 − S).
    pub fn inertia(&self, density: f64) -> [[f64; 3]; 3] {
        let s = &self.second_moments;
        let tr = s[0][0] + s[1][1] + s[2][2];
        let mut out = [[0.0; 3]; 3];
        for i in 0..3 {
            for k in 0..3 {
                out[i][k] = density * (if i == k { tr } else { 0.0 } - s[i][k]);
            }
        }
        out
    }

    /// Moment of inertia about the vertical (y) axis through the centre of mass, kg·m².
    pub fn inertia_yy(&self, density: f64) -> f64 {
        density * (self.second_moments[0][0] + self.second_moments[2][2])
    }
}

/// ∫1, ∫x and ∫x xᵀ over a solid about some origin, summed element by element (signed tetrahedra
/// of a mesh, or the voxels of a filled grid).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Moments {
    pub volume: f64,
    pub first: [f64; 3],
    pub second: [[f64; 3]; 3],
}

impl Moments {
    /// Exact moments of the solid bounded by a closed, consistently oriented mesh
    /// (counter-clockwise from outside gives a positive volume, an inside-out one the negated
    /// volume), about `origin`, summed over the signed tetrahedra (origin, a, b, c). Valid for
    /// non-convex shapes and cavities; an origin near the mesh keeps the terms small.
    pub fn of_closed_mesh(vertices: &[[f64; 3]], triangles: &[[u32; 3]], origin: [f64; 3]) -> Moments {
        let rel = |k: u32| {
            let p = vertices[k as usize];
            [p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]]
        };
        let mut m = Moments::default();
        for t in triangles {
            let [a, b, c] = t.map(rel);
            // 6V = det[a b c] = a · (b × c).
            let bc = [b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2], b[0] * c[1] - b[1] * c[0]];
            let det = a[0] * bc[0] + a[1] * bc[1] + a[2] * bc[2];
            m.volume += det / 6.0;
            let sum = [a[0] + b[0] + c[0], a[1] + b[1] + c[1], a[2] + b[2] + c[2]];
            for k in 0..3 {
                m.first[k] += det / 24.0 * sum[k];
            }
            // ∫ x_i x_j over the tetrahedron = det/120 · (Σ_corners p_i p_j + S_i S_j), S = a+b+c.
            for i in 0..3 {
                for j in i..3 {
                    m.second[i][j] += det / 120.0 * (a[i] * a[j] + b[i] * b[j] + c[i] * c[j] + sum[i] * sum[j]);
                }
            }
        }
        for i in 0..3 {
            for j in 0..i {
                m.second[i][j] = m.second[j][i];
            }
        }
        m
    }

    /// The centre of mass (about the moments' origin) and the mass properties about it.
    pub fn about_centre(&self) -> (MassProperties, [f64; 3]) {
        let v = self.volume;
        let c = if v != 0.0 { self.first.map(|f| f * (1.0 / v)) } else { [0.0; 3] };
        let mut s = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                // Parallel-axis shift: ∫(x−c)(x−c)ᵀ = ∫x xᵀ − V c cᵀ.
                s[i][j] = self.second[i][j] - v * c[i] * c[j];
            }
        }
        (MassProperties { volume: v, second_moments: s }, c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_closed_unit_cube_integrates_exactly_about_any_origin() {
        let v: Vec<[f64; 3]> = (0..8).map(|k| [(k & 1) as f64, ((k >> 1) & 1) as f64, ((k >> 2) & 1) as f64]).collect();
        // Two counter-clockwise triangles per face, seen from outside.
        let t = [
            [0, 2, 3],
            [0, 3, 1],
            [4, 5, 7],
            [4, 7, 6],
            [0, 1, 5],
            [0, 5, 4],
            [2, 6, 7],
            [2, 7, 3],
            [0, 4, 6],
            [0, 6, 2],
            [1, 3, 7],
            [1, 7, 5],
        ];
        for origin in [[0.0; 3], [0.5, 0.5, 0.5], [-3.0, 2.0, 7.0]] {
            let (mp, c) = Moments::of_closed_mesh(&v, &t, origin).about_centre();
            assert!((mp.volume - 1.0).abs() < 1e-12, "{origin:?}: volume {}", mp.volume);
            for k in 0..3 {
                assert!((c[k] + origin[k] - 0.5).abs() < 1e-12);
                assert!((mp.second_moments[k][k] - 1.0 / 12.0).abs() < 1e-12);
                assert!(mp.second_moments[k][(k + 1) % 3].abs() < 1e-12);
            }
        }
        // Inside out: the volume is negated.
        let flipped: Vec<[u32; 3]> = t.iter().map(|&[a, b, c]| [a, c, b]).collect();
        assert!((Moments::of_closed_mesh(&v, &flipped, [0.0; 3]).volume + 1.0).abs() < 1e-12);
    }

    /// Unit-density box a×b×c: ∫x² dV = a³bc/12.
    fn boxed(a: f64, b: f64, c: f64) -> MassProperties {
        let v = a * b * c;
        MassProperties {
            volume: v,
            second_moments: [[v * a * a / 12.0, 0.0, 0.0], [0.0, v * b * b / 12.0, 0.0], [0.0, 0.0, v * c * c / 12.0]],
        }
    }

    #[test]
    fn scaling_a_box_gives_the_scaled_box() {
        let s = boxed(1.0, 1.0, 1.0).scaled([0.5, 2.0, 1.5]);
        let want = boxed(0.5, 2.0, 1.5);
        assert!((s.volume - want.volume).abs() < 1e-12);
        for i in 0..3 {
            assert!((s.second_moments[i][i] - want.second_moments[i][i]).abs() < 1e-12);
        }
        // I_yy of a box = m (a² + c²) / 12
        let m = want.mass(25.0);
        assert!((s.inertia_yy(25.0) - m * (0.25 + 2.25) / 12.0).abs() < 1e-12);
        assert!((s.inertia(25.0)[1][1] - s.inertia_yy(25.0)).abs() < 1e-12);
    }
}
