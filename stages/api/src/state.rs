//! The planar state of an object sliding on the ground, as every stage that reads or predicts
//! motion holds it.

/// `[vx, vz, omega, x, z, yaw]`: m/s, m/s, rad/s, m, m, rad (y up, yaw about +y, unwrapped).
pub type State = [f64; 6];

/// Indices into a [`State`].
pub const VX: usize = 0;
pub const VZ: usize = 1;
pub const OMEGA: usize = 2;
pub const X: usize = 3;
pub const Z: usize = 4;
pub const YAW: usize = 5;
