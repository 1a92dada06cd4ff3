//! Error measures between predicted and simulated states, in the report's units (cm, degrees).

use crate::state::{State, VX, VZ, X, YAW, Z};

/// Centimetres per metre: states are in metres, the report's tables in centimetres.
pub const CM_PER_M: f64 = 100.0;

/// Seconds between two recorded frames (10 physics steps at 60 Hz).
pub const FRAME_DT_S: f64 = 10.0 / 60.0;

pub fn m_to_cm(m: f64) -> f64 {
    m * CM_PER_M
}

pub fn rad_to_deg(rad: f64) -> f64 {
    rad.to_degrees()
}

/// Time of a frame index, seconds.
pub fn frame_time_s(frame: usize) -> f64 {
    frame as f64 * FRAME_DT_S
}

/// Euclidean distance between the two positions in the x–z plane, cm.
pub fn position_error_cm(pred: &State, truth: &State) -> f64 {
    m_to_cm((pred[X] - truth[X]).hypot(pred[Z] - truth[Z]))
}

/// Mean of |Δx| and |Δz|, cm: the per-coordinate absolute error the original code used for its
/// single-step position error.
pub fn coordinate_error_cm(pred: &State, truth: &State) -> f64 {
    m_to_cm(((pred[X] - truth[X]).abs() + (pred[Z] - truth[Z]).abs()) / 2.0)
}

/// Absolute yaw difference, degrees. Yaw is unwrapped (integrated), so no wrapping is applied:
/// three whole turns too many is an error of 1080°, not 0°.
pub fn yaw_error_deg(pred_yaw: f64, truth_yaw: f64) -> f64 {
    rad_to_deg((pred_yaw - truth_yaw).abs())
}

/// Position (cm) and yaw (deg) errors of one state.
pub fn state_errors(pred: &State, truth: &State) -> (f64, f64) {
    (position_error_cm(pred, truth), yaw_error_deg(pred[YAW], truth[YAW]))
}

/// Errors of each state of a rollout against the truth of the same length.
pub fn per_step_errors(pred: &[State], truth: &[State]) -> Vec<(f64, f64)> {
    assert_eq!(pred.len(), truth.len(), "rollout and truth differ in length");
    pred.iter().zip(truth).map(|(p, t)| state_errors(p, t)).collect()
}

/// Multi-step error as the report defines it: the error of the state at `horizon`.
pub fn final_errors(pred: &[State], truth: &[State], horizon: usize) -> (f64, f64) {
    state_errors(&pred[horizon], &truth[horizon])
}

/// Multi-step error as the original code computed it: the mean over states 0..=horizon, the
/// initial state (error 0) included.
pub fn average_errors(pred: &[State], truth: &[State], horizon: usize) -> (f64, f64) {
    mean_pairs(per_step_errors(&pred[..=horizon], &truth[..=horizon]).into_iter())
}

/// Single-step errors over the first `horizon` transitions of a teacher-forced pass, where
/// `next[t]` predicts `truth[t + 1]`: (Euclidean position cm, per-coordinate position cm, yaw deg).
pub fn single_errors(next: &[State], truth: &[State], horizon: usize) -> (f64, f64, f64) {
    assert!(next.len() >= horizon && truth.len() > horizon, "teacher-forced pass shorter than the horizon");
    let n = horizon as f64;
    let (mut pos, mut coord, mut rot) = (0.0, 0.0, 0.0);
    for t in 0..horizon {
        pos += position_error_cm(&next[t], &truth[t + 1]);
        coord += coordinate_error_cm(&next[t], &truth[t + 1]);
        rot += yaw_error_deg(next[t][YAW], truth[t + 1][YAW]);
    }
    (pos / n, coord / n, rot / n)
}

/// Position and yaw errors of a directly predicted rest pose `[x, z, yaw]` against the rest state.
pub fn rest_errors(pred: [f64; 3], rest: &State) -> (f64, f64) {
    (m_to_cm((pred[0] - rest[X]).hypot(pred[1] - rest[Z])), yaw_error_deg(pred[2], rest[YAW]))
}

/// Linear speed of a state, m/s.
pub fn speed(s: &State) -> f64 {
    s[VX].hypot(s[VZ])
}

fn mean_pairs(it: impl ExactSizeIterator<Item = (f64, f64)>) -> (f64, f64) {
    let n = it.len() as f64;
    let (a, b) = it.fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
    (a / n, b / n)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9 * b.abs().max(1.0)
    }

    /// A straight slide at 0.6 m/s along x with a slow spin, frame by frame.
    fn slide(frames: usize) -> Vec<State> {
        (0..frames).map(|i| [0.6, 0.0, 0.3, 0.1 * i as f64, 0.0, 0.05 * i as f64]).collect()
    }

    /// The same slide with position off by (3 cm, 4 cm) and yaw off by 0.1 rad from frame 1 on.
    fn offset(truth: &[State]) -> Vec<State> {
        truth.iter().enumerate().map(|(i, s)| if i == 0 { *s } else { [s[0], s[1], s[2], s[3] + 0.03, s[4] + 0.04, s[5] + 0.1] }).collect()
    }

    #[test]
    fn unit_conversions() {
        assert!(close(m_to_cm(0.0123), 1.23));
        assert!(close(rad_to_deg(std::f64::consts::PI), 180.0));
        assert!(close(frame_time_s(6), 1.0));
        assert!(close(frame_time_s(40), 40.0 / 6.0));
    }

    #[test]
    fn known_offset_gives_known_errors() {
        let truth = slide(26);
        let pred = offset(&truth);
        // |(3, 4)| cm = 5 cm; 0.1 rad = 5.729578 deg.
        let (pos, rot) = final_errors(&pred, &truth, 25);
        assert!(close(pos, 5.0), "{pos}");
        assert!(close(rot, 0.1f64.to_degrees()), "{rot}");
        assert!(close(rot, 5.729_577_951_308_232), "{rot}");
        // The original code's average includes t = 0 (error 0): 25 of 26 states are off.
        let (apos, arot) = average_errors(&pred, &truth, 25);
        assert!(close(apos, 5.0 * 25.0 / 26.0), "{apos}");
        assert!(close(arot, 0.1f64.to_degrees() * 25.0 / 26.0), "{arot}");
        // A shorter horizon sees only its own prefix.
        let (apos15, _) = average_errors(&pred, &truth, 15);
        assert!(close(apos15, 5.0 * 15.0 / 16.0), "{apos15}");
    }

    #[test]
    fn single_step_errors_compare_each_prediction_with_the_next_frame() {
        let truth = slide(16);
        // Predictions of frames 1..=15, each off by (3 cm, 4 cm) and 0.1 rad.
        let next: Vec<State> = offset(&truth)[1..].to_vec();
        let (pos, coord, rot) = single_errors(&next, &truth, 15);
        assert!(close(pos, 5.0), "{pos}");
        assert!(close(coord, 3.5), "{coord}");
        assert!(close(rot, 0.1f64.to_degrees()), "{rot}");
        // Off only at the last step: a fifteenth of the error.
        let mut next = truth[1..].to_vec();
        next[14][3] += 0.15;
        let (pos, coord, _) = single_errors(&next, &truth, 15);
        assert!(close(pos, 1.0), "{pos}");
        assert!(close(coord, 0.5), "{coord}");
    }

    #[test]
    fn yaw_is_not_wrapped() {
        let ten = 10f64.to_radians();
        let three_turns = 3.0 * std::f64::consts::TAU;
        assert!(close(yaw_error_deg(three_turns + ten, ten), 1080.0));
        assert!(close(yaw_error_deg(ten, three_turns + ten), 1080.0));
        assert!(close(yaw_error_deg(-ten, ten), 20.0));
        assert!(close(yaw_error_deg(std::f64::consts::TAU - ten, -ten), 360.0));
    }

    #[test]
    fn rest_pose_errors() {
        let rest: State = [0.0, 0.0, 0.0, 1.0, -2.0, 4.0];
        let (pos, rot) = rest_errors([1.06, -2.08, 4.0 - 0.5f64.to_radians()], &rest);
        assert!(close(pos, 10.0), "{pos}");
        assert!(close(rot, 0.5), "{rot}");
    }

    #[test]
    fn per_step_errors_grow_with_the_drift() {
        let truth = slide(4);
        let pred: Vec<State> = truth.iter().enumerate().map(|(i, s)| [s[0], s[1], s[2], s[3] + 0.01 * i as f64, s[4], s[5]]).collect();
        let e = per_step_errors(&pred, &truth);
        let pos: Vec<f64> = e.iter().map(|p| p.0).collect();
        for (got, want) in pos.iter().zip([0.0, 1.0, 2.0, 3.0]) {
            assert!(close(*got, want), "{pos:?}");
        }
    }

    #[test]
    fn speed_is_the_planar_norm() {
        assert!(close(speed(&[0.3, 0.4, 9.0, 0.0, 0.0, 0.0]), 0.5));
    }
}
