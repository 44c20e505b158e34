//! PPO's optimiser: core's Adam (PyTorch semantics, no weight decay) over candle variables
//! with inspectable, saveable state, and global gradient-norm clipping (candle-nn has none).

use candle_core::backprop::GradStore;
use candle_core::{Tensor, Var};
use interplay_core::optim::AdamSettings;
use rayon::prelude::*;

use crate::error::Result;

/// Copies the gradient of every var out of `store` (zeros for a var without a gradient).
pub fn collect_grads(store: &GradStore, vars: &[Var]) -> Result<Vec<Vec<f32>>> {
    vars.iter()
        .map(|v| match store.get(v.as_tensor()) {
            Some(g) => Ok(g.flatten_all()?.to_vec1::<f32>()?),
            None => Ok(vec![0.0; v.elem_count()]),
        })
        .collect()
}

/// Global L2 norm over all gradients.
pub fn grad_norm(grads: &[Vec<f32>]) -> f64 {
    grads
        .iter()
        .flatten()
        .map(|g| f64::from(*g).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Scales all gradients by `max_norm / (norm + 1e-6)` when the global norm exceeds `max_norm`
/// (`torch.nn.utils.clip_grad_norm_`). Returns the norm before clipping.
pub fn clip_grad_norm(grads: &mut [Vec<f32>], max_norm: f64) -> f64 {
    let norm = grad_norm(grads);
    if norm > max_norm {
        let s = (max_norm / (norm + 1e-6)) as f32;
        grads.iter_mut().flatten().for_each(|g| *g *= s);
    }
    norm
}

/// Adam over candle variables: one moment vector per var, updated with core's
/// [`interplay_core::optim`] step in parallel chunks. The moments are public so checkpoints
/// can save and restore them for an exact resume.
#[derive(Debug)]
pub struct Adam {
    vars: Vec<Var>,
    /// Learning rate, β₁, β₂ and ε (the learning-rate schedules change `settings.lr`).
    pub settings: AdamSettings,
    /// Steps taken.
    pub step: u64,
    /// First moments, one per var.
    pub m: Vec<Vec<f32>>,
    /// Second moments, one per var.
    pub v: Vec<Vec<f32>>,
}

impl Adam {
    /// Adam over `vars` with β = (0.9, 0.999).
    pub fn new(vars: Vec<Var>, lr: f64, eps: f64) -> Self {
        let m: Vec<Vec<f32>> = vars.iter().map(|v| vec![0.0; v.elem_count()]).collect();
        let v = m.clone();
        Self {
            vars,
            settings: AdamSettings {
                eps,
                ..AdamSettings::with_lr(lr)
            },
            step: 0,
            m,
            v,
        }
    }

    /// The optimized variables.
    pub fn vars(&self) -> &[Var] {
        &self.vars
    }

    /// One update with `grads` (one vector per var, in order).
    pub fn apply(&mut self, grads: &[Vec<f32>]) -> Result<()> {
        self.step += 1;
        let step = self.settings.step::<f32>(self.step);
        for (i, var) in self.vars.iter().enumerate() {
            let mut p = var.flatten_all()?.to_vec1::<f32>()?;
            let (m, v, g) = (&mut self.m[i], &mut self.v[i], &grads[i]);
            // Elementwise, so chunks can run in parallel with the same result.
            p.par_chunks_mut(4096)
                .zip(m.par_chunks_mut(4096))
                .zip(v.par_chunks_mut(4096))
                .zip(g.par_chunks(4096))
                .for_each(|(((p, m), v), g)| step.apply(p, m, v, g));
            var.set(&Tensor::from_vec(p, var.shape(), var.device())?)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_core::Device;

    #[test]
    fn clipping_scales_to_max_norm() {
        let mut g = vec![vec![3.0_f32], vec![4.0, 0.0]];
        let n = clip_grad_norm(&mut g, 1.0);
        assert!((n - 5.0).abs() < 1e-12);
        assert!((grad_norm(&g) - 1.0).abs() < 1e-6);
        assert!((g[0][0] - 0.6).abs() < 1e-6 && (g[1][0] - 0.8).abs() < 1e-6);
        let mut small = vec![vec![0.3_f32, 0.4]];
        clip_grad_norm(&mut small, 1.0);
        assert_eq!(small, vec![vec![0.3, 0.4]]);
    }

    #[test]
    fn adam_matches_hand_computed_steps() -> Result<()> {
        let var = Var::from_tensor(&Tensor::new(&[1.0_f32, -2.0], &Device::Cpu)?)?;
        let mut opt = Adam::new(vec![var.clone()], 0.1, 1e-8);
        // Step 1: m̂ = g, v̂ = g², update = lr·sign(g) (up to ε).
        opt.apply(&[vec![0.5, -3.0]])?;
        let p = var.to_vec1::<f32>()?;
        assert!(
            (p[0] - 0.9).abs() < 1e-6 && (p[1] + 1.9).abs() < 1e-6,
            "{p:?}"
        );
        // Step 2 with g = (1, 0) on p0: m = 0.9·0.05 + 0.1 = 0.145, v = 0.999·2.5e-4 + 1e-3·1;
        // m̂ = 0.145/0.19, v̂ = v/(1 − 0.999²).
        opt.apply(&[vec![1.0, 0.0]])?;
        let m_hat = 0.145_f64 / (1.0 - 0.81);
        let v_hat = (0.999 * 2.5e-4 + 1e-3) / (1.0 - 0.999_f64.powi(2));
        let want = 0.9 - 0.1 * m_hat / (v_hat.sqrt() + 1e-8);
        let p = var.to_vec1::<f32>()?;
        assert!((f64::from(p[0]) - want).abs() < 1e-5, "{} vs {want}", p[0]);
        assert_eq!(opt.step, 2);
        Ok(())
    }
}
