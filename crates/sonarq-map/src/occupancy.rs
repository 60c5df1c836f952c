//! Trinary cells: [`Occupancy`] and the probability thresholds that classify a log-odds value.

use serde::{Deserialize, Serialize};

use crate::error::{MapError, Result};

/// What a map says about one cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Occupancy {
    /// Probability at most the free threshold.
    Free,
    /// Probability at least the occupied threshold.
    Occupied,
    /// Anything between (including never observed, p = 0.5).
    Unknown,
}

impl Occupancy {
    /// The byte ROS `map_saver` writes for it in a PGM: 254 free, 0 occupied, 205 unknown.
    pub fn pgm_value(self) -> u8 {
        match self {
            Self::Free => 254,
            Self::Occupied => 0,
            Self::Unknown => 205,
        }
    }

    /// Its value in a ROS `nav_msgs/OccupancyGrid`: 0 free, 100 occupied, −1 unknown.
    pub fn ros_value(self) -> i8 {
        match self {
            Self::Free => 0,
            Self::Occupied => 100,
            Self::Unknown => -1,
        }
    }

    /// Whether the map knows the cell (free or occupied).
    pub fn is_known(self) -> bool {
        self != Self::Unknown
    }
}

/// The probability thresholds of a trinary map, as log-odds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Thresholds {
    occupied: f64,
    free: f64,
}

impl Thresholds {
    /// Thresholds for `p ≥ occupied_thresh` (occupied) and `p ≤ free_thresh` (free), ROS
    /// `map_saver`'s inclusive comparisons.
    ///
    /// # Errors
    /// [`MapError::Input`] unless `0 < free_thresh < occupied_thresh < 1`.
    pub(crate) fn new(occupied_thresh: f64, free_thresh: f64) -> Result<Self> {
        let ordered = free_thresh > 0.0 && free_thresh < occupied_thresh && occupied_thresh < 1.0;
        if !ordered {
            return Err(MapError::input(
                "thresholds",
                format!(
                    "occupied_thresh = {occupied_thresh} and free_thresh = {free_thresh} must satisfy \
                     0 < free_thresh < occupied_thresh < 1"
                ),
            ));
        }
        Ok(Self { occupied: logit(occupied_thresh), free: logit(free_thresh) })
    }

    /// The class of a cell with log-odds `l`.
    pub(crate) fn classify(self, l: f32) -> Occupancy {
        let l = f64::from(l);
        if l >= self.occupied {
            Occupancy::Occupied
        } else if l <= self.free {
            Occupancy::Free
        } else {
            Occupancy::Unknown
        }
    }
}

/// `ln(p / (1 − p))`.
fn logit(p: f64) -> f64 {
    (p / (1.0 - p)).ln()
}

/// The probability of log-odds `l`: `1 − 1 / (1 + eˡ)`.
pub fn probability(l: f32) -> f32 {
    1.0 - 1.0 / (1.0 + l.exp())
}
