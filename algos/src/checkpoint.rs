//! Checkpoints in safetensors: everything needed to resume training bit-exactly.
//!
//! Every learner, PPO included, writes one container, [`LearnerCheckpoint`]: named tensors
//! (f32, plus f64 and u8 where a value must come back bit for bit), text metadata, and the
//! reserved `format`, `learner`, `iteration` and `env_schedule` entries. Files are written to a
//! temporary sibling and renamed (atomic); a `checksum` (FNV-1a 64 over every tensor and
//! metadata entry) lets [`verify`] tell a corrupt or partial file from a good one, so
//! [`latest_valid`] can fall back to the previous checkpoint after a crash.
//!
//! PPO's tensors: the flat parameters of every net (`actor.{k}.params`, `actor.{k}.log_std`,
//! `critic.{k}.params`; per layer `W [out, in]` row-major then `b [out]`), Adam moments
//! (`optim.m.<var>`, `optim.v.<var>`), normalizer statistics in f64 (`obs_norm.*`,
//! `critic_norm.*`, `value_norm.*`) and the rollout's last observation (`last.*`). Its
//! metadata: the config JSON, counters, the learning rate and normalizer counts as exact f64
//! bit patterns, and the ChaCha8 generator state (seed, stream, word position). The env's
//! schedule state (curriculum scales, failure bins) rides along as exact f64 bit patterns.
//! PPO files written before the common container (format `interplay-ppo-v1`, the same tensors
//! and metadata) still load.
//!
//! The agents' own widths (`agent_widths`: action, policy and critic observation per agent)
//! are saved too, so loading into an env whose agents differ names the agent and the widths.
//! When the agents' spaces differ PPO keeps one normalizer per agent (`obs_norm.{a}.*`,
//! `critic_norm.{a}.*` for a local critic); files without `agent_widths` were written for
//! agents that share their spaces, and load into such envs as before.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use candle_core::{Device, Tensor};
use interplay_core::env::{EnvSpec, StepOutput};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use safetensors::tensor::TensorView;
use safetensors::{Dtype, SafeTensors};
use serde::{Deserialize, Serialize};

use crate::config::{CriticInput, PpoConfig};
use crate::error::{AlgoError, Result};
use crate::ppo::Ppo;

/// The format tag of PPO checkpoints written before [`LEARNER_FORMAT`] (they still load).
pub const FORMAT: &str = "interplay-ppo-v1";

struct Entry {
    name: String,
    dtype: Dtype,
    shape: Vec<usize>,
    bytes: Vec<u8>,
}

fn f32_entry(name: impl Into<String>, v: &[f32]) -> Entry {
    let bytes = v.iter().flat_map(|x| x.to_le_bytes()).collect();
    Entry {
        name: name.into(),
        dtype: Dtype::F32,
        shape: vec![v.len()],
        bytes,
    }
}

fn f64_entry(name: impl Into<String>, v: &[f64]) -> Entry {
    let bytes = v.iter().flat_map(|x| x.to_le_bytes()).collect();
    Entry {
        name: name.into(),
        dtype: Dtype::F64,
        shape: vec![v.len()],
        bytes,
    }
}

fn io_err(path: &Path, source: std::io::Error) -> AlgoError {
    AlgoError::Io {
        path: path.to_owned(),
        source,
    }
}

/// The learner name PPO's checkpoints carry.
pub const PPO: &str = "ppo";

impl Ppo {
    /// Writes a checkpoint to `path` (atomically).
    pub fn save(&self, path: &Path) -> Result<()> {
        self.save_with_schedule(path, &[])
    }

    /// Writes a checkpoint to `path` (atomically) with the env's schedule state.
    pub fn save_with_schedule(&self, path: &Path, env_schedule: &[f64]) -> Result<()> {
        let mut ck = LearnerCheckpoint {
            learner: PPO.into(),
            iteration: self.iteration,
            env_schedule: env_schedule.to_vec(),
            ..LearnerCheckpoint::default()
        };
        let names = self.ac.var_names();
        for (i, (name, var)) in names.iter().zip(self.ac.vars()).enumerate() {
            let params = var.flatten_all()?.to_vec1::<f32>()?;
            ck.tensors.insert(name.clone(), params);
            ck.tensors
                .insert(format!("optim.m.{name}"), self.opt.m[i].clone());
            ck.tensors
                .insert(format!("optim.v.{name}"), self.opt.v[i].clone());
        }
        for (prefix, norms) in [
            ("obs_norm", &self.obs_norms[..]),
            ("critic_norm", &self.critic_norms[..]),
            ("value_norm", std::slice::from_ref(&self.value_norm.stats)),
        ] {
            for (k, n) in norms.iter().enumerate() {
                let prefix = norm_prefix(prefix, k, norms.len());
                ck.f64_tensors
                    .insert(format!("{prefix}.mean"), n.mean.clone());
                ck.f64_tensors
                    .insert(format!("{prefix}.var"), n.var.clone());
                ck.meta
                    .insert(format!("{prefix}.count"), n.count.to_bits().to_string());
            }
        }
        ck.set_agent_widths(&AgentWidths::of(&self.spec));
        if let Some(last) = &self.last {
            ck.tensors
                .insert("last.policy_obs".into(), last.policy_obs.clone());
            ck.tensors
                .insert("last.critic_obs".into(), last.critic_obs.clone());
            ck.tensors.insert("last.state".into(), last.state.clone());
            let active = last.active.iter().map(|a| u8::from(*a)).collect();
            ck.u8_tensors.insert("last.active".into(), active);
        }
        let cfg = serde_json::to_string(&self.cfg).map_err(|e| AlgoError::Checkpoint {
            path: path.to_owned(),
            msg: e.to_string(),
        })?;
        let seed: String = self
            .rng
            .get_seed()
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        for (k, v) in [
            ("config", cfg),
            ("env_steps", self.env_steps.to_string()),
            ("adam_step", self.opt.step.to_string()),
            ("lr_bits", self.opt.settings.lr.to_bits().to_string()),
            ("rng_seed", seed),
            ("rng_stream", self.rng.get_stream().to_string()),
            ("rng_word_pos", self.rng.get_word_pos().to_string()),
        ] {
            ck.meta.insert(k.to_owned(), v);
        }
        ck.save(path)
    }

    /// Loads a checkpoint written by [`Ppo::save`] for envs shaped like `spec`.
    pub fn load(path: &Path, spec: &EnvSpec, device: &Device) -> Result<Self> {
        Ok(Self::load_with_schedule(path, spec, device)?.0)
    }

    /// Loads a checkpoint and the env schedule state saved with it (empty if none).
    pub fn load_with_schedule(
        path: &Path,
        spec: &EnvSpec,
        device: &Device,
    ) -> Result<(Self, Vec<f64>)> {
        Self::load_inner(path, spec, device, true)
    }

    /// Loads a checkpoint to act with (evaluation, any number of envs): networks, normalizers
    /// and counters; the training envs' rollout state is left out, so `spec.n_envs` may differ
    /// from training (agents and dimensions may not).
    pub fn load_for_eval(path: &Path, spec: &EnvSpec, device: &Device) -> Result<Self> {
        Ok(Self::load_inner(path, spec, device, false)?.0)
    }

    fn load_inner(
        path: &Path,
        spec: &EnvSpec,
        device: &Device,
        rollout: bool,
    ) -> Result<(Self, Vec<f64>)> {
        let ck = LearnerCheckpoint::load(path)?;
        let err = |msg: String| AlgoError::Checkpoint {
            path: path.to_owned(),
            msg,
        };
        if ck.learner != PPO {
            return Err(err(format!(
                "written by learner `{}`, not {PPO}",
                ck.learner
            )));
        }
        let cfg: PpoConfig = serde_json::from_str(ck.meta_str(path, "config")?)
            .map_err(|e| err(format!("metadata `config`: {e}")))?;
        // The nets read the action and policy widths, and the critic observation's unless the
        // critic is centralized (its state width is checked with its tensors).
        let mut widths = vec![Width::Action, Width::Policy];
        if cfg.network.critic_input == CriticInput::Local {
            widths.push(Width::Critic);
        }
        ck.check_agent_widths(path, spec, &widths)?;
        let mut ppo = Ppo::new(cfg, spec, device)?;
        let names = ppo.ac.var_names();
        for (i, (name, var)) in names.iter().zip(ppo.ac.vars()).enumerate() {
            let n = var.elem_count();
            let p = ck.tensor(path, name, n)?.to_vec();
            var.set(&Tensor::from_vec(p, var.shape(), device)?)?;
            ppo.opt.m[i] = ck.tensor(path, &format!("optim.m.{name}"), n)?.to_vec();
            ppo.opt.v[i] = ck.tensor(path, &format!("optim.v.{name}"), n)?.to_vec();
        }
        for (prefix, norms) in [
            ("obs_norm", &mut ppo.obs_norms[..]),
            ("critic_norm", &mut ppo.critic_norms[..]),
            (
                "value_norm",
                std::slice::from_mut(&mut ppo.value_norm.stats),
            ),
        ] {
            let count = norms.len();
            for (k, n) in norms.iter_mut().enumerate() {
                let prefix = norm_prefix(prefix, k, count);
                n.mean = ck
                    .f64_tensor(path, &format!("{prefix}.mean"), n.dim())?
                    .to_vec();
                n.var = ck
                    .f64_tensor(path, &format!("{prefix}.var"), n.dim())?
                    .to_vec();
                n.count = f64::from_bits(ck.meta_parse(path, &format!("{prefix}.count"))?);
            }
        }
        if rollout && ck.tensors.contains_key("last.policy_obs") {
            let mut out = StepOutput::new(spec);
            out.policy_obs = ck
                .tensor(path, "last.policy_obs", out.policy_obs.len())?
                .to_vec();
            out.critic_obs = ck
                .tensor(path, "last.critic_obs", out.critic_obs.len())?
                .to_vec();
            out.state = ck.tensor(path, "last.state", out.state.len())?.to_vec();
            out.active = ck
                .u8_tensor(path, "last.active", out.active.len())?
                .iter()
                .map(|v| *v != 0)
                .collect();
            ppo.last = Some(out);
        }
        ppo.iteration = ck.iteration;
        ppo.env_steps = ck.meta_parse(path, "env_steps")?;
        ppo.opt.step = ck.meta_parse(path, "adam_step")?;
        ppo.opt.settings.lr = f64::from_bits(ck.meta_parse(path, "lr_bits")?);
        ppo.rng = rng_of(&ck, path)?;
        Ok((ppo, ck.env_schedule))
    }
}

/// Checkpoint name of normalizer `k` of `n`: `prefix` for a shared one, `prefix.k` per agent.
fn norm_prefix(prefix: &str, k: usize, n: usize) -> String {
    if n == 1 {
        prefix.to_owned()
    } else {
        format!("{prefix}.{k}")
    }
}

/// Metadata key of the agents' own widths a checkpoint was saved for (JSON, one entry per
/// agent).
pub const AGENT_WIDTHS: &str = "agent_widths";

/// One agent's own widths (its values in the env's padded rows).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct AgentWidths {
    /// Action values.
    pub action: usize,
    /// Policy observation values.
    pub policy: usize,
    /// Critic observation values.
    pub critic: usize,
}

impl AgentWidths {
    /// Each agent's widths in `spec`.
    pub fn of(spec: &EnvSpec) -> Vec<Self> {
        spec.agents
            .iter()
            .map(|a| Self {
                action: a.action.flat_dim(),
                policy: a.policy_obs.flat_dim(),
                critic: a.critic_obs.flat_dim(),
            })
            .collect()
    }

    fn get(&self, w: Width) -> usize {
        match w {
            Width::Action => self.action,
            Width::Policy => self.policy,
            Width::Critic => self.critic,
        }
    }

    fn describe(&self, widths: &[Width]) -> String {
        widths
            .iter()
            .map(|w| format!("{} {}", w.name(), self.get(*w)))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// A width a learner's saved state depends on (see [`LearnerCheckpoint::check_agent_widths`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Width {
    /// The action's.
    Action,
    /// The policy observation's.
    Policy,
    /// The critic observation's.
    Critic,
}

impl Width {
    fn name(self) -> &'static str {
        match self {
            Width::Action => "action",
            Width::Policy => "policy obs",
            Width::Critic => "critic obs",
        }
    }
}

/// The ChaCha8 generator PPO saved (seed, stream, word position).
fn rng_of(ck: &LearnerCheckpoint, path: &Path) -> Result<ChaCha8Rng> {
    let err = |msg: &str| AlgoError::Checkpoint {
        path: path.to_owned(),
        msg: msg.to_owned(),
    };
    let hex = ck.meta_str(path, "rng_seed")?;
    let mut seed = [0u8; 32];
    for (i, b) in seed.iter_mut().enumerate() {
        let s = hex
            .get(2 * i..2 * i + 2)
            .ok_or_else(|| err("metadata `rng_seed` too short"))?;
        *b = u8::from_str_radix(s, 16).map_err(|_| err("metadata `rng_seed` is not hex"))?;
    }
    let mut rng = ChaCha8Rng::from_seed(seed);
    rng.set_stream(ck.meta_parse(path, "rng_stream")?);
    rng.set_word_pos(ck.meta_parse(path, "rng_word_pos")?);
    Ok(rng)
}

/// Checksums `entries` and `meta` and writes them as one safetensors file (atomically).
fn write_checkpoint(
    path: &Path,
    entries: &[Entry],
    mut meta: HashMap<String, String>,
) -> Result<()> {
    let err = |msg: String| AlgoError::Checkpoint {
        path: path.to_owned(),
        msg,
    };
    meta.insert("checksum".into(), entries_checksum(entries, &meta));
    let views: Vec<(String, TensorView)> = entries
        .iter()
        .map(|e| TensorView::new(e.dtype, e.shape.clone(), &e.bytes).map(|v| (e.name.clone(), v)))
        .collect::<std::result::Result<_, _>>()
        .map_err(|e| err(e.to_string()))?;
    let bytes = safetensors::serialize(views, Some(meta)).map_err(|e| err(e.to_string()))?;
    write_atomic(path, &bytes)
}

/// Format tag of [`LearnerCheckpoint`] files.
pub const LEARNER_FORMAT: &str = "interplay-learner-v1";

/// The checkpoint container of every learner (PPO's and any registered one): named tensors
/// and string metadata, with an atomic write, a checksum, the iteration and the env's
/// schedule state, so [`latest_valid`], resume and evaluation treat every learner's run
/// directory alike.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LearnerCheckpoint {
    /// The registered learner name that reads the file back.
    pub learner: String,
    /// Completed iterations.
    pub iteration: u64,
    /// The env's schedule state at the checkpoint (see [`VecMultiAgentEnv::schedule_state`]).
    ///
    /// [`VecMultiAgentEnv::schedule_state`]: interplay_core::env::VecMultiAgentEnv::schedule_state
    pub env_schedule: Vec<f64>,
    /// The learner's tensors, flat.
    pub tensors: std::collections::BTreeMap<String, Vec<f32>>,
    /// Tensors kept in f64 (statistics that must come back bit for bit).
    pub f64_tensors: std::collections::BTreeMap<String, Vec<f64>>,
    /// Byte tensors (masks).
    pub u8_tensors: std::collections::BTreeMap<String, Vec<u8>>,
    /// The learner's other state, as text (keys other than the reserved `format`, `learner`,
    /// `iteration`, `env_schedule`, `checksum`).
    pub meta: std::collections::BTreeMap<String, String>,
}

const RESERVED: [&str; 5] = ["format", "learner", "iteration", "env_schedule", "checksum"];

impl LearnerCheckpoint {
    /// Writes the checkpoint to `path` atomically.
    pub fn save(&self, path: &Path) -> Result<()> {
        let mut entries: Vec<Entry> = self
            .tensors
            .iter()
            .map(|(k, v)| f32_entry(k.clone(), v))
            .collect();
        entries.extend(
            self.f64_tensors
                .iter()
                .map(|(k, v)| f64_entry(k.clone(), v)),
        );
        entries.extend(self.u8_tensors.iter().map(|(k, v)| Entry {
            name: k.clone(),
            dtype: Dtype::U8,
            shape: vec![v.len()],
            bytes: v.clone(),
        }));
        let mut meta: HashMap<String, String> = HashMap::new();
        for (k, v) in &self.meta {
            if RESERVED.contains(&k.as_str()) {
                return Err(AlgoError::Checkpoint {
                    path: path.to_owned(),
                    msg: format!("metadata key `{k}` is reserved"),
                });
            }
            meta.insert(k.clone(), v.clone());
        }
        meta.insert("format".into(), LEARNER_FORMAT.into());
        meta.insert("learner".into(), self.learner.clone());
        meta.insert("iteration".into(), self.iteration.to_string());
        meta.insert("env_schedule".into(), bits_text(&self.env_schedule));
        write_checkpoint(path, &entries, meta)
    }

    /// Reads a checkpoint written by [`LearnerCheckpoint::save`] (checksum verified), or a
    /// PPO file of the older `interplay-ppo-v1` format (learner `ppo`).
    pub fn load(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|e| io_err(path, e))?;
        let ck = Reader::new(path, &bytes)?;
        let learner = match ck.meta("format")? {
            LEARNER_FORMAT => ck.meta("learner")?.to_owned(),
            FORMAT => PPO.to_owned(),
            other => return Err(ck.err(format!("unknown checkpoint format `{other}`"))),
        };
        let mut out = Self {
            learner,
            iteration: ck.parse("iteration")?,
            // PPO files from before the schedule was saved have none.
            env_schedule: match ck.meta.get("env_schedule") {
                Some(text) => {
                    parse_bits(text).ok_or_else(|| ck.err("metadata `env_schedule`".into()))?
                }
                None => Vec::new(),
            },
            ..Self::default()
        };
        for (name, view) in ck.st.tensors() {
            let n = view.shape().iter().product();
            match view.dtype() {
                Dtype::F64 => drop(out.f64_tensors.insert(name.clone(), ck.f64(&name, n)?)),
                Dtype::U8 => drop(out.u8_tensors.insert(name.clone(), ck.u8(&name, n)?)),
                _ => drop(out.tensors.insert(name.clone(), ck.f32(&name, n)?)),
            }
        }
        out.meta = ck
            .meta
            .iter()
            .filter(|(k, _)| !RESERVED.contains(&k.as_str()))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        Ok(out)
    }

    /// Records the agents' widths (see [`LearnerCheckpoint::check_agent_widths`]).
    pub fn set_agent_widths(&mut self, widths: &[AgentWidths]) {
        let text = serde_json::to_string(widths).unwrap_or_default();
        self.meta.insert(AGENT_WIDTHS.into(), text);
    }

    /// Checks that `spec`'s agents have the saved widths named in `widths`; the error names
    /// the agent and both widths. A file without saved widths (written before they were
    /// saved) was for agents that share their spaces: it fits only an env whose agents do.
    pub fn check_agent_widths(&self, path: &Path, spec: &EnvSpec, widths: &[Width]) -> Result<()> {
        let err = |msg: String| AlgoError::Checkpoint {
            path: path.to_owned(),
            msg,
        };
        let env = AgentWidths::of(spec);
        let Some(text) = self.meta.get(AGENT_WIDTHS) else {
            if spec.agents_alike() {
                return Ok(());
            }
            let agents: Vec<String> = env
                .iter()
                .zip(&spec.agent_names)
                .map(|(w, name)| format!("{name}: {}", w.describe(widths)))
                .collect();
            return Err(err(format!(
                "saved for agents that share their spaces (no `{AGENT_WIDTHS}`), but this \
                 env's agents differ ({})",
                agents.join("; ")
            )));
        };
        let saved: Vec<AgentWidths> = serde_json::from_str(text)
            .map_err(|e| err(format!("metadata `{AGENT_WIDTHS}`: {e}")))?;
        if saved.len() != env.len() {
            return Err(err(format!(
                "saved for {} agents, the env has {}",
                saved.len(),
                env.len()
            )));
        }
        for (a, (s, e)) in saved.iter().zip(&env).enumerate() {
            if widths.iter().any(|w| s.get(*w) != e.get(*w)) {
                return Err(err(format!(
                    "agent {a} ({}) has {} in this env, the checkpoint was saved for {}",
                    spec.agent_names[a],
                    e.describe(widths),
                    s.describe(widths)
                )));
            }
        }
        Ok(())
    }

    /// A metadata entry parsed as a number, or an error naming the file and key.
    pub fn meta_parse<T: std::str::FromStr>(&self, path: &Path, key: &str) -> Result<T> {
        self.meta_str(path, key)?
            .parse()
            .map_err(|_| AlgoError::Checkpoint {
                path: path.to_owned(),
                msg: format!("metadata `{key}` is not a number"),
            })
    }

    /// A metadata entry, or an error naming the file and key.
    pub fn meta_str(&self, path: &Path, key: &str) -> Result<&str> {
        self.meta
            .get(key)
            .map(String::as_str)
            .ok_or_else(|| AlgoError::Checkpoint {
                path: path.to_owned(),
                msg: format!("missing metadata `{key}`"),
            })
    }

    /// A tensor, or an error naming the file, the tensor and the expected length.
    pub fn tensor(&self, path: &Path, name: &str, len: usize) -> Result<&[f32]> {
        sized(self.tensors.get(name), path, name, len)
    }

    /// An f64 tensor, as [`LearnerCheckpoint::tensor`].
    pub fn f64_tensor(&self, path: &Path, name: &str, len: usize) -> Result<&[f64]> {
        sized(self.f64_tensors.get(name), path, name, len)
    }

    /// A byte tensor, as [`LearnerCheckpoint::tensor`].
    pub fn u8_tensor(&self, path: &Path, name: &str, len: usize) -> Result<&[u8]> {
        sized(self.u8_tensors.get(name), path, name, len)
    }
}

/// `found` if it has `len` values, else an error naming the file, the tensor and the length.
fn sized<'a, T>(found: Option<&'a Vec<T>>, path: &Path, name: &str, len: usize) -> Result<&'a [T]> {
    match found {
        Some(t) if t.len() == len => Ok(t),
        found => Err(AlgoError::Checkpoint {
            path: path.to_owned(),
            msg: format!(
                "tensor `{name}`: {}, expected [{len}]",
                found.map_or_else(|| "missing".to_owned(), |t| format!("[{}]", t.len()))
            ),
        }),
    }
}

/// The learner that wrote a checkpoint: `ppo` for PPO files, the `learner` entry otherwise.
pub fn learner_of(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| io_err(path, e))?;
    let ck = Reader::new(path, &bytes)?;
    match ck.meta("format")? {
        FORMAT => Ok(PPO.into()),
        LEARNER_FORMAT => Ok(ck.meta("learner")?.to_owned()),
        other => Err(ck.err(format!("unknown checkpoint format `{other}`"))),
    }
}

/// The env schedule state saved in a checkpoint of any learner (empty if it has none).
pub fn env_schedule_of(path: &Path) -> Result<Vec<f64>> {
    let bytes = std::fs::read(path).map_err(|e| io_err(path, e))?;
    let ck = Reader::new(path, &bytes)?;
    match ck.meta.get("env_schedule") {
        Some(text) => parse_bits(text).ok_or_else(|| ck.err("metadata `env_schedule`".into())),
        None => Ok(Vec::new()),
    }
}

/// Checks that `path` is a complete, uncorrupted checkpoint (of PPO or any other learner);
/// returns its iteration.
pub fn verify(path: &Path) -> Result<u64> {
    let bytes = std::fs::read(path).map_err(|e| io_err(path, e))?;
    let ck = Reader::new(path, &bytes)?;
    let format = ck.meta("format")?;
    if format != FORMAT && format != LEARNER_FORMAT {
        return Err(ck.err(format!(
            "metadata `format` is `{format}`, not {FORMAT} or {LEARNER_FORMAT}"
        )));
    }
    ck.parse("iteration")
}

/// The newest checkpoint `iter_*.safetensors` in `dir` that [`verify`] accepts, with its
/// iteration, and the rejected newer ones with the reason (a crash mid-write, a truncated
/// copy). `None` if there is no usable checkpoint (or no directory).
pub fn latest_valid(dir: &Path) -> (Option<(PathBuf, u64)>, Vec<AlgoError>) {
    let Ok(read) = std::fs::read_dir(dir) else {
        return (None, Vec::new());
    };
    let mut files: Vec<(u64, PathBuf)> = read
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter_map(|p| {
            let n = p.file_name()?.to_str()?;
            let it = n.strip_prefix("iter_")?.strip_suffix(".safetensors")?;
            Some((it.parse().ok()?, p))
        })
        .collect();
    files.sort_by_key(|f| std::cmp::Reverse(f.0));
    let mut rejected = Vec::new();
    for (named, path) in files {
        match verify(&path) {
            Ok(it) if it == named => return (Some((path, it)), rejected),
            Ok(it) => rejected.push(AlgoError::Checkpoint {
                path,
                msg: format!("holds iteration {it}, its name says {named}"),
            }),
            Err(e) => rejected.push(e),
        }
    }
    (None, rejected)
}

fn bits_text(v: &[f64]) -> String {
    v.iter()
        .map(|x| x.to_bits().to_string())
        .collect::<Vec<_>>()
        .join(",")
}

fn parse_bits(text: &str) -> Option<Vec<f64>> {
    if text.is_empty() {
        return Some(Vec::new());
    }
    text.split(',')
        .map(|t| t.parse::<u64>().ok().map(f64::from_bits))
        .collect()
}

/// FNV-1a 64: fast and dependency-free; it guards against truncation and bit rot, not tampering.
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn eat(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u64::from(*b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
        // A length marker so that ("ab", "c") and ("a", "bc") differ.
        for b in (bytes.len() as u64).to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
}

/// Checksum over tensors (sorted by name: name, dtype, shape, data) and metadata (sorted,
/// without `checksum` itself), as a 16-digit hex string.
fn checksum<'a>(
    tensors: impl Iterator<Item = (&'a str, String, &'a [usize], &'a [u8])>,
    meta: &HashMap<String, String>,
) -> String {
    let mut t: Vec<_> = tensors.collect();
    t.sort_by(|a, b| a.0.cmp(b.0));
    let mut h = Fnv::new();
    for (name, dtype, shape, data) in t {
        h.eat(name.as_bytes());
        h.eat(dtype.as_bytes());
        for d in shape {
            h.eat(&(*d as u64).to_le_bytes());
        }
        h.eat(data);
    }
    let mut m: Vec<_> = meta.iter().filter(|(k, _)| *k != "checksum").collect();
    m.sort();
    for (k, v) in m {
        h.eat(k.as_bytes());
        h.eat(v.as_bytes());
    }
    format!("{:016x}", h.0)
}

fn entries_checksum(entries: &[Entry], meta: &HashMap<String, String>) -> String {
    checksum(
        entries.iter().map(|e| {
            (
                e.name.as_str(),
                format!("{:?}", e.dtype),
                e.shape.as_slice(),
                e.bytes.as_slice(),
            )
        }),
        meta,
    )
}

/// [`interplay_core::io::write_atomic`] with this crate's error.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    interplay_core::io::write_atomic(path, bytes).map_err(|e| io_err(path, e))
}

struct Reader<'a> {
    path: &'a Path,
    st: SafeTensors<'a>,
    meta: HashMap<String, String>,
}

impl<'a> Reader<'a> {
    fn new(path: &'a Path, bytes: &'a [u8]) -> Result<Self> {
        let err = |m: String| AlgoError::Checkpoint {
            path: path.to_owned(),
            msg: m,
        };
        let (_, header) = SafeTensors::read_metadata(bytes).map_err(|e| err(e.to_string()))?;
        let meta = header.metadata().clone().unwrap_or_default();
        let st = SafeTensors::deserialize(bytes).map_err(|e| err(e.to_string()))?;
        // Files from before checksums were added carry none and load unchecked.
        if let Some(stored) = meta.get("checksum") {
            let views = st.tensors();
            let actual = checksum(
                views
                    .iter()
                    .map(|(n, v)| (n.as_str(), format!("{:?}", v.dtype()), v.shape(), v.data())),
                &meta,
            );
            if &actual != stored {
                return Err(err(format!(
                    "checksum mismatch (stored {stored}, computed {actual}): the file is corrupt"
                )));
            }
        }
        Ok(Self { path, st, meta })
    }
    fn err(&self, msg: String) -> AlgoError {
        AlgoError::Checkpoint {
            path: self.path.to_owned(),
            msg,
        }
    }
    fn meta(&self, key: &str) -> Result<&str> {
        self.meta
            .get(key)
            .map(String::as_str)
            .ok_or_else(|| self.err(format!("missing metadata `{key}`")))
    }
    fn parse<T: std::str::FromStr>(&self, key: &str) -> Result<T> {
        self.meta(key)?
            .parse()
            .map_err(|_| self.err(format!("metadata `{key}` is not a number")))
    }
    fn raw(&self, name: &str, dtype: Dtype, len: usize) -> Result<Vec<u8>> {
        let t = self
            .st
            .tensor(name)
            .map_err(|_| self.err(format!("missing tensor `{name}`")))?;
        let n: usize = t.shape().iter().product();
        if t.dtype() != dtype || n != len {
            return Err(self.err(format!(
                "tensor `{name}`: {:?} {:?}, expected {dtype:?} [{len}]",
                t.dtype(),
                t.shape()
            )));
        }
        Ok(t.data().to_vec())
    }
    fn f32(&self, name: &str, len: usize) -> Result<Vec<f32>> {
        let b = self.raw(name, Dtype::F32, len)?;
        Ok(b.chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect())
    }
    fn f64(&self, name: &str, len: usize) -> Result<Vec<f64>> {
        let b = self.raw(name, Dtype::F64, len)?;
        Ok(b.chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
            .collect())
    }
    fn u8(&self, name: &str, len: usize) -> Result<Vec<u8>> {
        self.raw(name, Dtype::U8, len)
    }
}
