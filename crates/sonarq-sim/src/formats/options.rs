//! The options the importers of other tools' formats take.

/// Options for the importers of other tools' formats.
///
/// # Example
/// ```no_run
/// use sonarq_sim::{ImportOptions, World};
/// let opts = ImportOptions { unknown_is_obstacle: false };
/// let world = World::load_with("maps/floor.yaml", opts)?;
/// # Ok::<(), sonarq_sim::SimError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ImportOptions {
    /// Occupancy grids (ROS `map_server`): whether unknown cells, and the unknown space beyond the
    /// image, are obstacles (default `true`: the robot stays where the map is known). With
    /// `false`, a map whose free cells reach the image border is open and fails to load (see
    /// `formats::ros`).
    pub unknown_is_obstacle: bool,
}

impl Default for ImportOptions {
    fn default() -> Self {
        Self { unknown_is_obstacle: true }
    }
}
