//! PPO / MAPPO ([`interplay_algos::ppo::Ppo`]) as the registered learner `ppo`.

use candle_core::Device;
use interplay_algos::error::AlgoError;
use interplay_algos::ppo::Ppo;

use super::contract::{Learner, LearnerKind, LoadedLearner};

impl Learner for Ppo {
    fn act_deterministic(&self, policy_obs: &[f32]) -> Result<Vec<f32>, AlgoError> {
        Ppo::act_deterministic(self, policy_obs)
    }
    fn env_steps(&self) -> u64 {
        Ppo::env_steps(self)
    }
}

/// The registry entry of `ppo` (settings under `learner.ppo`, typed in the schema and checked
/// with the rest of the experiment, so the entry has nothing left to check).
pub(super) fn kind() -> LearnerKind {
    LearnerKind {
        name: "ppo",
        about: "PPO / MAPPO (IPPO with a local critic, MAPPO with a centralized one); settings under `learner.ppo`",
        check: |_| Ok(()),
        create: |init| {
            let mut cfg = init.experiment.learner.ppo.clone();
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
