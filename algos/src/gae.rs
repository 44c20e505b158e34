//! Generalized advantage estimation with termination and truncation kept apart.
//!
//! For one (env, agent) sequence of `T` steps:
//! `δₜ = rₜ + γ·Vₜ₊₁·(1 − endₜ) + γ·V(s_final)·truncₜ − Vₜ`,
//! `Aₜ = δₜ + γλ·(1 − endₜ)·Aₜ₊₁`, `Rₜ = Aₜ + Vₜ`,
//! where `endₜ` marks any episode boundary after step `t` (terminated, truncated or the agent
//! inactive) and `truncₜ` a truncation, whose final observation's value bootstraps the return.
//! `Vₜ₊₁` at `t = T−1` is the value of the observation after the rollout.

/// Per-step inputs of one sequence (all slices of length `T`).
pub struct GaeInputs<'a> {
    /// Rewards `rₜ`.
    pub rewards: &'a [f32],
    /// Values `V(sₜ)` (denormalized).
    pub values: &'a [f32],
    /// Episode boundary after step `t` (terminated, truncated, or inactive agent).
    pub ends: &'a [bool],
    /// Truncation after step `t`.
    pub truncated: &'a [bool],
    /// `V(s_final)` for truncated steps (ignored elsewhere).
    pub final_values: &'a [f32],
    /// Value of the observation following the last step.
    pub last_value: f32,
}

/// Writes advantages and returns (length `T`).
pub fn gae(inp: &GaeInputs, gamma: f32, lambda: f32, adv: &mut [f32], ret: &mut [f32]) {
    let t_len = inp.rewards.len();
    let mut next_adv = 0.0_f32;
    for t in (0..t_len).rev() {
        let next_value = if t + 1 < t_len {
            inp.values[t + 1]
        } else {
            inp.last_value
        };
        let not_end = if inp.ends[t] { 0.0 } else { 1.0 };
        let boot = if inp.truncated[t] {
            gamma * inp.final_values[t]
        } else {
            0.0
        };
        // TD error
        let delta = inp.rewards[t] + gamma * next_value * not_end + boot - inp.values[t];
        next_adv = delta + gamma * lambda * not_end * next_adv;
        adv[t] = next_adv;
        // bootstrap the return
        ret[t] = next_adv + inp.values[t];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed_sequence_with_truncation_and_termination() {
        // t:      0     1(trunc) 2     3(term)  4
        let rewards = [1.0, 2.0, 0.5, -1.0, 3.0];
        let values = [0.5, 1.0, 2.0, 1.5, 0.2];
        let ends = [false, true, false, true, false];
        let truncated = [false, true, false, false, false];
        let final_values = [0.0, 4.0, 0.0, 0.0, 0.0];
        let (g, l) = (0.9_f32, 0.8_f32);
        let inp = GaeInputs {
            rewards: &rewards,
            values: &values,
            ends: &ends,
            truncated: &truncated,
            final_values: &final_values,
            last_value: 1.0,
        };
        let (mut adv, mut ret) = ([0.0; 5], [0.0; 5]);
        gae(&inp, g, l, &mut adv, &mut ret);
        // By hand:
        // t4: δ = 3 + 0.9·1.0 − 0.2 = 3.7; A4 = 3.7
        // t3: terminal: δ = −1 − 1.5 = −2.5; A3 = −2.5
        // t2: δ = 0.5 + 0.9·1.5 − 2.0 = −0.15; A2 = −0.15 + 0.72·(−2.5) = −1.95
        // t1: truncated: δ = 2 + 0.9·4.0 − 1.0 = 4.6; A1 = 4.6
        // t0: δ = 1 + 0.9·1.0 − 0.5 = 1.4; A0 = 1.4 + 0.72·4.6 = 4.712
        let want = [4.712, 4.6, -1.95, -2.5, 3.7];
        for t in 0..5 {
            assert!(
                (adv[t] - want[t]).abs() < 1e-5,
                "t{t}: {} vs {}",
                adv[t],
                want[t]
            );
            assert!((ret[t] - (want[t] + values[t])).abs() < 1e-5);
        }
    }

    #[test]
    fn lambda_one_gives_discounted_returns() {
        let rewards = [1.0, 1.0, 1.0];
        let inp = GaeInputs {
            rewards: &rewards,
            values: &[0.3, -0.2, 0.7],
            ends: &[false; 3],
            truncated: &[false; 3],
            final_values: &[0.0; 3],
            last_value: 2.0,
        };
        let (mut adv, mut ret) = ([0.0; 3], [0.0; 3]);
        gae(&inp, 0.5, 1.0, &mut adv, &mut ret);
        assert!((ret[0] - (1.0 + 0.5 + 0.25 + 0.125 * 2.0)).abs() < 1e-6);
    }
}
