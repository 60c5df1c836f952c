//! sonarq-map builds an occupancy-grid map from sonar readings while the robot wanders — the
//! paper's "converting an initially unknown environment into a known one" — and scores it
//! against the true walls. It is fed plain data (poses, sonar mounts, readings, wall segments)
//! and depends on no simulator or learner; its only sonarq dependency is the leaf `sonarq-io`,
//! for atomic file writes.
//!
//! # The model
//!
//! A [`Mapper`] holds one log-odds value `l = ln(p / (1 − p))` per square cell (`f32`, all 0
//! at the start: p = 0.5, unknown) over a rectangle of the world ([`GridSpec`]). Each
//! [`Mapper::update`] places every sonar's cone at the robot's pose and applies the cone
//! inverse sensor model of Moravec and Elfes (1985) in its log-odds form (Thrun, Burgard and
//! Fox, *Probabilistic Robotics*, §9.2 and Table 9.2):
//!
//! - the cone is the sector of the beam's width about its axis, from the transducer out to the
//!   reading, widened by half a cell on each side (so a single ray still updates one cell in
//!   every row and column it crosses); a cell is in it when its centre is;
//! - a reading `r` below the beam's `max_range_m`: cells of the cone closer than `r − t/2` get
//!   `l_free`; cells between `r − t/2` and `r + t/2` (the echo's arc, `t` =
//!   `occupied_thickness_m`) get `l_occ`; nothing beyond changes;
//! - no echo (a reading at or beyond `max_range_m`, `+∞` or NaN): the whole cone up to
//!   `max_range_m` gets `l_free`, nothing is marked occupied; a negative reading is ignored;
//! - every value is then clamped to `[l_min, l_max]`, so a cell can change its mind.
//!
//! The prior is p = 0.5, so the update is a plain sum. Cells are classified
//! ([`Occupancy`]) as occupied when `p ≥ occupied_thresh`, free when `p ≤ free_thresh`.
//!
//! The cone is rasterised row by row in cell units (each row of a cone is one contiguous run of
//! cells, from three half-planes and two discs), so an update costs a few operations per row
//! and a vectorised add per cell; nothing is precomputed per heading and nothing is
//! quantised. See `benches/map_update.rs` for its cost.
//!
//! # Example
//! ```
//! use sonarq_map::{MapConfig, Mapper, SonarBeam, Truth};
//!
//! // A 4 m × 4 m box room; a robot at its centre turning in place with one forward sonar.
//! let walls = [[0.0, 0.0, 4.0, 0.0], [4.0, 0.0, 4.0, 4.0], [4.0, 4.0, 0.0, 4.0], [0.0, 4.0, 0.0, 0.0]];
//! let mut map = Mapper::new(MapConfig::default(), [0.0, 0.0, 4.0, 4.0])?;
//! let sonar = SonarBeam::from_degrees(0.0, 0.0, 0.0, 15.0, 5.0);
//! for step in 0..720 {
//!     let theta = f64::from(step) * 1.0_f64.to_radians();
//!     // The distance to the wall along the beam's axis from (2, 2).
//!     let reading = 2.0 / theta.cos().abs().max(theta.sin().abs());
//!     map.update([2.0, 2.0, theta], &[sonar], &[reading])?;
//! }
//! let truth = Truth::from_free_fn(map.grid(), &walls, |x, y| (0.0..4.0).contains(&x) && (0.0..4.0).contains(&y))?;
//! let metrics = map.metrics(&truth)?;
//! assert!(metrics.occupied_recall.expect("the room has walls") > 0.9, "{metrics:?}");
//! # Ok::<(), sonarq_map::MapError>(())
//! ```
//!
//! # Modules
//!
//! - [`config`] (`config.rs`): [`MapConfig`], the `[map]` table, with its limits.
//! - [`grid`] (`grid.rs`): [`GridSpec`], the cells' geometry and order, and [`MAX_CELLS`].
//! - [`cone`] (`cone.rs`): [`SonarBeam`] and the rasterisation of its cone.
//! - [`mapper`] (`mapper.rs`): [`Mapper`], the log-odds grid and its update.
//! - [`occupancy`] (`occupancy.rs`): [`Occupancy`] (free, occupied, unknown) and [`probability`].
//! - [`truth`] (`truth.rs`): [`Truth`], the true walls and free space on the map's grid.
//! - [`metrics`] (`metrics.rs`): [`MapMetrics`], precision and recall of the occupied cells and
//!   the explored share of the free space.
//! - [`ros_map`] (`ros_map.rs`): [`Mapper::write_ros_map`], the ROS `map_saver` PGM + YAML.
//! - [`figure`] (`figure.rs`): [`Mapper::write_png`], the map with the true walls over it.
//! - [`odometry`] (`odometry.rs`): [`Odometry`], dead reckoning with [`OdometryNoise`].
//! - `kernel` (`kernel.rs`, private): the update's hot loop, dispatched to AVX2 where present.
//! - `raster` (`raster.rs`, private): segments to cells, for the truth and the figure.
//! - [`error`] (`error.rs`): [`MapError`].

pub mod cone;
pub mod config;
pub mod error;
pub mod figure;
pub mod grid;
mod kernel;
pub mod mapper;
pub mod metrics;
pub mod occupancy;
pub mod odometry;
mod raster;
pub mod ros_map;
pub mod truth;

pub use cone::{MAX_SONAR_RANGE_M, SonarBeam};
pub use config::MapConfig;
pub use error::{MapError, Result};
pub use figure::{TRUE_WALL_ALPHA, TRUE_WALL_RGB};
pub use grid::{GridSpec, MAX_CELLS};
pub use mapper::Mapper;
pub use metrics::MapMetrics;
pub use occupancy::{Occupancy, probability};
pub use odometry::{Odometry, OdometryNoise};
pub use ros_map::{RosMapFiles, ros_pgm_bytes, ros_yaml_text};
pub use truth::Truth;

/// The README's examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
