//! A 2-agent cooperative task whose agents have different spaces: *plane-and-space rendezvous*.
//!
//! Agent 0 is a point `p₀ ∈ ℝ²` in the plane with a 2-D velocity action; agent 1 a point
//! `p₁ ∈ ℝ³` in space with a 3-D velocity action. Both start uniformly in `[−1, 1]^d`, the goal
//! `g` in `[−1, 1]²` on the plane (`G = (g, 0)`); `p ← p + 0.1·a` with `a` clamped to `[−1, 1]`.
//! Only agent 0 sees the goal:
//! `o₀ = (p₀, g − p₀, p₁ˣʸ − p₀)` (6 values) and `o₁ = (p₁, p₀ − p₁ˣʸ)` (5 values). The critic
//! observations are `o₀` and `(o₁, g − p₁ˣʸ)` (6 and 7 values), the global state
//! `(p₀, p₁, g)`. Both receive `r = −½(‖p₀ − g‖ + ‖p₁ − G‖)`: agent 1 scores by coming down
//! to the plane and following agent 0. Leaving `[−1.5, 1.5]^d` terminates an agent (frozen,
//! dead); episodes are truncated after 40 steps.
//!
//! The env's rows have the widest agent's widths (action 3, policy 6, critic 7): agent 0's
//! third action value is ignored, and the padding of the narrower observations is 0.

use interplay_core::env::{
    AgentSpaces, EnvError, EnvSpec, INFO_LENGTH, INFO_RETURN, StepOutput, VecMultiAgentEnv,
    check_actions,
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
/// Row widths (the widest agent's): action, policy, critic.
const ACT: usize = 3;
const POLICY: usize = 6;
const CRITIC: usize = 7;

#[derive(Clone, Copy, Default)]
struct Scene {
    p0: [f32; 2],
    p1: [f32; 3],
    g: [f32; 2],
    alive: [bool; 2],
    steps: usize,
    ret: f32,
}

impl Scene {
    /// `(‖p₀ − g‖, ‖p₁ − G‖)`.
    fn dists(&self) -> [f32; 2] {
        let (p0, p1, g) = (self.p0, self.p1, self.g);
        [
            ((p0[0] - g[0]).powi(2) + (p0[1] - g[1]).powi(2)).sqrt(),
            ((p1[0] - g[0]).powi(2) + (p1[1] - g[1]).powi(2) + p1[2].powi(2)).sqrt(),
        ]
    }
}

/// `n_envs` plane-and-space rendezvous scenes.
pub struct VecHeteroRendezvous {
    spec: EnvSpec,
    scenes: Vec<Scene>,
    rngs: Vec<ChaCha8Rng>,
}

impl VecHeteroRendezvous {
    /// `n_envs` scenes (reset before stepping).
    pub fn new(n_envs: usize) -> Self {
        let agent = |act: usize, policy: usize, critic: usize| AgentSpaces {
            action: BoxSpace::uniform(act, -1.0, 1.0).expect("static bounds"),
            policy_obs: BoxSpace::unbounded(policy),
            critic_obs: BoxSpace::unbounded(critic),
        };
        let spec = EnvSpec::new(
            n_envs,
            vec![agent(2, 6, 6), agent(3, 5, 7)],
            BoxSpace::unbounded(7),
            Vec::new(),
        );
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
            p0: [u(), u()],
            p1: [u(), u(), u()],
            g: [u(), u()],
            alive: [true; 2],
            ..Scene::default()
        };
    }

    fn write_obs(&self, e: usize, policy: &mut [f32], critic: &mut [f32], state: &mut [f32]) {
        let s = &self.scenes[e];
        let (p0, p1, g) = (s.p0, s.p1, s.g);
        let o0 = [
            p0[0],
            p0[1],
            g[0] - p0[0],
            g[1] - p0[1],
            p1[0] - p0[0],
            p1[1] - p0[1],
        ];
        let o1 = [p1[0], p1[1], p1[2], p0[0] - p1[0], p0[1] - p1[1]];
        let c1 = [
            o1[0],
            o1[1],
            o1[2],
            o1[3],
            o1[4],
            g[0] - p1[0],
            g[1] - p1[1],
        ];
        // Each row holds the agent's own values, then zeros up to the row width.
        let pad = |row: &mut [f32], own: &[f32]| {
            row[..own.len()].copy_from_slice(own);
            row[own.len()..].fill(0.0);
        };
        let (p, c) = (e * 2 * POLICY, e * 2 * CRITIC);
        pad(&mut policy[p..p + POLICY], &o0);
        pad(&mut policy[p + POLICY..p + 2 * POLICY], &o1);
        pad(&mut critic[c..c + CRITIC], &o0);
        pad(&mut critic[c + CRITIC..c + 2 * CRITIC], &c1);
        state[e * 7..e * 7 + 7].copy_from_slice(&[p0[0], p0[1], p1[0], p1[1], p1[2], g[0], g[1]]);
    }

    fn write_final(&self, e: usize, out: &mut StepOutput) {
        let (pol, cri, st) = (
            &mut out.final_policy_obs,
            &mut out.final_critic_obs,
            &mut out.final_state,
        );
        self.write_obs(e, pol, cri, st);
    }
}

impl VecMultiAgentEnv for VecHeteroRendezvous {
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
            let (a0, a1) = (e * 2 * ACT, (e * 2 + 1) * ACT);
            // Agent 0 reads its 2 values; the third of its row is padding.
            let moves: [(&mut [f32], &[f32]); 2] = [
                (&mut s.p0, &actions[a0..a0 + 2]),
                (&mut s.p1, &actions[a1..a1 + 3]),
            ];
            for (alive, (p, act)) in s.alive.iter().zip(moves) {
                if *alive {
                    for (p, v) in p.iter_mut().zip(act) {
                        *p += SPEED * v.clamp(-1.0, 1.0);
                    }
                }
            }
            s.steps += 1;
            let d = s.dists();
            let r = -0.5 * (d[0] + d[1]);
            s.ret += r;
            let outside = [
                s.p0.iter().any(|v| v.abs() > ARENA),
                s.p1.iter().any(|v| v.abs() > ARENA),
            ];
            for (a, (alive, outside)) in s.alive.iter_mut().zip(outside).enumerate() {
                let i = e * 2 + a;
                if *alive {
                    out.rewards[i] = r;
                    if outside {
                        *alive = false;
                        out.terminated[i] = true;
                    }
                }
            }
            let (alive, steps, ret) = (s.alive, s.steps, s.ret);
            if alive.iter().any(|v| *v) && steps >= MAX_STEPS {
                out.truncated[e * 2..e * 2 + 2].copy_from_slice(&alive);
            }
            let done = !alive.iter().any(|v| *v) || steps >= MAX_STEPS;
            if done {
                self.write_final(e, out);
                for _ in 0..2 {
                    out.episode_info.push(INFO_RETURN, ret);
                    out.episode_info.push(INFO_LENGTH, steps as f32);
                }
                out.episode_done[e] = true;
                self.reset_env(e);
            } else if out.terminated[e * 2] || out.terminated[e * 2 + 1] {
                self.write_final(e, out);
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
    fn spaces_rows_and_a_hand_computed_step() {
        let mut env = VecHeteroRendezvous::new(2);
        let spec = env.spec().clone();
        assert!(!spec.agents_alike());
        assert_eq!(
            (spec.act_dim(), spec.policy_dim(), spec.critic_dim()),
            (3, 6, 7)
        );
        let mut out = StepOutput::new(&spec);
        env.reset(1, &mut out).expect("reset");
        env.scenes[1] = Scene {
            p0: [0.0, 0.0],
            p1: [0.5, -0.5, 1.45],
            g: [0.3, 0.4],
            alive: [true; 2],
            ..Scene::default()
        };
        // Env 1: agent 0 moves +x (its padding value 9 is ignored), agent 1 moves −x and +z
        // and leaves the arena (z = 1.55 > 1.5).
        let mut actions = vec![0.0; 2 * 2 * 3];
        actions[6..12].copy_from_slice(&[1.0, 0.0, 9.0, -1.0, 0.0, 1.0]);
        env.step(&actions, &mut out).expect("step");
        // p₀ = (0.1, 0); p₁ = (0.4, −0.5, 1.55); G = (0.3, 0.4, 0).
        let d0 = (0.2_f32 * 0.2 + 0.4 * 0.4).sqrt();
        let d1 = (0.1_f32 * 0.1 + 0.9 * 0.9 + 1.55 * 1.55).sqrt();
        assert!(
            (out.rewards[2] + 0.5 * (d0 + d1)).abs() < 1e-6,
            "{}",
            out.rewards[2]
        );
        assert_eq!(out.rewards[2], out.rewards[3]);
        assert_eq!((out.terminated[2], out.terminated[3]), (false, true));
        assert_eq!((out.active[2], out.active[3]), (true, false));
        assert!(!out.episode_done[1]);
        // Agent 0's policy row (6): p₀, g − p₀, p₁ˣʸ − p₀.
        let close = |got: &[f32], want: &[f32]| {
            got.len() == want.len() && got.iter().zip(want).all(|(g, w)| (g - w).abs() < 1e-6)
        };
        let pol = &out.policy_obs[12..24];
        assert!(
            close(&pol[..6], &[0.1, 0.0, 0.2, 0.4, 0.3, -0.5]),
            "{pol:?}"
        );
        // Agent 1's (5 + 1 padding): p₁, p₀ − p₁ˣʸ, then exactly 0.
        assert!(close(&pol[6..11], &[0.4, -0.5, 1.55, -0.3, 0.5]), "{pol:?}");
        assert_eq!(pol[11], 0.0);
        // Critic rows (7): agent 0's o₀ and a zero; agent 1's o₁ and g − p₁ˣʸ.
        let cri = &out.critic_obs[14..28];
        assert!(close(&cri[..6], &pol[..6]) && cri[6] == 0.0, "{cri:?}");
        assert!(
            close(&cri[7..], &[0.4, -0.5, 1.55, -0.3, 0.5, -0.1, 0.9]),
            "{cri:?}"
        );
        assert!(close(
            &out.state[7..],
            &[0.1, 0.0, 0.4, -0.5, 1.55, 0.3, 0.4]
        ));
        // The dead agent is frozen; the reward still counts its distance.
        for t in 1..MAX_STEPS {
            env.step(&[0.0; 12], &mut out).expect("step");
            assert_eq!(out.rewards[3], 0.0, "dead agent gets no reward");
            assert_eq!(out.truncated[2], t + 1 == MAX_STEPS);
        }
        assert!(out.episode_done[1] && out.active[3]);
        let ret = out.episode_info.get(INFO_RETURN);
        // Env 1 ends with env 0 (same length): its return is the 40 rewards of a frozen scene.
        assert!((ret[2] + 40.0 * 0.5 * (d0 + d1)).abs() < 1e-3, "{ret:?}");
    }

    /// Mean return of a scripted policy over 256 episodes (`policy(own obs, agent)` → own action).
    fn scripted(policy: impl Fn(&[f32], usize) -> Vec<f32>) -> f32 {
        let mut env = VecHeteroRendezvous::new(256);
        let mut out = StepOutput::new(env.spec());
        env.reset(9, &mut out).expect("reset");
        let mut actions = vec![0.0; 256 * 2 * ACT];
        for _ in 0..MAX_STEPS {
            for i in 0..512 {
                let own = [6, 5][i % 2];
                let a = policy(&out.policy_obs[i * POLICY..i * POLICY + own], i % 2);
                actions[i * ACT..i * ACT + a.len()].copy_from_slice(&a);
            }
            env.step(&actions, &mut out).expect("step");
        }
        let r = out.episode_info.get(INFO_RETURN);
        r.iter().sum::<f32>() / r.len() as f32
    }

    /// The velocity toward `d` that does not overshoot.
    fn toward(d: &[f32]) -> Vec<f32> {
        let n = d.iter().map(|v| v * v).sum::<f32>().sqrt().max(1e-6);
        let s = (n / SPEED).min(1.0) / n;
        d.iter().map(|v| v * s).collect()
    }

    #[test]
    fn scripted_baselines_bracket_the_learning_threshold() {
        let zero = scripted(|_, a| vec![0.0; [2, 3][a]]);
        let leader_only = scripted(|o, a| {
            if a == 0 {
                toward(&o[2..4])
            } else {
                vec![0.0; 3]
            }
        });
        let both = scripted(|o, a| {
            if a == 0 {
                toward(&o[2..4])
            } else {
                toward(&[o[3], o[4], -o[2]])
            }
        });
        eprintln!("zero {zero:.2} leader-only {leader_only:.2} leader+follower {both:.2}");
        assert!(zero < -45.0, "{zero}");
        assert!(leader_only < -25.0, "{leader_only}");
        assert!(both > -14.0, "{both}");
    }
}
