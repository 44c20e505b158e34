//! A 2-agent cooperative continuous task that needs coordination: *guided rendezvous*.
//!
//! Two points `p₀, p₁ ∈ ℝ²` start uniformly in `[−1, 1]²`, a goal `g` too. Actions are velocities
//! in `[−1, 1]²`, `p ← p + 0.1·a`. Only agent 0 sees the goal: observations are
//! `o₀ = (p₀, g − p₀, p₁ − p₀)` and `o₁ = (p₁, 0, 0, p₀ − p₁)`. Both receive the shared reward
//! `r = −½(‖p₀ − g‖ + ‖p₁ − g‖)`, so agent 1 scores only by following agent 0 while agent 0
//! heads to the goal. An agent leaving `[−1.5, 1.5]²` terminates (is dead, frozen, for the rest
//! of the episode; the reward still counts its frozen position); episodes are truncated after
//! 40 steps. The global state is `(p₀, p₁, g)`.
//!
//! Reference returns (40 steps): a zero policy ≈ −40; agent 0 perfect and agent 1 still ≈ −25;
//! both perfect ≈ −5.

use interplay_core::env::{
    AgentSpaces, EnvError, EnvSpec, INFO_LENGTH, INFO_RETURN, INFO_TERM_PREFIX, StepOutput,
    VecMultiAgentEnv, check_actions,
};
use interplay_core::spaces::BoxSpace;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::env_rng;

/// Episode length.
pub const MAX_STEPS: usize = 40;
/// Arena half-width: leaving it terminates the agent.
pub const ARENA: f32 = 1.5;
const SPEED: f32 = 0.1;

#[derive(Clone, Copy, Default)]
struct Scene {
    p: [[f32; 2]; 2],
    g: [f32; 2],
    alive: [bool; 2],
    steps: usize,
    ret: f32,
    dist_sum: [f32; 2],
}

/// `n_envs` rendezvous scenes.
pub struct VecRendezvous {
    spec: EnvSpec,
    scenes: Vec<Scene>,
    rngs: Vec<ChaCha8Rng>,
}

fn dist(a: [f32; 2], b: [f32; 2]) -> f32 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

impl VecRendezvous {
    /// `n_envs` scenes (reset before stepping).
    pub fn new(n_envs: usize) -> Self {
        let agent = AgentSpaces {
            action: BoxSpace::uniform(2, -1.0, 1.0).expect("static bounds"),
            policy_obs: BoxSpace::unbounded(6),
            critic_obs: BoxSpace::unbounded(6),
        };
        let terms = vec!["dist_0".into(), "dist_1".into()];
        let spec = EnvSpec::new(n_envs, vec![agent; 2], BoxSpace::unbounded(6), terms);
        Self {
            spec,
            scenes: vec![Scene::default(); n_envs],
            rngs: (0..n_envs).map(|e| env_rng(0, e)).collect(),
        }
    }

    fn reset_env(&mut self, e: usize) {
        let rng = &mut self.rngs[e];
        let mut u = || rng.random_range(-1.0_f32..1.0);
        self.scenes[e] = Scene {
            p: [[u(), u()], [u(), u()]],
            g: [u(), u()],
            alive: [true; 2],
            ..Scene::default()
        };
    }

    fn write_obs(&self, e: usize, policy: &mut [f32], critic: &mut [f32], state: &mut [f32]) {
        let s = &self.scenes[e];
        let (p0, p1, g) = (s.p[0], s.p[1], s.g);
        let o0 = [
            p0[0],
            p0[1],
            g[0] - p0[0],
            g[1] - p0[1],
            p1[0] - p0[0],
            p1[1] - p0[1],
        ];
        let o1 = [p1[0], p1[1], 0.0, 0.0, p0[0] - p1[0], p0[1] - p1[1]];
        for buf in [&mut *policy, &mut *critic] {
            buf[e * 12..e * 12 + 6].copy_from_slice(&o0);
            buf[e * 12 + 6..e * 12 + 12].copy_from_slice(&o1);
        }
        state[e * 6..e * 6 + 6].copy_from_slice(&[p0[0], p0[1], p1[0], p1[1], g[0], g[1]]);
    }

    fn finish(&mut self, e: usize, out: &mut StepOutput) {
        {
            let (pol, cri, st) = (
                &mut out.final_policy_obs,
                &mut out.final_critic_obs,
                &mut out.final_state,
            );
            self.write_obs(e, pol, cri, st);
        }
        let s = self.scenes[e];
        for _ in 0..2 {
            out.episode_info.push(INFO_RETURN, s.ret);
            out.episode_info.push(INFO_LENGTH, s.steps as f32);
        }
        for (k, d) in s.dist_sum.iter().enumerate() {
            for _ in 0..2 {
                out.episode_info
                    .push(&format!("{INFO_TERM_PREFIX}dist_{k}"), -0.5 * d);
            }
        }
        out.episode_done[e] = true;
        self.reset_env(e);
    }
}

impl VecMultiAgentEnv for VecRendezvous {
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
            self.write_obs(e, &mut out.policy_obs, &mut out.critic_obs, &mut out.state);
        }
        Ok(())
    }

    fn step(&mut self, actions: &[f32], out: &mut StepOutput) -> Result<(), EnvError> {
        check_actions(&self.spec, actions)?;
        out.check(&self.spec)?;
        out.begin_step();
        for e in 0..self.spec.n_envs {
            let s = &mut self.scenes[e];
            for a in 0..2 {
                if s.alive[a] {
                    let act = &actions[(e * 2 + a) * 2..(e * 2 + a) * 2 + 2];
                    for (p, v) in s.p[a].iter_mut().zip(act) {
                        *p += SPEED * v.clamp(-1.0, 1.0);
                    }
                }
            }
            s.steps += 1;
            let d = [dist(s.p[0], s.g), dist(s.p[1], s.g)];
            let r = -0.5 * (d[0] + d[1]);
            s.ret += r;
            s.dist_sum[0] += d[0];
            s.dist_sum[1] += d[1];
            for a in 0..2 {
                let i = e * 2 + a;
                if s.alive[a] {
                    out.rewards[i] = r;
                    if s.p[a].iter().any(|v| v.abs() > ARENA) {
                        s.alive[a] = false;
                        out.terminated[i] = true;
                    }
                }
            }
            let (alive, steps) = (s.alive, s.steps);
            if alive.iter().any(|v| *v) && steps >= MAX_STEPS {
                out.truncated[e * 2..e * 2 + 2].copy_from_slice(&alive);
            }
            let done = !alive.iter().any(|v| *v) || steps >= MAX_STEPS;
            if done {
                self.finish(e, out);
            } else {
                let (pol, cri, st) = (
                    &mut out.final_policy_obs,
                    &mut out.final_critic_obs,
                    &mut out.final_state,
                );
                if out.terminated[e * 2] || out.terminated[e * 2 + 1] {
                    self.write_obs(e, pol, cri, st);
                }
            }
            for a in 0..2 {
                out.active[e * 2 + a] = done || self.scenes[e].alive[a];
            }
            self.write_obs(e, &mut out.policy_obs, &mut out.critic_obs, &mut out.state);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moves_rewards_dies_and_truncates() {
        let mut env = VecRendezvous::new(1);
        let mut out = StepOutput::new(env.spec());
        env.reset(1, &mut out).expect("reset");
        env.scenes[0].p = [[0.0, 0.0], [1.45, 0.0]];
        env.scenes[0].g = [0.3, 0.4];
        // Agent 0 moves +x, agent 1 moves +x and leaves the arena (1.55 > 1.5).
        env.step(&[1.0, 0.0, 1.0, 0.0], &mut out).expect("step");
        let d0 = dist([0.1, 0.0], [0.3, 0.4]);
        let d1 = dist([1.55, 0.0], [0.3, 0.4]);
        assert!((out.rewards[0] + 0.5 * (d0 + d1)).abs() < 1e-6);
        assert_eq!((out.terminated[0], out.terminated[1]), (false, true));
        assert_eq!((out.active[0], out.active[1]), (true, false));
        assert!(!out.episode_done[0]);
        // Agent 0's obs: g − p0 = (0.2, 0.4); agent 1 sees no goal.
        assert!((out.policy_obs[2] - 0.2).abs() < 1e-6 && (out.policy_obs[3] - 0.4).abs() < 1e-6);
        assert_eq!(&out.policy_obs[8..10], &[0.0, 0.0]);
        for t in 1..MAX_STEPS {
            env.step(&[0.0; 4], &mut out).expect("step");
            assert_eq!(out.rewards[1], 0.0, "dead agent gets no reward");
            assert_eq!(out.truncated[0], t + 1 == MAX_STEPS);
            assert!(!out.truncated[1]);
        }
        assert!(out.episode_done[0] && out.active[1]);
        assert_eq!(out.episode_info.get(INFO_LENGTH), [40.0, 40.0]);
    }

    /// Mean return of a scripted policy over 256 episodes.
    fn scripted(policy: impl Fn(&[f32], usize) -> [f32; 2]) -> f32 {
        let mut env = VecRendezvous::new(256);
        let mut out = StepOutput::new(env.spec());
        env.reset(9, &mut out).expect("reset");
        let mut actions = vec![0.0; 256 * 4];
        for _ in 0..MAX_STEPS {
            for i in 0..512 {
                let a = policy(&out.policy_obs[i * 6..i * 6 + 6], i % 2);
                actions[i * 2..i * 2 + 2].copy_from_slice(&a);
            }
            env.step(&actions, &mut out).expect("step");
        }
        let r = out.episode_info.get(INFO_RETURN);
        r.iter().sum::<f32>() / r.len() as f32
    }

    fn toward(dx: f32, dy: f32) -> [f32; 2] {
        let n = (dx * dx + dy * dy).sqrt().max(1e-6);
        let s = (n / SPEED).min(1.0) / n; // do not overshoot
        [dx * s, dy * s]
    }

    #[test]
    fn scripted_baselines_bracket_the_learning_threshold() {
        let zero = scripted(|_, _| [0.0, 0.0]);
        let leader_only = scripted(|o, a| {
            if a == 0 {
                toward(o[2], o[3])
            } else {
                [0.0, 0.0]
            }
        });
        let follow = scripted(|o, a| {
            if a == 0 {
                toward(o[2], o[3])
            } else {
                toward(o[4], o[5])
            }
        });
        eprintln!("zero {zero:.2} leader-only {leader_only:.2} leader+follower {follow:.2}");
        assert!(zero < -38.0 && zero > -45.0, "{zero}");
        assert!(leader_only < -20.0, "{leader_only}");
        assert!(follow > -12.0, "{follow}");
    }
}
