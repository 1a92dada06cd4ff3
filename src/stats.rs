//! The statistics behind `check`'s claims: Welch's one-sided t-test on two sets of replicates,
//! with the Student t distribution of `stage_api::student`.

use stage_api::student::t_upper_tail;

/// Mean and sample standard deviation (`None` for fewer than two values).
fn mean_sd(v: &[f64]) -> (f64, Option<f64>) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let sd = (v.len() > 1).then(|| (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt());
    (m, sd)
}

/// Welch's test of "mean(a) is not less than mean(b)": the one-sided p-value of mean(a) < mean(b).
/// A side with a single value is taken as exact (a deterministic model such as the physics
/// baseline, which has no seed to replicate), and the other side's mean is tested against it by
/// the one-sample t-test, Welch's limit for a side without spread. `None` when both sides have a
/// single value, or when neither varies.
pub fn welch_less(a: &[f64], b: &[f64]) -> Option<f64> {
    if a.is_empty() || b.is_empty() || (a.len() < 2 && b.len() < 2) {
        return None;
    }
    let ((ma, sa), (mb, sb)) = (mean_sd(a), mean_sd(b));
    let var = |sd: Option<f64>, n: usize| sd.map_or(0.0, |s| s * s / n as f64);
    let (va, vb) = (var(sa, a.len()), var(sb, b.len()));
    let se2 = va + vb;
    if se2 <= 0.0 {
        return None;
    }
    let t = (mb - ma) / se2.sqrt();
    // A single value contributes no variance and no degrees of freedom.
    let dof = |v: f64, n: usize| if n > 1 { v * v / (n as f64 - 1.0) } else { 0.0 };
    let df = se2 * se2 / (dof(va, a.len()) + dof(vb, b.len()));
    Some(t_upper_tail(t, df))
}

/// Holm–Bonferroni adjusted p-values of one family of claims, in the order given: the k-th
/// smallest raw p times the number of claims not yet rejected (m − k + 1), made non-decreasing in
/// that order and capped at 1. A claim holds at level α when its adjusted p is below α, which
/// bounds the chance of any false claim in the family by α.
pub fn holm(raw: &[f64]) -> Vec<f64> {
    let m = raw.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| raw[a].total_cmp(&raw[b]));
    let mut adjusted = vec![1.0; m];
    let mut running = 0f64;
    for (k, &i) in order.iter().enumerate() {
        running = running.max(((m - k) as f64 * raw[i]).min(1.0));
        adjusted[i] = running;
    }
    adjusted
}

#[cfg(test)]
mod tests {
    use super::*;
    use stage_api::student::ln_gamma;

    #[test]
    fn the_t_distribution_matches_its_tables() {
        // One-sided critical values: t(0.95; 1) = 6.314, t(0.95; 4) = 2.132, t(0.975; 10) = 2.228.
        assert!((t_upper_tail(6.313_752, 1.0) - 0.05).abs() < 1e-6);
        assert!((t_upper_tail(2.131_847, 4.0) - 0.05).abs() < 1e-6);
        assert!((t_upper_tail(2.228_139, 10.0) - 0.025).abs() < 1e-6);
        assert!((t_upper_tail(0.0, 3.0) - 0.5).abs() < 1e-12);
        assert!((t_upper_tail(-2.131_847, 4.0) - 0.95).abs() < 1e-6);
        // df = 1 is the Cauchy distribution: P(T > t) = 1/2 − atan(t)/π.
        for t in [0.3, 1.0, 4.0] {
            assert!((t_upper_tail(t, 1.0) - (0.5 - f64::atan(t) / std::f64::consts::PI)).abs() < 1e-10);
        }
        assert!((ln_gamma(5.0) - 24f64.ln()).abs() < 1e-12);
        assert!((ln_gamma(0.5) - std::f64::consts::PI.sqrt().ln()).abs() < 1e-12);
    }

    #[test]
    fn welch_is_one_sided_and_needs_two_replicates() {
        let a = [1.0, 1.2, 0.9];
        let b = [2.0, 2.3, 1.9];
        // By hand: t = 1.0333 / 0.14907 = 6.93, df = 3.67, so p is of the order of 0.001.
        let p = welch_less(&a, &b).unwrap();
        assert!(p > 0.0002 && p < 0.003, "{p}");
        let q = welch_less(&b, &a).unwrap();
        assert!((p + q - 1.0).abs() < 1e-12, "the two directions add to one");
        assert!(welch_less(&a[..1], &b[..1]).is_none());
        assert!(welch_less(&[1.0, 1.0], &[1.0, 1.0]).is_none());
        // One exact value against three: the one-sample t-test. By hand, b's mean 2.0667 and
        // sd 0.2082 against 1.9: t = 0.1667 / 0.1202 = 1.387 with 2 degrees of freedom, so
        // P(T > t) = 0.15 (t = 1.386 is the 85 % point of t with 2 degrees of freedom).
        let p = welch_less(&[1.9], &b).unwrap();
        assert!((p - 0.15).abs() < 0.002, "{p}");
        let q = welch_less(&b, &[1.9]).unwrap();
        assert!((p + q - 1.0).abs() < 1e-12);
    }

    #[test]
    fn holm_multiplies_the_kth_smallest_by_the_claims_left_and_keeps_the_order() {
        let adj = holm(&[0.01, 0.04, 0.03, 0.005]);
        let want = [0.03, 0.06, 0.06, 0.02];
        for (a, w) in adj.iter().zip(want) {
            assert!((a - w).abs() < 1e-12, "{adj:?}");
        }
        assert_eq!(holm(&[0.7, 0.9]), vec![1.0, 1.0]);
        assert_eq!(holm(&[0.02]), vec![0.02]);
        assert!(holm(&[]).is_empty());
    }
}
