//! `interplay._core.ProtocolRun`: the benchmark's evaluation protocol stepped from Python, so
//! `interplay.evaluate(policy_fn, task_id)` runs exactly the protocol the Rust evaluation runs.

use std::sync::Mutex;

use interplay_benchmark::{ProtocolRun as RustRun, task};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors;

/// The protocol of one task, in progress (one scene).
#[pyclass(module = "interplay._core", name = "ProtocolRun")]
pub struct ProtocolRun {
    run: Mutex<Option<RustRun>>,
    task: String,
}

impl ProtocolRun {
    fn run(&mut self) -> PyResult<&mut RustRun> {
        self.run
            .get_mut()
            .unwrap_or_else(|p| p.into_inner())
            .as_mut()
            .ok_or_else(|| errors::env(format!("{}: the protocol already finished", self.task)))
    }
}

/// Task ids with their one-line summaries.
#[pyfunction]
pub fn benchmark_tasks() -> Vec<(String, String)> {
    interplay_benchmark::TASKS
        .iter()
        .map(|t| (t.id.to_owned(), t.summary.to_owned()))
        .collect()
}

#[pymethods]
impl ProtocolRun {
    /// Loads task `task_id` (`overrides`: `KEY.PATH=VALUE` strings) and resets the protocol's
    /// env (retargeting the test clips if they are not cached).
    #[new]
    #[pyo3(signature = (task_id, overrides = Vec::new()))]
    fn new(py: Python<'_>, task_id: String, overrides: Vec<String>) -> PyResult<Self> {
        let run = py
            .detach(|| {
                let t = task(&task_id)?.load(&overrides)?;
                t.start_protocol()
            })
            .map_err(errors::config)?;
        Ok(Self {
            run: Mutex::new(Some(run)),
            task: task_id,
        })
    }

    /// `(n_agents, policy_dim, act_dim)`.
    fn dims(&mut self) -> PyResult<(usize, usize, usize)> {
        let spec = self.run()?.spec();
        Ok((spec.n_agents(), spec.policy_dim(), spec.act_dim()))
    }

    /// The agent names, in observation order.
    fn agent_names(&mut self) -> PyResult<Vec<String>> {
        Ok(self.run()?.spec().agent_names.clone())
    }

    /// The current policy observations, float32 `[n_agents, policy_dim]`.
    fn observations<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let run = self.run()?;
        let spec = run.spec();
        let shape = [spec.n_agents(), spec.policy_dim()];
        let obs = run.observations().to_vec();
        Ok(PyArray1::from_vec(py, obs).reshape(shape)?.into_any())
    }

    /// Steps with float32 `actions` `[n_agents, act_dim]`; returns whether the protocol is done.
    fn step(&mut self, py: Python<'_>, actions: PyReadonlyArrayDyn<'_, f32>) -> PyResult<bool> {
        let run = self.run()?;
        let spec = run.spec();
        let want = [spec.n_agents(), spec.act_dim()];
        if actions.shape() != want {
            return Err(errors::env(format!(
                "actions: shape {:?}, expected {want:?} (n_agents, act_dim)",
                actions.shape()
            )));
        }
        let slice = actions
            .as_slice()
            .map_err(|_| errors::env("actions: the array must be C-contiguous"))?;
        py.detach(|| run.step(slice)).map_err(errors::env)
    }

    /// Whether every protocol episode has been recorded.
    fn done(&mut self) -> PyResult<bool> {
        Ok(self.run()?.done())
    }

    /// Ends the run; returns the metrics JSON (the same as `interplay benchmark eval`).
    fn finish(&mut self, policy: &str) -> PyResult<String> {
        let run = self
            .run
            .get_mut()
            .unwrap_or_else(|p| p.into_inner())
            .take()
            .ok_or_else(|| errors::env(format!("{}: the protocol already finished", self.task)))?;
        serde_json::to_string_pretty(&run.finish(policy)).map_err(errors::env)
    }
}
