//! The PPO mini-batch loss (clipped surrogate, clipped value loss, entropy bonus).

use candle_core::Tensor;

use crate::error::Result;

/// Mini-batch tensors; all `[R]` unless noted, `R` = rows (agents × samples).
pub struct LossInputs<'a> {
    /// New log-probabilities (with graph).
    pub log_probs: &'a Tensor,
    /// Log-probabilities at collection.
    pub old_log_probs: &'a Tensor,
    /// Advantages (normalized if configured).
    pub advantages: &'a Tensor,
    /// New (normalized) values (with graph).
    pub values: &'a Tensor,
    /// Values at collection, in the critic's (normalized) scale.
    pub old_values: &'a Tensor,
    /// Return targets, in the critic's scale.
    pub returns: &'a Tensor,
    /// 1 for active (alive) rows, 0 for dead ones.
    pub mask: &'a Tensor,
    /// Entropy (scalar, with graph).
    pub entropy: &'a Tensor,
}

/// Coefficients of the loss.
#[derive(Debug, Clone, Copy)]
pub struct LossCoefs {
    /// Ratio clip ε (also the value clip).
    pub clip: f32,
    /// Clip the value loss.
    pub clip_value: bool,
    /// Value-loss coefficient.
    pub value_coef: f32,
    /// Entropy coefficient.
    pub entropy_coef: f32,
}

/// Loss terms: the total (with graph) and its parts.
pub struct LossOut {
    /// `policy + value_coef·value − entropy_coef·entropy`.
    pub total: Tensor,
    /// Clipped-surrogate loss.
    pub policy: Tensor,
    /// ½·(clipped) squared value error.
    pub value: Tensor,
    /// `exp(new − old)` log-prob ratio, `[R]`.
    pub ratio: Tensor,
}

fn masked_mean(x: &Tensor, mask: &Tensor) -> Result<Tensor> {
    let n = mask.sum_all()?.to_scalar::<f32>()?.max(1.0);
    Ok((x.mul(mask)?.sum_all()? / f64::from(n))?)
}

/// `L = mean(max(−A·r, −A·clip(r, 1±ε))) + c_v·½·mean(max((v−R)², (v_old + clip(v − v_old, ±ε) − R)²)) − c_e·H`,
/// means over active rows.
pub fn ppo_loss(x: &LossInputs, c: LossCoefs) -> Result<LossOut> {
    let ratio = x.log_probs.sub(x.old_log_probs)?.exp()?;
    let eps = f64::from(c.clip);
    let s1 = ratio.mul(x.advantages)?.neg()?;
    let s2 = ratio
        .clamp(1.0 - eps, 1.0 + eps)?
        .mul(x.advantages)?
        .neg()?;
    let policy = masked_mean(&s1.maximum(&s2)?, x.mask)?;
    let err = x.values.sub(x.returns)?.sqr()?;
    let err = if c.clip_value {
        let clipped = x
            .old_values
            .add(&x.values.sub(x.old_values)?.clamp(-eps, eps)?)?;
        err.maximum(&clipped.sub(x.returns)?.sqr()?)?
    } else {
        err
    };
    let value = (masked_mean(&err, x.mask)? * 0.5)?;
    let total = (policy.add(&(&value * f64::from(c.value_coef))?)?
        - (x.entropy * f64::from(c.entropy_coef))?)?;
    Ok(LossOut {
        total,
        policy,
        value,
        ratio,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_core::Device;

    #[test]
    fn hand_computed_loss() -> Result<()> {
        let d = Device::Cpu;
        let t = |v: &[f32]| Tensor::new(v, &d);
        // Row 0: ratio e^0.5 = 1.6487 > 1.2, A = 1 → max(−1.6487, −1.2) = −1.2.
        // Row 1: ratio e^−0.1 = 0.904837, A = −2 → max(1.809675, 1.8) = 1.809675.
        // Row 2 is masked out.
        let (lp, olp) = (t(&[0.5, -0.1, 3.0])?, t(&[0.0, 0.0, 0.0])?);
        let adv = t(&[1.0, -2.0, 100.0])?;
        // Values: v = (1.0, 0.0), v_old = (0.5, 0.3), R = (2.0, -1.0), ε = 0.2:
        // row 0: (1−2)² = 1; clipped v = 0.7 → (0.7−2)² = 1.69 → 1.69
        // row 1: (0+1)² = 1; clipped v = 0.1 → 1.21 → 1.21; value = ½·(1.69+1.21)/2 = 0.725
        let (v, ov, r) = (
            t(&[1.0, 0.0, 9.0])?,
            t(&[0.5, 0.3, 0.0])?,
            t(&[2.0, -1.0, 0.0])?,
        );
        let mask = t(&[1.0, 1.0, 0.0])?;
        let ent = Tensor::new(2.0_f32, &d)?;
        let inp = LossInputs {
            log_probs: &lp,
            old_log_probs: &olp,
            advantages: &adv,
            values: &v,
            old_values: &ov,
            returns: &r,
            mask: &mask,
            entropy: &ent,
        };
        let coefs = LossCoefs {
            clip: 0.2,
            clip_value: true,
            value_coef: 0.5,
            entropy_coef: 0.01,
        };
        let out = ppo_loss(&inp, coefs)?;
        let pol = (-1.2 + 2.0 * (-0.1_f64).exp()) / 2.0;
        assert!((f64::from(out.policy.to_scalar::<f32>()?) - pol).abs() < 1e-6);
        assert!((out.value.to_scalar::<f32>()? - 0.725).abs() < 1e-6);
        let total = pol + 0.5 * 0.725 - 0.02;
        assert!((f64::from(out.total.to_scalar::<f32>()?) - total).abs() < 1e-6);
        Ok(())
    }
}
