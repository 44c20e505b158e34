//! Learners selected by name: `learner.name` in an experiment YAML picks one from a registry,
//! so any registered learner trains on any experiment or benchmark task through the same
//! `interplay train`, `interplay grid`, evaluation and resume.
//!
//! Built in: `ppo` (PPO / MAPPO, configured by `learner.ppo`) and `constant_search`
//! ([`ConstantSearch`], a minimal example). A new Rust learner implements [`Learner`]
//! (training: [`Algorithm`](interplay_algos::trainer::Algorithm); acting: [`Learner::act_deterministic`]), saves itself as a
//! [`LearnerCheckpoint`] (so checkpoint lookup, resume and evaluation find and verify it), and
//! is made known with [`register_learner`] before the CLI runs: a binary of a few lines calling
//! `register_learner` and then `interplay_cli::run_from` is an `interplay` with one more
//! learner (see `docs/benchmark.md`).
//!
//! [`LearnerCheckpoint`]: interplay_algos::checkpoint::LearnerCheckpoint

use std::path::Path;
use std::sync::{LazyLock, RwLock};

use interplay_core::env::EnvSpec;

mod constant_search;
mod contract;
mod ppo;

pub use constant_search::{ConstantSearch, ConstantSearchParams};
pub use contract::{Learner, LearnerInit, LearnerKind, LoadedLearner};

use crate::run::RunnerError;

static REGISTRY: LazyLock<RwLock<Vec<LearnerKind>>> =
    LazyLock::new(|| RwLock::new(vec![ppo::kind(), constant_search::kind()]));

/// Makes a learner selectable by `learner.name` (replacing one of the same name).
pub fn register_learner(kind: LearnerKind) {
    let mut reg = REGISTRY
        .write()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    reg.retain(|k| k.name != kind.name);
    reg.push(kind);
}

/// Every registered learner, built-in ones first.
pub fn learners() -> Vec<LearnerKind> {
    REGISTRY
        .read()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
        .clone()
}

/// The registered learner `name`, or an error listing the known ones.
pub fn learner_kind(name: &str) -> Result<LearnerKind, UnknownLearner> {
    let all = learners();
    all.iter()
        .find(|k| k.name == name)
        .copied()
        .ok_or_else(|| UnknownLearner {
            name: name.to_owned(),
            registered: all.iter().map(|k| k.name).collect(),
        })
}

/// A learner name that no registered learner has.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown learner `{name}` (registered: {})", registered.join(", "))]
pub struct UnknownLearner {
    /// The name asked for.
    pub name: String,
    /// The registered names.
    pub registered: Vec<&'static str>,
}

/// Loads a checkpoint of any registered learner (the file says which) to act with.
pub fn load_for_eval(path: &Path, spec: &EnvSpec) -> Result<Box<dyn Learner>, RunnerError> {
    let name = interplay_algos::checkpoint::learner_of(path)?;
    let kind = learner_kind(&name).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok((kind.load)(path, spec)?.learner)
}
