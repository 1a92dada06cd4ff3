//! Mass properties of a solid at unit density, and how they change under per-axis scaling.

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

#[cfg(test)]
mod tests {
    use super::*;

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
