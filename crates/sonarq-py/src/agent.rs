//! `sonarq.Agent`: the learning core from Python.

use std::path::PathBuf;

use numpy::PyArray2;
use pyo3::prelude::*;
use sonarq::learn::{Agent, AgentConfig, PolicyKind};

use crate::arrays::{matrix, rows_to_array, vector};
use crate::error::{BindError, BindResult};

/// A Kohonen winner-take-all layer feeding a Q-table with replacing traces.
#[pyclass(name = "Agent", module = "sonarq._sonarq")]
pub struct PyAgent {
    pub(crate) inner: Agent,
}

impl PyAgent {
    fn input(&self, x: &Bound<'_, PyAny>) -> BindResult<Vec<f64>> {
        vector(x, "x", self.inner.config().n_inputs)
    }
}

fn finite_reward(reward: f64) -> BindResult<f64> {
    if reward.is_finite() {
        Ok(reward)
    } else {
        Err(BindError::Value(format!("`reward` must be finite, got {reward}")))
    }
}

#[pymethods]
impl PyAgent {
    #[new]
    #[pyo3(signature = (
        *, n_clusters = 30, n_inputs = 8, n_actions = 3, eta = 0.01, alpha = 0.05, gamma = 0.99,
        lam = 0.05, seed = 0, bootstrap_on_failure = false, policy = "greedy", epsilon = 0.1,
        temperature = 1.0, watkins_cut = false
    ))]
    #[expect(clippy::too_many_arguments, reason = "mirrors the keyword-only Python constructor")]
    fn new(
        n_clusters: usize,
        n_inputs: usize,
        n_actions: usize,
        eta: f64,
        alpha: f64,
        gamma: f64,
        lam: f64,
        seed: u64,
        bootstrap_on_failure: bool,
        policy: &str,
        epsilon: f64,
        temperature: f64,
        watkins_cut: bool,
    ) -> BindResult<Self> {
        let config = AgentConfig {
            n_clusters,
            n_inputs,
            n_actions,
            eta,
            alpha,
            gamma,
            lam,
            bootstrap_on_failure,
            policy: PolicyKind::from_name(policy)?,
            epsilon,
            temperature,
            watkins_cut,
        };
        Ok(Self { inner: Agent::new(config, seed)? })
    }

    /// One learning step on coded input `x` with the reward of the previous action; the action.
    fn step(&mut self, x: &Bound<'_, PyAny>, reward: f64) -> BindResult<usize> {
        let x = self.input(x)?;
        Ok(self.inner.step(&x, finite_reward(reward)?)?.action)
    }

    /// The failure step (terminal update, traces reset).
    #[pyo3(signature = (x, reward = -1.0), text_signature = "($self, x, reward=-1.0)")]
    fn fail(&mut self, x: &Bound<'_, PyAny>, reward: f64) -> BindResult<()> {
        let x = self.input(x)?;
        self.inner.fail(&x, finite_reward(reward)?)?;
        Ok(())
    }

    /// Ends the trial without a terminal update: traces zeroed, no previous step.
    fn reset_traces(&mut self) {
        self.inner.reset_traces();
    }

    /// The greedy action for `x`, without learning.
    fn act(&mut self, x: &Bound<'_, PyAny>) -> BindResult<usize> {
        let x = self.input(x)?;
        Ok(self.inner.act(&x)?)
    }

    /// The winning cluster for `x`, without learning.
    fn winner(&mut self, x: &Bound<'_, PyAny>) -> BindResult<usize> {
        let x = self.input(x)?;
        Ok(self.inner.winner(&x)?)
    }

    /// Writes a checkpoint atomically.
    #[expect(clippy::needless_pass_by_value, reason = "pyo3 extracts arguments as owned values")]
    fn save(&self, path: PathBuf) -> BindResult<()> {
        Ok(self.inner.save(&path)?)
    }

    /// Reads a checkpoint written by `save`.
    #[staticmethod]
    #[expect(clippy::needless_pass_by_value, reason = "pyo3 extracts arguments as owned values")]
    fn load(path: PathBuf) -> BindResult<Self> {
        Ok(Self { inner: Agent::load(&path)? })
    }

    /// Kohonen weights, shape (N, L) (a copy).
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<f64>>> {
        rows_to_array(py, &self.inner.weights())
    }

    #[setter]
    fn set_weights(&mut self, value: &Bound<'_, PyAny>) -> BindResult<()> {
        let c = self.inner.config();
        let rows = matrix(value, "weights", c.n_clusters, c.n_inputs)?;
        Ok(self.inner.set_weights(&rows)?)
    }

    /// Q values, shape (N, M) (a copy).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<f64>>> {
        rows_to_array(py, &self.inner.q())
    }

    #[setter]
    fn set_q(&mut self, value: &Bound<'_, PyAny>) -> BindResult<()> {
        let c = self.inner.config();
        let rows = matrix(value, "q", c.n_clusters, c.n_actions)?;
        Ok(self.inner.set_q(&rows)?)
    }

    /// Eligibility traces, shape (N, M) (a copy).
    #[getter]
    fn traces<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<f64>>> {
        rows_to_array(py, &self.inner.traces())
    }

    /// The configuration as a dict.
    #[getter]
    fn config(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        pythonize::pythonize(py, self.inner.config())
            .map(Bound::unbind)
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
    }

    /// The previous (cluster, action) of the current trial, or None.
    #[getter]
    fn previous(&self) -> Option<(usize, usize)> {
        self.inner.previous()
    }

    fn __repr__(&self) -> String {
        let c = self.inner.config();
        format!(
            "Agent(n_clusters={}, n_inputs={}, n_actions={}, policy={:?})",
            c.n_clusters,
            c.n_inputs,
            c.n_actions,
            c.policy.name()
        )
    }
}
