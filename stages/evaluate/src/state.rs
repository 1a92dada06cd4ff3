//! The planar state of an object and how a trajectory is cut or padded to a fixed length.

pub use stage_api::state::{State, OMEGA, VX, VZ, X, YAW, Z};

/// The state at rest where `s` is: same pose, no motion.
pub fn at_rest(s: &State) -> State {
    [0.0, 0.0, 0.0, s[X], s[Z], s[YAW]]
}

/// The first `frames` states of a trajectory; a shorter trajectory is continued with its rest
/// state (the last frame with v = ω = 0), as the simulated object stays where it stopped.
pub fn padded(states: &[State], frames: usize) -> Vec<State> {
    assert!(!states.is_empty(), "a trajectory has at least one frame");
    let mut out: Vec<State> = states.iter().take(frames).copied().collect();
    let rest = at_rest(states.last().expect("non-empty"));
    out.resize(frames, rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn padding_repeats_the_rest_state_and_cutting_keeps_the_start() {
        let traj: Vec<State> = vec![[1.0, 0.0, 2.0, 0.0, 0.0, 0.0], [0.1, 0.0, 0.1, 0.5, 0.2, 0.3]];
        let p = padded(&traj, 4);
        assert_eq!(p.len(), 4);
        assert_eq!(p[1], traj[1]);
        assert_eq!(p[2], [0.0, 0.0, 0.0, 0.5, 0.2, 0.3]);
        assert_eq!(p[3], p[2]);
        let c = padded(&traj, 1);
        assert_eq!(c, vec![traj[0]]);
    }
}
