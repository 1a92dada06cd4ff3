//! The canonical heading frame: the world turned about +y so a trajectory's initial velocity lies
//! on +x, and mirrored (z → −z) so its initial yaw rate is not negative. Planar sliding is
//! symmetric under both, so a model trained in this frame need not learn the symmetry from data.

use crate::State;

/// Below this initial speed (m/s) the heading is undefined and the rotation is left out.
const MIN_SPEED: f64 = 1e-9;

/// One trajectory's turn and mirror. `R(α)` maps (x, z) to (x cos α + z sin α, −x sin α + z cos α),
/// a turn by α about +y, the same convention as yaw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Heading {
    angle: f64,
    cos: f64,
    sin: f64,
    mirror: bool,
}

impl Default for Heading {
    fn default() -> Self {
        Heading { angle: 0.0, cos: 1.0, sin: 0.0, mirror: false }
    }
}

impl Heading {
    /// The frame of a trajectory starting in `initial` ([vx, vz, omega, x, z, yaw]).
    pub fn of(initial: &State) -> Heading {
        let (vx, vz) = (initial[0], initial[1]);
        let angle = if vx.hypot(vz) > MIN_SPEED { vz.atan2(vx) } else { 0.0 };
        Heading { angle, cos: angle.cos(), sin: angle.sin(), mirror: initial[2] < 0.0 }
    }

    fn turn(&self, x: f64, z: f64) -> (f64, f64) {
        (x * self.cos + z * self.sin, -x * self.sin + z * self.cos)
    }

    fn unturn(&self, x: f64, z: f64) -> (f64, f64) {
        (x * self.cos - z * self.sin, x * self.sin + z * self.cos)
    }

    /// A world state in the canonical frame.
    pub fn to_canonical(&self, s: &State) -> State {
        let (vx, vz) = self.turn(s[0], s[1]);
        let (x, z) = self.turn(s[3], s[4]);
        let mut out = [vx, vz, s[2], x, z, s[5] + self.angle];
        if self.mirror {
            for d in [1, 2, 4, 5] {
                out[d] = -out[d];
            }
        }
        out
    }

    /// A canonical-frame state back in the world.
    pub fn to_world(&self, s: &State) -> State {
        let mut c = *s;
        if self.mirror {
            for d in [1, 2, 4, 5] {
                c[d] = -c[d];
            }
        }
        let (vx, vz) = self.unturn(c[0], c[1]);
        let (x, z) = self.unturn(c[3], c[4]);
        [vx, vz, c[2], x, z, c[5] - self.angle]
    }

    /// A cloud in the object's body frame, posed at `yaw` in the world, seen in the canonical
    /// frame: turned by `yaw` then by the heading, then mirrored.
    pub fn cloud(&self, body: &[[f32; 3]], yaw: f64) -> Vec<[f32; 3]> {
        let (c, s) = ((yaw + self.angle).cos(), (yaw + self.angle).sin());
        body.iter()
            .map(|p| {
                let (x, z) = (p[0] as f64, p[2] as f64);
                let (x, z) = (x * c + z * s, -x * s + z * c);
                [x as f32, p[1], if self.mirror { -z as f32 } else { z as f32 }]
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_initial_velocity_lands_on_plus_x_with_a_non_negative_spin_and_comes_back() {
        for init in [[1.0, 2.0, -3.0, 0.5, -0.2, 0.3], [-1.5, -0.5, 2.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 1.0, 1.0, 1.0]] {
            let h = Heading::of(&init);
            let c = h.to_canonical(&init);
            assert!((c[0] - init[0].hypot(init[1])).abs() < 1e-12 && c[1].abs() < 1e-12, "{c:?}");
            assert!(c[2] >= 0.0 && (c[2].abs() - init[2].abs()).abs() < 1e-12);
            let back = h.to_world(&c);
            assert!(back.iter().zip(init).all(|(a, b)| (a - b).abs() < 1e-12), "{back:?}");
            // Distances and turned angles are kept.
            let later = [0.3, 0.1, 1.0, 1.2, -0.7, 0.9];
            let cl = h.to_canonical(&later);
            let d = |a: &State, b: &State| (a[3] - b[3]).hypot(a[4] - b[4]);
            assert!((d(&cl, &c) - d(&later, &init)).abs() < 1e-12);
            assert!(((cl[5] - c[5]).abs() - (later[5] - init[5]).abs()).abs() < 1e-12);
        }
    }

    #[test]
    fn a_cloud_turns_with_the_velocities() {
        // A point of the body on +x at yaw 0 moves like a velocity along +x.
        let init = [0.0, 1.0, -1.0, 0.0, 0.0, 0.0];
        let h = Heading::of(&init);
        let p = h.cloud(&[[1.0, 0.5, 0.0]], 0.0)[0];
        let v = h.to_canonical(&[1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert!((p[0] as f64 - v[0]).abs() < 1e-6 && (p[2] as f64 - v[1]).abs() < 1e-6 && p[1] == 0.5, "{p:?} {v:?}");
        // Posed at yaw θ, the body point is where R(θ) puts it in the world.
        let world = h.cloud(&[[1.0, 0.0, 0.0]], 0.4);
        let expect = Heading::default().cloud(&[[0.4f64.cos() as f32, 0.0, -0.4f64.sin() as f32]], 0.0);
        let expect = h.cloud(&expect, 0.0);
        assert!((world[0][0] - expect[0][0]).abs() < 1e-6 && (world[0][2] - expect[0][2]).abs() < 1e-6);
    }
}
