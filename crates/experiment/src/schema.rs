//! The typed experiment schema. Every key is documented in `experiments/base.yaml`.

use std::collections::BTreeMap;
use std::path::PathBuf;

use interplay_retarget::{Method, RetargetParams};
use interplay_robot::JointOverride;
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
    /// The robot every agent uses (unless `robots` is given).
    #[serde(default)]
    pub robot: RobotSection,
    /// One robot per agent, in agent order (`robots: [h1, g1]`: a mixed pair); each entry is
    /// a built-in name or a robot section, and a single entry (`robots: g1`) is every agent's.
    /// Empty (the default): every agent is `robot`.
    #[serde(
        default,
        deserialize_with = "one_or_many",
        skip_serializing_if = "Vec::is_empty"
    )]
    pub robots: Vec<RobotEntry>,
    /// Where the reference motions come from.
    #[serde(default)]
    pub data: DataSection,
    /// Retargeting of human clips (unused by `data.source: scripted`).
    #[serde(default)]
    pub retarget: RetargetSection,
    /// The multi-agent env: task, clips, observations, rewards, curriculum, terminations, sim.
    #[serde(default)]
    pub env: interplay_envs::EnvConfig,
    /// Which registered learner trains (see [`crate::learner`]), and the learners' settings.
    #[serde(default)]
    pub learner: LearnerSection,
    /// Seeds, output directory, threads.
    #[serde(default)]
    pub run: RunSection,
}

/// The learner: a name from the registry, and settings sections keyed by learner name
/// (`learner.constant_search.sigma`), so a grid can compare learners with one file: each
/// reads only its own section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearnerSection {
    /// A registered learner (`ppo`, `constant_search`, or one a program registered). Default `ppo`.
    #[serde(default = "default_learner")]
    pub name: String,
    /// PPO / MAPPO settings (`learner.ppo`; earlier versions had them at the top level as
    /// `algo:`, which still loads, with a warning: [`crate::MOVED_KEYS`]). Typed, so that an
    /// unknown or mistyped key is an error at its own line.
    #[serde(default)]
    pub ppo: interplay_algos::config::PpoConfig,
    /// Settings of the other learners by name.
    #[serde(flatten)]
    pub settings: serde_json::Map<String, serde_json::Value>,
}

impl Default for LearnerSection {
    fn default() -> Self {
        Self {
            name: default_learner(),
            ppo: interplay_algos::config::PpoConfig::default(),
            settings: serde_json::Map::new(),
        }
    }
}

impl LearnerSection {
    /// The selected learner's settings (an empty map when it has no section; PPO's typed ones
    /// as JSON).
    pub fn params(&self) -> serde_json::Value {
        if self.name == "ppo" {
            return serde_json::to_value(&self.ppo).unwrap_or_default();
        }
        self.settings
            .get(&self.name)
            .cloned()
            .unwrap_or_else(|| serde_json::Value::Object(serde_json::Map::new()))
    }
}

fn default_learner() -> String {
    "ppo".into()
}

/// `robots` as a list, or one entry on its own (every agent's robot).
fn one_or_many<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<RobotEntry>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum OneOrMany {
        Many(Vec<RobotEntry>),
        One(RobotEntry),
    }
    Ok(match OneOrMany::deserialize(d)? {
        OneOrMany::Many(list) => list,
        OneOrMany::One(entry) => vec![entry],
    })
}

/// One agent's robot in `robots`: a built-in name (`g1`) or a whole robot section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum RobotEntry {
    /// A built-in robot.
    Name(String),
    /// A robot section (`{name: g1, joints: ...}` or `{urdf: ..., config: ...}`).
    Section(RobotSection),
}

impl RobotEntry {
    /// The entry as a robot section.
    pub fn section(&self) -> RobotSection {
        match self {
            RobotEntry::Name(name) => RobotSection {
                name: name.clone(),
                ..RobotSection::default()
            },
            RobotEntry::Section(s) => s.clone(),
        }
    }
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
    /// Per-joint changes of the robot config's default position and PD gains, by joint name
    /// (e.g. stiffer ankles); empty keeps the robot's own values.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub joints: BTreeMap<String, JointOverride>,
}

impl Default for RobotSection {
    fn default() -> Self {
        Self {
            name: default_robot(),
            urdf: None,
            config: None,
            joints: BTreeMap::new(),
        }
    }
}

fn default_robot() -> String {
    interplay_robot::DEFAULT_ROBOT.into()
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
    /// Training iterations (each collects `learner.ppo.n_steps` steps in every env, then updates).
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DataSection {
    /// `library` (the embedded 56-clip two-person library), `clips` (a folder of clip npz
    /// files), `interx` (a folder of Inter-X sequence folders), all retargeted with the
    /// `retarget` section; or `scripted` (robot-FK scripts, no retargeting).
    #[serde(default)]
    pub source: DataSource,
    /// The folder for `clips` / `interx`, relative to the file that sets it.
    #[serde(default)]
    pub path: Option<PathBuf>,
    /// Which clips to load: `all`, clip names (`handshake_00`, an npz file stem, an Inter-X
    /// id) or category names (`hug`); ignored by `scripted` (use `env.clips`).
    #[serde(default = "default_clips")]
    pub clips: Vec<String>,
    /// Held-out clips (same syntax as `clips`, none of them a training clip): the final
    /// evaluation also plays them, retargeted like the training clips, and writes
    /// `test_eval.json` and the summary's `test`. Empty: no held-out evaluation. Left out of
    /// the serialized section when empty, so that task definitions keep their hashes.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub test_clips: Vec<String>,
    /// Crop every clip to its first this many frames (30 fps for the library); `null`: whole
    /// clips.
    #[serde(default)]
    pub max_frames: Option<usize>,
    /// The human body model the clips are expressed in: `builtin` or an SMPL-format npz
    /// (relative to the file that sets it).
    #[serde(default = "default_body")]
    pub body: String,
}

impl Default for DataSection {
    fn default() -> Self {
        Self {
            source: DataSource::default(),
            path: None,
            clips: default_clips(),
            test_clips: Vec::new(),
            max_frames: None,
            body: default_body(),
        }
    }
}

fn default_clips() -> Vec<String> {
    vec!["all".into()]
}

fn default_body() -> String {
    BUILTIN_BODY.into()
}

/// The `data.body` value that selects the built-in parametric body.
pub const BUILTIN_BODY: &str = "builtin";

/// Reference-motion sources.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DataSource {
    /// The embedded two-person library (`interplay motion list`), retargeted.
    #[default]
    Library,
    /// A folder of two-person clip npz files, retargeted.
    Clips,
    /// A folder of Inter-X sequences (`<id>/P1.npz`, `<id>/P2.npz`), retargeted.
    Interx,
    /// The env crate's scripted robot references.
    Scripted,
}

/// How human clips become robot references.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RetargetSection {
    /// `direct_copy` (ExBody), `phc` (single PHC per person), `phc_ic` (PHC + interaction
    /// constraint) or `harmanoid` (contact-aware).
    #[serde(default = "default_method")]
    pub method: Method,
    /// Every retargeting setting (`interplay_retarget::RetargetParams`).
    #[serde(default)]
    pub params: RetargetParams,
    /// Cache of retargeted references keyed by the hash of every input, relative to the file
    /// that sets it; `null`: no cache (retarget on every run).
    #[serde(default)]
    pub cache_dir: Option<PathBuf>,
}

impl Default for RetargetSection {
    fn default() -> Self {
        Self {
            method: default_method(),
            params: RetargetParams::default(),
            cache_dir: None,
        }
    }
}

fn default_method() -> Method {
    Method::HARMANOID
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
