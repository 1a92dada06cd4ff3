//! The statistics behind `check`'s claims: Welch's one-sided t-test on two sets of replicates,
//! with the Student t distribution from the regularised incomplete beta function.

/// Mean and sample standard deviation (`None` for fewer than two values).
fn mean_sd(v: &[f64]) -> (f64, Option<f64>) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let sd = (v.len() > 1).then(|| (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt());
    (m, sd)
}

/// ln Γ(x) for x > 0 (Lanczos, g = 7, nine terms: about 15 digits).
fn ln_gamma(x: f64) -> f64 {
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Γ(x) Γ(1 − x) = π / sin(πx).
        return (std::f64::consts::PI / (std::f64::consts::PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let t = x + 7.5;
    let mut a = C[0];
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// The continued fraction of the incomplete beta function (modified Lentz).
fn beta_fraction(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..=300 {
        let m = m as f64;
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        d = if d.abs() < TINY { TINY } else { d };
        c = 1.0 + aa / c;
        c = if c.abs() < TINY { TINY } else { c };
        d = 1.0 / d;
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        d = if d.abs() < TINY { TINY } else { d };
        c = 1.0 + aa / c;
        c = if c.abs() < TINY { TINY } else { c };
        d = 1.0 / d;
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// The regularised incomplete beta function I_x(a, b).
pub fn incomplete_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let front = (ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln()).exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_fraction(a, b, x) / a
    } else {
        1.0 - front * beta_fraction(b, a, 1.0 - x) / b
    }
}

/// P(T > t) for Student's t with `df` degrees of freedom (any real df > 0).
pub fn t_upper_tail(t: f64, df: f64) -> f64 {
    let tail = 0.5 * incomplete_beta(df / 2.0, 0.5, df / (df + t * t));
    if t >= 0.0 {
        tail
    } else {
        1.0 - tail
    }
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
