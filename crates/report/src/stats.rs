//! Aggregate statistics over seeds: mean with a Student-t 95 % interval, and the
//! interquartile mean (IQM) with a percentile-bootstrap interval as rliable recommends.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Mean and the half-width of its two-sided 95 % confidence interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanCi {
    /// Sample mean.
    pub mean: f64,
    /// Half-width `t(0.975, n-1) · s / √n`; `None` for fewer than two samples.
    pub half_width: Option<f64>,
    /// Number of samples.
    pub n: usize,
}

/// Mean ± Student-t 95 % interval of `xs` (non-finite values are ignored).
pub fn mean_ci95(xs: &[f64]) -> Option<MeanCi> {
    let xs: Vec<f64> = xs.iter().copied().filter(|x| x.is_finite()).collect();
    let n = xs.len();
    if n == 0 {
        return None;
    }
    let mean = xs.iter().sum::<f64>() / n as f64;
    let half_width = (n > 1).then(|| {
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        student_t_quantile(0.975, (n - 1) as f64) * (var / n as f64).sqrt()
    });
    Some(MeanCi {
        mean,
        half_width,
        n,
    })
}

/// Interquartile mean: the mean of the middle 50 % (25 % trimmed from each end,
/// fractional observations weighted, as `scipy.stats.trim_mean(x, 0.25)` for n divisible by 4).
pub fn iqm(xs: &[f64]) -> Option<f64> {
    let mut v: Vec<f64> = xs.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len() as f64;
    let (lo, hi) = (0.25 * n, 0.75 * n);
    let mut sum = 0.0;
    for (i, x) in v.iter().enumerate() {
        let (a, b) = (i as f64, i as f64 + 1.0);
        let weight = (b.min(hi) - a.max(lo)).max(0.0);
        sum += weight * x;
    }
    Some(sum / (hi - lo))
}

/// IQM with a 95 % percentile-bootstrap interval (`resamples` draws, seeded).
pub fn iqm_bootstrap_ci(xs: &[f64], resamples: usize, seed: u64) -> Option<(f64, f64, f64)> {
    let point = iqm(xs)?;
    let v: Vec<f64> = xs.iter().copied().filter(|x| x.is_finite()).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut stats: Vec<f64> = (0..resamples.max(1))
        .filter_map(|_| {
            let sample: Vec<f64> = (0..v.len())
                .map(|_| v[rng.random_range(0..v.len())])
                .collect();
            iqm(&sample)
        })
        .collect();
    stats.sort_by(f64::total_cmp);
    let at = |q: f64| stats[((q * (stats.len() - 1) as f64).round() as usize).min(stats.len() - 1)];
    Some((point, at(0.025), at(0.975)))
}

/// Quantile of Student's t distribution with `df` degrees of freedom (bisection on the CDF).
pub fn student_t_quantile(p: f64, df: f64) -> f64 {
    let (mut lo, mut hi) = (-1e3, 1e3);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if student_t_cdf(mid, df) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// CDF of Student's t: `1 − ½ I_{ν/(ν+t²)}(ν/2, ½)` for t ≥ 0, symmetric below.
pub fn student_t_cdf(t: f64, df: f64) -> f64 {
    let tail = 0.5 * incomplete_beta(df / (df + t * t), 0.5 * df, 0.5);
    if t >= 0.0 { 1.0 - tail } else { tail }
}

/// Regularized incomplete beta function I_x(a, b) (continued fraction, modified Lentz).
fn incomplete_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    if x < (a + 1.0) / (a + b + 2.0) {
        ln_front.exp() * beta_fraction(x, a, b) / a
    } else {
        1.0 - ln_front.exp() * beta_fraction(1.0 - x, b, a) / b
    }
}

fn beta_fraction(x: f64, a: f64, b: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    d = if d.abs() < TINY { TINY } else { d };
    d = 1.0 / d;
    let mut h = d;
    for m in 1..300 {
        let m = m as f64;
        let m2 = 2.0 * m;
        for aa in [
            m * (b - m) * x / ((qam + m2) * (a + m2)),
            -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2)),
        ] {
            d = 1.0 + aa * d;
            d = if d.abs() < TINY { TINY } else { d };
            c = 1.0 + aa / c;
            c = if c.abs() < TINY { TINY } else { c };
            d = 1.0 / d;
            h *= d * c;
        }
        if (d * c - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// ln Γ(x) for x > 0 (Lanczos, g = 7, 9 terms).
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
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let t = x + 7.5;
    let series = C[1..]
        .iter()
        .enumerate()
        .fold(C[0], |acc, (i, c)| acc + c / (x + i as f64 + 1.0));
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + series.ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_quantiles_match_published_tables() {
        // Two-sided 95 % critical values from standard t tables.
        for (df, expected) in [
            (1.0, 12.706),
            (2.0, 4.303),
            (4.0, 2.776),
            (10.0, 2.228),
            (30.0, 2.042),
        ] {
            let q = student_t_quantile(0.975, df);
            assert!((q - expected).abs() < 1e-3, "df {df}: {q} vs {expected}");
        }
        assert!(
            (student_t_quantile(0.975, 1e6) - 1.95996).abs() < 1e-4,
            "normal limit"
        );
    }

    #[test]
    fn t_cdf_with_one_dof_is_the_cauchy_cdf() {
        for t in [-3.0, -0.5, 0.0, 0.7, 4.0] {
            let cauchy = 0.5 + f64::atan(t) / std::f64::consts::PI;
            assert!((student_t_cdf(t, 1.0) - cauchy).abs() < 1e-12, "t={t}");
        }
    }

    #[test]
    fn ln_gamma_matches_factorials_and_sqrt_pi() {
        assert!((ln_gamma(5.0) - 24f64.ln()).abs() < 1e-12);
        assert!((ln_gamma(0.5) - std::f64::consts::PI.sqrt().ln()).abs() < 1e-12);
    }

    #[test]
    fn mean_ci_by_hand() {
        // xs = 1, 2, 3: mean 2, s = 1, half-width = 4.303 / √3.
        let ci = mean_ci95(&[1.0, 2.0, 3.0]).unwrap();
        assert_eq!(ci.mean, 2.0);
        assert!((ci.half_width.unwrap() - 4.302_652_7 / 3f64.sqrt()).abs() < 1e-5);
        assert_eq!(mean_ci95(&[5.0]).unwrap().half_width, None);
        assert!(mean_ci95(&[f64::NAN]).is_none());
    }

    #[test]
    fn iqm_by_hand() {
        // n = 8: drop two from each end, mean of 3, 4, 5, 6.
        assert_eq!(iqm(&[8.0, 1.0, 7.0, 2.0, 6.0, 3.0, 5.0, 4.0]), Some(4.5));
        // n = 5: bounds 1.25..3.75 of sorted [1, 2, 3, 4, 100]: (0.75·2 + 3 + 0.75·4) / 2.5 = 3.
        assert_eq!(iqm(&[100.0, 1.0, 2.0, 3.0, 4.0]), Some(3.0));
    }

    #[test]
    fn bootstrap_interval_contains_the_point_and_is_seeded() {
        let xs: Vec<f64> = (0..20).map(|i| (i as f64 * 0.37).sin()).collect();
        let (point, lo, hi) = iqm_bootstrap_ci(&xs, 500, 7).unwrap();
        assert!(lo <= point && point <= hi, "{lo} {point} {hi}");
        assert_eq!(iqm_bootstrap_ci(&xs, 500, 7), iqm_bootstrap_ci(&xs, 500, 7));
        let (_, lo1, hi1) = iqm_bootstrap_ci(&[2.0; 6], 100, 1).unwrap();
        assert_eq!((lo1, hi1), (2.0, 2.0));
    }
}
