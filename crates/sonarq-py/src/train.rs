//! `sonarq.train` and `sonarq.config`: the Rust training loop at full speed, and the effective
//! configuration, from the one schema.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use sonarq::run_dir::default_out_base;
use sonarq::{AnyJob, Mode, RunDir};

use crate::config::{Keywords, layers, valid_config};
use crate::error::{BindError, BindResult, from_facade};
use crate::world::world_arg;

/// Trains an agent with the Rust loop (GIL released) and returns `summary.json` as a dict.
///
/// `config` (a TOML file's path, or a dict shaped like one) is the base; keywords are the config
/// file's top-level keys (`steps`, `seed`, `learner`, `agent={...}`, `env={...}`, ...) and win
/// key by key. With `out`, every output is written there (a folder holding an earlier run's
/// files needs `overwrite=True`); `out=True` picks a fresh `runs/<world>-<seed>-<time>` folder.
#[pyfunction]
#[pyo3(signature = (*, world, out = None, overwrite = false, config = None, **keywords))]
pub fn train(
    py: Python<'_>,
    world: &Bound<'_, PyAny>,
    out: Option<&Bound<'_, PyAny>>,
    overwrite: bool,
    config: Option<&Bound<'_, PyAny>>,
    keywords: Option<&Bound<'_, PyDict>>,
) -> BindResult<Py<PyAny>> {
    let world = world_arg(world)?;
    let config = valid_config(py, config, keywords, Keywords::Run)?;
    let out = match out.filter(|o| !o.is_none()) {
        None => None,
        Some(o) if o.is_instance_of::<pyo3::types::PyBool>() => match o.extract::<bool>() {
            Ok(true) => {
                Some(RunDir::fresh(&default_out_base(&world.stem(), config.seed)).map_err(from_facade)?)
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
    let job = AnyJob { world, config, mode: Mode::Train, agent: None, out };
    let stop = AtomicBool::new(false);
    // With `live={"enabled": True}`, say where to connect (the port may have been picked).
    let mut announce = |p: &sonarq::run::Progress| {
        if let Some(notice) = p.live_notice() {
            eprintln!("{notice}");
        }
    };
    let result = py.detach(|| job.execute(&stop, &mut announce)).map_err(from_facade)?;
    pythonize::pythonize(py, &result.summary).map(Bound::unbind).map_err(|e| BindError::State(e.to_string()))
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
