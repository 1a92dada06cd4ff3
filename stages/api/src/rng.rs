//! Seeded random streams: one independent ChaCha stream per (seed, purpose, index), so results
//! never depend on the order in which parallel work is done.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The random stream for item `index` of `purpose` under `seed`.
pub fn stream(seed: u64, purpose: &str, index: u64) -> ChaCha8Rng {
    let mut h = blake3::Hasher::new();
    h.update(&seed.to_le_bytes());
    h.update(&(purpose.len() as u64).to_le_bytes());
    h.update(purpose.as_bytes());
    h.update(&index.to_le_bytes());
    ChaCha8Rng::from_seed(*h.finalize().as_bytes())
}

/// A 64-bit seed derived from a parent seed and a label (e.g. the stage seed from the manifest
/// seed and the stage name).
pub fn derive_seed(seed: u64, label: &str) -> u64 {
    let mut h = blake3::Hasher::new();
    h.update(&seed.to_le_bytes());
    h.update(label.as_bytes());
    u64::from_le_bytes(h.finalize().as_bytes()[..8].try_into().unwrap())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: u64 = stream(1, "sim", 3).random();
        let b: u64 = stream(1, "sim", 3).random();
        let c: u64 = stream(1, "sim", 4).random();
        let d: u64 = stream(2, "sim", 3).random();
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_ne!(a, d);
        assert_ne!(derive_seed(1, "a"), derive_seed(1, "b"));
    }
}
