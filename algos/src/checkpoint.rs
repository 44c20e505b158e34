//! Checkpoints in safetensors: everything needed to resume training bit-exactly.
//!
//! Tensors: the flat parameters of every net (`actor.{k}.params`, `actor.{k}.log_std`,
//! `critic.{k}.params`; per layer `W [out, in]` row-major then `b [out]`), Adam moments
//! (`optim.m.<var>`, `optim.v.<var>`), normalizer statistics in f64 (`obs_norm.*`,
//! `critic_norm.*`, `value_norm.*`) and the rollout's last observation (`last.*`). Metadata
//! (strings): format, config JSON, counters, the learning rate and normalizer counts as exact
//! f64 bit patterns, and the ChaCha8 generator state (seed, stream, word position).
//! Files are written to a temporary sibling and renamed (atomic).

use std::collections::HashMap;
use std::path::Path;

use candle_core::{Device, Tensor};
use interplay_core::env::{EnvSpec, StepOutput};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use safetensors::tensor::TensorView;
use safetensors::{Dtype, SafeTensors};

use crate::config::PpoConfig;
use crate::error::{AlgoError, Result};
use crate::normalizer::RunningMeanStd;
use crate::ppo::Ppo;

/// Format tag stored under the `format` metadata key.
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

fn norm_entries(
    prefix: &str,
    n: &RunningMeanStd,
    out: &mut Vec<Entry>,
    meta: &mut HashMap<String, String>,
) {
    out.push(f64_entry(format!("{prefix}.mean"), &n.mean));
    out.push(f64_entry(format!("{prefix}.var"), &n.var));
    meta.insert(format!("{prefix}.count"), n.count.to_bits().to_string());
}

fn io_err(path: &Path, source: std::io::Error) -> AlgoError {
    AlgoError::Io {
        path: path.to_owned(),
        source,
    }
}

impl Ppo {
    /// Writes a checkpoint to `path` (atomically).
    pub fn save(&self, path: &Path) -> Result<()> {
        let mut entries = Vec::new();
        let mut meta = HashMap::new();
        let names = self.ac.var_names();
        for (i, (name, var)) in names.iter().zip(self.ac.vars()).enumerate() {
            entries.push(f32_entry(
                name.clone(),
                &var.flatten_all()?.to_vec1::<f32>()?,
            ));
            entries.push(f32_entry(format!("optim.m.{name}"), &self.opt.m[i]));
            entries.push(f32_entry(format!("optim.v.{name}"), &self.opt.v[i]));
        }
        norm_entries("obs_norm", &self.obs_norm, &mut entries, &mut meta);
        norm_entries("critic_norm", &self.critic_norm, &mut entries, &mut meta);
        norm_entries(
            "value_norm",
            &self.value_norm.stats,
            &mut entries,
            &mut meta,
        );
        if let Some(last) = &self.last {
            entries.push(f32_entry("last.policy_obs", &last.policy_obs));
            entries.push(f32_entry("last.critic_obs", &last.critic_obs));
            entries.push(f32_entry("last.state", &last.state));
            let active: Vec<u8> = last.active.iter().map(|a| u8::from(*a)).collect();
            entries.push(Entry {
                name: "last.active".into(),
                dtype: Dtype::U8,
                shape: vec![active.len()],
                bytes: active,
            });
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
            ("format", FORMAT.to_owned()),
            ("config", cfg),
            ("iteration", self.iteration.to_string()),
            ("env_steps", self.env_steps.to_string()),
            ("adam_step", self.opt.step.to_string()),
            ("lr_bits", self.opt.lr.to_bits().to_string()),
            ("rng_seed", seed),
            ("rng_stream", self.rng.get_stream().to_string()),
            ("rng_word_pos", self.rng.get_word_pos().to_string()),
        ] {
            meta.insert(k.to_owned(), v);
        }
        let views: Vec<(String, TensorView)> = entries
            .iter()
            .map(|e| {
                TensorView::new(e.dtype, e.shape.clone(), &e.bytes).map(|v| (e.name.clone(), v))
            })
            .collect::<std::result::Result<_, _>>()
            .map_err(|e| AlgoError::Checkpoint {
                path: path.to_owned(),
                msg: e.to_string(),
            })?;
        let bytes =
            safetensors::serialize(views, Some(meta)).map_err(|e| AlgoError::Checkpoint {
                path: path.to_owned(),
                msg: e.to_string(),
            })?;
        write_atomic(path, &bytes)
    }

    /// Loads a checkpoint written by [`Ppo::save`] for envs shaped like `spec`.
    pub fn load(path: &Path, spec: &EnvSpec, device: &Device) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|e| io_err(path, e))?;
        let ck = Reader::new(path, &bytes)?;
        if ck.meta("format")? != FORMAT {
            return Err(ck.err(format!("metadata `format` is not {FORMAT}")));
        }
        let cfg: PpoConfig = serde_json::from_str(ck.meta("config")?)
            .map_err(|e| ck.err(format!("metadata `config`: {e}")))?;
        let mut ppo = Ppo::new(cfg, spec, device)?;
        let names = ppo.ac.var_names();
        for (i, (name, var)) in names.iter().zip(ppo.ac.vars()).enumerate() {
            let p = ck.f32(name, var.elem_count())?;
            var.set(&Tensor::from_vec(p, var.shape(), device)?)?;
            ppo.opt.m[i] = ck.f32(&format!("optim.m.{name}"), var.elem_count())?;
            ppo.opt.v[i] = ck.f32(&format!("optim.v.{name}"), var.elem_count())?;
        }
        ck.norm("obs_norm", &mut ppo.obs_norm)?;
        ck.norm("critic_norm", &mut ppo.critic_norm)?;
        ck.norm("value_norm", &mut ppo.value_norm.stats)?;
        if ck.has("last.policy_obs") {
            let mut out = StepOutput::new(spec);
            out.policy_obs = ck.f32("last.policy_obs", out.policy_obs.len())?;
            out.critic_obs = ck.f32("last.critic_obs", out.critic_obs.len())?;
            out.state = ck.f32("last.state", out.state.len())?;
            out.active = ck
                .u8("last.active", out.active.len())?
                .iter()
                .map(|v| *v != 0)
                .collect();
            ppo.last = Some(out);
        }
        ppo.iteration = ck.parse("iteration")?;
        ppo.env_steps = ck.parse("env_steps")?;
        ppo.opt.step = ck.parse("adam_step")?;
        ppo.opt.lr = f64::from_bits(ck.parse("lr_bits")?);
        ppo.rng = ck.rng()?;
        Ok(ppo)
    }
}

/// Writes `bytes` to `path` through a temporary sibling file and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, bytes).map_err(|e| io_err(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| io_err(path, e))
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
        Ok(Self { path, st, meta })
    }
    fn err(&self, msg: String) -> AlgoError {
        AlgoError::Checkpoint {
            path: self.path.to_owned(),
            msg,
        }
    }
    fn has(&self, name: &str) -> bool {
        self.st.tensor(name).is_ok()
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
    fn norm(&self, prefix: &str, n: &mut RunningMeanStd) -> Result<()> {
        n.mean = self.f64(&format!("{prefix}.mean"), n.dim())?;
        n.var = self.f64(&format!("{prefix}.var"), n.dim())?;
        n.count = f64::from_bits(self.parse(&format!("{prefix}.count"))?);
        Ok(())
    }
    fn rng(&self) -> Result<ChaCha8Rng> {
        let hex = self.meta("rng_seed")?;
        let mut seed = [0u8; 32];
        for (i, b) in seed.iter_mut().enumerate() {
            let s = hex
                .get(2 * i..2 * i + 2)
                .ok_or_else(|| self.err("metadata `rng_seed` too short".into()))?;
            *b = u8::from_str_radix(s, 16)
                .map_err(|_| self.err("metadata `rng_seed` is not hex".into()))?;
        }
        let mut rng = ChaCha8Rng::from_seed(seed);
        rng.set_stream(self.parse("rng_stream")?);
        rng.set_word_pos(self.parse("rng_word_pos")?);
        Ok(rng)
    }
}
