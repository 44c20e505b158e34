//! Learning validation: PPO on Pendulum-v1 and MAPPO on the 2-agent guided rendezvous.

use candle_core::Device;
use interplay_algos::config::{CriticInput, LrSchedule, NetworkConfig, PpoConfig};
use interplay_algos::fastmath::Activation;
use interplay_algos::ppo::Ppo;
use interplay_algos::testenvs::hetero::VecHeteroRendezvous;
use interplay_algos::testenvs::{pendulum::VecPendulum, rendezvous::VecRendezvous};
use interplay_core::env::VecMultiAgentEnv;

fn small_net() -> NetworkConfig {
    NetworkConfig {
        actor_hidden: vec![64, 64],
        critic_hidden: vec![64, 64],
        activation: Activation::Elu,
        ..NetworkConfig::default()
    }
}

fn pendulum_config() -> PpoConfig {
    PpoConfig {
        n_steps: 64,
        n_epochs: 10,
        n_minibatches: 8,
        gamma: 0.95,
        gae_lambda: 0.95,
        entropy_coef: 0.0,
        learning_rate: 1e-3,
        lr_schedule: LrSchedule::Adaptive,
        max_grad_norm: 0.5,
        seed: 1,
        network: small_net(),
        ..PpoConfig::default()
    }
}

/// Trains and returns the mean episodic return of the last `tail` iterations that had episodes.
fn run(ppo: &mut Ppo, env: &mut dyn VecMultiAgentEnv, iters: u64, tail: usize) -> f64 {
    let mut returns = Vec::new();
    for i in 0..iters {
        let m = ppo.train_iteration(env).expect("iteration");
        if let Some(r) = m.get("charts/episodic_return") {
            returns.push(*r);
            if std::env::var_os("INTERPLAY_VERBOSE").is_some() {
                eprintln!(
                    "iter {i} return {r:.1} kl {:.4} lr {:.2e}",
                    m["losses/approx_kl"], m["charts/learning_rate"]
                );
            }
        }
    }
    let n = returns.len().min(tail);
    returns[returns.len() - n..].iter().sum::<f64>() / n as f64
}

fn iters(default: u64) -> u64 {
    std::env::var("INTERPLAY_ITERS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

#[test]
fn ppo_solves_pendulum() {
    let mut env = VecPendulum::new(32);
    let mut ppo = Ppo::new(pendulum_config(), env.spec(), &Device::Cpu).expect("ppo");
    let ret = run(&mut ppo, &mut env, iters(60), 5);
    eprintln!("pendulum final return {ret:.1}");
    assert!(
        ret > -400.0,
        "PPO on Pendulum-v1 reached only {ret:.1} (random ≈ −1200)"
    );
}

fn rendezvous_config(critic: CriticInput) -> PpoConfig {
    PpoConfig {
        n_steps: 40,
        n_epochs: 10,
        n_minibatches: 4,
        gamma: 0.95,
        entropy_coef: 0.0,
        seed: 3,
        network: NetworkConfig {
            critic_input: critic,
            agent_id: true,
            init_std: 0.5,
            ..small_net()
        },
        ..PpoConfig::default()
    }
}

#[test]
fn mappo_coordinates_on_guided_rendezvous() {
    let mut env = VecRendezvous::new(32);
    let mut ppo = Ppo::new(
        rendezvous_config(CriticInput::Centralized),
        env.spec(),
        &Device::Cpu,
    )
    .expect("ppo");
    let ret = run(&mut ppo, &mut env, iters(80), 5);
    eprintln!("rendezvous final return {ret:.1}");
    assert!(
        ret > -17.0,
        "MAPPO reached only {ret:.1} (scripted: agent 1 idle ≈ −24.6, zero ≈ −42.7, leader + follower ≈ −7.9)"
    );
}

/// Two agents of different spaces (a 2-D and a 3-D point, observations of 6 and 5 values): the
/// preset's `share_parameters: true` cannot be honoured, so each gets its own nets.
#[test]
fn mappo_learns_with_agents_of_different_spaces() {
    let mut env = VecHeteroRendezvous::new(32);
    let mut ppo = Ppo::new(
        rendezvous_config(CriticInput::Centralized),
        env.spec(),
        &Device::Cpu,
    )
    .expect("ppo");
    let ac = ppo.actor_critic();
    assert_eq!(ac.actors.len(), 2);
    assert_eq!(ac.actors[0].layout().dims, [6 + 2, 64, 64, 2]);
    assert_eq!(ac.actors[1].layout().dims, [5 + 2, 64, 64, 3]);
    let first = run(&mut ppo, &mut env, 2, 1);
    let ret = run(&mut ppo, &mut env, iters(80), 5);
    eprintln!("hetero rendezvous: first {first:.1}, final {ret:.1}");
    assert!(
        ret > -22.0 && ret > first + 15.0,
        "MAPPO went from {first:.1} to {ret:.1} (scripted: zero ≈ −46.1, agent 1 idle ≈ −28.2, leader + follower ≈ −8.7)"
    );
}
