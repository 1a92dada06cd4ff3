//! Planar Coulomb friction at a body's support points, integrated frame by frame from an
//! initial state: each point carries an equal share of the weight and is braked against its own
//! sliding velocity, which couples the slide and the spin as dry friction does.

use crate::body::Body;

pub use stage_api::State;

pub const G: f64 = 9.81;
/// Seconds between recorded frames (every 10th step at 60 Hz).
pub const FRAME_DT: f64 = 1.0 / 6.0;
/// Integration steps per frame (the simulator's 60 Hz with 4 substeps).
pub const SUBSTEPS: usize = 40;

/// The model's coefficients: what the fit chooses.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Coefficients {
    /// Coulomb friction coefficient.
    pub mu: f64,
    /// Factor on the support points' distance from the centre of mass (the cloud's outline is
    /// not exactly where the pressure acts).
    pub radius_scale: f64,
    /// Factor on the cloud's squared radius of gyration (surface points are not the solid).
    pub inertia_scale: f64,
}

impl Default for Coefficients {
    fn default() -> Self {
        Coefficients { mu: 0.07, radius_scale: 1.0, inertia_scale: 1.0 }
    }
}

/// Sliding speeds below which a support point's direction is taken as undefined (m/s).
const TINY: f64 = 1e-9;

/// Accelerations (ax, az, alpha) of `body` moving with (vx, vz, omega) at heading `yaw`.
fn accelerations(body: &Body, c: &Coefficients, v: [f64; 3], yaw: f64) -> [f64; 3] {
    let (cs, sn) = (yaw.cos(), yaw.sin());
    let share = c.mu * G / body.support.len() as f64;
    let (mut ax, mut az, mut torque) = (0.0, 0.0, 0.0);
    for p in &body.support {
        let (px, pz) = (c.radius_scale * p[0], c.radius_scale * p[1]);
        // Rotated about +y by yaw: (x, z) → (x cos + z sin, −x sin + z cos).
        let (rx, rz) = (px * cs + pz * sn, -px * sn + pz * cs);
        // Velocity of the point: v + ω ŷ × r = (vx + ω rz, vz − ω rx).
        let (ux, uz) = (v[0] + v[2] * rz, v[1] - v[2] * rx);
        let n = ux.hypot(uz);
        if n < TINY {
            continue;
        }
        let (fx, fz) = (-share * ux / n, -share * uz / n);
        ax += fx;
        az += fz;
        // (r × F)_y for r = (rx, 0, rz), F = (fx, 0, fz).
        torque += rz * fx - rx * fz;
    }
    [ax, az, torque / (c.inertia_scale * body.rho2).max(1e-12)]
}

/// The state one frame after `s`.
pub fn step(body: &Body, c: &Coefficients, s: &State) -> State {
    let h = FRAME_DT / SUBSTEPS as f64;
    let mut s = *s;
    for _ in 0..SUBSTEPS {
        if s[0] == 0.0 && s[1] == 0.0 && s[2] == 0.0 {
            break;
        }
        let a = accelerations(body, c, [s[0], s[1], s[2]], s[5]);
        let (vx, vz, w) = (s[0] + a[0] * h, s[1] + a[1] * h, s[2] + a[2] * h);
        // Friction stops motion, never reverses it: a velocity that would turn back is zero.
        let slide_stops = vx * s[0] + vz * s[1] <= 0.0;
        let spin_stops = w * s[2] <= 0.0;
        s[0] = if slide_stops { 0.0 } else { vx };
        s[1] = if slide_stops { 0.0 } else { vz };
        s[2] = if spin_stops { 0.0 } else { w };
        s[3] += s[0] * h;
        s[4] += s[1] * h;
        s[5] += s[2] * h;
    }
    s
}

/// `steps + 1` states from `initial` (the first being it).
pub fn rollout(body: &Body, c: &Coefficients, initial: &State, steps: usize) -> Vec<State> {
    let mut out = Vec::with_capacity(steps + 1);
    out.push(*initial);
    for _ in 0..steps {
        let next = step(body, c, out.last().expect("non-empty"));
        out.push(next);
    }
    out
}
