//! interplay-experiment: one YAML describes an experiment end to end.
//!
//! [`Experiment`] is the typed schema (unknown keys are errors); [`load`] resolves a
//! file with its `extends:` chain and `--set` overrides, types it and validates what
//! types alone cannot (files exist, the robot loads, seeds are given).
//!
//! Sections: `name`, `description`, `robot`, `data` and `retarget` (where the reference
//! motions come from; [`data`] loads and retargets them, with a cache), `env`, `learner`
//! (which registered [`learner`] trains), `algo` (PPO's settings), `run`.
//!
//! [`grid`] expands grid files (experiments × axes × seeds) into cells; [`run`]
//! prepares run directories and runs cells on local workers, each failure kept to
//! its own cell.

mod constant_search;
pub mod data;
pub mod eval;
pub mod grid;
pub mod learner;
pub mod plot;
pub mod report;
pub mod run;
mod schema;
pub mod stats;
pub mod train;

pub use grid::{Cell, Grid, GridSpec, load_grid};
pub use run::{GridOptions, Runner, run_grid};
pub use schema::{
    DataSection, DataSource, Experiment, LearnerSection, RetargetSection, RobotSection, RunSection,
};

use std::path::{Path, PathBuf};

use interplay_core::config::{Config, ConfigError, Origin};
use interplay_robot::Robot;

/// Why an experiment file is not usable.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// Loading, layering or typing failed.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The config is well-typed but a value is unusable.
    #[error("{origin}: {key_path}: {message}")]
    Invalid {
        /// Where the key was set.
        origin: String,
        /// Dotted key path.
        key_path: String,
        /// What is wrong.
        message: String,
    },
}

/// A loaded experiment: the layered config (for printing, hashing, provenance) and its typed view.
#[derive(Debug, Clone)]
pub struct LoadedExperiment {
    /// The resolved, layered config.
    pub config: Config,
    /// The typed experiment.
    pub experiment: Experiment,
}

/// Loads, types and validates an experiment file with `--set` overrides.
pub fn load(path: &Path, overrides: &[String]) -> Result<LoadedExperiment, ExperimentError> {
    from_config(Config::load_with_overrides(path, overrides)?)
}

/// Types and validates an already layered config (e.g. an embedded benchmark task).
pub fn from_config(config: Config) -> Result<LoadedExperiment, ExperimentError> {
    let experiment: Experiment = config.deserialize()?;
    let loaded = LoadedExperiment { config, experiment };
    loaded.validate()?;
    Ok(loaded)
}

impl LoadedExperiment {
    /// Checks what the types cannot: the robot loads, the run section is usable and the learner
    /// is registered and accepts its params.
    pub fn validate(&self) -> Result<(), ExperimentError> {
        self.robot()?;
        if self.experiment.run.seeds.is_empty() {
            return Err(self.invalid("run.seeds", "give at least one seed".into()));
        }
        let section = &self.experiment.learner;
        learner::learner_kind(&section.name).map_err(|e| self.invalid("learner.name", e))?;
        // Every settings section belongs to a registered learner and passes its check, so a
        // typo in the name of a learner a grid axis selects later is caught now.
        for (name, params) in &section.settings {
            let key = format!("learner.{name}");
            let kind = learner::learner_kind(name)
                .map_err(|e| self.invalid(&key, format!("no such learner section: {e}")))?;
            (kind.check)(params).map_err(|e| self.invalid(&key, e))?;
        }
        Ok(())
    }

    /// Loads the robot the experiment names (built-in, or URDF + robot config files), with
    /// `robot.joints`' changes applied.
    pub fn robot(&self) -> Result<Robot, ExperimentError> {
        let mut robot = self.base_robot()?;
        for (name, change) in &self.experiment.robot.joints {
            robot = robot.with_joint_overrides([(name, change)]).map_err(|e| {
                let message = match e {
                    interplay_robot::RobotError::ConfigInvalid { message, .. } => message,
                    other => other.to_string(),
                };
                self.invalid(&format!("robot.joints.{name}"), message)
            })?;
        }
        Ok(robot)
    }

    fn base_robot(&self) -> Result<Robot, ExperimentError> {
        let section = &self.experiment.robot;
        match (&section.urdf, &section.config) {
            (None, None) => match section.name.as_str() {
                "h1" => Ok(Robot::h1()),
                other => Err(self.invalid(
                    "robot.name",
                    format!("unknown built-in robot `{other}` (known: h1); or give robot.urdf and robot.config"),
                )),
            },
            (Some(urdf), Some(cfg)) => {
                let urdf = self.resolve("robot.urdf", urdf);
                let cfg = self.resolve("robot.config", cfg);
                Robot::load(&urdf, &cfg).map_err(|e| self.invalid("robot.urdf", e.to_string()))
            }
            (Some(_), None) => Err(self.invalid("robot.urdf", "robot.urdf needs robot.config too".into())),
            (None, Some(_)) => Err(self.invalid("robot.config", "robot.config needs robot.urdf too".into())),
        }
    }

    /// A relative path resolved against the directory of the file that set the key.
    pub fn resolve(&self, key_path: &str, path: &Path) -> PathBuf {
        if path.is_absolute() {
            return path.to_owned();
        }
        match self.config.origin(key_path) {
            Some(Origin::File { file, .. }) => file.parent().unwrap_or(Path::new(".")).join(path),
            _ => path.to_owned(),
        }
    }

    pub(crate) fn invalid(&self, key_path: &str, message: String) -> ExperimentError {
        invalid_at(&self.config, key_path, message)
    }
}

/// An [`ExperimentError::Invalid`] pointing at where `key_path` was set (or at the file).
pub(crate) fn invalid_at(config: &Config, key_path: &str, message: String) -> ExperimentError {
    let origin = config.origin(key_path).map_or_else(
        || config.source().display().to_string(),
        ToString::to_string,
    );
    ExperimentError::Invalid {
        origin,
        key_path: key_path.to_owned(),
        message,
    }
}

#[cfg(test)]
mod tests;
