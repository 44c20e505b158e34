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
}

impl Default for RunSection {
    fn default() -> Self {
        Self {
            seeds: default_seeds(),
            output_dir: default_output_dir(),
            threads: 0,
        }
    }
}

fn default_seeds() -> Vec<u64> {
    vec![0]
}

fn default_output_dir() -> PathBuf {
    "runs".into()
}
