//! [`MapConfig`]: every parameter of the mapper, its default, unit and limits.

use serde::{Deserialize, Serialize};

use crate::error::{Result, check};
use crate::odometry::OdometryNoise;

/// Smallest accepted cell size, in metres.
pub const MIN_RESOLUTION_M: f64 = 0.001;
/// Largest accepted cell size, in metres.
pub const MAX_RESOLUTION_M: f64 = 10.0;
/// Largest accepted margin around the mapped bounds, in metres.
pub const MAX_MARGIN_M: f64 = 100.0;
/// Largest accepted magnitude of one log-odds increment (`l_free`, `l_occ`).
pub const MAX_LOG_ODDS_STEP: f64 = 20.0;
/// Largest accepted magnitude of a log-odds clamp bound (`l_min`, `l_max`).
pub const MAX_LOG_ODDS_BOUND: f64 = 100.0;
/// Largest accepted occupied-arc thickness, in metres.
pub const MAX_THICKNESS_M: f64 = 10.0;
/// Largest accepted `linear_update_m`, in metres.
pub const MAX_LINEAR_UPDATE_M: f64 = 100.0;
/// Largest accepted `angular_update_deg`, in degrees.
pub const MAX_ANGULAR_UPDATE_DEG: f64 = 360.0;

/// The occupancy-grid mapper's parameters; the `[map]` table of a run configuration.
///
/// Log-odds are natural (`l = ln(p / (1 − p))`); every cell starts at 0 (p = 0.5, unknown).
/// The defaults: `l_occ` = 0.85 (p = 0.7 per echo, ROS gmapping's beam increment), `l_free` =
/// −1.0 (p ≈ 0.27 per pass) and a one-cell echo arc (`occupied_thickness_m` = 0.05). A 15°
/// cone's arc marks its whole width occupied although the echo came from one part of it; the
/// other sonars' free passes are what erase the rest, so free evidence is weighted above the
/// echo's. Measured on the shipped worlds (100k steps, paper agent), against the earlier −0.4
/// and 0.1 m: the worst world's occupied precision went from 0.58 to 0.87, recall from 0.89 to
/// 0.86; on held-out generated worlds and public maps precision rose on every one (0.56–0.76 to
/// 0.85–0.97) at recall within 0.04. The clamps `l_min` = −2 and `l_max` = 3.5 are `OctoMap`'s
/// (p ≈ 0.12 and 0.97), so that a cell can change its mind after a few readings.
///
/// ```toml
/// [map]
/// resolution_m = 0.05
/// occupied_thickness_m = 0.05
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MapConfig {
    /// Whether a run builds a map (`train --map`); the [`crate::Mapper`] itself ignores it.
    /// Default false.
    pub enabled: bool,
    /// Side of a square cell in metres, within [`MIN_RESOLUTION_M`, `MAX_RESOLUTION_M`].
    /// Default 0.05.
    pub resolution_m: f64,
    /// Extra space mapped on every side of the bounds given to [`crate::Mapper::new`], in
    /// metres, within [0, `MAX_MARGIN_M`], so that walls on the bounds and the arcs drawn
    /// just past them stay on the map. Default 0.5.
    pub margin_m: f64,
    /// Log-odds added to a cell inside a cone before its echo: negative, at least
    /// −`MAX_LOG_ODDS_STEP`. Default −1.0.
    pub l_free: f64,
    /// Log-odds added to a cell on a cone's echo arc: positive, at most `MAX_LOG_ODDS_STEP`.
    /// Default 0.85.
    pub l_occ: f64,
    /// Lower clamp of a cell's log-odds: negative, at least −`MAX_LOG_ODDS_BOUND`. Default −2.
    pub l_min: f64,
    /// Upper clamp of a cell's log-odds: positive, at most `MAX_LOG_ODDS_BOUND`. Default 3.5.
    pub l_max: f64,
    /// Radial thickness of the occupied arc at a reading, in metres, within (0,
    /// `MAX_THICKNESS_M`]: cells whose centre lies within half of it of the reading are marked
    /// occupied. An arc is never thinner than one cell: a value under `resolution_m` acts as
    /// `resolution_m` (see [`MapConfig::arc_thickness_m`]). Default 0.05, one cell at the default
    /// resolution (a Pioneer's Polaroid transducer is accurate to about 1 % of the range).
    pub occupied_thickness_m: f64,
    /// A cell is occupied when its probability is at least this, in (0, 1). Default 0.65
    /// (ROS `map_saver`'s `-occ 65`).
    pub occupied_thresh: f64,
    /// A cell is free when its probability is at most this, in (0, `occupied_thresh`).
    /// Default 0.25 (ROS `map_saver`'s `-free 25`).
    pub free_thresh: f64,
    /// A run adds the readings to the map once the robot has moved at least this far (metres,
    /// within [0, `MAX_LINEAR_UPDATE_M`]) or turned `angular_update_deg` since the last update,
    /// and after every placement (gmapping's `linearUpdate`); 0 with 0 maps after every step.
    /// [`crate::Mapper::update`] itself always updates. Default 0.25 (every third forward
    /// step of 0.1 m: consecutive 5 m cones overlap almost wholly).
    pub linear_update_m: f64,
    /// The turn that triggers an update as `linear_update_m` does, in degrees, within [0,
    /// `MAX_ANGULAR_UPDATE_DEG`]. Default 60 (every second turning action of the paper's 30°:
    /// the eight cones span 180°, so one turn mostly re-covers what a neighbour saw).
    pub angular_update_deg: f64,
    /// Odometry noise for the caller's dead reckoning ([`crate::Odometry`]); the mapper itself
    /// maps at whatever pose it is given. Default: no noise.
    pub odometry: OdometryNoise,
}

impl Default for MapConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            resolution_m: 0.05,
            margin_m: 0.5,
            l_free: -1.0,
            l_occ: 0.85,
            l_min: -2.0,
            l_max: 3.5,
            occupied_thickness_m: 0.05,
            occupied_thresh: 0.65,
            free_thresh: 0.25,
            linear_update_m: 0.25,
            angular_update_deg: 60.0,
            odometry: OdometryNoise::default(),
        }
    }
}

impl MapConfig {
    /// The occupied arc's thickness as the mapper draws it: `occupied_thickness_m`, but at least
    /// one cell (`resolution_m`).
    #[must_use]
    pub fn arc_thickness_m(&self) -> f64 {
        self.occupied_thickness_m.max(self.resolution_m)
    }

    /// Checks every field, naming the first bad one with its value and limit.
    pub fn validate(&self) -> Result<()> {
        let r = self.resolution_m;
        check(
            "map.resolution_m",
            r,
            (MIN_RESOLUTION_M..=MAX_RESOLUTION_M).contains(&r),
            format!("must be within [{MIN_RESOLUTION_M}, {MAX_RESOLUTION_M}] metres"),
        )?;
        check(
            "map.margin_m",
            self.margin_m,
            (0.0..=MAX_MARGIN_M).contains(&self.margin_m),
            format!("must be within [0, {MAX_MARGIN_M}] metres"),
        )?;
        check(
            "map.l_free",
            self.l_free,
            self.l_free < 0.0 && self.l_free >= -MAX_LOG_ODDS_STEP,
            format!("must be negative and at least -{MAX_LOG_ODDS_STEP}"),
        )?;
        check(
            "map.l_occ",
            self.l_occ,
            self.l_occ > 0.0 && self.l_occ <= MAX_LOG_ODDS_STEP,
            format!("must be positive and at most {MAX_LOG_ODDS_STEP}"),
        )?;
        check(
            "map.l_min",
            self.l_min,
            self.l_min < 0.0 && self.l_min >= -MAX_LOG_ODDS_BOUND,
            format!("must be negative and at least -{MAX_LOG_ODDS_BOUND}"),
        )?;
        check(
            "map.l_max",
            self.l_max,
            self.l_max > 0.0 && self.l_max <= MAX_LOG_ODDS_BOUND,
            format!("must be positive and at most {MAX_LOG_ODDS_BOUND}"),
        )?;
        check(
            "map.occupied_thickness_m",
            self.occupied_thickness_m,
            self.occupied_thickness_m > 0.0 && self.occupied_thickness_m <= MAX_THICKNESS_M,
            format!("must be within (0, {MAX_THICKNESS_M}] metres"),
        )?;
        check(
            "map.occupied_thresh",
            self.occupied_thresh,
            self.occupied_thresh > 0.0 && self.occupied_thresh < 1.0,
            "must be within (0, 1)",
        )?;
        check(
            "map.free_thresh",
            self.free_thresh,
            self.free_thresh > 0.0 && self.free_thresh < self.occupied_thresh,
            format!("must be within (0, map.occupied_thresh = {})", self.occupied_thresh),
        )?;
        check(
            "map.linear_update_m",
            self.linear_update_m,
            (0.0..=MAX_LINEAR_UPDATE_M).contains(&self.linear_update_m),
            format!("must be within [0, {MAX_LINEAR_UPDATE_M}] metres"),
        )?;
        check(
            "map.angular_update_deg",
            self.angular_update_deg,
            (0.0..=MAX_ANGULAR_UPDATE_DEG).contains(&self.angular_update_deg),
            format!("must be within [0, {MAX_ANGULAR_UPDATE_DEG}] degrees"),
        )?;
        self.odometry.validate()
    }
}
