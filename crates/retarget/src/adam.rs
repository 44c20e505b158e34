//! A small Adam optimiser (Kingma & Ba 2015) over a flat parameter vector.
//!
//! `m ← β₁m + (1−β₁)g`, `v ← β₂v + (1−β₂)g²`, `x ← x − lr · m̂ / (√v̂ + ε)` with the bias
//! corrections `m̂ = m / (1−β₁ᵗ)`, `v̂ = v / (1−β₂ᵗ)` (PyTorch's defaults: β₁ 0.9, β₂ 0.999,
//! ε 1e-8).

/// Adam state for `n` parameters.
#[derive(Debug, Clone)]
pub struct Adam {
    /// Learning rate.
    pub lr: f64,
    /// First-moment decay.
    pub beta1: f64,
    /// Second-moment decay.
    pub beta2: f64,
    /// Denominator guard.
    pub eps: f64,
    m: Vec<f64>,
    v: Vec<f64>,
    t: i32,
}

impl Adam {
    /// Adam with PyTorch's default moments for `n` parameters.
    pub fn new(n: usize, lr: f64) -> Self {
        Self {
            lr,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
            m: vec![0.0; n],
            v: vec![0.0; n],
            t: 0,
        }
    }

    /// Steps taken so far.
    pub fn steps(&self) -> i32 {
        self.t
    }

    /// One update of `x` with gradient `g` (both of the length given to [`Adam::new`]).
    pub fn step(&mut self, x: &mut [f64], g: &[f64]) {
        self.t += 1;
        let c1 = 1.0 - self.beta1.powi(self.t);
        let c2 = 1.0 - self.beta2.powi(self.t);
        for i in 0..x.len().min(g.len()).min(self.m.len()) {
            self.m[i] = self.beta1 * self.m[i] + (1.0 - self.beta1) * g[i];
            self.v[i] = self.beta2 * self.v[i] + (1.0 - self.beta2) * g[i] * g[i];
            let m_hat = self.m[i] / c1;
            let v_hat = self.v[i] / c2;
            x[i] -= self.lr * m_hat / (v_hat.sqrt() + self.eps);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_step_moves_by_lr_times_sign() {
        // With bias correction, m̂ = g and v̂ = g² after one step: Δx = −lr·g/(|g|+ε).
        let mut adam = Adam::new(2, 0.1);
        let mut x = [1.0, -2.0];
        adam.step(&mut x, &[4.0, -0.5]);
        assert!((x[0] - (1.0 - 0.1 * 4.0 / (4.0 + 1e-8))).abs() < 1e-12);
        assert!((x[1] - (-2.0 + 0.1 * 0.5 / (0.5 + 1e-8))).abs() < 1e-12);
    }

    #[test]
    fn second_step_matches_hand_computation() {
        let mut adam = Adam::new(1, 0.01);
        let mut x = [0.0];
        adam.step(&mut x, &[1.0]);
        adam.step(&mut x, &[3.0]);
        // m = 0.9·0.1 + 0.1·3 = 0.39, v = 0.999·0.001 + 0.001·9 = 0.009999
        let m_hat = 0.39 / (1.0 - 0.81);
        let v_hat: f64 = 0.009999 / (1.0 - 0.998001);
        let expected = -0.01 / (1.0 + 1e-8) - 0.01 * m_hat / (v_hat.sqrt() + 1e-8);
        assert!((x[0] - expected).abs() < 1e-12, "{} vs {expected}", x[0]);
    }

    #[test]
    fn minimises_a_quadratic() {
        let target = [0.3, -1.2, 2.0];
        let mut x = [0.0; 3];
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
