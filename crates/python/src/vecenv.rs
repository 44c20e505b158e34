//! `interplay._core.VecEnv`: `n_envs` two-robot scenes of one experiment, stepped together in
//! Rust with the GIL released; numpy arrays in and out (layouts of
//! `interplay_core::env`).

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use interplay_core::config::Override;
use interplay_core::env::{StepOutput, VecMultiAgentEnv};
use interplay_core::spaces::BoxSpace;
use interplay_envs::InteractionEnv;
use interplay_envs::obs::{ObsGroup, ObsLayout};
use interplay_experiment::LoadedExperiment;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors;

/// `(low, high)` arrays of a space.
type Bounds<'py> = (Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>);

/// The Rust state behind one Python `VecEnv` (behind a mutex so the class is `Sync`).
struct Inner {
    env: InteractionEnv,
    out: StepOutput,
    /// This env's own rayon pool and the process that made it (see [`Inner::pool`]).
    pool: (u32, rayon::ThreadPool),
}

/// A rayon pool for one env (`RAYON_NUM_THREADS` or every core).
fn new_pool() -> PyResult<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .build()
        .map_err(|e| errors::env(format!("cannot start the env's thread pool: {e}")))
}

impl Inner {
    /// The env's rayon pool, rebuilt in a forked child (`multiprocessing` with `fork`, as
    /// SuperSuit's and Gymnasium's process vector envs use it): a child inherits the pool but
    /// not its threads, and work sent to it would never run. The stale pool is leaked, not
    /// dropped (its threads do not exist in this process).
    fn pool(&mut self) -> PyResult<&rayon::ThreadPool> {
        if self.pool.0 != std::process::id() {
            let fresh = (std::process::id(), new_pool()?);
            std::mem::forget(std::mem::replace(&mut self.pool, fresh));
        }
        Ok(&self.pool.1)
    }
}

/// A vectorized two-agent env built from an experiment file.
#[pyclass(module = "interplay._core", name = "VecEnv")]
pub struct VecEnv {
    inner: Mutex<Inner>,
    exp: LoadedExperiment,
    /// The term layout of each observation group, per agent.
    layouts: Vec<ObsLayout>,
    control_dt: f64,
    max_episode_steps: usize,
}

impl VecEnv {
    fn inner(&mut self) -> &mut Inner {
        self.inner.get_mut().unwrap_or_else(|p| p.into_inner())
    }

    /// Builds the scenes of a loaded experiment (GIL released).
    fn build(py: Python<'_>, exp: LoadedExperiment, n_envs: usize, eval: bool) -> PyResult<Self> {
        // Never rayon's global pool: a forked child could not use it (see `Inner::pool`).
        let pool = new_pool()?;
        let env = py
            .detach(|| {
                pool.install(|| -> Result<_, String> {
                    interplay_experiment::data::build_env(&exp, n_envs, eval)
                        .map_err(|e| e.to_string())
                })
            })
            .map_err(errors::config)?;
        let out = StepOutput::new(env.spec());
        let layouts = (0..env.n_agents())
            .map(|a| env.observation_layout(a))
            .collect();
        let control_dt = exp.experiment.env.sim.control_dt();
        let max_episode_steps =
            ((exp.experiment.env.episode_s / control_dt).round() as usize).max(1);
        Ok(VecEnv {
            inner: Mutex::new(Inner {
                env,
                out,
                pool: (std::process::id(), pool),
            }),
            exp,
            layouts,
            control_dt,
            max_episode_steps,
        })
    }
}

/// Loads an experiment file with `--set` overrides, mapping errors to `ConfigError`.
pub fn load_experiment(path: &Path, overrides: &[String]) -> PyResult<LoadedExperiment> {
    interplay_experiment::load(path, overrides).map_err(errors::config)
}

#[pymethods]
impl VecEnv {
    /// Builds `n_envs` scenes of the experiment at `path` (`overrides`: `KEY.PATH=VALUE`
    /// strings, as `--set`); `eval` uses the evaluation protocol (episodes start at frame 0,
    /// clips round robin).
    #[new]
    #[pyo3(signature = (path, n_envs = 1, overrides = Vec::new(), eval = false))]
    fn new(
        py: Python<'_>,
        path: PathBuf,
        n_envs: usize,
        overrides: Vec<String>,
        eval: bool,
    ) -> PyResult<Self> {
        let exp = load_experiment(&path, &overrides)?;
        Self::build(py, exp, n_envs, eval)
    }

    /// Builds `n_envs` scenes from a resolved config given as YAML text, as
    /// [`VecEnv::portable_config`] writes it (how a pickled env is rebuilt); `name` appears in
    /// error messages.
    #[staticmethod]
    #[pyo3(signature = (text, n_envs = 1, eval = false, name = "<resolved config>".to_string()))]
    fn from_config_yaml(
        py: Python<'_>,
        text: &str,
        n_envs: usize,
        eval: bool,
        name: String,
    ) -> PyResult<Self> {
        let config = interplay_experiment::config_from_str(text, name).map_err(errors::config)?;
        let exp = interplay_experiment::from_config(config).map_err(errors::config)?;
        Self::build(py, exp, n_envs, eval)
    }

    /// The resolved config as YAML with every relative path (`robot.urdf`, `robot.config`,
    /// `data.path`, `data.body`, `retarget.cache_dir`, `run.output_dir`) made absolute, so it
    /// rebuilds the same env anywhere on this machine ([`VecEnv::from_config_yaml`]).
    fn portable_config(&self) -> PyResult<String> {
        let mut config = self.exp.config.clone();
        for (key, resolved) in &self.exp.resolved.paths {
            let quoted =
                serde_json::to_string(&resolved.to_string_lossy()).map_err(errors::config)?;
            let o = Override::parse(&format!("{key}={quoted}")).map_err(errors::config)?;
            config.apply(&o);
        }
        Ok(config.to_yaml())
    }

    /// The env's schedule state (curriculum scales), as a checkpoint stores it.
    fn schedule_state(&mut self) -> Vec<f64> {
        self.inner().env.schedule_state()
    }

    /// Restores a state from [`VecEnv::schedule_state`].
    fn set_schedule_state(&mut self, state: Vec<f64>) -> PyResult<()> {
        self.inner()
            .env
            .set_schedule_state(&state)
            .map_err(errors::env)
    }

    /// Number of scenes.
    #[getter]
    fn n_envs(&mut self) -> usize {
        self.inner().env.spec().n_envs
    }

    /// Number of agents per scene (2).
    #[getter]
    fn n_agents(&mut self) -> usize {
        self.inner().env.spec().n_agents()
    }

    /// `["humanoid_0", "humanoid_1"]`.
    #[getter]
    fn agent_names(&mut self) -> Vec<String> {
        self.inner().env.spec().agent_names.clone()
    }

    /// Action width of an agent's row (one PD target offset per joint; the widest agent's
    /// when the agents are different robots, see `act_dims`).
    #[getter]
    fn act_dim(&mut self) -> usize {
        self.inner().env.spec().act_dim()
    }

    /// Policy observation width of an agent's row (the widest agent's).
    #[getter]
    fn policy_dim(&mut self) -> usize {
        self.inner().env.spec().policy_dim()
    }

    /// Critic observation width of an agent's row (the widest agent's).
    #[getter]
    fn critic_dim(&mut self) -> usize {
        self.inner().env.spec().critic_dim()
    }

    /// Each agent's own action dimension: its values are the first ones of its row.
    #[getter]
    fn act_dims(&mut self) -> Vec<usize> {
        let spec = self.inner().env.spec();
        spec.agents.iter().map(|a| a.action.flat_dim()).collect()
    }

    /// Each agent's own policy observation dimension.
    #[getter]
    fn policy_dims(&mut self) -> Vec<usize> {
        let spec = self.inner().env.spec();
        spec.agents
            .iter()
            .map(|a| a.policy_obs.flat_dim())
            .collect()
    }

    /// Each agent's own critic observation dimension.
    #[getter]
    fn critic_dims(&mut self) -> Vec<usize> {
        let spec = self.inner().env.spec();
        spec.agents
            .iter()
            .map(|a| a.critic_obs.flat_dim())
            .collect()
    }

    /// Each agent's robot (`h1`, `g1`, ...).
    #[getter]
    fn robots(&mut self) -> Vec<String> {
        let env = &self.inner().env;
        (0..env.n_agents())
            .map(|a| env.robot(a).config.name.clone())
            .collect()
    }

    /// Global state dimension per scene.
    #[getter]
    fn state_dim(&mut self) -> usize {
        self.inner().env.spec().state_dim()
    }

    /// Reward term names (`episode_reward/<term>` keys of the episode statistics).
    #[getter]
    fn reward_terms(&mut self) -> Vec<String> {
        self.inner().env.spec().reward_terms.clone()
    }

    /// Seconds per control step.
    #[getter]
    fn control_dt(&self) -> f64 {
        self.control_dt
    }

    /// Control steps after which an episode is truncated (`env.episode_s / control_dt`).
    #[getter]
    fn max_episode_steps(&self) -> usize {
        self.max_episode_steps
    }

    /// `env.action.clip`: the bound the Python envs clip actions to.
    #[getter]
    fn action_clip(&self) -> f64 {
        self.exp.experiment.env.action.clip
    }

    /// `env.observations.clip`: the bound the Python envs clip observations to.
    #[getter]
    fn obs_clip(&self) -> f64 {
        self.exp.experiment.env.observations.clip
    }

    /// The experiment name.
    #[getter]
    fn name(&self) -> String {
        self.exp.experiment.name.clone()
    }

    /// The resolved experiment config as YAML.
    fn config_yaml(&self) -> String {
        self.exp.config.to_yaml()
    }

    /// SHA-256 of the resolved config.
    fn config_hash(&self) -> String {
        self.exp.config.hash()
    }

    /// `(low, high)` float32 bounds of a space: `action`, `policy`, `critic` or `state`;
    /// with `agent`, that agent's own space (its dims only), else a row's.
    #[pyo3(signature = (space, agent = None))]
    fn bounds<'py>(
        &mut self,
        py: Python<'py>,
        space: &str,
        agent: Option<usize>,
    ) -> PyResult<Bounds<'py>> {
        let spec = self.inner().env.spec();
        let own = match agent {
            Some(a) => Some(spec.agents.get(a).ok_or_else(|| {
                pyo3::exceptions::PyIndexError::new_err(format!(
                    "agent {a}: the env has {} agents",
                    spec.n_agents()
                ))
            })?),
            None => None,
        };
        let b: &BoxSpace = match (space, own) {
            ("action", None) => &spec.action_space,
            ("policy", None) => &spec.policy_obs_space,
            ("critic", None) => &spec.critic_obs_space,
            ("action", Some(a)) => &a.action,
            ("policy", Some(a)) => &a.policy_obs,
            ("critic", Some(a)) => &a.critic_obs,
            ("state", _) => &spec.state_space,
            (other, _) => {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "unknown space `{other}`: expected action, policy, critic or state"
                )));
            }
        };
        Ok((
            PyArray1::from_slice(py, b.low()),
            PyArray1::from_slice(py, b.high()),
        ))
    }

    /// `{"policy": [(term, dim), ...], "critic": [...], "state": [...]}` of `agent`; the
    /// global state is the `state` terms of agent 0 followed by those of agent 1, ...
    #[pyo3(signature = (agent = 0))]
    fn observation_layout<'py>(
        &self,
        py: Python<'py>,
        agent: usize,
    ) -> PyResult<Bound<'py, PyDict>> {
        let layout = self.layouts.get(agent).ok_or_else(|| {
            pyo3::exceptions::PyIndexError::new_err(format!(
                "agent {agent}: the env has {} agents",
                self.layouts.len()
            ))
        })?;
        let d = PyDict::new(py);
        for group in ObsGroup::ALL {
            let terms = layout.get(group).iter().map(|(n, k)| (*n, *k));
            d.set_item(group.name(), PyList::new(py, terms)?)?;
        }
        Ok(d)
    }

    /// Resets every scene from `seed` (scene `e` from `(seed, e)`); returns the output dict.
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyDict>> {
        let inner = self.inner();
        inner.pool()?;
        let Inner { env, out, pool } = inner;
        py.detach(|| pool.1.install(|| env.reset(seed, out)))
            .map_err(errors::env)?;
        outputs(py, inner)
    }

    /// Steps every scene with float32 `actions` of shape `[n_envs, n_agents, act_dim]`
    /// (C-contiguous); returns the output dict (auto-reset scenes already hold their next
    /// first observation; `final_*` hold the pre-reset ones).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArrayDyn<'py, f32>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let inner = self.inner();
        let spec = inner.env.spec();
        let want = [spec.n_envs, spec.n_agents(), spec.act_dim()];
        if actions.shape() != want {
            return Err(errors::env(format!(
                "actions: shape {:?}, expected {want:?} (n_envs, n_agents, act_dim)",
                actions.shape()
            )));
        }
        let slice = actions
            .as_slice()
            .map_err(|_| errors::env("actions: the array must be C-contiguous"))?;
        inner.pool()?;
        let Inner { env, out, pool } = inner;
        py.detach(|| pool.1.install(|| env.step(slice, out)))
            .map_err(errors::env)?;
        outputs(py, inner)
    }

    /// An RGB frame (`uint8`, `height × width × 3`) of scene `env`.
    #[pyo3(signature = (env = 0, width = 320, height = 240))]
    fn render<'py>(
        &mut self,
        py: Python<'py>,
        env: usize,
        width: u32,
        height: u32,
    ) -> PyResult<Bound<'py, PyAny>> {
        let inner = self.inner.get_mut().unwrap_or_else(|p| p.into_inner());
        let frame = py
            .detach(|| crate::render::render_scene(&inner.env, env, width, height))
            .map_err(errors::render)?;
        let shape = [frame.height as usize, frame.width as usize, 3];
        Ok(PyArray1::from_vec(py, frame.rgb).reshape(shape)?.into_any())
    }

    /// Benchmark baseline: `steps` control steps with zero actions in a Rust loop (no Python
    /// between steps, outputs not copied out); returns the wall seconds.
    fn bench_raw(&mut self, py: Python<'_>, steps: usize) -> PyResult<f64> {
        let inner = self.inner();
        let spec = inner.env.spec();
        let actions = vec![0.0f32; spec.n_envs * spec.n_agents() * spec.act_dim()];
        inner.pool()?;
        let Inner { env, out, pool } = inner;
        py.detach(|| {
            pool.1.install(|| {
                let start = std::time::Instant::now();
                for _ in 0..steps {
                    env.step(&actions, out)?;
                }
                Ok(start.elapsed().as_secs_f64())
            })
        })
        .map_err(|e: interplay_core::env::EnvError| errors::env(e))
    }

    /// Advances the env's schedules (curriculum) as a learner does after an iteration;
    /// returns the logged `(name, value)` pairs.
    fn end_iteration(&mut self) -> Vec<(String, f64)> {
        self.inner().env.end_iteration()
    }

    fn __repr__(&mut self) -> String {
        let name = self.exp.experiment.name.clone();
        let spec = self.inner().env.spec();
        format!(
            "VecEnv(name={name:?}, n_envs={}, agents={:?}, act_dim={}, policy_dim={}, state_dim={})",
            spec.n_envs,
            spec.agent_names,
            spec.act_dim(),
            spec.policy_dim(),
            spec.state_dim()
        )
    }
}

/// Copies the step buffers into fresh numpy arrays (the caller may keep them).
fn outputs<'py>(py: Python<'py>, inner: &Inner) -> PyResult<Bound<'py, PyDict>> {
    let spec = inner.env.spec();
    let (e, a) = (spec.n_envs, spec.n_agents());
    let out = &inner.out;
    let d = PyDict::new(py);
    let f3 = |v: &[f32], k: usize| PyArray1::from_slice(py, v).reshape([e, a, k]);
    let f2 = |v: &[f32], k: usize| PyArray1::from_slice(py, v).reshape([e, k]);
    let b2 = |v: &[bool]| PyArray1::from_slice(py, v).reshape([e, a]);
    d.set_item("policy_obs", f3(&out.policy_obs, spec.policy_dim())?)?;
    d.set_item("critic_obs", f3(&out.critic_obs, spec.critic_dim())?)?;
    d.set_item("state", f2(&out.state, spec.state_dim())?)?;
    d.set_item("rewards", f2(&out.rewards, a)?)?;
    d.set_item("terminated", b2(&out.terminated)?)?;
    d.set_item("truncated", b2(&out.truncated)?)?;
    d.set_item("active", b2(&out.active)?)?;
    d.set_item("episode_done", PyArray1::from_slice(py, &out.episode_done))?;
    d.set_item(
        "final_policy_obs",
        f3(&out.final_policy_obs, spec.policy_dim())?,
    )?;
    d.set_item(
        "final_critic_obs",
        f3(&out.final_critic_obs, spec.critic_dim())?,
    )?;
    d.set_item("final_state", f2(&out.final_state, spec.state_dim())?)?;
    let info = PyDict::new(py);
    for (key, values) in out.episode_info.iter() {
        info.set_item(key, PyArray1::from_slice(py, values))?;
    }
    d.set_item("episode_info", info)?;
    Ok(d)
}
