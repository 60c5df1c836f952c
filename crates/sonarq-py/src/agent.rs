//! `sonarq.Agent`: every learner of the learning core from Python, behind one class.
//!
//! `Agent(learner="kohonen" | "grid" | "linear" | "grow", ...)` builds any learner from the one
//! config schema (its keywords are the config file's `[agent]` keys, plus `learner`, `seed` and
//! the learner's own table: `grid={"bins": 4}`, `linear={...}`, `grow={...}`); `Agent.load`
//! reads any checkpoint. Every learner steps, acts, fails, saves and shows its state the same
//! way; what one learner does not have (a grid has no weights, a linear learner no Q-table) is a
//! `ValueError` that says so.

use std::path::PathBuf;

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sonarq::job::fresh_learner;
use sonarq::learn::{AnyLearner, Learner};

use crate::arrays::{matrix, rows_to_array, vector};
use crate::config::{Keywords, layers};
use crate::error::{BindError, BindResult, from_facade};

/// Any learner: the paper's Kohonen agent, or a grid, linear or growing one.
#[pyclass(name = "Agent", module = "sonarq._sonarq")]
pub struct PyAgent {
    pub(crate) inner: AnyLearner,
}

impl PyAgent {
    fn input(&self, x: &Bound<'_, PyAny>) -> BindResult<Vec<f64>> {
        vector(x, "x", self.inner.agent_config().n_inputs)
    }

    fn lacks(&self, what: &str) -> BindError {
        BindError::Value(format!("the {} learner has no {what}", self.inner.kind().name()))
    }
}

fn finite_reward(reward: f64) -> BindResult<f64> {
    if reward.is_finite() {
        Ok(reward)
    } else {
        Err(BindError::Value(format!("`reward` must be finite, got {reward}")))
    }
}

fn to_py<T: serde::Serialize>(py: Python<'_>, value: &T) -> BindResult<Py<PyAny>> {
    pythonize::pythonize(py, value).map(Bound::unbind).map_err(|e| BindError::State(e.to_string()))
}

#[pymethods]
impl PyAgent {
    /// `Agent(*, config=None, **keywords)`: keywords are `[agent]` keys (`n_clusters`, `eta`,
    /// `alpha`, `gamma`, `lam`, `policy`, ...), `learner`, `seed`, and the learner's table.
    #[new]
    #[pyo3(signature = (*, config = None, **keywords))]
    fn new(
        py: Python<'_>,
        config: Option<&Bound<'_, PyAny>>,
        keywords: Option<&Bound<'_, PyDict>>,
    ) -> BindResult<Self> {
        let config = layers(py, config, keywords, Keywords::Agent)?.build().map_err(from_facade)?;
        config.validate_learner().map_err(from_facade)?;
        Ok(Self { inner: fresh_learner(&config).map_err(from_facade)? })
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
        Ok(self.inner.act(&x)?.action)
    }

    /// The discrete state `act(x)` uses, without learning: the winning cluster (kohonen, grow),
    /// the grid cell (grid), or the 3-bin grid cell a linear learner logs.
    fn state(&mut self, x: &Bound<'_, PyAny>) -> BindResult<usize> {
        let x = self.input(x)?;
        Ok(self.inner.act(&x)?.cluster)
    }

    /// The winning Kohonen cluster for `x` (the same as `state(x)`).
    fn winner(&mut self, x: &Bound<'_, PyAny>) -> BindResult<usize> {
        self.state(x)
    }

    /// The action values for `x`, shape (M,), without learning.
    fn q_values<'py>(
        &mut self,
        py: Python<'py>,
        x: &Bound<'_, PyAny>,
    ) -> BindResult<Bound<'py, PyArray1<f64>>> {
        let x = self.input(x)?;
        let values = match &mut self.inner {
            AnyLearner::Linear(l) => l.q_values(&x)?,
            other => {
                let state = other.act(&x)?.cluster;
                other.q_row(state).to_vec()
            }
        };
        Ok(PyArray1::from_vec(py, values))
    }

    /// Writes a checkpoint atomically (a directory, device or FIFO there is refused; a symlink
    /// is written through).
    #[expect(clippy::needless_pass_by_value, reason = "pyo3 extracts arguments as owned values")]
    fn save(&self, path: PathBuf) -> BindResult<()> {
        Ok(self.inner.save_checkpoint(&path)?)
    }

    /// Reads a checkpoint of any learner written by `save` or `train`.
    #[staticmethod]
    #[expect(clippy::needless_pass_by_value, reason = "pyo3 extracts arguments as owned values")]
    fn load(path: PathBuf) -> BindResult<Self> {
        Ok(Self { inner: AnyLearner::load(&path)? })
    }

    /// The learner: `kohonen`, `grid`, `linear` or `grow`.
    #[getter]
    fn learner(&self) -> &'static str {
        self.inner.kind().name()
    }

    /// Discrete states (clusters, grid cells) or, for a linear learner, features.
    #[getter]
    fn n_states(&self) -> usize {
        self.inner.size()
    }

    /// Weights: Kohonen clusters, shape (N, L) (kohonen, grow), or the linear weights, shape
    /// (M, F). A copy; the kohonen learner's can be set.
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<f64>>> {
        let rows = match &self.inner {
            AnyLearner::Kohonen(a) => a.weights(),
            AnyLearner::Grow(g) => g.weights(),
            AnyLearner::Linear(l) => l.weights(),
            AnyLearner::Grid(_) => return Err(self.lacks("weights")),
        };
        rows_to_array(py, &rows)
    }

    #[setter]
    fn set_weights(&mut self, value: &Bound<'_, PyAny>) -> BindResult<()> {
        let AnyLearner::Kohonen(agent) = &mut self.inner else {
            return Err(BindError::Value("only the kohonen learner's weights can be set".into()));
        };
        let c = agent.config();
        let rows = matrix(value, "weights", c.n_clusters, c.n_inputs)?;
        Ok(agent.set_weights(&rows)?)
    }

    /// The Q-table, shape (states, M) (kohonen, grid, grow). A copy; the kohonen learner's can
    /// be set.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<f64>>> {
        let rows = match &self.inner {
            AnyLearner::Kohonen(a) => a.q(),
            AnyLearner::Grid(g) => g.table().q_rows(),
            AnyLearner::Grow(g) => g.table().q_rows(),
            AnyLearner::Linear(_) => return Err(self.lacks("Q-table (use q_values(x))")),
        };
        rows_to_array(py, &rows)
    }

    #[setter]
    fn set_q(&mut self, value: &Bound<'_, PyAny>) -> BindResult<()> {
        let AnyLearner::Kohonen(agent) = &mut self.inner else {
            return Err(BindError::Value("only the kohonen learner's Q-table can be set".into()));
        };
        let c = agent.config();
        let rows = matrix(value, "q", c.n_clusters, c.n_actions)?;
        Ok(agent.set_q(&rows)?)
    }

    /// Eligibility traces: shape (states, M), or (M, F) for a linear learner (a copy).
    #[getter]
    fn traces<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<f64>>> {
        let rows = match &self.inner {
            AnyLearner::Kohonen(a) => a.traces(),
            AnyLearner::Grid(g) => g.table().trace_rows(),
            AnyLearner::Grow(g) => g.table().trace_rows(),
            AnyLearner::Linear(l) => l.traces(),
        };
        rows_to_array(py, &rows)
    }

    /// The `[agent]` parameters as a dict (the config file's keys).
    #[getter]
    fn config(&self, py: Python<'_>) -> BindResult<Py<PyAny>> {
        to_py(py, self.inner.agent_config())
    }

    /// The learner's own table (`grid`, `linear` or `grow` keys) as a dict; None for kohonen.
    #[getter]
    fn learner_config(&self, py: Python<'_>) -> BindResult<Option<Py<PyAny>>> {
        Ok(match &self.inner {
            AnyLearner::Kohonen(_) => None,
            AnyLearner::Grid(g) => Some(to_py(py, g.grid())?),
            AnyLearner::Linear(l) => Some(to_py(py, l.linear())?),
            AnyLearner::Grow(g) => Some(to_py(py, g.grow())?),
        })
    }

    /// The previous (state, action) of the current trial, or None (kohonen, grid, grow; a
    /// linear learner's previous step is a set of features, not a state).
    #[getter]
    fn previous(&self) -> BindResult<Option<(usize, usize)>> {
        match &self.inner {
            AnyLearner::Kohonen(a) => Ok(a.previous()),
            AnyLearner::Grid(g) => Ok(g.previous()),
            AnyLearner::Grow(g) => Ok(g.previous()),
            AnyLearner::Linear(_) => Err(self.lacks("previous state (its state is a set of features)")),
        }
    }

    fn __repr__(&self) -> String {
        let c = self.inner.agent_config();
        format!(
            "Agent(learner={:?}, n_states={}, n_inputs={}, n_actions={}, policy={:?})",
            self.inner.kind().name(),
            self.inner.size(),
            c.n_inputs,
            c.n_actions,
            c.policy.name()
        )
    }
}
