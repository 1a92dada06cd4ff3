//! The push that starts a simulation: a horizontal impulse at a surface point at the height of the
//! centre of mass, turned from the line to the centre by a bounded random amount.

use rand::Rng;

use crate::error::SimError;
use crate::geometry::{ray_mesh, P3};
use crate::object::ScaledObject;

/// Rays that miss the surface (a gap in the mesh at that height) are retried this often.
const RAY_TRIES: u32 = 100;
/// Proposals for the direction that all point out of the surface are retried this often before
/// falling back to the line through the centre of mass (which always points in).
const DIRECTION_TRIES: u32 = 1000;

/// A uniform draw from [lo, hi].
pub fn uniform(rng: &mut impl Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * rng.random::<f64>()
}

/// Where and how hard the object is pushed, in its centre-of-mass frame (the object starts
/// unrotated, so directions are the same in the world).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Push {
    /// Surface point relative to the centre of mass (m); y = 0.
    pub point: P3,
    /// Unit horizontal direction of the impulse.
    pub dir: P3,
    /// Speed the impulse gives the centre of mass (m/s).
    pub speed: f64,
}

impl Push {
    /// Impulse (N·s) for a body of `mass` kg.
    pub fn impulse(&self, mass: f64) -> P3 {
        [self.dir[0] * mass * self.speed, 0.0, self.dir[2] * mass * self.speed]
    }
}

/// Draws a push following the original simulator: a horizontal ray from a random direction toward
/// the centre of mass gives the point (first hit); the direction d (point → centre of mass, length
/// kept) plus a·p, with p the horizontal unit perpendicular and a ~ U(−force_dist_max,
/// force_dist_max), redrawn until it points into the surface; the speed is U(speed).
pub fn draw_push(obj: &ScaledObject, rng: &mut impl Rng, speed: [f64; 2], force_dist_max: f64) -> Result<Push, SimError> {
    let reach = obj.vertices.iter().map(|v| (v[0] * v[0] + v[2] * v[2]).sqrt()).fold(0.0, f64::max) * 2.0 + 1.0;
    for _ in 0..RAY_TRIES {
        let phi = uniform(rng, 0.0, std::f64::consts::TAU);
        let (c, s) = (phi.cos(), phi.sin());
        let origin = [reach * c, 0.0, reach * s];
        let ray = [-c, 0.0, -s];
        let Some((t, normal)) = ray_mesh(origin, ray, &obj.vertices, obj.triangles) else {
            continue;
        };
        let point = [origin[0] + t * ray[0], 0.0, origin[2] + t * ray[2]];
        let d = [-point[0], 0.0, -point[2]];
        let len = (d[0] * d[0] + d[2] * d[2]).sqrt();
        let p = [-d[2] / len, 0.0, d[0] / len];
        let mut dir = d;
        for _ in 0..DIRECTION_TRIES {
            let a = uniform(rng, -force_dist_max, force_dist_max);
            let q = [d[0] + a * p[0], 0.0, d[2] + a * p[2]];
            if q[0] * normal[0] + q[2] * normal[2] < 0.0 {
                dir = q;
                break;
            }
        }
        let n = (dir[0] * dir[0] + dir[2] * dir[2]).sqrt();
        let v = uniform(rng, speed[0], speed[1]);
        return Ok(Push { point, dir: [dir[0] / n, 0.0, dir[2] / n], speed: v });
    }
    Err(SimError::NoImpulsePoint { object: obj.id.to_string(), tries: RAY_TRIES })
}
