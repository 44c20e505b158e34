//! The interaction constraint of "Single PHC + IC": the paper's relative keypoint discrepancy
//! between the two robots (`paper.md` §3.2) as a retargeting loss term.
//!
//! For upper-body keypoints `u` of robot 1 and `v` of robot 2 and each frame:
//!
//! ```text
//! Δˢ = p¹_u − p²_v (robots),   Δʳ = p̂¹_u − p̂²_v (targets: robot-shaped human joints)
//! w(u,v) = softmax_{u,v}(−‖Δʳ‖ / σ_iw)
//! E(u,v) = ½ ‖Δˢ − Δʳ‖ / max(‖Δˢ‖, d_min) + ½ ‖Δˢ − Δʳ‖ / max(‖Δʳ‖, d_min)
//! L_ic = weight · mean_t Σ_{u,v} w(u,v) E(u,v)
//! ```
//!
//! `d_min` guards the denominators when two keypoints touch (the paper leaves it open).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

type V3 = Vector3<f64>;

/// Settings of the interaction term.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IcParams {
    /// Term weight (relative to the mean keypoint distance in metres).
    pub weight: f64,
    /// Importance temperature σ_iw (m).
    pub sigma_iw: f64,
    /// Denominator guard d_min (m).
    pub d_min: f64,
    /// Robot keypoint names of the upper body (must be fitted keypoints).
    pub keypoints: Vec<String>,
}

impl Default for IcParams {
    fn default() -> Self {
        Self {
            weight: 0.5,
            sigma_iw: 0.2,
            d_min: 0.03,
            keypoints: [
                "head_link",
                "left_shoulder_roll_link",
                "left_elbow_link",
                "left_hand_link",
                "right_shoulder_roll_link",
                "right_elbow_link",
                "right_hand_link",
            ]
            .map(String::from)
            .to_vec(),
        }
    }
}

/// The interaction term with its per-frame reference offsets and weights precomputed.
#[derive(Debug, Clone)]
pub struct IcTerm {
    weight: f64,
    d_min: f64,
    /// Indices (into each robot's fitted keypoints) of the upper-body points, robot 0's first.
    idx: [Vec<usize>; 2],
    /// Per frame, `(u, v, Δʳ, w)` for every cross pair.
    frames: Vec<Vec<(usize, usize, V3, f64)>>,
}

impl IcTerm {
    /// Precomputes `Δʳ` and `w` from the two robots' targets (`T × K` each); `idx` are the
    /// upper-body keypoint indices into each robot's fitted keypoints (robot 0's first).
    pub fn new(
        params: &IcParams,
        idx: [Vec<usize>; 2],
        targets_a: &[Vec<V3>],
        targets_b: &[Vec<V3>],
    ) -> Self {
        let frames = targets_a
            .iter()
            .zip(targets_b)
            .map(|(a, b)| {
                let mut pairs = Vec::with_capacity(idx[0].len() * idx[1].len());
                for &u in &idx[0] {
                    for &v in &idx[1] {
                        pairs.push((u, v, a[u] - b[v], 0.0));
                    }
                }
                let m = pairs
                    .iter()
                    .map(|p| -p.2.norm() / params.sigma_iw)
                    .fold(f64::NEG_INFINITY, f64::max);
                let z: f64 = pairs
                    .iter()
                    .map(|p| (-p.2.norm() / params.sigma_iw - m).exp())
                    .sum();
                for p in &mut pairs {
                    p.3 = (-p.2.norm() / params.sigma_iw - m).exp() / z;
                }
                pairs
            })
            .collect();
        Self {
            weight: params.weight,
            d_min: params.d_min,
            idx,
            frames,
        }
    }

    /// The upper-body keypoint indices of each robot.
    pub fn indices(&self) -> &[Vec<usize>; 2] {
        &self.idx
    }

    /// `E(u,v)` and `∂E/∂Δˢ` for one pair.
    fn pair(&self, ds: &V3, dr: &V3) -> (f64, V3) {
        let diff = ds - dr;
        let a = diff.norm();
        let bs = ds.norm();
        let big_s = bs.max(self.d_min);
        let big_r = dr.norm().max(self.d_min);
        let e = 0.5 * a / big_s + 0.5 * a / big_r;
        let da = if a > 1e-12 { diff / a } else { V3::zeros() };
        let dbs = if bs > self.d_min {
            ds / bs
        } else {
            V3::zeros()
        };
        let grad = (da / big_s - dbs * (a / (big_s * big_s))) * 0.5 + da * (0.5 / big_r);
        (e, grad)
    }

    /// The term's value over all frames, given each robot's keypoints per frame
    /// (`points_a(t)`, `points_b(t)`); adds `∂L/∂p` of both robots to `ga`, `gb`.
    pub(crate) fn loss_grad<'p>(
        &self,
        points_a: impl Fn(usize) -> &'p [V3],
        points_b: impl Fn(usize) -> &'p [V3],
        ga: &mut [Vec<V3>],
        gb: &mut [Vec<V3>],
    ) -> f64 {
        let scale = self.weight / self.frames.len().max(1) as f64;
        let mut loss = 0.0;
        for (t, pairs) in self.frames.iter().enumerate() {
            let (pa, pb) = (points_a(t), points_b(t));
            for &(u, v, dr, w) in pairs {
                let ds = pa[u] - pb[v];
                let (e, g) = self.pair(&ds, &dr);
                loss += scale * w * e;
                ga[t][u] += g * (scale * w);
                gb[t][v] -= g * (scale * w);
            }
        }
        loss
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pair_value_by_hand_and_zero_at_reference() {
        let params = IcParams::default();
        let term = IcTerm::new(
            &params,
            [vec![0], vec![0]],
            &[vec![V3::zeros()]],
            &[vec![V3::zeros()]],
        );
        let dr = V3::new(0.4, 0.0, 0.0);
        let (e0, _) = term.pair(&dr, &dr);
        assert_eq!(e0, 0.0);
        // Δˢ = (0.4, 0.3, 0): a = 0.3, |Δˢ| = 0.5, |Δʳ| = 0.4 → E = 0.15/0.5 + 0.15/0.4 = 0.675.
        let (e, _) = term.pair(&V3::new(0.4, 0.3, 0.0), &dr);
        assert!((e - 0.675).abs() < 1e-12, "{e}");
        // Touching keypoints use d_min in the denominators.
        let (e, _) = term.pair(&V3::new(0.01, 0.0, 0.0), &V3::zeros());
        assert!((e - (0.5 * 0.01 / 0.03 * 2.0)).abs() < 1e-12, "{e}");
    }

    #[test]
    fn weights_are_a_softmax_over_pairs() {
        let params = IcParams {
            sigma_iw: 0.5,
            ..IcParams::default()
        };
        let a = vec![V3::zeros(), V3::new(1.0, 0.0, 0.0)];
        let b = vec![V3::new(0.5, 0.0, 0.0), V3::new(2.0, 0.0, 0.0)];
        let term = IcTerm::new(&params, [vec![0, 1], vec![0, 1]], &[a], &[b]);
        let w: Vec<f64> = term.frames[0].iter().map(|p| p.3).collect();
        // distances: (0,0) 0.5, (0,1) 2.0, (1,0) 0.5, (1,1) 1.0
        let raw = [
            (-1.0f64).exp(),
            (-4.0f64).exp(),
            (-1.0f64).exp(),
            (-2.0f64).exp(),
        ];
        let z: f64 = raw.iter().sum();
        for (wi, r) in w.iter().zip(raw) {
            assert!((wi - r / z).abs() < 1e-12);
        }
    }
}
