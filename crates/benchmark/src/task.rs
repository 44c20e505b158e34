//! Versioned benchmark tasks with frozen definitions and fixed train/test splits.
//!
//! A task is an experiment file under `experiments/tasks/` (embedded here, so the ids work from
//! an installed package too) that trains on the train split, plus the test split and the
//! protocol kept in [`TASKS`]. The definition — robot, data, retargeting, env, test split and
//! protocol, not the training recipe — is hashed; [`TaskInfo::frozen_hash`] pins that hash, and a
//! test fails when a definition drifts. Changing a task means adding `-v1`, never editing `-v0`.

use interplay_core::config::{Config, Override, content_hash};
use interplay_envs::InteractionEnv;
use interplay_experiment::{DataSource, LoadedExperiment};
use serde_json::{Value, json};
use sha2::{Digest, Sha256};

use crate::error::{BenchmarkError, Result};
use crate::protocol::{Protocol, ProtocolRun, protocol_env_config};

/// Which clips a task tests on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TestSplit {
    /// These built-in library clips (never in the train split).
    Clips(&'static [&'static str]),
    /// The official Inter-X test split (`<data.path>/splits/test.txt`) restricted to the
    /// task's categories; training uses `splits/train.txt`.
    InterxOfficial,
}

/// One registered task.
#[derive(Debug, Clone, Copy)]
pub struct TaskInfo {
    /// Versioned id, e.g. `Hug-H1-v0`.
    pub id: &'static str,
    /// One line for `interplay benchmark list`.
    pub summary: &'static str,
    /// The experiment file (train split), as embedded text.
    pub yaml: &'static str,
    /// The test split.
    pub test: TestSplit,
    /// The evaluation protocol.
    pub protocol: Protocol,
    /// The pinned hash of [`LoadedTask::definition`].
    pub frozen_hash: &'static str,
}

/// Where task runs cache retargeted references unless the config says otherwise (relative to
/// the working directory; the same folder `experiments/base.yaml` names from the repository).
const DEFAULT_CACHE: &str = "retarget.cache_dir=runs/retarget-cache";

const PROTOCOL: Protocol = Protocol {
    episodes_per_clip: 2,
    seed: 0,
};

/// The test split of the InteractionTrack tasks: variants 05 and 06 of every category.
const INTERACTION_TRACK_TEST: &[&str] = &[
    "hug_05",
    "hug_06",
    "handshake_05",
    "handshake_06",
    "high_five_05",
    "high_five_06",
    "linked_arms_05",
    "linked_arms_06",
    "shoulder_to_shoulder_05",
    "shoulder_to_shoulder_06",
    "dance_holding_hands_05",
    "dance_holding_hands_06",
    "push_05",
    "push_06",
    "pat_on_back_05",
    "pat_on_back_06",
];

/// The test split of the Handshake tasks.
const HANDSHAKE_TEST: &[&str] = &[
    "handshake_05",
    "handshake_06",
    "high_five_05",
    "high_five_06",
];

/// Every task. Test clips are variants 05 and 06 of each category; 00–04 train.
pub const TASKS: &[TaskInfo] = &[
    TaskInfo {
        id: "InteractionTrack-H1-v0",
        summary: "all 8 built-in contact-rich categories (40 train / 16 test clips)",
        yaml: include_str!("../../../experiments/tasks/InteractionTrack-H1-v0.yaml"),
        test: TestSplit::Clips(INTERACTION_TRACK_TEST),
        protocol: PROTOCOL,
        frozen_hash: "bdf4cb3bc5f74a7e244815220133d1605abcdc2f82c8472615d26c73f9eb82ea",
    },
    TaskInfo {
        id: "Hug-H1-v0",
        summary: "hugs (5 train / 2 test clips)",
        yaml: include_str!("../../../experiments/tasks/Hug-H1-v0.yaml"),
        test: TestSplit::Clips(&["hug_05", "hug_06"]),
        protocol: PROTOCOL,
        frozen_hash: "5a0dd2e22712daacee77b015555d55f9697a7d35afb99ca788aa9be085b12f08",
    },
    TaskInfo {
        id: "Handshake-H1-v0",
        summary: "hand-to-hand contact: handshakes and high fives (10 train / 4 test clips)",
        yaml: include_str!("../../../experiments/tasks/Handshake-H1-v0.yaml"),
        test: TestSplit::Clips(HANDSHAKE_TEST),
        protocol: PROTOCOL,
        frozen_hash: "e3b00fe3b9580415164873652ff57ee7dc9e1f6642cad892ecceb0c348a62610",
    },
    TaskInfo {
        id: "Hug-H1-v1",
        summary: "hugs on the main job's env (5 train / 2 test clips)",
        yaml: include_str!("../../../experiments/tasks/Hug-H1-v1.yaml"),
        test: TestSplit::Clips(&["hug_05", "hug_06"]),
        protocol: PROTOCOL,
        frozen_hash: "4348f6805d3ba9f4adefa2212f4d1ac518173309502486dbf4014e80d4337f45",
    },
    TaskInfo {
        id: "Handshake-H1-v1",
        summary: "handshakes and high fives on the main job's env (10 train / 4 test clips)",
        yaml: include_str!("../../../experiments/tasks/Handshake-H1-v1.yaml"),
        test: TestSplit::Clips(HANDSHAKE_TEST),
        protocol: PROTOCOL,
        frozen_hash: "8ddfde99bbec7c9122c35d54f64b4e0bb44ce5eecc1d6804f0d08dabae2d09c7",
    },
    TaskInfo {
        id: "Handshake-G1-v0",
        summary: "handshakes and high fives on a Unitree G1 pair (10 train / 4 test clips)",
        yaml: include_str!("../../../experiments/tasks/Handshake-G1-v0.yaml"),
        test: TestSplit::Clips(HANDSHAKE_TEST),
        protocol: PROTOCOL,
        frozen_hash: "fb887f2004eff8aa087f6e86f335996b5745df57b82ed40a233bcfadd40972b8",
    },
    TaskInfo {
        id: "Handshake-H1G1-v0",
        summary: "handshakes and high fives on a mixed pair, an H1 and a G1 (10 train / 4 test clips)",
        yaml: include_str!("../../../experiments/tasks/Handshake-H1G1-v0.yaml"),
        test: TestSplit::Clips(HANDSHAKE_TEST),
        protocol: PROTOCOL,
        frozen_hash: "1dfe895347a7b2c76f2c86fcf58d2b63790e2e742cd49118225cb5655c98736c",
    },
    TaskInfo {
        id: "InteractionTrack-H1-v1",
        summary: "all 8 categories on the main job's env (40 train / 16 test clips)",
        yaml: include_str!("../../../experiments/tasks/InteractionTrack-H1-v1.yaml"),
        test: TestSplit::Clips(INTERACTION_TRACK_TEST),
        protocol: PROTOCOL,
        frozen_hash: "6fc01f74af3303a2a80759d1522ad8866f9bf3a2e2f61a6e4593d34c08927fe4",
    },
    TaskInfo {
        id: "LinkArms-H1-v0",
        summary: "side by side: linked arms and shoulder to shoulder (10 train / 4 test clips)",
        yaml: include_str!("../../../experiments/tasks/LinkArms-H1-v0.yaml"),
        test: TestSplit::Clips(&[
            "linked_arms_05",
            "linked_arms_06",
            "shoulder_to_shoulder_05",
            "shoulder_to_shoulder_06",
        ]),
        protocol: PROTOCOL,
        frozen_hash: "eecb0476a4a08ffb0233e6ecf631b6c5106bf2572db9e7d46aabb1fb0e24ad2a",
    },
    TaskInfo {
        id: "Dance-H1-v0",
        summary: "dancing holding hands (5 train / 2 test clips)",
        yaml: include_str!("../../../experiments/tasks/Dance-H1-v0.yaml"),
        test: TestSplit::Clips(&["dance_holding_hands_05", "dance_holding_hands_06"]),
        protocol: PROTOCOL,
        frozen_hash: "8a1780b001b604559db5291a5bdd4dc047d55ec60a89c2945214e206bbc2129d",
    },
    TaskInfo {
        id: "InteractionTrack-InterX-H1-v0",
        summary: "a user's Inter-X folder (--set data.path=...), 8 contact-rich categories, official splits",
        yaml: include_str!("../../../experiments/tasks/InteractionTrack-InterX-H1-v0.yaml"),
        test: TestSplit::InterxOfficial,
        protocol: PROTOCOL,
        frozen_hash: "c5727b92437e5204bec0caa2c69c50433abeb81998fee36b4611047e50e9ae82",
    },
];

/// The task with this id.
pub fn task(id: &str) -> Result<&'static TaskInfo> {
    TASKS
        .iter()
        .find(|t| t.id == id)
        .ok_or_else(|| BenchmarkError::UnknownTask {
            id: id.to_owned(),
            known: TASKS.iter().map(|t| t.id).collect::<Vec<_>>().join(", "),
        })
}

/// A task loaded with the user's overrides (only paths like `data.path` should differ between
/// users; anything that changes the definition changes its hash, which results record).
pub struct LoadedTask {
    /// The registry entry.
    pub info: &'static TaskInfo,
    /// The experiment on the train split.
    pub train: LoadedExperiment,
    /// The test clips, resolved.
    pub test_clips: Vec<String>,
    definition: Value,
}

impl TaskInfo {
    /// Where the embedded file lives in the repository (for messages and `--task` training).
    pub fn file(&self) -> String {
        format!("experiments/tasks/{}.yaml", self.id)
    }

    /// Loads the task with `--set` style overrides.
    pub fn load(&'static self, overrides: &[String]) -> Result<LoadedTask> {
        let exp_err = |source| BenchmarkError::Experiment {
            task: self.id.to_owned(),
            source,
        };
        let mut config = interplay_experiment::config_from_str(self.yaml, self.file())
            .map_err(|e| exp_err(e.into()))?;
        for text in overrides {
            config.apply(&Override::parse(text).map_err(|e| exp_err(e.into()))?);
        }
        self.from_config(config)
    }

    /// The task from an already resolved experiment config (a grid cell of a task file,
    /// say): the test split and, for Inter-X, the train split are applied to it.
    pub fn from_config(&'static self, mut config: Config) -> Result<LoadedTask> {
        let exp_err = |source| BenchmarkError::Experiment {
            task: self.id.to_owned(),
            source,
        };
        if config
            .value()
            .pointer("/retarget/cache_dir")
            .is_none_or(Value::is_null)
        {
            config.apply(&Override::parse(DEFAULT_CACHE).map_err(|e| exp_err(e.into()))?);
        }
        // The definition is taken before the Inter-X split fills in sequence ids, so it does
        // not depend on which sequences a user's copy holds.
        let definition =
            self.definition(&interplay_experiment::from_config(config.clone()).map_err(exp_err)?);
        let test_clips = match self.test {
            TestSplit::Clips(c) => c.iter().map(|s| (*s).to_owned()).collect(),
            TestSplit::InterxOfficial => {
                let split = crate::interx::OfficialSplit::read(self.id, &config)?;
                set_clips(&mut config, &split.train).map_err(exp_err)?;
                split.test
            }
        };
        let train = interplay_experiment::from_config(config).map_err(exp_err)?;
        Ok(LoadedTask {
            info: self,
            train,
            test_clips,
            definition,
        })
    }

    /// The frozen definition: what the task is, independent of how one trains on it and of
    /// where the user keeps data.
    fn definition(&self, exp: &LoadedExperiment) -> Value {
        let e = &exp.experiment;
        // Locations are not part of a task: where the data and the cache live.
        let mut data = serde_json::to_value(&e.data).unwrap_or(Value::Null);
        if let Some(obj) = data.as_object_mut() {
            obj.remove("path");
        }
        let mut retarget = serde_json::to_value(&e.retarget).unwrap_or(Value::Null);
        if let Some(obj) = retarget.as_object_mut() {
            obj.remove("cache_dir");
        }
        // The -v0 tasks were frozen on rapier before `sim.backend` existed and pin it: rapier
        // is left out of the definition so that their hashes stay; any other backend is in.
        let mut env = serde_json::to_value(&e.env).unwrap_or(Value::Null);
        if let Some(sim) = env.get_mut("sim").and_then(Value::as_object_mut)
            && sim.get("backend").and_then(Value::as_str) == Some("rapier")
        {
            sim.remove("backend");
        }
        let test = match self.test {
            TestSplit::Clips(c) => json!(c),
            TestSplit::InterxOfficial => json!("interx official splits/test.txt"),
        };
        json!({
            "id": self.id,
            "robot": e.robot,
            "data": data,
            "clips_digest": self.clips_digest(exp),
            "retarget": retarget,
            "env": env,
            "test": test,
            "protocol": self.protocol,
        })
    }

    /// For built-in clips, a SHA-256 of every train and test clip's content, so a change of the
    /// motion library changes the definition too (`null` for user datasets and scripted data).
    fn clips_digest(&self, exp: &LoadedExperiment) -> Value {
        let (DataSource::Library, TestSplit::Clips(test)) = (exp.experiment.data.source, self.test)
        else {
            return Value::Null;
        };
        let mut names: Vec<&str> = exp
            .experiment
            .data
            .clips
            .iter()
            .map(String::as_str)
            .collect();
        names.extend(test.iter().copied());
        let mut h = Sha256::new();
        for name in names {
            h.update(name.as_bytes());
            match interplay_human::loaders::load_any(name) {
                Ok(clip) => h.update(format!("{clip:?}").as_bytes()),
                Err(e) => h.update(format!("error: {e}").as_bytes()),
            }
        }
        Value::String(h.finalize().iter().map(|b| format!("{b:02x}")).collect())
    }
}

impl LoadedTask {
    /// The frozen definition (see [`TaskInfo`]).
    pub fn definition(&self) -> &Value {
        &self.definition
    }

    /// The hash of [`LoadedTask::definition`].
    pub fn definition_hash(&self) -> String {
        content_hash(&self.definition)
    }

    /// The experiment on the test split (what the protocol evaluates on).
    pub fn test_experiment(&self) -> Result<LoadedExperiment> {
        let exp_err = |source| BenchmarkError::Experiment {
            task: self.info.id.to_owned(),
            source,
        };
        let mut config = self.train.config.clone();
        set_clips(&mut config, &self.test_clips).map_err(exp_err)?;
        interplay_experiment::from_config(config).map_err(exp_err)
    }

    /// Starts the protocol on the test split.
    pub fn start_protocol(&self) -> Result<ProtocolRun> {
        let test = self.test_experiment()?;
        let exp_err = |source| BenchmarkError::Experiment {
            task: self.info.id.to_owned(),
            source,
        };
        let robots = &test.resolved.robots;
        let refs = interplay_experiment::data::references(&test).map_err(exp_err)?;
        let max_clip_steps = max_steps(&test, &refs);
        let cfg = protocol_env_config(&test.experiment.env);
        let env = InteractionEnv::with_robots(&cfg, robots, &refs, 1).map_err(|e| {
            BenchmarkError::Env {
                task: self.info.id.to_owned(),
                message: e.to_string(),
            }
        })?;
        ProtocolRun::new(
            self.info.id,
            &self.definition_hash(),
            env,
            self.info.protocol,
            max_clip_steps,
        )
    }
}

/// Sets `data.clips` to an explicit list of clip names.
fn set_clips(
    config: &mut Config,
    clips: &[String],
) -> std::result::Result<(), interplay_experiment::ExperimentError> {
    let list = serde_json::to_string(clips).unwrap_or_default();
    config.apply(&Override::parse(&format!("data.clips={list}"))?);
    Ok(())
}

/// An upper bound on one episode's control steps: the episode limit or the longest clip.
fn max_steps(exp: &LoadedExperiment, refs: &[interplay_envs::ReferencePair]) -> usize {
    let env = &exp.experiment.env;
    let dt = env.sim.dt * env.sim.decimation as f64;
    let longest = refs
        .iter()
        .map(|r| r.agents[0].frames() as f64 / r.fps)
        .fold(0.0, f64::max);
    (env.episode_s.max(longest) / dt).ceil() as usize + 1
}
