//! Orthogonal weight initialization (Saxe et al. 2014), as `torch.nn.init.orthogonal_`.
//!
//! For a `rows × cols` weight: draw a Gaussian matrix of shape `max × min` of the two sizes, take its
//! QR decomposition, fix the signs of `Q`'s columns by `sign(diag(R))` so the result is uniformly
//! distributed (Haar), transpose back if `rows < cols`, and scale by `gain`. The rows (if
//! `rows ≤ cols`) or columns (otherwise) are then orthonormal times `gain`.

use nalgebra::DMatrix;
use rand::Rng;
use rand_distr::StandardNormal;

/// A `rows × cols` row-major orthogonal matrix scaled by `gain`.
pub fn orthogonal(rows: usize, cols: usize, gain: f32, rng: &mut impl Rng) -> Vec<f32> {
    if rows == 0 || cols == 0 {
        return Vec::new();
    }
    let (tall, short) = (rows.max(cols), rows.min(cols));
    let a = DMatrix::<f64>::from_fn(tall, short, |_, _| rng.sample::<f64, _>(StandardNormal));
    let qr = a.qr();
    let mut q = qr.q(); // tall × short, orthonormal columns
    let r = qr.r();
    for j in 0..short {
        if r[(j, j)] < 0.0 {
            q.column_mut(j).neg_mut();
        }
    }
    let mut out = Vec::with_capacity(rows * cols);
    for i in 0..rows {
        for j in 0..cols {
            let v = if rows >= cols { q[(i, j)] } else { q[(j, i)] };
            out.push(gain * v as f32);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// `M Mᵀ` (rows ≤ cols) or `Mᵀ M` (rows > cols) must equal `gain² I`.
    fn check(rows: usize, cols: usize, gain: f32) {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let w = orthogonal(rows, cols, gain, &mut rng);
        let m = DMatrix::from_row_slice(rows, cols, &w).map(f64::from);
        let g = if rows <= cols {
            &m * m.transpose()
        } else {
            m.transpose() * &m
        };
        let want = DMatrix::<f64>::identity(g.nrows(), g.ncols()) * f64::from(gain * gain);
        let err = (g - want).abs().max();
        assert!(err < 1e-5, "{rows}x{cols} gain {gain}: max deviation {err}");
    }

    #[test]
    fn rows_or_columns_are_orthonormal() {
        check(64, 200, 2f32.sqrt());
        check(200, 64, 1.0);
        check(19, 128, 0.01);
        check(32, 32, 1.0);
    }

    #[test]
    fn seeded_and_not_degenerate() {
        let a = orthogonal(8, 4, 1.0, &mut ChaCha8Rng::seed_from_u64(1));
        let b = orthogonal(8, 4, 1.0, &mut ChaCha8Rng::seed_from_u64(1));
        let c = orthogonal(8, 4, 1.0, &mut ChaCha8Rng::seed_from_u64(2));
        assert_eq!(a, b);
        assert_ne!(a, c);
    }
}
