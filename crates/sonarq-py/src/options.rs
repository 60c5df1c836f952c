//! Keyword options shared by `Env`, `VecEnv` and `train`, parsed in one place.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use sonarq::sim::{EnvConfig, Reduction, RobotConfig, World};
use sonarq::worlds::resolve_world;

use crate::error::{BindError, BindResult};
use crate::world::PyWorld;

/// The simulator keywords of `Env(...)` and `VecEnv(...)`, with their `EnvConfig` meaning.
pub const ENV_KEYS: [&str; 15] = [
    "robot",
    "sonar_rays",
    "beam_width_deg",
    "max_range",
    "reduction",
    "noise_std",
    "noise_proportional",
    "angle_noise_deg",
    "dropout",
    "danger_zone",
    "safe_margin",
    "front_clearance",
    "max_recovery_moves",
    "recovery_back_off",
    "recovery_turn_deg",
];

fn extract<'py, T: pyo3::conversion::FromPyObjectOwned<'py>>(
    key: &str,
    value: &Bound<'py, PyAny>,
) -> BindResult<T> {
    value.extract::<T>().map_err(|_| {
        let type_name = value.get_type().name().map_or_else(|_| "?".to_owned(), |n| n.to_string());
        BindError::Type(format!("`{key}` has the wrong type ({type_name})"))
    })
}

/// Applies one simulator keyword to `config`; `Ok(false)` if `key` is not a simulator keyword.
pub fn apply_env_key(config: &mut EnvConfig, key: &str, value: &Bound<'_, PyAny>) -> BindResult<bool> {
    let sonar = &mut config.sonar;
    match key {
        "robot" => config.robot = RobotConfig::preset(&extract::<String>(key, value)?)?,
        "sonar_rays" => sonar.rays = extract(key, value)?,
        "beam_width_deg" => sonar.beam_width_deg = extract(key, value)?,
        "max_range" => sonar.max_range_m = extract(key, value)?,
        "reduction" => {
            sonar.reduction = match extract::<String>(key, value)?.as_str() {
                "nearest" => Reduction::Nearest,
                "single" => Reduction::Single,
                "mean" => Reduction::Mean,
                other => {
                    return Err(BindError::Value(format!(
                        "`reduction` must be nearest, single or mean, got {other:?}"
                    )));
                }
            }
        }
        "noise_std" => sonar.range_noise_const_m = extract(key, value)?,
        "noise_proportional" => sonar.range_noise_proportional = extract(key, value)?,
        "angle_noise_deg" => sonar.angle_noise_deg = extract(key, value)?,
        "dropout" => sonar.dropout_prob = extract(key, value)?,
        "danger_zone" => config.danger_zone_m = extract(key, value)?,
        "safe_margin" => config.safe_margin_m = extract(key, value)?,
        "front_clearance" => config.front_clearance_m = extract(key, value)?,
        "max_recovery_moves" => config.max_recovery_moves = extract(key, value)?,
        "recovery_back_off" => config.recovery_back_off_m = extract(key, value)?,
        "recovery_turn_deg" => config.recovery_turn_deg = extract(key, value)?,
        _ => return Ok(false),
    }
    Ok(true)
}

/// An `EnvConfig` from the simulator keywords in `options` (any other key is a `TypeError`).
pub fn env_config(options: Option<&Bound<'_, PyDict>>) -> BindResult<EnvConfig> {
    let mut config = EnvConfig::default();
    if let Some(options) = options {
        for (key, value) in options.iter() {
            let key: String = extract("keyword", &key)?;
            if !apply_env_key(&mut config, &key, &value)? {
                return Err(BindError::Type(format!(
                    "unexpected keyword argument `{key}` (simulator keywords: {})",
                    ENV_KEYS.join(", ")
                )));
            }
        }
    }
    config.validate()?;
    Ok(config)
}

/// A world argument: a `World`, or a path / shipped name as `str` or `os.PathLike`.
pub fn world_arg(world: &Bound<'_, PyAny>) -> BindResult<(std::sync::Arc<World>, String)> {
    if let Ok(w) = world.cast::<PyWorld>() {
        let w = w.borrow();
        return Ok((w.inner.clone(), w.source.clone()));
    }
    let spec = if let Ok(s) = world.cast::<PyString>() {
        s.to_string()
    } else if let Ok(path) = world.extract::<std::path::PathBuf>() {
        path.display().to_string()
    } else {
        return Err(BindError::Type(
            "`world` must be a sonarq.World, a path or a shipped world's name".into(),
        ));
    };
    let (w, source) = resolve_world(&spec).map_err(crate::error::from_facade)?;
    Ok((std::sync::Arc::new(w), source))
}
