//! The ROC curve of flagging a trajectory as fake when its log-likelihood is below a threshold,
//! and the area under it.

/// One operating point: trajectories with log-likelihood below `threshold` are flagged fake.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RocPoint {
    pub threshold: f64,
    /// Fraction of real trajectories flagged.
    pub fpr: f64,
    /// Fraction of fake trajectories flagged.
    pub tpr: f64,
}

/// The curve from (0, 0) to (1, 1), one point per distinct log-likelihood plus the end point.
/// Equal values move together, so ties give diagonal segments (half credit in the area).
pub fn roc(real: &[f64], fake: &[f64]) -> Vec<RocPoint> {
    assert!(!real.is_empty() && !fake.is_empty(), "both classes are needed for a ROC curve");
    let mut all: Vec<(f64, bool)> = real.iter().map(|&l| (l, false)).chain(fake.iter().map(|&l| (l, true))).collect();
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (nr, nf) = (real.len() as f64, fake.len() as f64);
    let (mut flagged_real, mut flagged_fake) = (0usize, 0usize);
    let mut points = Vec::new();
    let mut i = 0;
    while i < all.len() {
        let value = all[i].0;
        points.push(RocPoint { threshold: value, fpr: flagged_real as f64 / nr, tpr: flagged_fake as f64 / nf });
        while i < all.len() && all[i].0 == value {
            if all[i].1 {
                flagged_fake += 1;
            } else {
                flagged_real += 1;
            }
            i += 1;
        }
    }
    points.push(RocPoint { threshold: all[all.len() - 1].0 + 1.0, fpr: 1.0, tpr: 1.0 });
    points
}

/// Trapezoidal area under the curve: the probability that a fake trajectory has the lower
/// likelihood of a random (real, fake) pair, ties counting half.
pub fn auc(points: &[RocPoint]) -> f64 {
    points.windows(2).map(|w| (w[1].fpr - w[0].fpr) * 0.5 * (w[0].tpr + w[1].tpr)).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pairwise definition, computed directly.
    fn pairwise(real: &[f64], fake: &[f64]) -> f64 {
        let mut s = 0.0;
        for r in real {
            for f in fake {
                s += if f < r {
                    1.0
                } else if f == r {
                    0.5
                } else {
                    0.0
                };
            }
        }
        s / (real.len() * fake.len()) as f64
    }

    #[test]
    fn perfect_reversed_and_tied() {
        assert_eq!(auc(&roc(&[1.0, 2.0], &[-1.0, -2.0])), 1.0);
        assert_eq!(auc(&roc(&[-1.0, -2.0], &[1.0, 2.0])), 0.0);
        assert_eq!(auc(&roc(&[0.0, 0.0], &[0.0])), 0.5);
    }

    #[test]
    fn matches_the_pairwise_probability_with_ties() {
        let real = [-1.0, -2.0, -2.0, -3.5, 0.5];
        let fake = [-2.0, -4.0, -3.5, -0.5];
        // 13.5 of the 20 pairs have the fake lower (ties half).
        assert_eq!(pairwise(&real, &fake), 13.5 / 20.0);
        assert!((auc(&roc(&real, &fake)) - 13.5 / 20.0).abs() < 1e-12);
    }

    #[test]
    fn curve_runs_from_origin_to_corner_monotonically() {
        let pts = roc(&[-1.0, -2.0, 3.0], &[-2.0, -5.0]);
        assert_eq!((pts[0].fpr, pts[0].tpr), (0.0, 0.0));
        let last = pts[pts.len() - 1];
        assert_eq!((last.fpr, last.tpr), (1.0, 1.0));
        assert!(pts.windows(2).all(|w| w[1].fpr >= w[0].fpr && w[1].tpr >= w[0].tpr && w[1].threshold > w[0].threshold));
    }
}
