//! The parameters of a generated world: `key = value` numbers, each kind's table of known keys
//! with their defaults and limits, and their validation.

use std::collections::BTreeMap;
use std::fmt;

use crate::error::{Result, SimError};

/// One parameter a kind of generated world knows: its key, default and accepted range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamDef {
    /// The key, as written in a spec (`width` in `gen:maze:3:width=1.4`).
    pub key: &'static str,
    /// The value used when the key is not given.
    pub default: f64,
    /// The smallest accepted value.
    pub min: f64,
    /// The largest accepted value.
    pub max: f64,
    /// Whether the value must be a whole number (a count).
    pub whole: bool,
    /// What the parameter sets, with its unit.
    pub doc: &'static str,
}

impl ParamDef {
    /// A length or fraction (any value within `min..=max`).
    pub(crate) const fn real(key: &'static str, default: f64, min: f64, max: f64, doc: &'static str) -> Self {
        Self { key, default, min, max, whole: false, doc }
    }

    /// A count (a whole number within `min..=max`).
    pub(crate) const fn count(
        key: &'static str,
        default: f64,
        min: f64,
        max: f64,
        doc: &'static str,
    ) -> Self {
        Self { key, default, min, max, whole: true, doc }
    }
}

/// Parameters of a generated world: `key = value` numbers, kept sorted by key so that a spec
/// has one canonical text. Keys not given take their kind's default ([`ParamDef::default`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GenParams(BTreeMap<String, f64>);

impl GenParams {
    /// No parameters: every key takes its default.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets `key` to `value` (replacing an earlier value).
    #[must_use]
    pub fn with(mut self, key: impl Into<String>, value: f64) -> Self {
        self.0.insert(key.into(), value);
        self
    }

    /// Sets `key` to `value` (replacing an earlier value).
    pub fn set(&mut self, key: impl Into<String>, value: f64) {
        self.0.insert(key.into(), value);
    }

    /// The value given for `key`, if any.
    pub fn get(&self, key: &str) -> Option<f64> {
        self.0.get(key).copied()
    }

    /// Whether no parameter is given.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The given parameters, sorted by key.
    pub fn iter(&self) -> impl Iterator<Item = (&str, f64)> {
        self.0.iter().map(|(k, v)| (k.as_str(), *v))
    }
}

/// `key=value` pairs joined by `:`, sorted by key (the tail of a canonical spec).
impl fmt::Display for GenParams {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, (key, value)) in self.iter().enumerate() {
            if i > 0 {
                f.write_str(":")?;
            }
            write!(f, "{key}={value}")?;
        }
        Ok(())
    }
}

/// Checks `params` against the table `defs` of the kind `kind` and returns every parameter's
/// value in table order (the default where none is given). An unknown key, a non-finite value,
/// a value out of range, or a fractional count is a [`SimError::Config`] naming `kind.key`,
/// the value and the limit.
pub(crate) fn resolve(kind: &str, defs: &[ParamDef], params: &GenParams) -> Result<Vec<f64>> {
    for (key, value) in params.iter() {
        if !defs.iter().any(|d| d.key == key) {
            let known = defs.iter().map(|d| d.key).collect::<Vec<_>>().join(", ");
            return Err(SimError::config(
                format!("{kind}.{key}"),
                value,
                format!("{kind} has no parameter {key:?} (its parameters: {known})"),
            ));
        }
    }
    defs.iter()
        .map(|d| {
            let value = params.get(d.key).unwrap_or(d.default);
            let field = || format!("{kind}.{}", d.key);
            if !(value.is_finite() && value >= d.min && value <= d.max) {
                return Err(SimError::config(
                    field(),
                    value,
                    format!("must be within [{}, {}]", d.min, d.max),
                ));
            }
            if d.whole && value.fract() != 0.0 {
                return Err(SimError::config(field(), value, "must be a whole number"));
            }
            Ok(value)
        })
        .collect()
}

/// The error for a kind whose layout got a different number of values than its table has (a
/// bug, reported rather than a panic).
pub(crate) fn table_mismatch(kind: &str) -> SimError {
    SimError::config(kind, "(parameters)", "internal error: the values do not match the parameter table")
}

/// A [`SimError::Config`] for a parameter whose limit depends on another one.
pub(crate) fn too_large(kind: &str, key: &str, value: f64, limit: f64, why: &str) -> SimError {
    SimError::config(format!("{kind}.{key}"), value, format!("must be at most {limit} ({why})"))
}

#[cfg(test)]
mod tests {
    use super::*;

    const DEFS: &[ParamDef] =
        &[ParamDef::real("width", 2.0, 1.0, 5.0, "m"), ParamDef::count("cols", 6.0, 2.0, 40.0, "cells")];

    #[test]
    fn defaults_fill_what_is_not_given_in_table_order() {
        let values = resolve("maze", DEFS, &GenParams::new().with("cols", 9.0)).unwrap();
        assert_eq!(values, vec![2.0, 9.0]);
    }

    #[test]
    fn errors_name_the_kind_key_value_and_limit() {
        let msg = resolve("maze", DEFS, &GenParams::new().with("width", 0.5)).unwrap_err().to_string();
        assert!(msg.contains("maze.width") && msg.contains("0.5") && msg.contains("[1, 5]"), "{msg}");
        let msg = resolve("maze", DEFS, &GenParams::new().with("cols", 2.5)).unwrap_err().to_string();
        assert!(msg.contains("maze.cols") && msg.contains("whole number"), "{msg}");
        let msg = resolve("maze", DEFS, &GenParams::new().with("depth", 1.0)).unwrap_err().to_string();
        assert!(msg.contains("\"depth\"") && msg.contains("width, cols"), "{msg}");
        let msg = resolve("maze", DEFS, &GenParams::new().with("width", f64::NAN)).unwrap_err().to_string();
        assert!(msg.contains("NaN"), "{msg}");
    }

    #[test]
    fn display_is_sorted_by_key() {
        let p = GenParams::new().with("width", 1.4).with("cols", 8.0);
        assert_eq!(p.to_string(), "cols=8:width=1.4");
    }
}
