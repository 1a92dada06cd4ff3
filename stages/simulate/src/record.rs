//! What is kept of a simulation: one frame every few physics steps, with the yaw unwrapped.

use crate::scene::BodyState;

/// One recorded frame (world frame, centre of mass, SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// 0 = right after the impulse.
    pub frame: u32,
    /// Physics step.
    pub step: u64,
    pub t: f64,
    pub x: f64,
    pub z: f64,
    /// Rotation about +y since the start (rad), unwrapped.
    pub yaw: f64,
    pub vx: f64,
    pub vz: f64,
    /// Yaw rate (rad/s).
    pub omega: f64,
    pub y: f64,
    /// Quaternion (x, y, z, w).
    pub q: [f64; 4],
}

impl Frame {
    pub fn new(frame: u32, step: u64, dt: f64, yaw: f64, s: &BodyState) -> Frame {
        Frame {
            frame,
            step,
            t: step as f64 * dt,
            x: s.pos[0],
            z: s.pos[2],
            yaw,
            vx: s.linvel[0],
            vz: s.linvel[2],
            omega: s.angvel[1],
            y: s.pos[1],
            q: s.quat,
        }
    }
}

/// Unwraps the body's yaw by following it every physics step: a step turns the body by far less
/// than half a turn, so the wrapped change per step is the true change and no turn is lost. Unlike
/// summing ω·dt, the result stays consistent with the recorded pose.
#[derive(Debug, Clone, Copy)]
pub struct YawTracker {
    last: f64,
    total: f64,
}

impl YawTracker {
    pub fn new(s: &BodyState) -> Self {
        YawTracker { last: s.yaw(), total: 0.0 }
    }

    /// Feeds the state after a physics step; returns the unwrapped yaw.
    pub fn update(&mut self, s: &BodyState) -> f64 {
        let now = s.yaw();
        let d = (now - self.last + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        self.total += d;
        self.last = now;
        self.total
    }

    pub fn total(&self) -> f64 {
        self.total
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at_yaw(theta: f64) -> BodyState {
        let h = theta / 2.0;
        BodyState { pos: [0.0; 3], quat: [0.0, h.sin(), 0.0, h.cos()], linvel: [0.0; 3], angvel: [0.0; 3] }
    }

    #[test]
    fn several_turns_are_kept() {
        let mut t = YawTracker::new(&at_yaw(0.0));
        let mut last = 0.0;
        for k in 1..=200 {
            last = t.update(&at_yaw(0.2 * k as f64));
        }
        assert!((last - 40.0).abs() < 1e-4, "{last}");
        let mut t = YawTracker::new(&at_yaw(0.0));
        for k in 1..=100 {
            last = t.update(&at_yaw(-0.3 * k as f64));
        }
        assert!((last + 30.0).abs() < 1e-4, "{last}");
    }
}
