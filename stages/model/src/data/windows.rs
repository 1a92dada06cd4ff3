//! Windows of consecutive frames cut from a trajectory, padded with the rest state when the
//! trajectory is shorter (as the original: repeat the last frame with v = ω = 0).

use rand::Rng;

use crate::State;

/// Start of a random window of `len` frames: uniform over every start that fits (inclusive), or 0
/// when the trajectory is not longer than the window.
pub fn random_start(frames: usize, len: usize, rng: &mut impl Rng) -> usize {
    if frames <= len {
        0
    } else {
        rng.random_range(0..=frames - len)
    }
}

/// `len` frames from `start`; frames past the end repeat the last frame's pose at rest.
pub fn cut(frames: &[State], start: usize, len: usize) -> Vec<State> {
    let last = *frames.last().expect("trajectories have at least one frame");
    let rest = [0.0, 0.0, 0.0, last[3], last[4], last[5]];
    (start..start + len).map(|i| frames.get(i).copied().unwrap_or(rest)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn short_trajectories_are_padded_at_rest() {
        let f: Vec<State> = vec![[1.0, 0.0, 0.5, 0.0, 0.0, 0.0], [0.2, 0.0, 0.1, 0.3, 0.0, 0.2]];
        let w = cut(&f, 0, 4);
        assert_eq!(w.len(), 4);
        assert_eq!(w[1], f[1]);
        assert_eq!(w[3], [0.0, 0.0, 0.0, 0.3, 0.0, 0.2]);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        assert_eq!(random_start(2, 4, &mut rng), 0);
        let starts: Vec<usize> = (0..200).map(|_| random_start(10, 4, &mut rng)).collect();
        assert_eq!(*starts.iter().max().unwrap(), 6);
        assert_eq!(*starts.iter().min().unwrap(), 0);
    }
}
