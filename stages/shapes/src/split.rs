//! The object split: a seeded shuffle puts a fraction of the objects in test, a fraction of the
//! rest in val, and the others in train; a family of one object is split by simulation instead.

use rand::seq::SliceRandom;
use stage_api::schema::{ANY, TEST, TRAIN, VAL};

/// How many of `n` items a fraction takes: rounded, but at least one when the fraction is
/// positive and at least one item would be left over.
fn share(n: usize, fraction: f64) -> usize {
    if fraction <= 0.0 || n < 2 {
        return 0;
    }
    ((n as f64 * fraction).round() as usize).clamp(1, n - 1)
}

/// The split of each of `n` objects, in object order.
pub fn split_objects(n: usize, test_fraction: f64, val_fraction: f64, seed: u64) -> Vec<&'static str> {
    if n == 1 {
        return vec![ANY];
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.shuffle(&mut stage_api::rng::stream(seed, "split", 0));
    let n_test = share(n, test_fraction);
    let n_val = share(n - n_test, val_fraction);
    let mut out = vec![TRAIN; n];
    for (rank, &i) in order.iter().enumerate() {
        out[i] = if rank < n_test {
            TEST
        } else if rank < n_test + n_val {
            VAL
        } else {
            TRAIN
        };
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn counts(s: &[&str]) -> [usize; 3] {
        [TRAIN, VAL, TEST].map(|k| s.iter().filter(|&&x| x == k).count())
    }

    #[test]
    fn report_family_sizes_split_as_expected() {
        assert_eq!(counts(&split_objects(200, 0.2, 0.1, 1)), [144, 16, 40]);
        assert_eq!(counts(&split_objects(37, 0.2, 0.1, 1)), [27, 3, 7]);
        assert_eq!(counts(&split_objects(47, 0.2, 0.1, 1)), [34, 4, 9]);
        assert_eq!(split_objects(1, 0.2, 0.1, 1), vec![ANY]);
        assert_eq!(counts(&split_objects(2, 0.2, 0.1, 1)), [1, 0, 1]);
        assert_eq!(counts(&split_objects(5, 0.0, 0.0, 1)), [5, 0, 0]);
    }

    #[test]
    fn the_shuffle_follows_the_seed() {
        assert_eq!(split_objects(50, 0.2, 0.1, 3), split_objects(50, 0.2, 0.1, 3));
        assert_ne!(split_objects(50, 0.2, 0.1, 3), split_objects(50, 0.2, 0.1, 4));
    }
}
