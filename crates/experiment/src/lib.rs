//! interplay-experiment: one YAML describes an experiment end to end.
//!
//! [`Experiment`] is the typed schema (unknown keys are errors); [`load`] resolves a
//! file with its `extends:` chain and `--set` overrides, types it and validates what
//! types alone cannot (files exist, the robot loads, seeds are given).
//!
//! Sections: `name`, `description`, `robot`, `data` and `retarget` (where the reference
//! motions come from; [`data`] loads and retargets them, with a cache), `env`, `learner`
//! (which registered [`learner`] trains, and its settings: `learner.ppo` for PPO), `run`.
//!
//! [`grid`] expands grid files (experiments × axes × seeds) into cells; [`run`]
//! prepares run directories and runs cells on local workers, each failure kept to
//! its own cell.

pub mod data;
pub mod eval;
pub mod grid;
pub mod learner;
pub mod run;
mod schema;
pub mod train;

pub use grid::{Cell, Grid, GridSpec, load_grid};
pub use run::{GridOptions, Runner, run_grid};
pub use schema::{
    DataSection, DataSource, Experiment, LearnerSection, RetargetSection, RobotEntry, RobotSection,
    RunSection,
};

use std::path::{Path, PathBuf};

use interplay_core::config::{Config, ConfigError, MovedKey, Origin};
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

/// A loaded experiment: the layered config (for printing, hashing, provenance), its typed
/// view, and what its names and relative paths resolve to.
#[derive(Debug, Clone)]
pub struct LoadedExperiment {
    /// The resolved, layered config.
    pub config: Config,
    /// The typed experiment.
    pub experiment: Experiment,
    /// The robot and the paths, resolved once when the experiment loads.
    pub resolved: Resolved,
}

/// What an experiment's names and relative paths resolve to, computed once by
/// [`from_config`] so that everything downstream reads values instead of resolving sections
/// again (each relative path against the file that set it).
#[derive(Debug, Clone)]
pub struct Resolved {
    /// The robots: one for every agent (`robot`: its name, or `robot.urdf` + `robot.config`,
    /// with `robot.joints`' changes applied), or one per agent (`robots`).
    pub robots: Vec<Robot>,
    /// `data.path`: the clips or Inter-X folder, if set.
    pub data_path: Option<PathBuf>,
    /// `data.body` as a file; `None` for the built-in body.
    pub body_file: Option<PathBuf>,
    /// `retarget.cache_dir`, if set.
    pub cache_dir: Option<PathBuf>,
    /// `run.output_dir`.
    pub output_dir: PathBuf,
    /// Every path key the config sets ([`PATH_KEYS`]) → where it points, made absolute (what
    /// a run directory records in [`RUN_PATHS_FILE`]).
    pub paths: PathAnchors,
}

impl Resolved {
    /// One robot per agent for a scene of `n_agents` (the clips decide the count).
    pub fn robots_for(&self, n_agents: usize) -> Result<Vec<&Robot>, interplay_envs::EnvsError> {
        interplay_envs::env::robots_per_agent(&self.robots, n_agents)
    }

    /// The robot of every agent: `None` when the agents are different robots (`robots`).
    pub fn shared_robot(&self) -> Option<&Robot> {
        match self.robots.as_slice() {
            [one] => Some(one),
            _ => None,
        }
    }

    fn of(config: &Config, e: &Experiment, anchors: &PathAnchors) -> Result<Self, ExperimentError> {
        let path = |key: &str, p: &Path| resolve_path(config, key, p, anchors);
        let paths = path_keys(e)
            .iter()
            .filter_map(|key| {
                let key = key.as_str();
                let pointer = format!("/{}", key.replace('.', "/"));
                let value = config.value().pointer(&pointer)?.as_str()?;
                if key == "data.body" && value == schema::BUILTIN_BODY {
                    return None;
                }
                let p = path(key, Path::new(value));
                Some((key.to_owned(), std::path::absolute(&p).unwrap_or(p)))
            })
            .collect();
        Ok(Self {
            robots: load_robots(config, e, anchors)?,
            data_path: e.data.path.as_deref().map(|p| path("data.path", p)),
            body_file: (e.data.body != schema::BUILTIN_BODY)
                .then(|| path("data.body", Path::new(&e.data.body))),
            cache_dir: e
                .retarget
                .cache_dir
                .as_deref()
                .map(|p| path("retarget.cache_dir", p)),
            output_dir: path("run.output_dir", &e.run.output_dir),
            paths,
        })
    }
}

/// Sections of the experiment schema that moved. Files and overrides may still use the old
/// names in this release (each use is a warning); hashes are taken at the old places, so no
/// run's or task's hash moved with them.
pub const MOVED_KEYS: &[MovedKey] = &[MovedKey {
    old: "algo",
    new: "learner.ppo",
}];

/// Reads an experiment file with its `extends:` chain and `--set` overrides, untyped (old
/// names of [`MOVED_KEYS`] read at their new places).
pub fn load_config(path: &Path, overrides: &[impl AsRef<str>]) -> Result<Config, ConfigError> {
    Config::load_with_moved_keys(path, overrides, MOVED_KEYS)
}

/// [`load_config`] for a text without `extends:` (an embedded experiment).
pub fn config_from_str(text: &str, name: impl Into<PathBuf>) -> Result<Config, ConfigError> {
    Config::from_yaml_str_with_moved_keys(text, name, MOVED_KEYS)
}

/// Loads, types and validates an experiment file with `--set` overrides.
pub fn load(path: &Path, overrides: &[String]) -> Result<LoadedExperiment, ExperimentError> {
    from_config(load_config(path, overrides)?)
}

/// Every path key of `e`: [`PATH_KEYS`], and the robot files of each `robots` entry.
fn path_keys(e: &Experiment) -> Vec<String> {
    let own =
        (0..e.robots.len()).flat_map(|i| ["urdf", "config"].map(|k| format!("robots.{i}.{k}")));
    PATH_KEYS.iter().map(|k| k.to_string()).chain(own).collect()
}

/// The keys whose values are paths, each relative to the file that set it.
pub const PATH_KEYS: [&str; 6] = [
    "robot.urdf",
    "robot.config",
    "data.path",
    "data.body",
    "retarget.cache_dir",
    "run.output_dir",
];

/// Written beside a run's `config.resolved.yaml`: where each path of the config pointed when
/// the run started. The stored config keeps the paths as the files wrote them, relative to
/// those files, so read from the run directory they would point somewhere else.
pub const RUN_PATHS_FILE: &str = "config.paths.json";

/// Path key → the absolute path it resolves to.
pub type PathAnchors = std::collections::BTreeMap<String, PathBuf>;

/// Loads a run directory's experiment (`<run>/config.resolved.yaml`, with `--set` overrides)
/// with its paths pointing where they did when the run started ([`RUN_PATHS_FILE`]); a path
/// an override sets is the override's. For `eval`, `train --resume <run>` and the benchmark.
pub fn load_run(run_dir: &Path, overrides: &[String]) -> Result<LoadedExperiment, ExperimentError> {
    let file = run_dir.join("config.resolved.yaml");
    let config = load_config(&file, overrides)?;
    let anchors_file = run_dir.join(RUN_PATHS_FILE);
    // Runs written before the file existed: their paths resolve against the run directory.
    let anchors = match std::fs::read_to_string(&anchors_file) {
        Ok(text) => serde_json::from_str(&text).map_err(|e| ExperimentError::Invalid {
            origin: anchors_file.display().to_string(),
            key_path: ".".into(),
            message: format!("not a map of paths: {e}"),
        })?,
        Err(_) => PathAnchors::new(),
    };
    from_config_anchored(config, &anchors)
}

/// Types and validates an already layered config (e.g. an embedded benchmark task).
///
/// What the robot decides is filled in here, once: the env's keypoint sets left out
/// (`env.bodies.*`) become the robot config's `body_sets`, so everything downstream (the env,
/// a task's hashed definition) sees the sets in use.
pub fn from_config(config: Config) -> Result<LoadedExperiment, ExperimentError> {
    from_config_anchored(config, &PathAnchors::new())
}

fn from_config_anchored(
    config: Config,
    anchors: &PathAnchors,
) -> Result<LoadedExperiment, ExperimentError> {
    for used in config.old_names() {
        let at = used.origin.as_ref().map_or_else(
            || config.source().display().to_string(),
            ToString::to_string,
        );
        tracing::warn!(
            "{at}: `{}` is now `{}`; the old name still loads in this release",
            used.moved.old,
            used.moved.new
        );
    }
    let experiment: Experiment = config.deserialize()?;
    let resolved = Resolved::of(&config, &experiment, anchors)?;
    let mut loaded = LoadedExperiment {
        config,
        experiment,
        resolved,
    };
    // Agents of different robots fill their sets from their own robots when the env is built.
    let filled = loaded
        .resolved
        .shared_robot()
        .map(|robot| loaded.experiment.env.bodies.filled_from(robot));
    if let Some(filled) = filled {
        loaded.experiment.env.bodies = filled.map_err(|e| loaded.env_error(e))?;
    }
    loaded.validate()?;
    Ok(loaded)
}

impl LoadedExperiment {
    /// Checks what the types cannot (the robot loaded when the experiment did): the run
    /// section is usable, the data is there, the env and PPO settings are valid, and the
    /// learner is registered and accepts its params.
    ///
    /// This is the one check `config check`, grid dry runs and `train` share: whatever
    /// `train` would reject for its config is rejected here, before any run directory or
    /// cache is touched. Errors name the file and line where the key was set.
    pub fn validate(&self) -> Result<(), ExperimentError> {
        self.validate_run()?;
        self.validate_data()?;
        self.experiment
            .env
            .validate()
            .map_err(|e| self.env_error(e))?;
        self.experiment
            .learner
            .ppo
            .validate()
            .map_err(|e| match e {
                interplay_algos::error::AlgoError::Config { key, msg } => {
                    self.invalid(&format!("learner.ppo.{key}"), msg)
                }
                other => self.invalid("learner.ppo", other.to_string()),
            })?;
        let section = &self.experiment.learner;
        learner::learner_kind(&section.name)
            .map_err(|e| self.invalid("learner.name", e.to_string()))?;
        // Every settings section belongs to a registered learner and passes its check, so a
        // typo in the name of a learner a grid axis selects later is caught now.
        for (name, params) in &section.settings {
            let key = format!("learner.{name}");
            let kind = learner::learner_kind(name)
                .map_err(|e| self.invalid(&key, format!("no such learner section: {e}")))?;
            (kind.check)(params).map_err(|e| self.invalid(&e.key_path(&key), e.message))?;
        }
        Ok(())
    }

    fn validate_run(&self) -> Result<(), ExperimentError> {
        let run = &self.experiment.run;
        if run.seeds.is_empty() {
            return Err(self.invalid("run.seeds", "give at least one seed".into()));
        }
        if !(1..=MAX_N_ENVS).contains(&run.n_envs) {
            return Err(self.invalid(
                "run.n_envs",
                format!("must be in 1..={MAX_N_ENVS}, got {}", run.n_envs),
            ));
        }
        if let Some(available) = available_memory_bytes() {
            let need = run.n_envs as u64 * MIN_BYTES_PER_ENV;
            if need > available {
                return Err(self.invalid(
                    "run.n_envs",
                    format!(
                        "{} scenes need at least {} MiB, more than the {} MiB of memory available",
                        run.n_envs,
                        need >> 20,
                        available >> 20
                    ),
                ));
            }
        }
        if run.eval_episodes == 0 {
            return Err(self.invalid(
                "run.eval_episodes",
                "must be >= 1 (an evaluation of no episodes has no success rate)".into(),
            ));
        }
        Ok(())
    }

    fn validate_data(&self) -> Result<(), ExperimentError> {
        let data = &self.experiment.data;
        if data.max_frames == Some(0) {
            return Err(self.invalid(
                "data.max_frames",
                "must be >= 1 (or null for whole clips)".into(),
            ));
        }
        if matches!(data.source, DataSource::Clips | DataSource::Interx) {
            let Some(dir) = &self.resolved.data_path else {
                return Err(self.invalid(
                    "data.source",
                    "data.source clips / interx needs data.path (the dataset folder)".into(),
                ));
            };
            if !dir.is_dir() {
                return Err(self.invalid("data.path", format!("{}: not a folder", dir.display())));
            }
        }
        crate::data::check_test_clips(self)
    }

    /// An env-section error at the key it names (`env.rewards.pos.sigma`, `env.sim.dt`).
    fn env_error(&self, e: interplay_envs::EnvsError) -> ExperimentError {
        match e {
            interplay_envs::EnvsError::Config { key, message } => {
                self.invalid(&format!("env.{key}"), message)
            }
            interplay_envs::EnvsError::Sim(interplay_sim::SimError::InvalidParameter {
                key,
                message,
            }) => self.invalid(&format!("env.{key}"), message),
            other => self.invalid("env", other.to_string()),
        }
    }

    pub(crate) fn invalid(&self, key_path: &str, message: String) -> ExperimentError {
        invalid_at(&self.config, key_path, message)
    }
}

/// The most scenes one run may have.
pub const MAX_N_ENVS: usize = 16_384;

/// A lower bound of the memory one scene takes (two robots' physics, buffers, rollouts), so an
/// `n_envs` that cannot fit is refused before anything is allocated.
const MIN_BYTES_PER_ENV: u64 = 1 << 20;

/// `MemAvailable` of `/proc/meminfo` (Linux), if readable.
fn available_memory_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// A relative path resolved against the directory of the file that set `key_path` (as given
/// when a command-line override or no file set it). An anchored key (a run directory's config, see [`load_run`]) set by that file resolves to its
/// anchor instead.
fn resolve_path(config: &Config, key_path: &str, path: &Path, anchors: &PathAnchors) -> PathBuf {
    if path.is_absolute() {
        return path.to_owned();
    }
    match config.origin(key_path) {
        Some(Origin::File { .. }) if anchors.contains_key(key_path) => anchors[key_path].clone(),
        Some(Origin::File { file, .. }) => file.parent().unwrap_or(Path::new(".")).join(path),
        _ => path.to_owned(),
    }
}

/// The robots of `robot` (one for every agent) or of `robots` (one per agent).
fn load_robots(
    config: &Config,
    e: &Experiment,
    anchors: &PathAnchors,
) -> Result<Vec<Robot>, ExperimentError> {
    if e.robots.is_empty() {
        return Ok(vec![load_robot(config, &e.robot, "robot", anchors)?]);
    }
    let r = &e.robot;
    if r.urdf.is_some() || r.config.is_some() || !r.joints.is_empty() {
        return Err(invalid_at(
            config,
            "robots",
            "gives each agent's robot, so robot.urdf, robot.config and robot.joints would be \
             ignored: move them into the entries of `robots`"
                .into(),
        ));
    }
    e.robots
        .iter()
        .enumerate()
        .map(|(i, entry)| load_robot(config, &entry.section(), &format!("robots.{i}"), anchors))
        .collect()
}

/// The robot a robot section at `key` (`robot`, `robots.1`) names (built-in, or URDF + robot
/// config files), with its `joints` changes applied.
fn load_robot(
    config: &Config,
    section: &RobotSection,
    key: &str,
    anchors: &PathAnchors,
) -> Result<Robot, ExperimentError> {
    let invalid = |sub: &str, message: String| invalid_at(config, &format!("{key}.{sub}"), message);
    let mut robot = match (&section.urdf, &section.config) {
        (None, None) => {
            Robot::builtin(&section.name).map_err(|e| invalid("name", e.to_string()))?
        }
        (Some(urdf), Some(cfg)) => {
            let urdf = resolve_path(config, &format!("{key}.urdf"), urdf, anchors);
            let cfg = resolve_path(config, &format!("{key}.config"), cfg, anchors);
            Robot::load(&urdf, &cfg).map_err(|e| invalid("urdf", e.to_string()))?
        }
        (Some(_), None) => {
            return Err(invalid(
                "urdf",
                format!("{key}.urdf needs {key}.config too"),
            ));
        }
        (None, Some(_)) => {
            return Err(invalid(
                "config",
                format!("{key}.config needs {key}.urdf too"),
            ));
        }
    };
    for (name, change) in &section.joints {
        robot = robot.with_joint_overrides([(name, change)]).map_err(|e| {
            let message = match e {
                interplay_robot::RobotError::ConfigInvalid { message, .. } => message,
                other => other.to_string(),
            };
            invalid(&format!("joints.{name}"), message)
        })?;
    }
    Ok(robot)
}

/// An [`ExperimentError::Invalid`] pointing at where `key_path` was set: the key itself, or
/// its nearest ancestor that a file or `--set` set (or the file).
pub(crate) fn invalid_at(config: &Config, key_path: &str, message: String) -> ExperimentError {
    let found = config.nearest_origin(key_path);
    let origin = found.map_or_else(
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
