//! Adam (Kingma & Ba 2015), the one implementation every optimiser in interplay uses: the
//! retargeting fits (f64, one flat vector) and PPO (f32, one vector per network variable,
//! updated in parallel chunks).
//!
//! `m ← β₁m + (1−β₁)g`, `v ← β₂v + (1−β₂)g²`, `x ← x − lr · (m/c₁) / (√v/√c₂ + ε)` with
//! `c₁ = 1−β₁ᵗ`, `c₂ = 1−β₂ᵗ`. The order of operations is PyTorch's (`torch.optim.Adam`
//! divides `√v` by `√c₂` rather than taking `√(v/c₂)`), so f32 runs round as PyTorch's do.

use std::ops::{Add, Div, Mul, Sub};

/// The float types Adam runs on (f32 for networks, f64 for the retargeting fits).
pub trait AdamFloat:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self>
{
    /// `x` rounded to this type.
    fn of(x: f64) -> Self;
    /// Square root.
    fn sqrt(self) -> Self;
}

impl AdamFloat for f32 {
    fn of(x: f64) -> Self {
        x as f32
    }
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }
}

impl AdamFloat for f64 {
    fn of(x: f64) -> Self {
        x
    }
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
}

/// Adam's hyper-parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdamSettings {
    /// Learning rate.
    pub lr: f64,
    /// First-moment decay β₁.
    pub beta1: f64,
    /// Second-moment decay β₂.
    pub beta2: f64,
    /// Denominator guard ε.
    pub eps: f64,
}

impl AdamSettings {
    /// PyTorch's defaults (β₁ 0.9, β₂ 0.999, ε 1e-8) at learning rate `lr`.
    pub fn with_lr(lr: f64) -> Self {
        AdamSettings {
            lr,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
        }
    }

    /// The coefficients of step `t` (1 for the first step), rounded to `T`.
    pub fn step<T: AdamFloat>(&self, t: u64) -> AdamStep<T> {
        // The bias corrections are computed in f64 and rounded once, as PyTorch does.
        let t = i32::try_from(t).unwrap_or(i32::MAX);
        AdamStep {
            lr: T::of(self.lr),
            beta1: T::of(self.beta1),
            beta2: T::of(self.beta2),
            eps: T::of(self.eps),
            c1: T::of(1.0 - self.beta1.powi(t)),
            sqrt_c2: T::of((1.0 - self.beta2.powi(t)).sqrt()),
        }
    }
}

/// One step's coefficients; [`AdamStep::apply`] updates any slice of the parameters, so a
/// caller can split a large vector into chunks and update them in parallel.
#[derive(Clone, Copy, Debug)]
pub struct AdamStep<T> {
    lr: T,
    beta1: T,
    beta2: T,
    eps: T,
    c1: T,
    sqrt_c2: T,
}

impl<T: AdamFloat> AdamStep<T> {
    /// Updates the moments `m`, `v` and the parameters `x` with gradient `g`, element by
    /// element (over the shortest of the four slices).
    pub fn apply(&self, x: &mut [T], m: &mut [T], v: &mut [T], g: &[T]) {
        let one = T::of(1.0);
        for (((x, m), v), &g) in x.iter_mut().zip(m.iter_mut()).zip(v.iter_mut()).zip(g) {
            *m = self.beta1 * *m + (one - self.beta1) * g;
            *v = self.beta2 * *v + (one - self.beta2) * g * g;
            *x = *x - self.lr * (*m / self.c1) / (v.sqrt() / self.sqrt_c2 + self.eps);
        }
    }
}

/// Adam state over one flat parameter vector.
#[derive(Clone, Debug)]
pub struct Adam<T> {
    /// Hyper-parameters.
    pub settings: AdamSettings,
    m: Vec<T>,
    v: Vec<T>,
    t: u64,
}

impl<T: AdamFloat> Adam<T> {
    /// Adam with PyTorch's default moments for `n` parameters.
    pub fn new(n: usize, lr: f64) -> Self {
        Adam {
            settings: AdamSettings::with_lr(lr),
            m: vec![T::of(0.0); n],
            v: vec![T::of(0.0); n],
            t: 0,
        }
    }

    /// Steps taken so far.
    pub fn steps(&self) -> u64 {
        self.t
    }

    /// One update of `x` with gradient `g` (both of the length given to [`Adam::new`]).
    pub fn step(&mut self, x: &mut [T], g: &[T]) {
        self.t += 1;
        self.settings
            .step(self.t)
            .apply(x, &mut self.m, &mut self.v, g);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_step_moves_by_lr_times_sign() {
        // With bias correction, m̂ = g and v̂ = g² after one step: Δx = −lr·g/(|g|+ε).
        let mut adam = Adam::new(2, 0.1);
        let mut x = [1.0_f64, -2.0];
        adam.step(&mut x, &[4.0, -0.5]);
        assert!((x[0] - (1.0 - 0.1 * 4.0 / (4.0 + 1e-8))).abs() < 1e-12);
        assert!((x[1] - (-2.0 + 0.1 * 0.5 / (0.5 + 1e-8))).abs() < 1e-12);
        assert_eq!(adam.steps(), 1);
    }

    #[test]
    fn second_step_matches_hand_computation() {
        let mut adam = Adam::new(1, 0.01);
        let mut x = [0.0_f64];
        adam.step(&mut x, &[1.0]);
        adam.step(&mut x, &[3.0]);
        // m = 0.9·0.1 + 0.1·3 = 0.39, v = 0.999·0.001 + 0.001·9 = 0.009999
        let m_hat = 0.39 / (1.0 - 0.81);
        let v_hat: f64 = 0.009999 / (1.0 - 0.998001);
        let expected = -0.01 / (1.0 + 1e-8) - 0.01 * m_hat / (v_hat.sqrt() + 1e-8);
        assert!((x[0] - expected).abs() < 1e-12, "{} vs {expected}", x[0]);
    }

    #[test]
    fn f32_rounds_like_pytorch_order_of_operations() {
        // The f32 path computed by hand in PyTorch's order: bias corrections in f64, rounded
        // once; √v divided by √c₂.
        let mut adam = Adam::<f32>::new(1, 0.1);
        let mut x = [0.5_f32];
        adam.step(&mut x, &[0.25]);
        adam.step(&mut x, &[-2.0]);
        let (b1, b2) = (0.9_f32, 0.999_f32);
        let (mut m, mut v, mut p) = (0.0_f32, 0.0_f32, 0.5_f32);
        for (t, g) in [(1, 0.25_f32), (2, -2.0)] {
            m = b1 * m + (1.0 - b1) * g;
            v = b2 * v + (1.0 - b2) * g * g;
            let c1 = (1.0 - 0.9_f64.powi(t)) as f32;
            let sqrt_c2 = (1.0 - 0.999_f64.powi(t)).sqrt() as f32;
            p -= 0.1 * (m / c1) / (v.sqrt() / sqrt_c2 + 1e-8);
        }
        assert_eq!(x[0].to_bits(), p.to_bits());
    }

    #[test]
    fn chunked_updates_equal_one_update() {
        // PPO updates a variable chunk by chunk in parallel; the split must not matter.
        let g: Vec<f32> = (0..10).map(|i| (i as f32 - 4.5) * 0.3).collect();
        let mut whole = Adam::<f32>::new(10, 0.05);
        let mut x_whole = vec![1.0_f32; 10];
        whole.step(&mut x_whole, &g);
        let step = AdamSettings::with_lr(0.05).step::<f32>(1);
        let (mut x, mut m, mut v) = (vec![1.0_f32; 10], vec![0.0; 10], vec![0.0; 10]);
        let (xa, xb) = x.split_at_mut(3);
        let (ma, mb) = m.split_at_mut(3);
        let (va, vb) = v.split_at_mut(3);
        step.apply(xa, ma, va, &g[..3]);
        step.apply(xb, mb, vb, &g[3..]);
        assert_eq!(x, x_whole);
    }

    #[test]
    fn minimises_a_quadratic() {
        let target = [0.3, -1.2, 2.0];
        let mut x = [0.0_f64; 3];
        let mut adam = Adam::new(3, 0.05);
        for _ in 0..2000 {
            let g: Vec<f64> = x.iter().zip(&target).map(|(a, b)| 2.0 * (a - b)).collect();
            adam.step(&mut x, &g);
        }
        for (a, b) in x.iter().zip(&target) {
            assert!((a - b).abs() < 1e-3, "{a} vs {b}");
        }
    }
}
