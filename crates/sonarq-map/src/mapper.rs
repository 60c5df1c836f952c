//! [`Mapper`]: the log-odds occupancy grid and its update from one set of sonar readings.

use crate::cone::{BeamTrig, Ranges, RowSpans, SonarBeam};
use crate::config::MapConfig;
use crate::error::{MapError, Result};
use crate::grid::GridSpec;
use crate::kernel::{ApplyCones, ConeInput, Increments, PADDING};
use crate::occupancy::{Occupancy, Thresholds, probability};

/// An occupancy-grid map built from sonar cones (see the crate docs for the sensor model).
///
/// # Example
/// ```
/// use sonarq_map::{MapConfig, Mapper, Occupancy, SonarBeam};
///
/// // A 4 m × 4 m area; one forward sonar, 15° wide, 5 m range, 1 m from a wall.
/// let mut map = Mapper::new(MapConfig::default(), [0.0, 0.0, 4.0, 4.0])?;
/// let sonar = SonarBeam::from_degrees(0.0, 0.0, 0.0, 15.0, 5.0);
/// for _ in 0..3 {
///     map.update([1.0, 2.0, 0.0], &[sonar], &[1.0])?;
/// }
/// let grid = *map.grid();
/// let cells = map.trinary();
/// let at = |x, y| cells[grid.cell_of(x, y).expect("on the map")];
/// assert_eq!(at(1.5, 2.0), Occupancy::Free);
/// assert_eq!(at(2.0, 2.0), Occupancy::Occupied);
/// assert_eq!(at(2.5, 2.0), Occupancy::Unknown);
/// # Ok::<(), sonarq_map::MapError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Mapper {
    config: MapConfig,
    grid: GridSpec,
    log_odds: Vec<f32>,
    inc: Increments,
    /// Half the occupied arc's thickness, in cells.
    half_thickness: f64,
    thresholds: Thresholds,
    /// The beams of the last update and their trigonometry, recomputed only when they change.
    beams: Vec<SonarBeam>,
    trig: Vec<BeamTrig>,
    /// Scratch: one update's cones and one cone's row spans.
    cones: Vec<ConeInput>,
    spans: Vec<RowSpans>,
    arch: pulp::Arch,
    updates: u64,
}

impl Mapper {
    /// An empty map (every cell unknown, log-odds 0) over `bounds` = `[min_x, min_y, max_x,
    /// max_y]` in metres, widened by `config.margin_m` on every side.
    ///
    /// # Errors
    /// [`MapError::Config`] for a bad field of `config`, [`MapError::Bounds`] for non-finite or
    /// reversed bounds, [`MapError::GridTooLarge`] beyond [`crate::MAX_CELLS`] cells.
    pub fn new(config: MapConfig, bounds: [f64; 4]) -> Result<Self> {
        config.validate()?;
        let grid = GridSpec::covering(bounds, config.resolution_m, config.margin_m)?;
        Ok(Self {
            log_odds: vec![0.0; grid.len() + PADDING],
            cones: Vec::new(),
            spans: Vec::new(),
            arch: pulp::Arch::new(),
            inc: Increments {
                free: config.l_free as f32,
                occ: config.l_occ as f32,
                min: config.l_min as f32,
                max: config.l_max as f32,
            },
            half_thickness: 0.5 * config.occupied_thickness_m / config.resolution_m,
            thresholds: Thresholds::new(config.occupied_thresh, config.free_thresh)?,
            grid,
            config,
            beams: Vec::new(),
            trig: Vec::new(),
            updates: 0,
        })
    }

    /// The configuration the map was built with.
    pub fn config(&self) -> &MapConfig {
        &self.config
    }

    /// Where the cells lie.
    pub fn grid(&self) -> &GridSpec {
        &self.grid
    }

    /// Every cell's log-odds, in [`GridSpec`]'s cell order, each within `[l_min, l_max]`.
    pub fn log_odds(&self) -> &[f32] {
        &self.log_odds[..self.grid.len()]
    }

    /// How many calls of [`Mapper::update`] have been applied.
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// Forgets everything: every cell back to log-odds 0.
    pub fn clear(&mut self) {
        self.log_odds.fill(0.0);
        self.updates = 0;
    }

    /// Adds one set of readings taken at `pose` = `[x_m, y_m, θ_rad]` (world frame) by
    /// `sonars` (robot frame): `readings[i]` is the distance in metres from sonar `i`'s
    /// transducer to its echo.
    ///
    /// For each sonar: a reading `r` in `[0, max_range_m)` frees the cone's cells closer than
    /// `r − t/2` (`t` = `occupied_thickness_m`) and marks occupied those between `r − t/2` and
    /// `r + t/2`; a reading at or beyond `max_range_m`, `+∞` or NaN is "no echo" and frees the
    /// cone up to `max_range_m`, marking nothing; a negative reading is ignored. Nothing beyond
    /// `r + t/2` changes. Cells off the grid are skipped.
    ///
    /// # Errors
    /// [`MapError::Input`] when `readings` and `sonars` differ in length, a beam is invalid
    /// ([`SonarBeam::validate`]) or the pose is not finite; the map is then unchanged.
    pub fn update(&mut self, pose: [f64; 3], sonars: &[SonarBeam], readings: &[f64]) -> Result<()> {
        if sonars.len() != readings.len() {
            return Err(MapError::input(
                "readings",
                format!("{} readings for {} sonars", readings.len(), sonars.len()),
            ));
        }
        if !pose.iter().all(|v| v.is_finite()) {
            return Err(MapError::input("pose", format!("{pose:?} must be finite")));
        }
        self.refresh_beams(sonars)?;
        let [x, y, theta] = pose;
        let (s, c) = theta.sin_cos();
        let cell = 1.0 / self.grid.resolution_m();
        self.cones.clear();
        for ((beam, trig), &reading) in sonars.iter().zip(&self.trig).zip(readings) {
            let Some(ranges) = self.ranges(beam, reading) else {
                continue;
            };
            let apex =
                self.grid.cell_coords(x + c * beam.x_m - s * beam.y_m, y + s * beam.x_m + c * beam.y_m);
            let ranges = Ranges { free: ranges.free * cell, outer: ranges.outer * cell };
            self.cones.push(ConeInput { trig: *trig, apex, ranges });
        }
        self.arch.dispatch(ApplyCones {
            log_odds: &mut self.log_odds,
            spans: &mut self.spans,
            cones: &self.cones,
            heading: [c, s],
            width: self.grid.width(),
            height: self.grid.height(),
            inc: self.inc,
        });
        self.updates += 1;
        Ok(())
    }

    /// The free and outer radii (metres) of a reading, `None` to skip it.
    fn ranges(&self, beam: &SonarBeam, reading: f64) -> Option<Ranges> {
        if reading.is_nan() || reading >= beam.max_range_m {
            return Some(Ranges { free: beam.max_range_m, outer: beam.max_range_m });
        }
        if reading < 0.0 {
            return None;
        }
        let half = self.half_thickness * self.grid.resolution_m();
        Some(Ranges { free: reading - half, outer: reading + half })
    }

    /// Validates and caches the beams' trigonometry when they differ from the last update's.
    fn refresh_beams(&mut self, sonars: &[SonarBeam]) -> Result<()> {
        if self.beams == sonars {
            return Ok(());
        }
        for (i, beam) in sonars.iter().enumerate() {
            beam.validate(i)?;
        }
        self.beams = sonars.to_vec();
        self.trig = sonars.iter().map(BeamTrig::new).collect();
        Ok(())
    }

    /// Every cell's occupancy probability `1 − 1/(1 + eˡ)`, in [`GridSpec`]'s cell order.
    pub fn probabilities(&self) -> Vec<f32> {
        self.log_odds().iter().map(|&l| probability(l)).collect()
    }

    /// The occupancy probability of the cell containing (`x`, `y`) in metres, if it is on the
    /// map.
    pub fn probability_at(&self, x: f64, y: f64) -> Option<f32> {
        self.grid.cell_of(x, y).map(|i| probability(self.log_odds[i]))
    }

    /// Every cell classified with the configured thresholds (`map.occupied_thresh`,
    /// `map.free_thresh`), in [`GridSpec`]'s cell order.
    pub fn trinary(&self) -> Vec<Occupancy> {
        self.classify(self.thresholds)
    }

    /// Every cell classified: occupied when its probability is at least `occupied_thresh`,
    /// free when at most `free_thresh`, unknown otherwise (ROS `map_saver`'s comparisons).
    ///
    /// # Errors
    /// [`MapError::Input`] unless `0 < free_thresh < occupied_thresh < 1`.
    pub fn to_trinary(&self, occupied_thresh: f64, free_thresh: f64) -> Result<Vec<Occupancy>> {
        Ok(self.classify(Thresholds::new(occupied_thresh, free_thresh)?))
    }

    fn classify(&self, thresholds: Thresholds) -> Vec<Occupancy> {
        self.log_odds().iter().map(|&l| thresholds.classify(l)).collect()
    }
}
