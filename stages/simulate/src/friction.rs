//! Dry (Coulomb) friction at fixed points of the footprint, solved exactly: each point's impulse
//! opposes its slip at the end of the step, or holds the point still, within the cone
//! μ × its share of the normal impulse (the maximum-dissipation principle).
//!
//! rapier's own `Coulomb` model caps each contact's friction impulse by its length after an
//! unconstrained solve in the contact's effective-mass metric, so the impulse is skewed from the
//! slip wherever that metric is anisotropic (any contact off the vertical through the centre of
//! mass): a box on its 4 corners then brakes at only ≈0.93 μg. Here the per-point problem
//! min ½ λᵀKλ + λᵀu over |λ| ≤ b is solved exactly, λ = −(K + νI)⁻¹u with ν ≥ 0, which makes the
//! friction antiparallel to the resulting slip, as Coulomb's law says.

use crate::geometry::{cross, dot, P3};

/// Projected Gauss–Seidel sweeps per step at most; sliding contacts converge in 2–3 (warm start).
const MAX_SWEEPS: usize = 40;
/// Converged when no impulse changes by more than this fraction of its bound.
const TOL: f64 = 1e-4;
/// At most this many friction points per body.
pub const MAX_POINTS: usize = 8;
/// Height scale (m) over which a footprint point lifted above the lowest one loses its share of
/// the load: an upright object loads all points equally, a tipping one its lowest points.
const LOAD_HEIGHT: f64 = 1e-3;

/// Friction state of one body: its footprint points and last step's solution (warm start).
#[derive(Debug, Clone)]
pub struct PointFriction {
    mu: f64,
    /// Body-frame points on the bottom of the footprint (m, centre-of-mass frame).
    points: Vec<P3>,
    inv_mass: f64,
    /// Body-frame inverse inertia (1/(kg·m²)).
    inv_inertia: [[f64; 3]; 3],
    /// Each point's last impulse (x, z).
    warm: Vec<[f64; 2]>,
    /// Each point's last ν of the cone projection (warm start of its Newton iteration).
    nu: Vec<f64>,
    /// Gauss–Seidel sweeps done so far (for profiling).
    pub sweeps: u64,
}

/// The body's state as the friction solve needs it (world frame, f64).
#[derive(Debug, Clone, Copy)]
pub struct Kinematics {
    /// (x, y, z, w)
    pub quat: [f64; 4],
    pub linvel: P3,
    pub angvel: P3,
}

impl PointFriction {
    pub fn new(mu: f64, points: Vec<P3>, mass: f64, inertia: [[f64; 3]; 3]) -> Self {
        let n = points.len();
        assert!((1..=MAX_POINTS).contains(&n), "1 to {MAX_POINTS} friction points, not {n}");
        PointFriction {
            mu,
            points,
            inv_mass: 1.0 / mass,
            inv_inertia: inverse(inertia),
            warm: vec![[0.0; 2]; n],
            nu: vec![0.0; n],
            sweeps: 0,
        }
    }

    /// Velocity changes (Δv, Δω) that friction makes this step, given the normal impulse (N·s)
    /// the ground gives the body over a step.
    pub fn solve(&mut self, k: &Kinematics, normal_impulse: f64) -> (P3, P3) {
        let n = self.points.len();
        let rot = rotation_matrix(k.quat);
        let inv_i = similarity(&rot, &self.inv_inertia);
        let mut r = [[0.0; 3]; MAX_POINTS];
        for (ri, p) in r.iter_mut().zip(&self.points) {
            *ri = mat_vec(&rot, *p);
        }

        // Load shares: equal for an upright object, concentrated on the lowest points of a tilted one.
        let low = r[..n].iter().map(|p| p[1]).fold(f64::MAX, f64::min);
        let mut bound = [0.0; MAX_POINTS];
        for (b, p) in bound.iter_mut().zip(&r[..n]) {
            *b = (-(p[1] - low) / LOAD_HEIGHT).exp();
        }
        let scale = self.mu * normal_impulse.max(0.0) / bound[..n].iter().sum::<f64>();
        bound[..n].iter_mut().for_each(|b| *b *= scale);

        // Per point and tangent t_a (x, z): j_a = r × t_a maps ω to the slip along t_a
        // (slip_a = v_a + ω·j_a), a_a = I⁻¹ j_a is the spin a unit impulse along t_a adds, and
        // K_ab = δ_ab/m + j_a·a_b is the point's effective inverse mass in the tangent plane.
        let mut jac = [[[0.0; 3]; 2]; MAX_POINTS];
        let mut ang = [[[0.0; 3]; 2]; MAX_POINTS];
        let mut kmat = [[[0.0; 2]; 2]; MAX_POINTS];
        for i in 0..n {
            let j = [cross(r[i], [1.0, 0.0, 0.0]), cross(r[i], [0.0, 0.0, 1.0])];
            let a = [mat_vec(&inv_i, j[0]), mat_vec(&inv_i, j[1])];
            kmat[i] = [[self.inv_mass + dot(j[0], a[0]), dot(j[0], a[1])], [dot(j[1], a[0]), self.inv_mass + dot(j[1], a[1])]];
            jac[i] = j;
            ang[i] = a;
        }

        let inv_m = self.inv_mass;
        let apply = |v: &mut [f64; 2], w: &mut P3, a: &[P3; 2], d: [f64; 2]| {
            v[0] += d[0] * inv_m;
            v[1] += d[1] * inv_m;
            for c in 0..3 {
                w[c] += a[0][c] * d[0] + a[1][c] * d[1];
            }
        };
        // Start from last step's impulses, clipped to this step's cones.
        let (mut v, mut w) = ([k.linvel[0], k.linvel[2]], k.angvel);
        let (lam, nu) = (&mut self.warm, &mut self.nu);
        for i in 0..n {
            let l = &mut lam[i];
            let len = (l[0] * l[0] + l[1] * l[1]).sqrt();
            if len > bound[i] {
                let s = if len > 0.0 { bound[i] / len } else { 0.0 };
                *l = [l[0] * s, l[1] * s];
            }
            apply(&mut v, &mut w, &ang[i], *l);
        }
        for _ in 0..MAX_SWEEPS {
            self.sweeps += 1;
            let mut change: f64 = 0.0;
            for i in 0..n {
                if bound[i] == 0.0 && lam[i] == [0.0, 0.0] {
                    continue;
                }
                let (km, l) = (&kmat[i], lam[i]);
                // Slip this point would have without its own impulse.
                let free = [
                    v[0] + dot(w, jac[i][0]) - (km[0][0] * l[0] + km[0][1] * l[1]),
                    v[1] + dot(w, jac[i][1]) - (km[1][0] * l[0] + km[1][1] * l[1]),
                ];
                let new = project(km, free, bound[i], &mut nu[i]);
                let d = [new[0] - l[0], new[1] - l[1]];
                change = change.max(d[0].abs().max(d[1].abs()) / bound[i].max(1e-300));
                apply(&mut v, &mut w, &ang[i], d);
                lam[i] = new;
            }
            if change < TOL {
                break;
            }
        }
        let dv = [v[0] - k.linvel[0], 0.0, v[1] - k.linvel[2]];
        (dv, [w[0] - k.angvel[0], w[1] - k.angvel[1], w[2] - k.angvel[2]])
    }
}

/// argmin over |λ| ≤ b of ½ λᵀKλ + λᵀu: −K⁻¹u if that is inside the disk (the point sticks),
/// else −(K + νI)⁻¹u with ν > 0 chosen so |λ| = b (it slides, and the slip u + Kλ = −νλ is
/// antiparallel to λ). `nu_warm` holds the point's last ν, in and out.
fn project(k: &[[f64; 2]; 2], u: [f64; 2], b: f64, nu_warm: &mut f64) -> [f64; 2] {
    if b <= 0.0 {
        return [0.0, 0.0];
    }
    let (k00, k01, k11) = (k[0][0], k[0][1], k[1][1]);
    // λ(ν) = −(K + νI)⁻¹ u, written out for the 2×2 case.
    let solve = |nu: f64| {
        let (a, d) = (k00 + nu, k11 + nu);
        let inv_det = 1.0 / (a * d - k01 * k01);
        ([-(d * u[0] - k01 * u[1]) * inv_det, -(a * u[1] - k01 * u[0]) * inv_det], a, d, inv_det)
    };
    let (l0, ..) = solve(0.0);
    if l0[0] * l0[0] + l0[1] * l0[1] <= b * b {
        *nu_warm = 0.0;
        return l0;
    }
    // 1/|λ(ν)| is concave and increasing in ν (linear for isotropic K): a Newton step from either
    // side lands at or left of the root, and from the left it climbs without overshooting. The
    // point's last ν, which barely changes between sweeps and steps, is the start.
    let inv_b = 1.0 / b;
    let mut nu = nu_warm.max(0.0);
    let mut l = l0;
    for _ in 0..30 {
        let (lam, a, d, inv_det) = solve(nu);
        l = lam;
        let inv_n = 1.0 / (l[0] * l[0] + l[1] * l[1]).sqrt();
        let f = inv_n - inv_b;
        if f.abs() <= 1e-10 * inv_b {
            break;
        }
        // d(1/|λ|)/dν = λᵀ(K + νI)⁻¹λ / |λ|³
        let q = (d * l[0] * l[0] - 2.0 * k01 * l[0] * l[1] + a * l[1] * l[1]) * inv_det;
        nu = (nu - f / (q * inv_n * inv_n * inv_n)).max(0.0);
    }
    *nu_warm = nu;
    // Land exactly on the cone boundary.
    let s = b / (l[0] * l[0] + l[1] * l[1]).sqrt();
    [l[0] * s, l[1] * s]
}

pub fn rotation_matrix(q: [f64; 4]) -> [[f64; 3]; 3] {
    let [x, y, z, w] = q;
    [
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
        [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
        [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
    ]
}

pub fn mat_vec(m: &[[f64; 3]; 3], v: P3) -> P3 {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}

/// R A Rᵀ
fn similarity(r: &[[f64; 3]; 3], a: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut ra = [[0.0; 3]; 3];
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            ra[i][j] = (0..3).map(|k| r[i][k] * a[k][j]).sum();
        }
    }
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = (0..3).map(|k| ra[i][k] * r[j][k]).sum();
        }
    }
    out
}

fn inverse(m: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let c = |i: usize, j: usize| {
        m[(i + 1) % 3][(j + 1) % 3] * m[(i + 2) % 3][(j + 2) % 3] - m[(i + 1) % 3][(j + 2) % 3] * m[(i + 2) % 3][(j + 1) % 3]
    };
    let det = m[0][0] * c(0, 0) + m[0][1] * c(0, 1) + m[0][2] * c(0, 2);
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = c(j, i) / det;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projection_opposes_the_resulting_slip() {
        let k = [[4.0, -1.5], [-1.5, 4.0]];
        let u = [1.0, 0.0];
        let l = project(&k, u, 0.01, &mut 0.0);
        assert!((l[0].hypot(l[1]) - 0.01).abs() < 1e-12);
        let slip = [u[0] + k[0][0] * l[0] + k[0][1] * l[1], u[1] + k[1][0] * l[0] + k[1][1] * l[1]];
        let cos = -(slip[0] * l[0] + slip[1] * l[1]) / (slip[0].hypot(slip[1]) * 0.01);
        assert!((cos - 1.0).abs() < 1e-9, "{cos}");
        // Inside the cone the point sticks: zero slip afterwards.
        let l = project(&k, [0.001, 0.0], 1.0, &mut 0.0);
        let slip = [0.001 + k[0][0] * l[0] + k[0][1] * l[1], k[1][0] * l[0] + k[1][1] * l[1]];
        assert!(slip[0].abs() < 1e-15 && slip[1].abs() < 1e-15);
    }

    #[test]
    fn inverse_and_rotation_are_consistent() {
        let m = [[2.0, 0.3, 0.1], [0.3, 1.5, -0.2], [0.1, -0.2, 1.0]];
        let inv = inverse(m);
        for i in 0..3 {
            let row = mat_vec(&inv, [m[0][i], m[1][i], m[2][i]]);
            for j in 0..3 {
                assert!((row[j] - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12);
            }
        }
        let h = 0.4f64;
        let r = rotation_matrix([0.0, h.sin(), 0.0, h.cos()]);
        // A yaw of 0.8 rad takes x̂ to (cos 0.8, 0, −sin 0.8).
        let x = mat_vec(&r, [1.0, 0.0, 0.0]);
        assert!((x[0] - 0.8f64.cos()).abs() < 1e-12 && (x[2] + 0.8f64.sin()).abs() < 1e-12);
    }
}
