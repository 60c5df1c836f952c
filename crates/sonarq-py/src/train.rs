//! `sonarq.train`, `sonarq.evaluate` and `sonarq.config`: the Rust loop at full speed, and the
//! effective configuration, from the one schema.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use sonarq::job::config_for_learner;
use sonarq::learn::AnyLearner;
use sonarq::run_dir::default_out_base;
use sonarq::{AnyJob, JobResult, LoadedWorld, Mode, RunDir, ValidConfig};

use crate::agent::PyAgent;
use crate::config::{Keywords, layers, valid_config};
use crate::error::{BindError, BindResult, from_facade};
use crate::world::worlds_arg;

/// Trains an agent with the Rust loop (GIL released) and returns `summary.json` as a dict.
///
/// `world` is a `World`, a path, a shipped name or a generated world's spec, or a list of them
/// (trained over in turn, `worlds={"switch_every": K}`); a spec `gen:<kind>:<a>..<b>` is one
/// world per seed.
///
/// `preset="wander"` is the base layer; `config` (a TOML file's path, or a dict shaped like one)
/// goes over it; keywords are the config file's top-level keys (`steps`, `seed`, `learner`,
/// `agent={...}`, `env={...}`, ...) and win key by key. With `out`, every output is written there (a folder holding an earlier run's
/// files needs `overwrite=True`); `out=True` picks a fresh `runs/<world>-<seed>-<time>` folder.
/// `live` serves the run over the Foxglove WebSocket protocol as `train --live` does: `True`,
/// `"HOST:PORT"` or the `[live]` table as a dict (see `crate::config`).
#[pyfunction]
#[pyo3(signature = (*, world, out = None, overwrite = false, config = None, live = None, **keywords))]
pub fn train(
    py: Python<'_>,
    world: &Bound<'_, PyAny>,
    out: Option<&Bound<'_, PyAny>>,
    overwrite: bool,
    config: Option<&Bound<'_, PyAny>>,
    live: Option<&Bound<'_, PyAny>>,
    keywords: Option<&Bound<'_, PyDict>>,
) -> BindResult<Py<PyAny>> {
    let worlds = worlds_arg(world)?;
    let keywords = with_live(py, keywords, live)?;
    let config = valid_config(py, config, keywords.as_ref(), Keywords::Run)?;
    run_job(py, worlds, config, Mode::Train, None, out, overwrite)
}

/// Evaluates a trained agent greedily (no learning) with the Rust loop and returns
/// `summary.json` as a dict: what the `eval` command does.
///
/// `agent` is an `Agent` or a checkpoint's path; the run takes its learner and `[agent]` keys
/// from it (setting one to something else is an error; a preset's give way). `world`, `out`,
/// `overwrite`, `config` and the keywords are those of `train` (e.g. `preset="wander"`, or the
/// training run's `config.toml`, so the eval senses and moves as training did), and `live`.
#[pyfunction]
#[pyo3(signature = (*, world, agent, out = None, overwrite = false, config = None, live = None, **keywords))]
#[expect(clippy::too_many_arguments, reason = "the Python function's keyword arguments")]
pub fn evaluate(
    py: Python<'_>,
    world: &Bound<'_, PyAny>,
    agent: &Bound<'_, PyAny>,
    out: Option<&Bound<'_, PyAny>>,
    overwrite: bool,
    config: Option<&Bound<'_, PyAny>>,
    live: Option<&Bound<'_, PyAny>>,
    keywords: Option<&Bound<'_, PyDict>>,
) -> BindResult<Py<PyAny>> {
    let keywords = with_live(py, keywords, live)?;
    let keywords = keywords.as_ref();
    let worlds = worlds_arg(world)?;
    let mut layers = layers(py, config, keywords, Keywords::Run)?;
    let learner = if let Ok(a) = agent.cast::<PyAgent>() {
        a.borrow().inner.clone()
    } else {
        let path: PathBuf = agent
            .extract()
            .map_err(|_| BindError::Type("`agent` must be an Agent or a checkpoint's path".into()))?;
        sonarq::trained::adopt_training_run(&mut layers, &path).map_err(from_facade)?;
        AnyLearner::load(&path)?
    };
    let config =
        config_for_learner(&layers, &learner).map_err(from_facade)?.validate().map_err(from_facade)?;
    run_job(py, worlds, config, Mode::Eval, Some(learner), out, overwrite)
}

/// The keywords with `live` among them (as the keyword `live`), unless it is `None`.
fn with_live<'py>(
    py: Python<'py>,
    keywords: Option<&Bound<'py, PyDict>>,
    live: Option<&Bound<'py, PyAny>>,
) -> BindResult<Option<Bound<'py, PyDict>>> {
    let Some(live) = live.filter(|l| !l.is_none()) else { return Ok(keywords.cloned()) };
    let all = keywords.map_or_else(|| Ok(PyDict::new(py)), PyDictMethods::copy).map_err(BindError::Python)?;
    all.set_item("live", live).map_err(BindError::Python)?;
    Ok(Some(all))
}

/// Runs one job with the GIL released, its run folder from `out` (a path, `True` for a fresh
/// `runs/...` folder, or `None`); `summary.json` as a dict.
fn run_job(
    py: Python<'_>,
    worlds: Vec<LoadedWorld>,
    config: ValidConfig,
    mode: Mode,
    agent: Option<AnyLearner>,
    out: Option<&Bound<'_, PyAny>>,
    overwrite: bool,
) -> BindResult<Py<PyAny>> {
    let out = match out.filter(|o| !o.is_none()) {
        None => None,
        Some(o) if o.is_instance_of::<pyo3::types::PyBool>() => match o.extract::<bool>() {
            Ok(true) => {
                let stem = worlds.first().map_or_else(|| "run".to_owned(), LoadedWorld::stem);
                Some(RunDir::fresh(&default_out_base(&stem, config.seed)).map_err(from_facade)?)
            }
            _ => None,
        },
        Some(o) => {
            let dir: PathBuf = o
                .extract()
                .map_err(|_| BindError::Type("`out` must be a folder path, True or None".into()))?;
            Some(RunDir::prepare(&dir, overwrite).map_err(from_facade)?)
        }
    };
    let job = AnyJob { worlds, config, mode, agent, out };
    let result = execute_interruptibly(py, job)?;
    pythonize::pythonize(py, &result.summary).map(Bound::unbind).map_err(|e| BindError::State(e.to_string()))
}

/// How often a running job's caller looks for Ctrl-C.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Runs `job` on a worker thread while this (the main) thread, GIL released between looks,
/// watches for Ctrl-C: a `KeyboardInterrupt` stops the run at its next step (every output
/// written, the live view shut down, as `train` does on Ctrl-C) and is raised once it ended.
/// A run with `live={"enabled": True}` prints its URL on stderr (the port may have been picked).
fn execute_interruptibly(py: Python<'_>, job: AnyJob) -> BindResult<JobResult<AnyLearner>> {
    let stop = AtomicBool::new(false);
    let stop_flag = &stop;
    let (result, interrupt) = std::thread::scope(|scope| {
        let worker = scope.spawn(move || {
            let mut announce = |p: &sonarq::run::Progress| {
                if let Some(notice) = p.live_notice() {
                    eprintln!("{notice}");
                }
            };
            job.execute(stop_flag, &mut announce)
        });
        let mut interrupt = None;
        while !worker.is_finished() {
            py.detach(|| std::thread::sleep(SIGNAL_POLL));
            if interrupt.is_none()
                && let Err(e) = py.check_signals()
            {
                stop_flag.store(true, Ordering::Relaxed);
                interrupt = Some(e);
            }
        }
        (worker.join(), interrupt)
    });
    let result = result.map_err(|_| BindError::State("the run's thread panicked".into()))?;
    if let Some(interrupt) = interrupt {
        return Err(BindError::Python(interrupt));
    }
    result.map_err(from_facade)
}

/// The effective configuration as a dict (what `train --print-config` prints): the defaults,
/// then `config`, then the keywords. `validate=False` returns the merged keys unchecked.
#[pyfunction]
#[pyo3(signature = (*, config = None, validate = true, **keywords))]
pub fn config(
    py: Python<'_>,
    config: Option<&Bound<'_, PyAny>>,
    validate: bool,
    keywords: Option<&Bound<'_, PyDict>>,
) -> BindResult<Py<PyAny>> {
    let built = layers(py, config, keywords, Keywords::Run)?.build().map_err(from_facade)?;
    let built = if validate { built.validate().map_err(from_facade)?.into_inner() } else { built };
    pythonize::pythonize(py, &built).map(Bound::unbind).map_err(|e| BindError::State(e.to_string()))
}

/// Runs the command line (`argv[0]` the program, `argv[1]` the command: `train`, `eval` or
/// `convert`) with the GIL released; its exit code. What the `sonarq` console script calls.
#[pyfunction]
pub fn cli(py: Python<'_>, argv: Vec<std::ffi::OsString>) -> u8 {
    py.detach(|| sonarq_cli::sonarq(argv))
}
