//! Temporal Gaussian smoothing of per-frame signals (PHC's kernel 5, σ 0.75).
//!
//! Weights `w_k ∝ exp(−k² / (2σ²))` for `k = −r..=r` (`r = size / 2`), normalised to sum 1;
//! frames beyond the ends repeat the first/last frame ("nearest" padding), so a constant
//! signal is unchanged.

/// Normalised Gaussian kernel of odd `size` and standard deviation `sigma` (frames).
pub fn gaussian_kernel(size: usize, sigma: f64) -> Vec<f64> {
    let r = (size / 2) as i64;
    let raw: Vec<f64> = (-r..=r)
        .map(|k| (-(k * k) as f64 / (2.0 * sigma * sigma)).exp())
        .collect();
    let sum: f64 = raw.iter().sum();
    raw.into_iter().map(|w| w / sum).collect()
}

/// Smooths `data` (`frames × width`, row-major) along the frame axis, in place.
pub fn smooth_frames(data: &mut [f64], width: usize, kernel: &[f64]) {
    if width == 0 || kernel.len() <= 1 {
        return;
    }
    let frames = data.len() / width;
    let r = (kernel.len() / 2) as i64;
    let src = data.to_vec();
    for t in 0..frames {
        for c in 0..width {
            let mut acc = 0.0;
            for (k, w) in kernel.iter().enumerate() {
                let s = (t as i64 + k as i64 - r).clamp(0, frames as i64 - 1) as usize;
                acc += w * src[s * width + c];
            }
            data[t * width + c] = acc;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernel_matches_hand_values() {
        let k = gaussian_kernel(5, 0.75);
        // exp(−1/1.125) = 0.41111, exp(−4/1.125) = 0.028566; sum = 1 + 2·0.41111 + 2·0.028566.
        let (e1, e2) = ((-1.0f64 / 1.125).exp(), (-4.0f64 / 1.125).exp());
        let s = 1.0 + 2.0 * e1 + 2.0 * e2;
        let expected = [e2 / s, e1 / s, 1.0 / s, e1 / s, e2 / s];
        for (a, b) in k.iter().zip(expected) {
            assert!((a - b).abs() < 1e-12);
        }
        assert!((k[2] - 0.532_097).abs() < 1e-5, "{}", k[2]);
    }

    #[test]
    fn constant_is_kept_and_impulse_spreads() {
        let k = gaussian_kernel(5, 0.75);
        let mut c = vec![2.5; 14];
        smooth_frames(&mut c, 2, &k);
        assert!(c.iter().all(|&x| (x - 2.5).abs() < 1e-12));
        let mut imp = vec![0.0; 9];
        imp[4] = 1.0;
        smooth_frames(&mut imp, 1, &k);
        for (i, w) in k.iter().enumerate() {
            assert!((imp[2 + i] - w).abs() < 1e-12);
        }
        // Nearest padding at the start: frame 0 sees frames (0, 0, 0, 1, 2).
        let mut ramp: Vec<f64> = (0..6).map(|i| i as f64).collect();
        smooth_frames(&mut ramp, 1, &k);
        assert!((ramp[0] - (k[3] + 2.0 * k[4])).abs() < 1e-12);
    }
}
