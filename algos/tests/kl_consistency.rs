//! The KL / ratio of the first PPO mini-batch is ~0: the update sees exactly the policy that acted.

use candle_core::Device;
use interplay_algos::config::{CriticInput, LrSchedule, NetworkConfig, PpoConfig};
use interplay_algos::ppo::Ppo;
use interplay_algos::testenvs::hetero::VecHeteroRendezvous;
use interplay_algos::testenvs::{pendulum::VecPendulum, rendezvous::VecRendezvous};
use interplay_core::env::VecMultiAgentEnv;

fn cfg(network: NetworkConfig) -> PpoConfig {
    PpoConfig {
        n_steps: 16,
        n_epochs: 1,
        n_minibatches: 1,
        learning_rate: 1e-3,
        lr_schedule: LrSchedule::Fixed,
        network: NetworkConfig {
            actor_hidden: vec![32, 32],
            critic_hidden: vec![32, 32],
            init_std: 0.3,
            ..network
        },
        ..PpoConfig::default()
    }
}

fn check(ppo: &mut Ppo, env: &mut dyn VecMultiAgentEnv) {
    for it in 0..4 {
        let m = ppo.train_iteration(env).expect("iteration");
        let (kl, akl, cf) = (m["losses/kl"], m["losses/approx_kl"], m["losses/clipfrac"]);
        eprintln!("iter {it}: kl {kl:e} approx_kl {akl:e} clipfrac {cf}");
        assert!(
            kl.abs() < 1e-6 && akl.abs() < 1e-6 && cf == 0.0,
            "iter {it}: {m:?}"
        );
    }
}

#[test]
fn first_minibatch_kl_is_zero_pendulum() {
    let mut env = VecPendulum::new(8);
    let mut ppo = Ppo::new(cfg(NetworkConfig::default()), env.spec(), &Device::Cpu).expect("ppo");
    check(&mut ppo, &mut env);
}

#[test]
fn first_minibatch_kl_is_zero_rendezvous() {
    for (share, central) in [
        (true, CriticInput::Centralized),
        (false, CriticInput::Local),
    ] {
        let net = NetworkConfig {
            share_parameters: share,
            agent_id: true,
            critic_input: central,
            ..NetworkConfig::default()
        };
        let mut env = VecRendezvous::new(8);
        let mut ppo = Ppo::new(cfg(net), env.spec(), &Device::Cpu).expect("ppo");
        check(&mut ppo, &mut env);
    }
}

/// Stored log-probs equal the ones recomputed from the stored inputs (negligible update step).
#[test]
fn stored_log_probs_replay_exactly() {
    let net = NetworkConfig {
        share_parameters: false,
        agent_id: true,
        ..NetworkConfig::default()
    };
    let mut c = cfg(net);
    c.learning_rate = 1e-12;
    let mut env = VecRendezvous::new(8);
    let mut ppo = Ppo::new(c, env.spec(), &Device::Cpu).expect("ppo");
    for it in 0..3 {
        ppo.train_iteration(&mut env).expect("iteration");
        let (dlp, kl) = ppo.replay_rollout().expect("replay");
        eprintln!("iter {it}: max |Δ log π| {dlp:e}, KL {kl:e}");
        assert!(dlp < 1e-4 && kl < 1e-9, "iter {it}: {dlp} {kl}");
    }
}

/// Agents of different widths: the log-probabilities and KLs over each agent's own action dims
/// replay exactly, and the first mini-batch sees the policy that acted.
#[test]
fn agents_of_different_spaces_replay_exactly() {
    for central in [CriticInput::Centralized, CriticInput::Local] {
        let net = NetworkConfig {
            agent_id: true,
            critic_input: central,
            ..NetworkConfig::default()
        };
        let mut env = VecHeteroRendezvous::new(8);
        let mut ppo = Ppo::new(cfg(net.clone()), env.spec(), &Device::Cpu).expect("ppo");
        check(&mut ppo, &mut env);
        let mut c = cfg(net);
        c.learning_rate = 1e-12;
        let mut ppo = Ppo::new(c, env.spec(), &Device::Cpu).expect("ppo");
        for it in 0..3 {
            ppo.train_iteration(&mut env).expect("iteration");
            let (dlp, kl) = ppo.replay_rollout().expect("replay");
            assert!(dlp < 1e-4 && kl < 1e-9, "{central:?} iter {it}: {dlp} {kl}");
        }
    }
}
