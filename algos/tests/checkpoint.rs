//! Checkpoint round trip and exact resume.

use candle_core::Device;
use interplay_algos::config::{CriticInput, NetworkConfig, PpoConfig};
use interplay_algos::error::AlgoError;
use interplay_algos::ppo::Ppo;
use interplay_algos::testenvs::hetero::VecHeteroRendezvous;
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
    // For acting, the rollout state is left out: the same actor acts in 3 envs.
    let eval = Ppo::load_for_eval(&path, VecRendezvous::new(3).spec(), &Device::Cpu).expect("load");
    let obs1 = vec![0.25f32; env.spec().n_agents() * env.spec().policy_dim()];
    let one = back.act_deterministic(&obs1[..]).expect("act");
    let three = eval.act_deterministic(&obs1.repeat(3)).expect("act");
    assert_eq!(three, one.repeat(3));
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
    fn schedule_state(&self) -> Vec<f64> {
        vec![f64::from(self.calls)]
    }
    fn set_schedule_state(&mut self, state: &[f64]) -> Result<(), interplay_core::env::EnvError> {
        self.calls = state.first().copied().unwrap_or(0.0) as u32;
        Ok(())
    }
}

fn counting(n: usize) -> Counting {
    Counting {
        inner: VecRendezvous::new(n),
        calls: 0,
    }
}

fn iterations_logged(dir: &std::path::Path) -> Vec<u64> {
    std::fs::read_to_string(dir.join("metrics.jsonl"))
        .expect("jsonl")
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).expect("row");
            v["iteration"].as_f64().expect("iteration") as u64
        })
        .collect()
}

#[test]
fn a_crashed_run_resumes_past_a_corrupt_checkpoint_bit_for_bit() {
    use interplay_algos::trainer::{TrainOptions, resume_ppo, train, train_with};
    let opts = |dir: &std::path::Path| TrainOptions {
        iterations: 6,
        run_dir: Some(dir.to_owned()),
        checkpoint_every: 2,
        progress: false,
    };
    let straight_dir = tempfile::tempdir().expect("tmp");
    let mut env_a = counting(3);
    let mut straight = Ppo::new(config(false), env_a.spec(), &Device::Cpu).expect("ppo");
    train(&mut straight, &mut env_a, &opts(straight_dir.path())).expect("train");

    // The crash: the process dies in iteration 5 (after checkpoints 2 and 4) ...
    let dir = tempfile::tempdir().expect("tmp");
    let mut env_b = counting(3);
    let mut crashed = Ppo::new(config(false), env_b.spec(), &Device::Cpu).expect("ppo");
    let err = train_with(
        &mut crashed,
        &mut env_b,
        &opts(dir.path()),
        &mut |_, it, _| {
            if it == 5 {
                Err(AlgoError::Mismatch("simulated crash".into()))
            } else {
                Ok(())
            }
        },
    );
    assert!(err.is_err());
    drop((crashed, env_b));
    // ... while writing checkpoint 4, which is cut short, and mid-way through a metrics line.
    let ck = dir.path().join("checkpoints");
    let newest = ck.join("iter_000004.safetensors");
    let len = std::fs::metadata(&newest).expect("ck").len();
    let file = std::fs::OpenOptions::new()
        .write(true)
        .open(&newest)
        .expect("open");
    file.set_len(len - 100).expect("truncate");
    let mut jsonl = std::fs::read_to_string(dir.path().join("metrics.jsonl")).expect("jsonl");
    jsonl.push_str(r#"{"charts/episodic_return":-1.2,"iterat"#);
    std::fs::write(dir.path().join("metrics.jsonl"), jsonl).expect("write");

    let mut env_c = counting(3);
    let resumed = resume_ppo(dir.path(), &mut env_c, &Device::Cpu)
        .expect("resume")
        .expect("a checkpoint");
    assert!(resumed.checkpoint.ends_with("iter_000002.safetensors"));
    assert_eq!(resumed.rejected.len(), 1, "{:?}", resumed.rejected);
    assert!(resumed.rejected[0].to_string().contains("iter_000004"));
    assert_eq!(env_c.calls, 2, "schedule state restored");
    let mut ppo = resumed.learner;
    train(&mut ppo, &mut env_c, &opts(dir.path())).expect("resume training");

    assert_eq!(params(&straight), params(&ppo), "parameters differ");
    assert_eq!(straight.env_steps(), ppo.env_steps());
    assert_eq!(iterations_logged(dir.path()), vec![1, 2, 3, 4, 5, 6]);
    assert_eq!(
        iterations_logged(straight_dir.path()),
        vec![1, 2, 3, 4, 5, 6]
    );
    let csv = std::fs::read_to_string(dir.path().join("metrics.csv")).expect("csv");
    assert_eq!(csv.lines().count(), 7, "header + 6 rows");
    assert_eq!(straight.obs_normalizer(), ppo.obs_normalizer());
    assert_eq!(
        straight.learning_rate().to_bits(),
        ppo.learning_rate().to_bits()
    );
    assert_eq!(env_a.calls, env_c.calls);
}

#[test]
fn a_flipped_byte_fails_the_checksum() {
    let dir = tempfile::tempdir().expect("tmp");
    let path = dir.path().join("ck.safetensors");
    let mut env = VecRendezvous::new(2);
    let mut ppo = Ppo::new(config(true), env.spec(), &Device::Cpu).expect("ppo");
    ppo.train_iteration(&mut env).expect("iter");
    ppo.save_with_schedule(&path, &[0.5, 2.0]).expect("save");
    assert_eq!(
        interplay_algos::checkpoint::verify(&path).expect("valid"),
        1
    );
    let (_, schedule) = Ppo::load_with_schedule(&path, env.spec(), &Device::Cpu).expect("load");
    assert_eq!(schedule, vec![0.5, 2.0]);
    let mut bytes = std::fs::read(&path).expect("read");
    let n = bytes.len();
    bytes[n - 3] ^= 0x10;
    std::fs::write(&path, bytes).expect("write");
    let e = interplay_algos::checkpoint::verify(&path).expect_err("corrupt");
    assert!(e.to_string().contains("checksum mismatch"), "{e}");
    assert!(e.to_string().contains("ck.safetensors"), "{e}");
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

#[test]
fn a_learner_checkpoint_round_trips_and_shares_the_checks_of_ppo_files() {
    use interplay_algos::checkpoint::{
        LearnerCheckpoint, env_schedule_of, latest_valid, learner_of, verify,
    };
    let dir = tempfile::tempdir().expect("tmp");
    let ck = LearnerCheckpoint {
        learner: "es".into(),
        iteration: 7,
        env_schedule: vec![0.25, f64::NEG_INFINITY, 1e-300],
        tensors: [("best".to_owned(), vec![1.5, -2.0, 0.0])].into(),
        f64_tensors: [("stats".to_owned(), vec![1e-300, -0.1])].into(),
        u8_tensors: [("mask".to_owned(), vec![0, 1, 1])].into(),
        meta: [("sigma".to_owned(), "0.1".to_owned())].into(),
    };
    let ckpts = dir.path().join("checkpoints");
    std::fs::create_dir_all(&ckpts).expect("dir");
    let path = ckpts.join("iter_000007.safetensors");
    ck.save(&path).expect("save");
    assert_eq!(LearnerCheckpoint::load(&path).expect("load"), ck);
    assert_eq!(verify(&path).expect("valid"), 7);
    assert_eq!(learner_of(&path).expect("learner"), "es");
    assert_eq!(env_schedule_of(&path).expect("schedule"), ck.env_schedule);
    assert_eq!(
        ck.tensor(&path, "best", 3).expect("best"),
        &[1.5, -2.0, 0.0]
    );
    let wrong = ck.tensor(&path, "best", 4).expect_err("length");
    assert!(wrong.to_string().contains("expected [4]"), "{wrong}");

    // A PPO file says `ppo`; a reserved key is refused; a corrupt newer file is skipped.
    let ppo = Ppo::new(config(true), VecRendezvous::new(2).spec(), &Device::Cpu).expect("ppo");
    let ppo_path = dir.path().join("ppo.safetensors");
    ppo.save(&ppo_path).expect("save");
    assert_eq!(learner_of(&ppo_path).expect("learner"), "ppo");
    let mut reserved = ck.clone();
    reserved.meta.insert("iteration".into(), "9".into());
    assert!(reserved.save(&dir.path().join("r.safetensors")).is_err());
    let newer = ckpts.join("iter_000008.safetensors");
    let mut bytes = std::fs::read(&path).expect("read");
    let last = bytes.len() - 1;
    bytes[last] ^= 0x40;
    std::fs::write(&newer, &bytes).expect("write");
    let (found, rejected) = latest_valid(&ckpts);
    assert_eq!(found.expect("a valid one").1, 7);
    assert!(
        rejected[0].to_string().contains("checksum"),
        "{:?}",
        rejected
    );
}

/// PPO files of the format before the common container (`interplay-ppo-v1`: the same tensors
/// and metadata, no `learner` entry) still load, and resume the same as the new file.
#[test]
fn a_ppo_file_of_the_older_format_still_loads_and_resumes_the_same() {
    use interplay_algos::checkpoint::{FORMAT, LearnerCheckpoint, learner_of};
    use safetensors::SafeTensors;
    let dir = tempfile::tempdir().expect("tmp");
    let mut env = VecRendezvous::new(4);
    let mut ppo = Ppo::new(config(true), env.spec(), &Device::Cpu).expect("ppo");
    ppo.train_iteration(&mut env).expect("iter");
    let new = dir.path().join("new.safetensors");
    ppo.save(&new).expect("save");
    assert_eq!(
        LearnerCheckpoint::load(&new).expect("container").learner,
        "ppo"
    );

    // The same file as the older writer made it: its format tag, no `learner` entry (and no
    // checksum, which such a file loads without).
    let bytes = std::fs::read(&new).expect("read");
    let (_, header) = SafeTensors::read_metadata(&bytes).expect("header");
    let mut meta = header.metadata().clone().expect("meta");
    meta.insert("format".into(), FORMAT.into());
    meta.remove("learner");
    meta.remove("checksum");
    let st = SafeTensors::deserialize(&bytes).expect("tensors");
    let views: Vec<(String, safetensors::tensor::TensorView)> = st.tensors();
    let old = dir.path().join("old.safetensors");
    std::fs::write(
        &old,
        safetensors::serialize(views, Some(meta)).expect("ser"),
    )
    .expect("write");
    assert_eq!(learner_of(&old).expect("learner"), "ppo");

    let mut from_new = Ppo::load(&new, env.spec(), &Device::Cpu).expect("new loads");
    let mut from_old = Ppo::load(&old, env.spec(), &Device::Cpu).expect("old loads");
    let (mut env_a, mut env_b) = (VecRendezvous::new(4), VecRendezvous::new(4));
    from_new.train_iteration(&mut env_a).expect("iter");
    from_old.train_iteration(&mut env_b).expect("iter");
    assert_eq!(params(&from_new), params(&from_old));
}

fn hetero_config(critic: CriticInput) -> PpoConfig {
    PpoConfig {
        network: NetworkConfig {
            critic_input: critic,
            agent_id: true,
            ..config(true).network
        },
        ..config(true)
    }
}

/// Agents of different spaces: per-agent nets and normalizers come back bit for bit, and an
/// interrupted run resumes as the uninterrupted one.
#[test]
fn agents_of_different_spaces_round_trip_and_resume_exactly() {
    use interplay_algos::checkpoint::LearnerCheckpoint;
    for critic in [CriticInput::Local, CriticInput::Centralized] {
        let dir = tempfile::tempdir().expect("tmp");
        let path = dir.path().join("mid.safetensors");
        let mut env_a = VecHeteroRendezvous::new(6);
        let mut straight =
            Ppo::new(hetero_config(critic), env_a.spec(), &Device::Cpu).expect("ppo");
        for _ in 0..4 {
            straight.train_iteration(&mut env_a).expect("iter");
        }
        let mut env_b = VecHeteroRendezvous::new(6);
        let mut first = Ppo::new(hetero_config(critic), env_b.spec(), &Device::Cpu).expect("ppo");
        for _ in 0..2 {
            first.train_iteration(&mut env_b).expect("iter");
        }
        first.save(&path).expect("save");
        let back = Ppo::load(&path, env_b.spec(), &Device::Cpu).expect("load");
        assert_eq!(params(&first), params(&back), "{critic:?}");
        assert_eq!(
            first.obs_normalizers(),
            back.obs_normalizers(),
            "{critic:?}"
        );
        assert_eq!(back.config(), first.config());
        let ck = LearnerCheckpoint::load(&path).expect("container");
        assert_eq!(ck.f64_tensors["obs_norm.1.mean"].len(), 5);
        // A local critic keeps one normalizer per agent; a centralized one reads one state.
        let critic_norms: Vec<(&str, usize)> = ck
            .f64_tensors
            .iter()
            .filter(|(k, _)| k.starts_with("critic_norm.") && k.ends_with(".mean"))
            .map(|(k, v)| (k.as_str(), v.len()))
            .collect();
        let want = match critic {
            CriticInput::Local => vec![("critic_norm.0.mean", 6), ("critic_norm.1.mean", 7)],
            CriticInput::Centralized => vec![("critic_norm.mean", 7)],
        };
        assert_eq!(critic_norms, want, "{critic:?}");
        drop((first, back));
        let mut resumed = Ppo::load(&path, env_b.spec(), &Device::Cpu).expect("load");
        for _ in 0..2 {
            resumed.train_iteration(&mut env_b).expect("iter");
        }
        assert_eq!(
            params(&straight),
            params(&resumed),
            "{critic:?}: parameters differ"
        );
        assert_eq!(straight.obs_normalizers(), resumed.obs_normalizers());
        assert_eq!(
            straight.learning_rate().to_bits(),
            resumed.learning_rate().to_bits()
        );
        assert_eq!(straight.env_steps(), resumed.env_steps());
        let obs = vec![0.3_f32; 6 * 2 * 6];
        let acts = straight.act_deterministic(&obs).expect("act");
        assert_eq!(acts, resumed.act_deterministic(&obs).expect("act"));
        // For acting in another number of envs, the same actors.
        let eval = Ppo::load_for_eval(&path, VecHeteroRendezvous::new(1).spec(), &Device::Cpu)
            .expect("eval");
        let one = eval.act_deterministic(&obs[..12]).expect("act");
        assert_eq!(one.len(), 6);
        assert_eq!(one[2], 0.0, "agent 0's padding");
    }
}

/// A checkpoint of agents with other spaces is an error naming the agent and the widths.
#[test]
fn a_checkpoint_of_agents_with_other_spaces_is_refused_naming_the_agent() {
    use interplay_algos::checkpoint::{AGENT_WIDTHS, LearnerCheckpoint};
    let dir = tempfile::tempdir().expect("tmp");
    let (hetero_env, alike_env) = (VecHeteroRendezvous::new(2), VecRendezvous::new(2));
    let hetero = dir.path().join("hetero.safetensors");
    let cfg = hetero_config(CriticInput::Local);
    Ppo::new(cfg.clone(), hetero_env.spec(), &Device::Cpu)
        .expect("ppo")
        .save(&hetero)
        .expect("save");
    let alike = dir.path().join("alike.safetensors");
    Ppo::new(cfg, alike_env.spec(), &Device::Cpu)
        .expect("ppo")
        .save(&alike)
        .expect("save");
    // Agent 0 is the same in both envs (action 2, policy 6, critic 6); agent 1 differs.
    let e = Ppo::load(&hetero, alike_env.spec(), &Device::Cpu)
        .err()
        .expect("error");
    let msg = e.to_string();
    assert!(matches!(e, AlgoError::Checkpoint { .. }), "{msg}");
    assert!(
        msg.contains("hetero.safetensors")
            && msg.contains("agent 1 (humanoid_1) has action 2, policy obs 6, critic obs 6")
            && msg.contains("saved for action 3, policy obs 5, critic obs 7"),
        "{msg}"
    );
    let e = Ppo::load_for_eval(&alike, hetero_env.spec(), &Device::Cpu)
        .err()
        .expect("error");
    assert!(
        e.to_string()
            .contains("agent 1 (humanoid_1) has action 3, policy obs 5, critic obs 7"),
        "{e}"
    );
    // A file from before the widths were saved was for agents alike: it loads into such an
    // env, and is refused by one whose agents differ.
    let mut old = LearnerCheckpoint::load(&alike).expect("container");
    assert!(old.meta.remove(AGENT_WIDTHS).is_some());
    let old_path = dir.path().join("old.safetensors");
    old.save(&old_path).expect("save");
    Ppo::load(&old_path, alike_env.spec(), &Device::Cpu).expect("an alike env loads it");
    let e = Ppo::load(&old_path, hetero_env.spec(), &Device::Cpu)
        .err()
        .expect("error");
    assert!(
        e.to_string().contains("share their spaces")
            && e.to_string().contains("humanoid_1: action 3"),
        "{e}"
    );
}
