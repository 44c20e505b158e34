//! PPO / MAPPO ([`interplay_algos::ppo::Ppo`]) as the registered learner `ppo`.

use candle_core::Device;
use interplay_algos::error::AlgoError;
use interplay_algos::ppo::Ppo;
use serde_json::Value;

use super::contract::{Learner, LearnerKind, LoadedLearner};

impl Learner for Ppo {
    fn act_deterministic(&self, policy_obs: &[f32]) -> Result<Vec<f32>, AlgoError> {
        Ppo::act_deterministic(self, policy_obs)
    }
    fn env_steps(&self) -> u64 {
        Ppo::env_steps(self)
    }
}

/// The registry entry of `ppo` (settings under `algo:`).
pub(super) fn kind() -> LearnerKind {
    LearnerKind {
        name: "ppo",
        about: "PPO / MAPPO (IPPO with a local critic, MAPPO with a centralized one); settings under `algo:`",
        check: |params| match params {
            Value::Null => Ok(()),
            Value::Object(m) if m.is_empty() => Ok(()),
            _ => Err("ppo takes its settings from `algo:`, not from `learner.ppo`".into()),
        },
        create: |init| {
            let mut cfg = init.experiment.algo.clone();
            cfg.seed = init.seed;
            Ok(Box::new(Ppo::new(cfg, init.spec, &Device::Cpu)?))
        },
        load: |path, spec| {
            // The rollout state is not loaded: a resumed run restarts its episodes anyway
            // (see `interplay_algos::trainer`), and evaluation may use another env count.
            Ok(LoadedLearner {
                learner: Box::new(Ppo::load_for_eval(path, spec, &Device::Cpu)?),
                env_schedule: interplay_algos::checkpoint::env_schedule_of(path)?,
            })
        },
    }
}
