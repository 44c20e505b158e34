//! Vectorizable activation kernels (ELU, ReLU, tanh) and their derivatives, in place.
//!
//! candle 0.11's built-in `elu` is scalar, single-threaded libm code (16–20 ms on a 4096 × 512
//! tensor). These kernels are branch-free loops that LLVM vectorizes; on x86-64 an AVX2+FMA copy
//! is selected at run time. `expm1` uses the Cephes `expf` range reduction and polynomial,
//! written so that `x → 0` keeps full relative precision.

use serde::{Deserialize, Serialize};

/// Hidden-layer activation of an MLP.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Activation {
    /// `x` for `x > 0`, `exp(x) − 1` otherwise (α = 1).
    Elu,
    /// `max(x, 0)`.
    Relu,
    /// `tanh(x)`.
    Tanh,
}

const LOG2E: f32 = std::f32::consts::LOG2_E;
const LN2_HI: f32 = 0.693_359_4;
const LN2_LO: f32 = -2.121_944_4e-4;
/// 1.5 · 2²³: adding it rounds to the nearest integer in the low mantissa bits.
const ROUND_MAGIC: f32 = 12_582_912.0;

/// `exp(x) − 1` for `x ≤ 0` (inputs below −87 saturate to −1); ≈ 2 ulp.
#[inline(always)]
pub fn expm1_neg(x: f32) -> f32 {
    let x = x.clamp(-87.0, 0.0);
    let shifted = x * LOG2E + ROUND_MAGIC;
    let n = shifted - ROUND_MAGIC;
    let n_int = (shifted.to_bits() as i32).wrapping_sub(ROUND_MAGIC.to_bits() as i32);
    let r = x - n * LN2_HI - n * LN2_LO;
    let mut p = 1.987_569_1e-4_f32;
    p = p * r + 1.398_199_9e-3;
    p = p * r + 8.333_452e-3;
    p = p * r + 4.166_579_6e-2;
    p = p * r + 1.666_666_5e-1;
    p = p * r + 0.5;
    let q = p * r * r + r; // expm1(r)
    let scale = f32::from_bits(((n_int + 127) as u32) << 23); // 2^n
    scale * q + (scale - 1.0)
}

#[inline(always)]
fn elu_body(x: &mut [f32]) {
    for v in x.iter_mut() {
        let e = expm1_neg(*v);
        *v = if *v > 0.0 { *v } else { e };
    }
}

#[inline(always)]
fn elu_grad_body(y: &[f32], g: &mut [f32]) {
    for (gv, yv) in g.iter_mut().zip(y) {
        let d = if *yv > 0.0 { 1.0 } else { *yv + 1.0 };
        *gv *= d;
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn elu_avx2(x: &mut [f32]) {
    elu_body(x)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn elu_grad_avx2(y: &[f32], g: &mut [f32]) {
    elu_grad_body(y, g)
}

fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// ELU (α = 1) in place.
pub fn elu_inplace(x: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU supports AVX2 and FMA (checked above).
        return unsafe { elu_avx2(x) };
    }
    elu_body(x)
}

/// `g *= elu'(x)` computed from the ELU output `y = elu(x)`: 1 where `y > 0`, `y + 1` elsewhere.
pub fn elu_grad_inplace(y: &[f32], g: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU supports AVX2 and FMA (checked above).
        return unsafe { elu_grad_avx2(y, g) };
    }
    elu_grad_body(y, g)
}

impl Activation {
    /// Applies the activation in place.
    pub fn apply(self, x: &mut [f32]) {
        match self {
            Activation::Elu => elu_inplace(x),
            Activation::Relu => x.iter_mut().for_each(|v| *v = v.max(0.0)),
            Activation::Tanh => x.iter_mut().for_each(|v| *v = v.tanh()),
        }
    }

    /// Multiplies `g` by the activation's derivative, expressed through its output `y`.
    pub fn grad_from_output(self, y: &[f32], g: &mut [f32]) {
        match self {
            Activation::Elu => elu_grad_inplace(y, g),
            Activation::Relu => g
                .iter_mut()
                .zip(y)
                .for_each(|(gv, yv)| *gv = if *yv > 0.0 { *gv } else { 0.0 }),
            Activation::Tanh => g
                .iter_mut()
                .zip(y)
                .for_each(|(gv, yv)| *gv *= 1.0 - yv * yv),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expm1_matches_libm() {
        let mut worst = 0.0_f64;
        for i in 0..=200_000 {
            let x = -90.0 + 90.0 * i as f32 / 200_000.0;
            let want = (x as f64).exp_m1();
            let got = expm1_neg(x) as f64;
            let tol = want.abs().max(1e-30);
            worst = worst.max((got - want).abs() / tol);
        }
        assert!(worst < 5e-7, "max relative error {worst}");
        assert_eq!(expm1_neg(0.0), 0.0);
        assert_eq!(expm1_neg(-1e-9), -1e-9);
    }

    #[test]
    fn elu_and_grad_match_definition() {
        let xs: Vec<f32> = (0..1003).map(|i| (i as f32 - 500.0) * 0.013).collect();
        let mut y = xs.clone();
        Activation::Elu.apply(&mut y);
        let mut g = vec![2.0; xs.len()];
        Activation::Elu.grad_from_output(&y, &mut g);
        for ((x, y), g) in xs.iter().zip(&y).zip(&g) {
            let want = if *x > 0.0 { *x } else { x.exp_m1() };
            assert!(
                (y - want).abs() <= 1e-6 * want.abs().max(1e-3),
                "{x}: {y} vs {want}"
            );
            let dwant = if *x > 0.0 { 2.0 } else { 2.0 * x.exp() };
            assert!((g - dwant).abs() < 1e-5, "{x}: {g} vs {dwant}");
        }
    }

    #[test]
    fn relu_tanh_grads() {
        let mut y = vec![-1.0, 0.5];
        Activation::Relu.apply(&mut y);
        let mut g = vec![3.0, 3.0];
        Activation::Relu.grad_from_output(&y, &mut g);
        assert_eq!((y, g), (vec![0.0, 0.5], vec![0.0, 3.0]));
        let mut t = vec![0.3_f32];
        Activation::Tanh.apply(&mut t);
        let mut g = vec![1.0];
        Activation::Tanh.grad_from_output(&t, &mut g);
        assert!((g[0] - (1.0 - 0.3_f32.tanh().powi(2))).abs() < 1e-7);
    }
}
