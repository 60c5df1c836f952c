//! `sonarq.train`: the Rust training loop at full speed, returning the CLI's summary.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use sonarq::learn::{LearnerKind, PolicyKind, TraceKind};
use sonarq::{AnyJob, Mode, RunConfig};

use crate::error::{BindError, BindResult, from_facade};
use crate::json::to_python;
use crate::options::apply_env_key;

/// Applies one `train(**config)` keyword to `config`; unknown keywords are a `TypeError`.
fn apply_run_key(config: &mut RunConfig, key: &str, value: &Bound<'_, PyAny>) -> BindResult<()> {
    let wrong = |_| BindError::Type(format!("`{key}` has the wrong type"));
    let a = &mut config.agent;
    match key {
        "n_clusters" | "clusters" => a.n_clusters = value.extract().map_err(wrong)?,
        "eta" => a.eta = value.extract().map_err(wrong)?,
        "alpha" => a.alpha = value.extract().map_err(wrong)?,
        "gamma" => a.gamma = value.extract().map_err(wrong)?,
        "lam" => a.lam = value.extract().map_err(wrong)?,
        "epsilon" => a.epsilon = value.extract().map_err(wrong)?,
        "temperature" => a.temperature = value.extract().map_err(wrong)?,
        "watkins_cut" => a.watkins_cut = value.extract().map_err(wrong)?,
        "bootstrap_on_failure" => a.bootstrap_on_failure = value.extract().map_err(wrong)?,
        "policy" => a.policy = PolicyKind::from_name(&value.extract::<String>().map_err(wrong)?)?,
        "learner" => config.learner = LearnerKind::from_name(&value.extract::<String>().map_err(wrong)?)?,
        "bins" => config.grid.bins = value.extract().map_err(wrong)?,
        "max_clusters" => config.grow.max_clusters = value.extract().map_err(wrong)?,
        "threshold" => config.grow.threshold = value.extract().map_err(wrong)?,
        "tilings" => config.linear.tilings = value.extract().map_err(wrong)?,
        "tiles" => config.linear.tiles = value.extract().map_err(wrong)?,
        "pairs" => config.linear.pairs = value.extract().map_err(wrong)?,
        "traces" => {
            config.linear.traces = match value.extract::<String>().map_err(wrong)?.as_str() {
                "replacing" => TraceKind::Replacing,
                "accumulating" => TraceKind::Accumulating,
                other => {
                    return Err(BindError::Value(format!(
                        "`traces` must be replacing or accumulating, got {other:?}"
                    )));
                }
            }
        }
        "window" => config.window = value.extract().map_err(wrong)?,
        "trajectory_steps" => config.trajectory_steps = value.extract().map_err(wrong)?,
        "range_min" => config.coding.range_min_m = value.extract().map_err(wrong)?,
        "range_max" => config.coding.range_max_m = value.extract().map_err(wrong)?,
        "record" => {
            config.record.every = match value.extract::<String>() {
                Ok(s) => sonarq::cli::parse_record(&s).map_err(|e| BindError::Value(format!("{e:#}")))?,
                Err(_) => value.extract().map_err(wrong)?,
            }
        }
        _ => {
            if !apply_env_key(&mut config.env, key, value)? {
                return Err(BindError::Type(format!("train() got an unexpected keyword argument `{key}`")));
            }
        }
    }
    Ok(())
}

/// Trains an agent with the Rust loop (GIL released) and returns `summary.json` as a dict.
///
/// `config` is a TOML config file used as the base; keywords override it (`learner="grid"` or
/// `"linear"` picks a baseline learner, with `bins`, or `tilings`, `tiles`, `pairs`, `traces`;
/// `"grow"` the growing Kohonen agent, with `max_clusters` and `threshold`). With `out`, every
/// output (agent.json, metrics.csv, summary.json, PNGs, run.mcap) is written there.
#[pyfunction]
#[pyo3(signature = (*, world, steps, seed = 0, out = None, config = None, **options))]
pub fn train(
    py: Python<'_>,
    world: &Bound<'_, PyAny>,
    steps: u64,
    seed: u64,
    out: Option<PathBuf>,
    config: Option<PathBuf>,
    options: Option<&Bound<'_, PyDict>>,
) -> BindResult<Py<PyAny>> {
    let world = if let Ok(w) = world.cast::<crate::world::PyWorld>() {
        w.borrow().source.clone()
    } else {
        world
            .extract::<PathBuf>()
            .map_err(|_| BindError::Type("`world` must be a path, a name or a World".into()))?
            .display()
            .to_string()
    };
    let mut run_config = match config {
        Some(path) => RunConfig::from_file(&path).map_err(from_facade)?,
        None => RunConfig::default(),
    };
    run_config.steps = steps;
    run_config.seed = seed;
    if let Some(options) = options {
        for (key, value) in options.iter() {
            let key: String =
                key.extract().map_err(|_| BindError::Type("keywords must be strings".into()))?;
            apply_run_key(&mut run_config, &key, &value)?;
        }
    }
    let job = AnyJob { world, config: run_config, mode: Mode::Train, agent: None, out };
    let stop = AtomicBool::new(false);
    let result = py.detach(|| job.execute(&stop, &mut |_| {})).map_err(from_facade)?;
    let value = serde_json::to_value(&result.summary).map_err(|e| BindError::Value(e.to_string()))?;
    to_python(py, &value).map_err(|e| BindError::State(e.to_string()))
}
