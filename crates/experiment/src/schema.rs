//! The typed experiment schema. Every key is documented in `experiments/base.yaml`.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

/// One experiment: data → retargeting → env → algorithm → run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Experiment {
    /// Experiment name; runs are written to `<run.output_dir>/<name>/<run-id>/`.
    pub name: String,
    /// Free text shown in reports.
    #[serde(default)]
    pub description: String,
    /// The robot both agents use.
    #[serde(default)]
    pub robot: RobotSection,
    /// Where the reference motions come from.
    #[serde(default)]
    pub data: DataSection,
    /// The multi-agent env: task, clips, observations, rewards, curriculum, terminations, sim.
    #[serde(default)]
    pub env: interplay_envs::EnvConfig,
    /// PPO / MAPPO settings.
    #[serde(default)]
    pub algo: interplay_algos::config::PpoConfig,
    /// Seeds, output directory, threads.
    #[serde(default)]
    pub run: RunSection,
}

/// Which robot model to use.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSection {
    /// A built-in robot (`h1`); ignored when `urdf` and `config` are given.
    #[serde(default = "default_robot")]
    pub name: String,
    /// A URDF file, relative to the YAML file that sets this key.
    #[serde(default)]
    pub urdf: Option<PathBuf>,
    /// The robot config (gains, default pose, keypoints) that goes with `urdf`.
    #[serde(default)]
    pub config: Option<PathBuf>,
}

impl Default for RobotSection {
    fn default() -> Self {
        Self {
            name: default_robot(),
            urdf: None,
            config: None,
        }
    }
}

fn default_robot() -> String {
    "h1".into()
}

/// How runs are executed and where they are written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSection {
    /// One run per seed.
    #[serde(default = "default_seeds")]
    pub seeds: Vec<u64>,
    /// Root of run directories.
    #[serde(default = "default_output_dir")]
    pub output_dir: PathBuf,
    /// Worker threads for a run; 0 uses every core.
    #[serde(default)]
    pub threads: usize,
    /// Training iterations (each collects `algo.n_steps` steps in every env, then updates).
    #[serde(default = "default_iterations")]
    pub iterations: u64,
    /// Parallel scenes.
    #[serde(default = "default_n_envs")]
    pub n_envs: usize,
    /// Save a checkpoint every this many iterations (0: only at the end).
    #[serde(default)]
    pub checkpoint_every: u64,
    /// Episodes of the deterministic policy in the evaluation before and after training.
    #[serde(default = "default_eval_episodes")]
    pub eval_episodes: usize,
    /// Evaluate the deterministic policy every this many iterations during training (0: only
    /// before and after).
    #[serde(default)]
    pub eval_every: u64,
    /// Save a GIF of the first episode of every evaluated clip in the final evaluation.
    #[serde(default = "default_true")]
    pub eval_video: bool,
}

fn default_true() -> bool {
    true
}

fn default_iterations() -> u64 {
    100
}

fn default_n_envs() -> usize {
    8
}

fn default_eval_episodes() -> usize {
    8
}

/// The source of reference motions.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DataSection {
    /// `scripted`: robot-FK interaction scripts (standing pair reaching to meet hands, ...),
    /// needing no human data. Retargeted human clips arrive with the retargeting wiring.
    #[serde(default)]
    pub source: DataSource,
}

/// Reference-motion sources.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DataSource {
    /// The env crate's scripted robot references.
    #[default]
    Scripted,
}

impl Default for RunSection {
    fn default() -> Self {
        Self {
            seeds: default_seeds(),
            output_dir: default_output_dir(),
            threads: 0,
            iterations: default_iterations(),
            n_envs: default_n_envs(),
            checkpoint_every: 0,
            eval_episodes: default_eval_episodes(),
            eval_every: 0,
            eval_video: true,
        }
    }
}

fn default_seeds() -> Vec<u64> {
    vec![0]
}

fn default_output_dir() -> PathBuf {
    "runs".into()
}
