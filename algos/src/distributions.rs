//! Diagonal Gaussian policy distribution with a state-independent log standard deviation.
//!
//! `log π(a) = Σᵢ [−(aᵢ − μᵢ)² / (2σᵢ²) − log σᵢ − ½ log 2π]`,
//! `H = Σᵢ [½ + ½ log 2π + log σᵢ]`,
//! `KL(old ‖ new) = Σᵢ [log(σᵢⁿ/σᵢᵒ) + (σᵢᵒ² + (μᵢᵒ − μᵢⁿ)²) / (2σᵢⁿ²) − ½]`.

use candle_core::Tensor;
use rand::Rng;
use rand_distr::StandardNormal;

use crate::error::Result;

/// `½ log 2π`.
pub const HALF_LOG_2PI: f64 = 0.918_938_533_204_672_7;

/// Log-probabilities `[B]` of `actions` `[B, A]` under `N(mean [B, A], exp(log_std [A])²)`.
pub fn log_prob(actions: &Tensor, mean: &Tensor, log_std: &Tensor) -> Result<Tensor> {
    let z = actions.sub(mean)?.broadcast_div(&log_std.exp()?)?;
    let per_dim = (z.sqr()? * -0.5)?.broadcast_sub(log_std)?;
    let a = log_std.dim(0)? as f64;
    Ok((per_dim.sum(1)? - a * HALF_LOG_2PI)?)
}

/// Entropy (a scalar tensor) of the Gaussian with `log_std` `[A]`.
pub fn entropy(log_std: &Tensor) -> Result<Tensor> {
    let a = log_std.dim(0)? as f64;
    Ok((log_std.sum_all()? + a * (0.5 + HALF_LOG_2PI))?)
}

/// Log-probability of one action (plain slices, for rollouts).
pub fn log_prob_raw(action: &[f32], mean: &[f32], log_std: &[f32]) -> f32 {
    let mut s = 0.0_f64;
    for ((a, m), ls) in action.iter().zip(mean).zip(log_std) {
        let z = f64::from(a - m) / f64::from(*ls).exp();
        s += -0.5 * z * z - f64::from(*ls) - HALF_LOG_2PI;
    }
    s as f32
}

/// Writes `mean + exp(log_std) · ε`, `ε ~ N(0, I)`, into `out`.
pub fn sample_raw(mean: &[f32], log_std: &[f32], rng: &mut impl Rng, out: &mut [f32]) {
    for ((o, m), ls) in out.iter_mut().zip(mean).zip(log_std) {
        let eps: f32 = rng.sample(StandardNormal);
        *o = m + ls.exp() * eps;
    }
}

/// `KL(old ‖ new)` of two diagonal Gaussians (plain slices).
pub fn kl_raw(mu_old: &[f32], ls_old: &[f32], mu_new: &[f32], ls_new: &[f32]) -> f64 {
    let mut kl = 0.0;
    for i in 0..mu_old.len() {
        let (lo, ln) = (f64::from(ls_old[i]), f64::from(ls_new[i]));
        let d = f64::from(mu_old[i] - mu_new[i]);
        kl += ln - lo + ((2.0 * lo).exp() + d * d) / (2.0 * (2.0 * ln).exp()) - 0.5;
    }
    kl
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_core::Device;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn log_prob_and_entropy_match_closed_forms() -> Result<()> {
        let dev = Device::Cpu;
        // Hand-computed: a = (0.5, -1), μ = (0, 0), σ = (1, e^0.5).
        // log p = [-0.125 - 0 - 0.918939] + [-0.5·(1/e) - 0.5 - 0.918939] = -2.645817
        let a = Tensor::new(&[[0.5_f32, -1.0]], &dev)?;
        let mu = Tensor::new(&[[0.0_f32, 0.0]], &dev)?;
        let ls = Tensor::new(&[0.0_f32, 0.5], &dev)?;
        let lp = log_prob(&a, &mu, &ls)?.to_vec1::<f32>()?[0];
        let want = -0.125 - 0.918_938_5 - 0.5 * (-1.0_f64).exp() - 0.5 - 0.918_938_5;
        assert!((f64::from(lp) - want).abs() < 1e-6, "{lp} vs {want}");
        assert!((log_prob_raw(&[0.5, -1.0], &[0.0, 0.0], &[0.0, 0.5]) as f64 - want).abs() < 1e-6);
        // H = 2·(0.5 + 0.918939) + 0.5 = 3.337877
        let h = entropy(&ls)?.to_scalar::<f32>()?;
        assert!((f64::from(h) - 3.337_877_07).abs() < 1e-6, "{h}");
        Ok(())
    }

    #[test]
    fn kl_is_zero_for_equal_and_matches_formula() {
        assert_eq!(kl_raw(&[0.3], &[0.1], &[0.3], &[0.1]), 0.0);
        // KL(N(0,1) ‖ N(1, e²)) = 1 + (1 + 1)/(2e²) − ½
        let want = 1.0 + 2.0 / (2.0 * 2.0_f64.exp()) - 0.5;
        assert!((kl_raw(&[0.0], &[0.0], &[1.0], &[1.0]) - want).abs() < 1e-12);
    }

    #[test]
    fn samples_have_the_right_moments() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let n = 20_000;
        let mut out = [0.0_f32; 1];
        let (mut s, mut s2) = (0.0_f64, 0.0_f64);
        for _ in 0..n {
            sample_raw(&[2.0], &[-1.0], &mut rng, &mut out);
            s += f64::from(out[0]);
            s2 += f64::from(out[0]).powi(2);
        }
        let mean = s / n as f64;
        let std = (s2 / n as f64 - mean * mean).sqrt();
        assert!((mean - 2.0).abs() < 0.01 && (std - (-1.0_f64).exp()).abs() < 0.01);
    }
}
