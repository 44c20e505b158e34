//! Gymnasium's `Pendulum-v1` (gymnasium/envs/classic_control/pendulum.py), vectorized, 1 agent.
//!
//! State `(θ, θ̇)` in `f64`; `g = 10`, `m = l = 1`, `dt = 0.05`, torque clipped to ±2, speed to ±8:
//! `cost = norm(θ)² + 0.1·θ̇² + 0.001·u²`, `θ̇' = clip(θ̇ + (3g/(2l)·sin θ + 3/(m l²)·u)·dt, ±8)`,
//! `θ' = θ + θ̇'·dt`, reward `−cost`; observation `(cos θ, sin θ, θ̇)`; reset `θ ~ U(−π, π)`,
//! `θ̇ ~ U(−1, 1)`; episodes are truncated after 200 steps (`TimeLimit`), never terminated.

use interplay_core::env::{
    AgentSpaces, EnvError, EnvSpec, INFO_LENGTH, INFO_RETURN, INFO_TERM_PREFIX, StepOutput,
    VecMultiAgentEnv, check_actions,
};
use interplay_core::spaces::BoxSpace;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::env_rng;

/// Gravity.
pub const G: f64 = 10.0;
/// Time step.
pub const DT: f64 = 0.05;
/// Torque limit.
pub const MAX_TORQUE: f64 = 2.0;
/// Speed limit.
pub const MAX_SPEED: f64 = 8.0;
/// Episode length (Gymnasium's registered `max_episode_steps`).
pub const MAX_STEPS: usize = 200;

/// `((x + π) mod 2π) − π` with a non-negative modulo, as Gymnasium's `angle_normalize`.
pub fn angle_normalize(x: f64) -> f64 {
    (x + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
}

/// One Pendulum-v1 transition: returns `(θ', θ̇', reward, [angle, velocity, torque] costs)`.
pub fn dynamics(th: f64, thdot: f64, u: f64) -> (f64, f64, f64, [f64; 3]) {
    let (m, l) = (1.0, 1.0);
    let u = u.clamp(-MAX_TORQUE, MAX_TORQUE);
    let costs = [
        angle_normalize(th).powi(2),
        0.1 * thdot * thdot,
        0.001 * u * u,
    ];
    let new_thdot = thdot + (3.0 * G / (2.0 * l) * th.sin() + 3.0 / (m * l * l) * u) * DT;
    let new_thdot = new_thdot.clamp(-MAX_SPEED, MAX_SPEED);
    let new_th = th + new_thdot * DT;
    (new_th, new_thdot, -(costs[0] + costs[1] + costs[2]), costs)
}

const TERMS: [&str; 3] = ["angle", "velocity", "torque"];

/// `n_envs` pendulums.
pub struct VecPendulum {
    spec: EnvSpec,
    state: Vec<(f64, f64)>,
    steps: Vec<usize>,
    ret: Vec<f64>,
    term_sums: Vec<[f64; 3]>,
    rngs: Vec<ChaCha8Rng>,
}

impl VecPendulum {
    /// `n_envs` pendulums (reset before stepping).
    pub fn new(n_envs: usize) -> Self {
        let obs = BoxSpace::new(vec![-1.0, -1.0, -8.0], vec![1.0, 1.0, 8.0], vec![3])
            .expect("static bounds");
        let agent = AgentSpaces {
            action: BoxSpace::uniform(1, -2.0, 2.0).expect("static bounds"),
            policy_obs: obs.clone(),
            critic_obs: obs.clone(),
        };
        let terms = TERMS.iter().map(|s| s.to_string()).collect();
        let spec = EnvSpec::new(n_envs, vec![agent], obs, terms);
        Self {
            spec,
            state: vec![(0.0, 0.0); n_envs],
            steps: vec![0; n_envs],
            ret: vec![0.0; n_envs],
            term_sums: vec![[0.0; 3]; n_envs],
            rngs: (0..n_envs).map(|e| env_rng(0, e)).collect(),
        }
    }

    /// `(θ, θ̇)` of env `e`.
    pub fn state(&self, e: usize) -> (f64, f64) {
        self.state[e]
    }

    /// Sets `(θ, θ̇)` of env `e` (tests).
    pub fn set_state(&mut self, e: usize, th: f64, thdot: f64) {
        self.state[e] = (th, thdot);
    }

    fn reset_env(&mut self, e: usize) {
        let rng = &mut self.rngs[e];
        let th = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        let thdot = rng.random_range(-1.0..1.0);
        self.state[e] = (th, thdot);
        self.steps[e] = 0;
        self.ret[e] = 0.0;
        self.term_sums[e] = [0.0; 3];
    }

    fn write_obs(&self, e: usize, obs: &mut [f32]) {
        let (th, thdot) = self.state[e];
        obs[e * 3..e * 3 + 3].copy_from_slice(&[th.cos() as f32, th.sin() as f32, thdot as f32]);
    }

    fn write_all_obs(&self, e: usize, out: &mut StepOutput) {
        self.write_obs(e, &mut out.policy_obs);
        self.write_obs(e, &mut out.critic_obs);
        self.write_obs(e, &mut out.state);
    }
}

impl VecMultiAgentEnv for VecPendulum {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: u64, out: &mut StepOutput) -> Result<(), EnvError> {
        out.check(&self.spec)?;
        out.begin_step();
        out.active.fill(true);
        for e in 0..self.spec.n_envs {
            self.rngs[e] = env_rng(seed, e);
            self.reset_env(e);
            self.write_all_obs(e, out);
        }
        Ok(())
    }

    fn step(&mut self, actions: &[f32], out: &mut StepOutput) -> Result<(), EnvError> {
        check_actions(&self.spec, actions)?;
        out.check(&self.spec)?;
        out.begin_step();
        for e in 0..self.spec.n_envs {
            let (th, thdot) = self.state[e];
            let u = actions.get(e).copied().unwrap_or(0.0);
            let (nth, nthdot, r, costs) = dynamics(th, thdot, f64::from(u));
            self.state[e] = (nth, nthdot);
            self.steps[e] += 1;
            self.ret[e] += r;
            (0..3).for_each(|k| self.term_sums[e][k] += costs[k]);
            out.rewards[e] = r as f32;
            if self.steps[e] >= MAX_STEPS {
                out.truncated[e] = true;
                out.episode_done[e] = true;
                self.write_obs(e, &mut out.final_policy_obs);
                self.write_obs(e, &mut out.final_critic_obs);
                self.write_obs(e, &mut out.final_state);
                out.episode_info.push(INFO_RETURN, self.ret[e] as f32);
                out.episode_info.push(INFO_LENGTH, self.steps[e] as f32);
                for (k, name) in TERMS.iter().enumerate() {
                    out.episode_info.push(
                        &format!("{INFO_TERM_PREFIX}{name}"),
                        -self.term_sums[e][k] as f32,
                    );
                }
                self.reset_env(e);
            }
            self.write_all_obs(e, out);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transitions_match_hand_computed_values() {
        // θ = 1, θ̇ = 0.5, u = 1.5:
        // θ̇' = 0.5 + (15·sin 1 + 3·1.5)·0.05 = 0.5 + (12.6220647 + 4.5)·0.05 = 1.35610324
        // θ' = 1 + 1.35610324·0.05 = 1.06780516
        // cost = 1 + 0.1·0.25 + 0.001·2.25 = 1.02725
        let (th, thdot, r, _) = dynamics(1.0, 0.5, 1.5);
        assert!((thdot - 1.356_103_238_6).abs() < 1e-8, "{thdot}");
        assert!((th - 1.067_805_161_9).abs() < 1e-8, "{th}");
        assert!((r + 1.027_25).abs() < 1e-12);
        // Torque and speed clipping: θ = π/2, θ̇ = 7.9, u = 5 → u = 2, θ̇' = 7.9 + 21·0.05 → 8.
        let (th, thdot, r, c) = dynamics(std::f64::consts::FRAC_PI_2, 7.9, 5.0);
        assert_eq!(thdot, 8.0);
        assert!((th - (std::f64::consts::FRAC_PI_2 + 0.4)).abs() < 1e-12);
        assert!((c[0] - std::f64::consts::FRAC_PI_2.powi(2)).abs() < 1e-12);
        assert!((c[2] - 0.004).abs() < 1e-12 && (r + c.iter().sum::<f64>()).abs() < 1e-12);
        // 3π/2 normalizes to −π/2.
        assert!(
            (angle_normalize(1.5 * std::f64::consts::PI) + std::f64::consts::FRAC_PI_2).abs()
                < 1e-12
        );
        assert!((angle_normalize(-3.5) - (-3.5 + 2.0 * std::f64::consts::PI)).abs() < 1e-12);
    }

    #[test]
    fn truncates_at_200_with_final_obs_and_info() {
        let mut env = VecPendulum::new(2);
        let mut out = StepOutput::new(env.spec());
        env.reset(5, &mut out).expect("reset");
        let (th0, _) = env.state(0);
        assert!((out.policy_obs[0] - th0.cos() as f32).abs() < 1e-7);
        let mut ret = 0.0;
        for t in 0..MAX_STEPS {
            env.step(&[0.3, -0.3], &mut out).expect("step");
            ret += f64::from(out.rewards[0]);
            assert_eq!(out.truncated[0], t + 1 == MAX_STEPS);
            assert!(!out.terminated[0]);
        }
        assert!(out.episode_done[0] && out.episode_info.get(INFO_RETURN).len() == 2);
        assert!((f64::from(out.episode_info.get(INFO_RETURN)[0]) - ret).abs() < 1e-3);
        assert_ne!(out.final_policy_obs[0..3], out.policy_obs[0..3]);
        // The same seed reproduces the initial states; another seed does not.
        let (mut a, mut b) = (VecPendulum::new(2), VecPendulum::new(2));
        let (mut oa, mut ob) = (StepOutput::new(a.spec()), StepOutput::new(b.spec()));
        a.reset(5, &mut oa).expect("reset");
        b.reset(5, &mut ob).expect("reset");
        assert_eq!((a.state(0), a.state(1)), (b.state(0), b.state(1)));
        assert_ne!(a.state(0), a.state(1));
        b.reset(6, &mut ob).expect("reset");
        assert_ne!(a.state(0), b.state(0));
    }
}
