//! The simulator's error type: every variant names its culprit (file, line, field, value).

use std::path::PathBuf;

/// Everything that can go wrong in `sonarq-sim`: loading a world, validating a configuration,
/// or driving an [`Env`](crate::Env) the wrong way. Never a panic on user input.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A world file could not be read from disk.
    #[error("{}: cannot read world file: {source}", path.display())]
    Io {
        /// The file that was asked for.
        path: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },

    /// A world file's extension names no format this crate reads.
    #[error(
        "{}: unsupported world file extension {extension:?} (supported: {supported})",
        path.display()
    )]
    UnsupportedFormat {
        /// The file that was asked for.
        path: PathBuf,
        /// Its extension (empty when it has none).
        extension: String,
        /// The extensions that are supported, comma-separated.
        supported: String,
    },

    /// A world file is not well-formed (syntax, unknown key, wrong type).
    #[error("{file}:{line}:{column}: {message}")]
    Parse {
        /// The file (or source label) being read.
        file: String,
        /// 1-based line of the problem (0 when the parser gave no position).
        line: usize,
        /// 1-based column of the problem (0 when the parser gave no position).
        column: usize,
        /// What is wrong.
        message: String,
    },

    /// A world is well-formed but its geometry is invalid (non-finite number, zero-length
    /// segment, non-positive size or radius, polygon with fewer than 3 points, start pose inside
    /// an obstacle, ...).
    #[error("{file}:{line}: {message}")]
    Geometry {
        /// The file (or source label) the world came from.
        file: String,
        /// 1-based line of the offending item (0 when the world was built in memory).
        line: usize,
        /// What is wrong.
        message: String,
    },

    /// The world's start pose leaves the robot overlapping (or touching) an obstacle.
    #[error(
        "{file}:{line}: start pose (x = {x} m, y = {y} m, theta = {theta_deg} deg) puts the robot \
         {clearance_m:.4} m from the nearest obstacle (it must not touch any)"
    )]
    StartBlocked {
        /// The file (or source label) the world came from.
        file: String,
        /// 1-based line of the `[start]` table (0 when unknown).
        line: usize,
        /// Start x in metres.
        x: f64,
        /// Start y in metres.
        y: f64,
        /// Start heading in degrees.
        theta_deg: f64,
        /// Distance between the footprint and the nearest obstacle (0 when overlapping).
        clearance_m: f64,
    },

    /// A world is larger than a documented limit: obstacles (`world::MAX_OBSTACLES`), outline
    /// segments (`world::MAX_SEGMENTS`), merged grid boxes (`formats::MAX_GRID_BOXES`), ARIA
    /// DATA points (`formats::aria::MAX_DATA_POINTS`). Checked before the memory is spent.
    #[error("{file}:{line}: too many {what}: {count} (the limit is {limit})")]
    TooLarge {
        /// The file (or source label) the world came from.
        file: String,
        /// 1-based line where the limit was passed (0 when not tied to a line).
        line: usize,
        /// What was counted, e.g. `obstacles` or `merged grid boxes`.
        what: String,
        /// How many there are (or, when reading stopped at the limit, how many were reached).
        count: u64,
        /// The limit.
        limit: u64,
    },

    /// The start pose lies outside the world's enclosed free space (beyond its bounds, or in a
    /// pocket with no free cell of the coverage grid).
    #[error(
        "{file}:{line}: start pose (x = {x} m, y = {y} m) is outside the world's enclosed free space \
         (no free cell of the coverage grid around it is reachable)"
    )]
    StartOutside {
        /// The file (or source label) the world came from.
        file: String,
        /// 1-based line of the start pose (0 when unknown).
        line: usize,
        /// Start x in metres.
        x: f64,
        /// Start y in metres.
        y: f64,
    },

    /// The world is not closed: the free space the robot can reach (from the start pose, or,
    /// without one, any free space at all) reaches the outside of the world's bounds.
    #[error("{file}:{line}: {}: the world must be closed so the robot cannot leave", leak(*start))]
    NotClosed {
        /// The file (or source label) the world came from.
        file: String,
        /// 1-based line of the start pose (0 when unknown or without one).
        line: usize,
        /// The start pose's (x, y) in metres, if the world has one.
        start: Option<(f64, f64)>,
    },

    /// A generated-world spec (`gen:<kind>:<seed>[:key=value...]`) is malformed: unknown kind,
    /// bad seed or seed range, a parameter that is not `key=number`.
    #[error(
        "generated world {spec:?}: {message} (the form is gen:<kind>:<seed>[:key=value...], or gen:<kind>:<a>..<b> for seeds a to b - 1)"
    )]
    GenSpec {
        /// The spec as given.
        spec: String,
        /// What is wrong.
        message: String,
    },

    /// A configuration value is out of range.
    #[error("invalid configuration: {field} = {value}: {reason}")]
    Config {
        /// Dotted path of the field, e.g. `sonar.max_range_m`.
        field: String,
        /// The offending value, as text.
        value: String,
        /// Why it is rejected.
        reason: String,
    },

    /// A robot preset name is not known.
    #[error("unknown robot preset {name:?} (known presets: {known})")]
    UnknownPreset {
        /// The name that was asked for.
        name: String,
        /// The known preset names, comma-separated.
        known: String,
    },

    /// An action index is outside the configured action set.
    #[error("action {action} is out of range: the action set has {count} actions (0..{count})")]
    InvalidAction {
        /// The index that was passed.
        action: usize,
        /// The number of configured actions.
        count: usize,
    },

    /// `step` was called on an environment that is in a failure state.
    #[error("the robot is in a failure state: call recover() before the next step")]
    NeedsRecovery,

    /// A batch call got the wrong number of items.
    #[error("expected {expected} {what}, got {got}")]
    BatchSize {
        /// What was counted (e.g. `actions`).
        what: &'static str,
        /// How many were expected.
        expected: usize,
        /// How many were passed.
        got: usize,
    },

    /// A restored environment state (`Env::set_state`) does not fit the environment.
    #[error("the state does not fit this environment: expected {expected} {what}, got {got}")]
    StateMismatch {
        /// What was counted (e.g. `readings`).
        what: &'static str,
        /// How many this environment has.
        expected: usize,
        /// How many the state has.
        got: usize,
    },

    /// A pose was rejected (non-finite, or the robot would overlap an obstacle there).
    #[error("pose (x = {x} m, y = {y} m, theta = {theta} rad) is not free: {reason}")]
    PoseBlocked {
        /// x in metres.
        x: f64,
        /// y in metres.
        y: f64,
        /// Heading in radians.
        theta: f64,
        /// Why it is rejected.
        reason: String,
    },

    /// Rejection sampling found no free pose within its budget.
    #[error(
        "world {world:?}: no free pose found in {tries} random tries (clearance {clearance_m} m); \
         is the world's free space too narrow for the robot?"
    )]
    NoFreePose {
        /// The world's name.
        world: String,
        /// How many candidates were drawn.
        tries: usize,
        /// The clearance that was required, in metres.
        clearance_m: f64,
    },

    /// The goal task could not give a goal: none far enough is reachable, or a named point
    /// cannot be reached from where the robot is.
    #[error("world {world:?}: no goal can be given from ({x}, {y}): {reason}")]
    NoGoal {
        /// The world's name.
        world: String,
        /// Where the robot was, metres.
        x: f64,
        /// Where the robot was, metres.
        y: f64,
        /// Why.
        reason: String,
    },
}

/// What leaks in a [`SimError::NotClosed`] world.
fn leak(start: Option<(f64, f64)>) -> String {
    match start {
        Some((x, y)) => format!(
            "the free space reachable from the start pose (x = {x} m, y = {y} m) reaches the outside of \
             the world's bounds"
        ),
        None => "all of the world's free space reaches the outside of its bounds (no start pose)".to_owned(),
    }
}

/// Shorthand for results in this crate.
pub type Result<T, E = SimError> = std::result::Result<T, E>;

impl SimError {
    /// A [`SimError::Config`] for `field` with `value` and `reason`.
    pub(crate) fn config(
        field: impl Into<String>,
        value: impl std::fmt::Display,
        reason: impl Into<String>,
    ) -> Self {
        Self::Config { field: field.into(), value: value.to_string(), reason: reason.into() }
    }
}

/// Whether a range's lower bound belongs to it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Lower {
    /// `[lo, hi]`.
    Closed,
    /// `(lo, hi]`.
    Open,
}

/// Checks that `value` is finite and within `lo..=hi` (`lo` excluded when `lower` is
/// [`Lower::Open`]); else a [`SimError::Config`] naming `field`, the value and the range.
pub(crate) fn check_within(field: &str, value: f64, (lo, lower): (f64, Lower), hi: f64) -> Result<()> {
    let lo_ok = match lower {
        Lower::Closed => value >= lo,
        Lower::Open => value > lo,
    };
    if value.is_finite() && lo_ok && value <= hi {
        Ok(())
    } else {
        let bracket = if lower == Lower::Open { '(' } else { '[' };
        Err(SimError::config(field, value, format!("must be within {bracket}{lo}, {hi}]")))
    }
}

/// Checks that the count `value` of config field `field` lies within `[lo, hi]`, naming field,
/// value and range otherwise.
pub(crate) fn check_count(field: &str, value: usize, lo: usize, hi: usize) -> Result<()> {
    if (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(SimError::config(field, value, format!("must be within [{lo}, {hi}]")))
    }
}

/// Checks a clearance `value` (metres) of config field `field`: within `[0, limit_m]` and under
/// the sonar's `max_range_m` (else no reading could ever clear it).
pub(crate) fn check_clearance(field: &str, value: f64, limit_m: f64, max_range_m: f64) -> Result<()> {
    check_within(field, value, (0.0, Lower::Closed), limit_m)?;
    if value >= max_range_m {
        return Err(SimError::config(
            field,
            value,
            format!("must be within [0, sonar.max_range_m = {max_range_m})"),
        ));
    }
    Ok(())
}
