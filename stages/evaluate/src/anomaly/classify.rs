//! A likelihood threshold chosen for balanced accuracy, and the confusion matrix it gives.
//! A trajectory is classified real when its log-likelihood is at least the threshold.

use serde::Serialize;

/// The threshold maximising balanced accuracy (mean of the real and fake hit rates) on the given
/// log-likelihoods, and that accuracy. Candidates are the midpoints between neighbouring distinct
/// values and one step beyond either end; of equally good ones the lowest is taken.
pub fn best_threshold(real: &[f64], fake: &[f64]) -> (f64, f64) {
    assert!(!real.is_empty() && !fake.is_empty(), "both classes are needed to choose a threshold");
    let mut values: Vec<f64> = real.iter().chain(fake).copied().collect();
    values.sort_by(f64::total_cmp);
    values.dedup();
    let (lo, hi) = (values[0], values[values.len() - 1]);
    let mut candidates = vec![lo - 1.0];
    candidates.extend(values.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    candidates.push(hi + 1.0);
    let mut best = (candidates[0], f64::NEG_INFINITY);
    for &t in &candidates {
        let acc = Confusion::of(real, fake, t).balanced_accuracy();
        if acc > best.1 {
            best = (t, acc);
        }
    }
    best
}

/// Counts of a classification at a threshold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Confusion {
    pub real_as_real: usize,
    pub real_as_fake: usize,
    pub fake_as_real: usize,
    pub fake_as_fake: usize,
}

/// The confusion matrix in per cent of each true class, as in the report's Table 4.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ConfusionPct {
    pub real_classified_real_pct: f64,
    pub real_classified_fake_pct: f64,
    pub fake_classified_real_pct: f64,
    pub fake_classified_fake_pct: f64,
}

impl Confusion {
    pub fn of(real: &[f64], fake: &[f64], threshold: f64) -> Confusion {
        let real_as_real = real.iter().filter(|&&l| l >= threshold).count();
        let fake_as_real = fake.iter().filter(|&&l| l >= threshold).count();
        Confusion { real_as_real, real_as_fake: real.len() - real_as_real, fake_as_real, fake_as_fake: fake.len() - fake_as_real }
    }

    pub fn balanced_accuracy(&self) -> f64 {
        let real = self.real_as_real as f64 / (self.real_as_real + self.real_as_fake) as f64;
        let fake = self.fake_as_fake as f64 / (self.fake_as_real + self.fake_as_fake) as f64;
        0.5 * (real + fake)
    }

    pub fn pct(&self) -> ConfusionPct {
        let pct = |n: usize, of: usize| 100.0 * n as f64 / of as f64;
        let (nr, nf) = (self.real_as_real + self.real_as_fake, self.fake_as_real + self.fake_as_fake);
        ConfusionPct {
            real_classified_real_pct: pct(self.real_as_real, nr),
            real_classified_fake_pct: pct(self.real_as_fake, nr),
            fake_classified_real_pct: pct(self.fake_as_real, nf),
            fake_classified_fake_pct: pct(self.fake_as_fake, nf),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn separable_classes_get_a_threshold_between_them() {
        let (t, acc) = best_threshold(&[-1.0, -2.0, -3.0], &[-10.0, -12.0]);
        assert_eq!(t, -6.5);
        assert_eq!(acc, 1.0);
    }

    #[test]
    fn overlapping_classes_get_the_best_balanced_cut() {
        // real: -1 -2 -5; fake: -4 -6 -7 -8. Cut at -3: real 2/3 right, fake 4/4 -> 0.8333;
        // cut at -5.5: real 3/3, fake 3/4 -> 0.875 (best); cut at -4.5: 2/3 and 3/4 -> 0.7083.
        let (t, acc) = best_threshold(&[-1.0, -2.0, -5.0], &[-4.0, -6.0, -7.0, -8.0]);
        assert_eq!(t, -5.5);
        assert!((acc - 0.875).abs() < 1e-12);
    }

    #[test]
    fn balanced_accuracy_is_not_fooled_by_class_sizes() {
        // Nine real at 0, one fake at 0 and one fake at -1: calling everything real scores 0.5
        // balanced (plain accuracy would be 10/11); the cut at -0.5 scores 0.75.
        let real = [0.0; 9];
        let (t, acc) = best_threshold(&real, &[0.0, -1.0]);
        assert_eq!(t, -0.5);
        assert_eq!(acc, 0.75);
    }

    #[test]
    fn confusion_in_per_cent() {
        let c = Confusion::of(&[1.0, 2.0, 3.0, -1.0], &[-5.0, 1.5], 0.0);
        assert_eq!(c, Confusion { real_as_real: 3, real_as_fake: 1, fake_as_real: 1, fake_as_fake: 1 });
        let p = c.pct();
        assert_eq!((p.real_classified_real_pct, p.real_classified_fake_pct), (75.0, 25.0));
        assert_eq!((p.fake_classified_real_pct, p.fake_classified_fake_pct), (50.0, 50.0));
    }
}
