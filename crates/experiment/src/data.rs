//! Where an experiment's reference motions come from, and the env built on them.

use interplay_envs::sampling::{ClipOrder, PhaseSampling};
use interplay_envs::{InteractionEnv, ReferencePair};
use interplay_robot::Robot;

use crate::schema::DataSource;
use crate::{ExperimentError, LoadedExperiment};

/// The reference pairs an experiment trains on.
pub fn references(
    exp: &LoadedExperiment,
    robot: &Robot,
) -> Result<Vec<ReferencePair>, ExperimentError> {
    match exp.experiment.data.source {
        DataSource::Scripted => {
            interplay_envs::scripted::library(robot).map_err(|e| invalid(exp, "data.source", e))
        }
    }
}

/// Builds the vectorized env of an experiment with `n_envs` scenes (`eval`: every episode
/// starts at frame 0 and clips go round robin, the evaluation protocol).
pub fn build_env(
    exp: &LoadedExperiment,
    n_envs: usize,
    eval: bool,
) -> Result<InteractionEnv, ExperimentError> {
    let robot = exp.robot()?;
    let library = references(exp, &robot)?;
    let mut cfg = exp.experiment.env.clone();
    if eval {
        cfg.reset.sampling = PhaseSampling::Start;
        cfg.reset.clip_order = ClipOrder::RoundRobin;
    }
    InteractionEnv::new(&cfg, &robot, &library, n_envs).map_err(|e| invalid(exp, "env", e))
}

fn invalid(exp: &LoadedExperiment, key: &str, e: impl std::fmt::Display) -> ExperimentError {
    exp.invalid(key, e.to_string())
}
