//! Checkpoint round trip and exact resume.

use candle_core::Device;
use interplay_algos::config::{CriticInput, NetworkConfig, PpoConfig};
use interplay_algos::error::AlgoError;
use interplay_algos::ppo::Ppo;
use interplay_algos::testenvs::rendezvous::VecRendezvous;
use interplay_core::env::VecMultiAgentEnv;

fn config(shared: bool) -> PpoConfig {
    PpoConfig {
        n_steps: 16,
        n_epochs: 2,
        n_minibatches: 2,
        seed: 11,
        network: NetworkConfig {
            actor_hidden: vec![32],
            critic_hidden: vec![32],
            share_parameters: shared,
            agent_id: shared,
            critic_input: CriticInput::Centralized,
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

#[test]
fn interrupted_training_resumes_exactly() {
    for shared in [true, false] {
        let dir = tempfile::tempdir().expect("tmp");
        let path = dir.path().join("mid.safetensors");
        let mut env_a = VecRendezvous::new(8);
        let mut straight = Ppo::new(config(shared), env_a.spec(), &Device::Cpu).expect("ppo");
        for _ in 0..4 {
            straight.train_iteration(&mut env_a).expect("iter");
        }
        let mut env_b = VecRendezvous::new(8);
        let mut first = Ppo::new(config(shared), env_b.spec(), &Device::Cpu).expect("ppo");
        for _ in 0..2 {
            first.train_iteration(&mut env_b).expect("iter");
        }
        first.save(&path).expect("save");
        drop(first);
        let mut resumed = Ppo::load(&path, env_b.spec(), &Device::Cpu).expect("load");
        assert_eq!(resumed.iteration(), 2);
        for _ in 0..2 {
            resumed.train_iteration(&mut env_b).expect("iter");
        }
        assert_eq!(
            params(&straight),
            params(&resumed),
            "shared={shared}: parameters differ"
        );
        assert_eq!(straight.obs_normalizer(), resumed.obs_normalizer());
        assert_eq!(
            straight.learning_rate().to_bits(),
            resumed.learning_rate().to_bits()
        );
        assert_eq!(straight.env_steps(), resumed.env_steps());
        // The two runs must also act identically from here on.
        let obs = vec![0.3_f32; 8 * 2 * 6];
        assert_eq!(
            straight.act_deterministic(&obs).expect("act"),
            resumed.act_deterministic(&obs).expect("act")
        );
    }
}

#[test]
fn round_trip_restores_state_and_errors_name_the_file() {
    let dir = tempfile::tempdir().expect("tmp");
    let path = dir.path().join("ck.safetensors");
    let mut env = VecRendezvous::new(4);
    let mut ppo = Ppo::new(config(true), env.spec(), &Device::Cpu).expect("ppo");
    ppo.train_iteration(&mut env).expect("iter");
    ppo.save(&path).expect("save");
    assert!(
        !dir.path().join("ck.tmp").exists(),
        "temporary file left behind"
    );
    let back = Ppo::load(&path, env.spec(), &Device::Cpu).expect("load");
    assert_eq!(params(&ppo), params(&back));
    assert_eq!(ppo.obs_normalizer(), back.obs_normalizer());
    assert_eq!(back.config(), ppo.config());
    assert_ne!(
        params(&back),
        params(&Ppo::new(config(true), env.spec(), &Device::Cpu).expect("fresh"))
    );

    let missing = dir.path().join("nope.safetensors");
    let e = Ppo::load(&missing, env.spec(), &Device::Cpu)
        .err()
        .expect("error");
    assert!(matches!(e, AlgoError::Io { .. }) && e.to_string().contains("nope.safetensors"));
    std::fs::write(&missing, b"garbage").expect("write");
    let e = Ppo::load(&missing, env.spec(), &Device::Cpu)
        .err()
        .expect("error");
    assert!(matches!(e, AlgoError::Checkpoint { .. }), "{e}");
    // The checkpoint carries its own config (networks of other sizes load as saved) ...
    let other = PpoConfig {
        network: NetworkConfig {
            actor_hidden: vec![8],
            ..config(true).network
        },
        ..config(true)
    };
    let mut p2 = Ppo::new(other, env.spec(), &Device::Cpu).expect("ppo");
    p2.train_iteration(&mut env).expect("iter");
    p2.save(&path).expect("save");
    let back = Ppo::load(&path, env.spec(), &Device::Cpu).expect("load");
    assert_eq!(back.actor_critic().actors[0].layout().dims, [6 + 2, 8, 2]);
    // ... but an env of another size is rejected, naming the tensor.
    let e = Ppo::load(&path, VecRendezvous::new(3).spec(), &Device::Cpu)
        .err()
        .expect("error");
    assert!(e.to_string().contains("last.policy_obs"), "{e}");
}

/// Delegates to the rendezvous env and counts the learner's end-of-iteration calls.
struct Counting {
    inner: VecRendezvous,
    calls: u32,
}

impl VecMultiAgentEnv for Counting {
    fn spec(&self) -> &interplay_core::env::EnvSpec {
        self.inner.spec()
    }
    fn reset(
        &mut self,
        seed: u64,
        out: &mut interplay_core::env::StepOutput,
    ) -> Result<(), interplay_core::env::EnvError> {
        self.inner.reset(seed, out)
    }
    fn step(
        &mut self,
        actions: &[f32],
        out: &mut interplay_core::env::StepOutput,
    ) -> Result<(), interplay_core::env::EnvError> {
        self.inner.step(actions, out)
    }
    fn end_iteration(&mut self) -> Vec<(String, f64)> {
        self.calls += 1;
        vec![("schedule/calls".into(), f64::from(self.calls))]
    }
}

#[test]
fn the_trainer_ends_every_iteration_on_the_env_and_logs_its_metrics() {
    let mut env = Counting {
        inner: VecRendezvous::new(2),
        calls: 0,
    };
    let mut ppo = Ppo::new(config(true), env.spec(), &Device::Cpu).expect("ppo");
    let opts = interplay_algos::trainer::TrainOptions {
        iterations: 3,
        run_dir: None,
        checkpoint_every: 0,
        progress: false,
    };
    let last = interplay_algos::trainer::train(&mut ppo, &mut env, &opts).expect("train");
    assert_eq!(env.calls, 3);
    assert_eq!(last.get("schedule/calls"), Some(&3.0));
}
