//! PPO with agents of different spaces: the padding of the env's rows is never read and never
//! written (actions sent to the env have zeros there, padded observations change nothing).

use candle_core::Device;
use interplay_algos::config::{CriticInput, NetworkConfig, PpoConfig};
use interplay_algos::ppo::{Metrics, Ppo};
use interplay_algos::testenvs::hetero::VecHeteroRendezvous;
use interplay_core::env::{EnvError, EnvSpec, StepOutput, VecMultiAgentEnv};

/// The hetero env, recording every action batch it receives and optionally writing `fill`
/// into the padding of every observation row (policy, critic and their final copies).
struct Probe {
    inner: VecHeteroRendezvous,
    fill: Option<f32>,
    actions: Vec<Vec<f32>>,
}

impl Probe {
    fn new(n_envs: usize, fill: Option<f32>) -> Self {
        Self {
            inner: VecHeteroRendezvous::new(n_envs),
            fill,
            actions: Vec::new(),
        }
    }

    fn dirty(&self, out: &mut StepOutput) {
        let Some(v) = self.fill else { return };
        let spec = self.inner.spec();
        let own = |a: usize| {
            let s = &spec.agents[a];
            (s.policy_obs.flat_dim(), s.critic_obs.flat_dim())
        };
        for (buf, width, critic) in [
            (&mut out.policy_obs, spec.policy_dim(), false),
            (&mut out.final_policy_obs, spec.policy_dim(), false),
            (&mut out.critic_obs, spec.critic_dim(), true),
            (&mut out.final_critic_obs, spec.critic_dim(), true),
        ] {
            for (i, row) in buf.chunks_mut(width).enumerate() {
                let (p, c) = own(i % 2);
                row[if critic { c } else { p }..].fill(v);
            }
        }
    }
}

impl VecMultiAgentEnv for Probe {
    fn spec(&self) -> &EnvSpec {
        self.inner.spec()
    }
    fn reset(&mut self, seed: u64, out: &mut StepOutput) -> Result<(), EnvError> {
        self.inner.reset(seed, out)?;
        self.dirty(out);
        Ok(())
    }
    fn step(&mut self, actions: &[f32], out: &mut StepOutput) -> Result<(), EnvError> {
        self.actions.push(actions.to_vec());
        self.inner.step(actions, out)?;
        self.dirty(out);
        Ok(())
    }
}

fn config(critic: CriticInput, agent_id: bool) -> PpoConfig {
    PpoConfig {
        n_steps: 16,
        n_epochs: 2,
        n_minibatches: 2,
        seed: 4,
        network: NetworkConfig {
            actor_hidden: vec![16],
            critic_hidden: vec![16],
            critic_input: critic,
            agent_id,
            ..NetworkConfig::default()
        },
        ..PpoConfig::default()
    }
}

fn params(p: &Ppo) -> Vec<Vec<f32>> {
    p.actor_critic()
        .vars()
        .iter()
        .map(|v| v.flatten_all().and_then(|t| t.to_vec1()).expect("vec"))
        .collect()
}

/// Three iterations; the metrics as bit patterns (but the timing).
fn train(cfg: &PpoConfig, env: &mut Probe) -> (Ppo, Vec<Vec<(String, u64)>>) {
    let mut ppo = Ppo::new(cfg.clone(), env.spec(), &Device::Cpu).expect("ppo");
    let metrics = (0..3)
        .map(|_| {
            let m: Metrics = ppo.train_iteration(env).expect("iteration");
            m.into_iter()
                .filter(|(k, _)| k != "charts/SPS")
                .map(|(k, v)| (k, v.to_bits()))
                .collect()
        })
        .collect();
    (ppo, metrics)
}

#[test]
fn the_env_gets_zeros_in_the_padding_and_padded_observations_change_nothing() {
    for (critic, agent_id) in [
        (CriticInput::Local, true),
        (CriticInput::Centralized, false),
    ] {
        let cfg = config(critic, agent_id);
        let mut clean = Probe::new(4, None);
        let (a, metrics_a) = train(&cfg, &mut clean);
        assert_eq!(a.actor_critic().actors.len(), 2, "one actor per agent");
        // Agent 0 acts in 2 dims: the third value of its row is exactly 0; agent 1 uses 3.
        let rows: Vec<&[f32]> = clean.actions.iter().flat_map(|b| b.chunks(3)).collect();
        assert_eq!(rows.len(), 3 * 16 * 4 * 2);
        assert!(rows.iter().step_by(2).all(|r| r[2] == 0.0 && r[0] != 0.0));
        assert!(rows.iter().skip(1).step_by(2).all(|r| r[2] != 0.0));

        // The same run with garbage in every observation's padding is the same run.
        let mut dirty = Probe::new(4, Some(1e6));
        let (b, metrics_b) = train(&cfg, &mut dirty);
        assert_eq!(clean.actions, dirty.actions, "{critic:?}: actions differ");
        assert_eq!(params(&a), params(&b), "{critic:?}: parameters differ");
        assert_eq!(metrics_a, metrics_b, "{critic:?}: metrics differ");
        assert_eq!(a.obs_normalizers(), b.obs_normalizers());
        // Each agent's statistics are over its own dims.
        let widths: Vec<usize> = a.obs_normalizers().iter().map(|n| n.dim()).collect();
        assert_eq!(widths, [6, 5]);

        // Acting: NaN in the padding reaches no output, and the padding of the actions is 0.
        let mut out = StepOutput::new(clean.spec());
        clean.reset(8, &mut out).expect("reset");
        let acts = a.act_deterministic(&out.policy_obs).expect("act");
        for row in out.policy_obs.chunks_mut(6).skip(1).step_by(2) {
            row[5] = f32::NAN;
        }
        assert_eq!(acts, a.act_deterministic(&out.policy_obs).expect("act"));
        assert_eq!(acts.len(), 4 * 2 * 3);
        for row in acts.chunks(6) {
            assert!(row[2] == 0.0 && row[0] != 0.0 && row[5] != 0.0, "{row:?}");
        }
    }
}
