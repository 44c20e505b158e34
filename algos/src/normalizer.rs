//! Running mean / variance statistics for observation and value normalization.
//!
//! Batches merge with the parallel-variance rule of Chan et al. (count-weighted, exact: the
//! statistics after several batches equal those of their concatenation). State is `f64`.

/// Per-feature running mean and (population) variance.
#[derive(Debug, Clone, PartialEq)]
pub struct RunningMeanStd {
    /// Per-feature mean.
    pub mean: Vec<f64>,
    /// Per-feature population variance.
    pub var: Vec<f64>,
    /// Number of samples seen.
    pub count: f64,
}

impl RunningMeanStd {
    /// Empty statistics for `dim` features (mean 0, variance 1, count 0).
    pub fn new(dim: usize) -> Self {
        Self {
            mean: vec![0.0; dim],
            var: vec![1.0; dim],
            count: 0.0,
        }
    }

    /// Feature count.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// Merges the rows of `x` (`[n, dim]` row-major) selected by `keep` (all rows if `None`).
    pub fn update(&mut self, x: &[f32], keep: Option<&[bool]>) {
        let d = self.dim();
        if d == 0 {
            return;
        }
        let rows = x
            .chunks_exact(d)
            .enumerate()
            .filter(|(i, _)| keep.is_none_or(|k| k[*i]));
        let (mut n, mut s) = (0.0_f64, vec![0.0_f64; d]);
        for (_, r) in rows.clone() {
            n += 1.0;
            s.iter_mut().zip(r).for_each(|(a, v)| *a += f64::from(*v));
        }
        if n == 0.0 {
            return;
        }
        let bmean: Vec<f64> = s.iter().map(|v| v / n).collect();
        let mut m2 = vec![0.0_f64; d];
        for (_, r) in rows {
            for j in 0..d {
                let dv = f64::from(r[j]) - bmean[j];
                m2[j] += dv * dv;
            }
        }
        let tot = self.count + n;
        for j in 0..d {
            let delta = bmean[j] - self.mean[j];
            let m_a = self.var[j] * self.count;
            let m = m_a + m2[j] + delta * delta * self.count * n / tot;
            self.mean[j] += delta * n / tot;
            self.var[j] = m / tot;
        }
        self.count = tot;
    }

    /// `(x − mean) / sqrt(var + 1e-8)`, clipped to `±clip`, in place on `[n, dim]` rows.
    pub fn normalize(&self, x: &mut [f32], clip: f32) {
        self.normalize_with(x, clip, &[]);
    }

    /// [`RunningMeanStd::normalize`], except that feature `j` with `fixed[j] = Some((centre,
    /// half_width))` becomes `(x − centre) / half_width` whatever the statistics say
    /// (`fixed` may be shorter than a row: the rest use the statistics).
    pub fn normalize_with(&self, x: &mut [f32], clip: f32, fixed: &[Option<(f64, f64)>]) {
        let d = self.dim().max(1);
        let (shift, inv): (Vec<f64>, Vec<f64>) = (0..self.dim())
            .map(|j| match fixed.get(j).copied().flatten() {
                Some((centre, half)) => (centre, 1.0 / half),
                None => (self.mean[j], 1.0 / (self.var[j] + 1e-8).sqrt()),
            })
            .unzip();
        for row in x.chunks_exact_mut(d) {
            for ((v, m), s) in row.iter_mut().zip(&shift).zip(&inv) {
                *v = (((f64::from(*v) - m) * s) as f32).clamp(-clip, clip);
            }
        }
    }
}

/// The fixed scaling of a space's bounded features for [`RunningMeanStd::normalize_with`]:
/// `(centre, half_width)` of each feature whose bounds are both finite, so `[low, high]` maps
/// onto `[−1, 1]` (a zero-width feature, a padding slot, maps to 0); `None` for the others.
pub fn bounds_scaling(low: &[f32], high: &[f32]) -> Vec<Option<(f64, f64)>> {
    low.iter()
        .zip(high)
        .map(|(&l, &h)| {
            let (l, h) = (f64::from(l), f64::from(h));
            (l.is_finite() && h.is_finite()).then(|| {
                let half = (h - l) / 2.0;
                (l + half, if half > 0.0 { half } else { 1.0 })
            })
        })
        .collect()
}

/// Scalar return normalization for the critic (MAPPO's `ValueNorm`, count-weighted).
///
/// The critic regresses normalized returns; values are denormalized before GAE.
#[derive(Debug, Clone, PartialEq)]
pub struct ValueNorm {
    /// Running statistics of the returns.
    pub stats: RunningMeanStd,
}

impl Default for ValueNorm {
    fn default() -> Self {
        Self {
            stats: RunningMeanStd::new(1),
        }
    }
}

impl ValueNorm {
    fn std(&self) -> f64 {
        self.stats.var[0].max(1e-2).sqrt()
    }
    /// `(v − mean) / std` (variance clamped at ≥ 1e-2 as in MAPPO).
    pub fn normalize(&self, v: f32) -> f32 {
        ((f64::from(v) - self.stats.mean[0]) / self.std()) as f32
    }
    /// `v · std + mean`.
    pub fn denormalize(&self, v: f32) -> f32 {
        (f64::from(v) * self.std() + self.stats.mean[0]) as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_scaling_maps_finite_bounds_onto_plus_minus_one() {
        let inf = f32::INFINITY;
        let scaling = bounds_scaling(&[0.0, -inf, -2.0, 0.0, 0.0], &[1.0, inf, 6.0, 0.0, inf]);
        assert_eq!(
            scaling,
            [
                Some((0.5, 0.5)),
                None,
                Some((2.0, 4.0)),
                Some((0.0, 1.0)),
                None
            ]
        );
        let mut s = RunningMeanStd::new(5);
        s.update(&[0.0, 3.0, 1.0, 0.0, 5.0, 0.0, 5.0, 3.0, 0.0, 7.0], None);
        let mut x = vec![1.0, 5.0, 6.0, 0.0, 7.0];
        let mut plain = x.clone();
        s.normalize_with(&mut x, 10.0, &scaling);
        s.normalize(&mut plain, 10.0);
        // Bounded: (1 − 0.5)/0.5, (6 − 2)/4, padding 0; unbounded: the statistics (mean 4,
        // variance 1 for feature 1; mean 6, variance 1 for feature 4), as `normalize` gives.
        assert_eq!(x, [1.0, plain[1], 1.0, 0.0, plain[4]]);
        assert!((plain[1] - 1.0).abs() < 1e-6 && (plain[4] - 1.0).abs() < 1e-6);
    }

    #[test]
    fn batched_updates_equal_the_concatenation() {
        let a: Vec<f32> = vec![1.0, 10.0, 2.0, 20.0, 3.0, 33.0];
        let b: Vec<f32> = vec![-4.0, 0.0, 8.0, 1.0];
        let mut s = RunningMeanStd::new(2);
        s.update(&a, None);
        s.update(&b, None);
        // Column 0: 1,2,3,-4,8 → mean 2, var (1+0+1+36+36)/5 = 14.8.
        assert!((s.mean[0] - 2.0).abs() < 1e-12 && (s.var[0] - 14.8).abs() < 1e-12);
        // Column 1: 10,20,33,0,1 → mean 12.8, var = (7.84+51.84+408.04+163.84+139.24)/5 = 154.16.
        assert!((s.mean[1] - 12.8).abs() < 1e-12 && (s.var[1] - 154.16).abs() < 1e-9);
        assert_eq!(s.count, 5.0);
        let mut x = vec![2.0_f32, 12.8 + 3.0 * 154.16_f32.sqrt()];
        s.normalize(&mut x, 2.5);
        assert!(x[0].abs() < 1e-6 && x[1] == 2.5);
    }

    #[test]
    fn masked_rows_are_skipped_and_value_norm_round_trips() {
        let mut s = RunningMeanStd::new(1);
        s.update(&[1.0, 100.0, 3.0], Some(&[true, false, true]));
        assert_eq!((s.mean[0], s.var[0], s.count), (2.0, 1.0, 2.0));
        let mut vn = ValueNorm::default();
        vn.stats.update(&[-10.0, -30.0], None); // mean -20, var 100
        assert!((vn.normalize(-10.0) - 1.0).abs() < 1e-6);
        assert!((vn.denormalize(vn.normalize(-7.5)) + 7.5).abs() < 1e-5);
        let mut tiny = ValueNorm::default();
        tiny.stats.update(&[5.0, 5.0], None); // var 0 → clamped to 1e-2
        assert!((tiny.normalize(6.0) - 10.0).abs() < 1e-5);
    }
}
