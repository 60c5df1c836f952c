//! The world: static obstacles turned into rapier2d colliders and queried through rapier's
//! query pipeline (ray casts, shape casts, AABB and point queries), with an exact f64 twin of
//! every collider for clearances and the sonar scan.
//!
//! | module | job |
//! |---|---|
//! | `spec` | [`Obstacle`], [`NamedPoint`], [`Bounds`], and the spec every importer produces |
//! | `build` | validation, size limits, colliders, exact parts, outline segments |
//! | `query` | the scene: ray casts, clearances, sonar ray sets, random free poses |
//! | `edge_grid` | the uniform grid of a large scene's edges that sonar rays walk in ray order |
//! | `grid` | [`FreeGrid`], the free-cell grid (coverage, the region reachable from the start) |
//! | `definition` | [`WorldDef`], a world by value (serde), rebuilt bit for bit |
//!
//! A world must be *closed*: the free space the robot can reach — from the start pose, or, in a
//! world without one, any free cell of the [`FreeGrid`] not connected to the outside — must not
//! reach the outside of the world's bounds, so that the robot cannot leave. This is checked on
//! the coverage grid ([`COVERAGE_CELL_M`] cells, neighbours connected when the segment between
//! their centres crosses no obstacle), when the world is built.

mod build;
mod definition;
mod edge_grid;
mod grid;
#[cfg(test)]
mod index_tests;
mod query;
mod spec;

use std::fmt;

use rand::Rng;

pub use build::{CIRCLE_OUTLINE_SEGMENTS, MAX_COORD_M, MAX_OBSTACLES, MAX_POLYGON_POINTS, MAX_SEGMENTS};
pub use definition::WorldDef;
pub(crate) use grid::grid_dims;
pub use grid::{COVERAGE_CELL_M, FreeGrid, MAX_GRID_CELLS};
pub(crate) use query::Scene;
pub use spec::{Bounds, NamedPoint, Obstacle};
pub(crate) use spec::{RayOutline, WorldSpec};

use crate::error::{Result, SimError};
use crate::movers::Mover;
use crate::narrow::MIN_CLEARANCE_M;
use crate::pose::Pose;
use crate::robot::Robot;

/// A static world: named obstacles, bounds, an optional start pose, and the rapier2d colliders
/// that sonar rays and robot motion are checked against.
///
/// # Example
/// ```
/// use sonarq_sim::{Obstacle, Pose, World};
/// let world = World::new(
///     "box room",
///     vec![Obstacle::Wall {
///         points: vec![[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0]],
///         closed: true,
///     }],
///     Some(Pose::new(2.0, 1.5, 0.0)),
/// )?;
/// // A ray from the start towards +x meets the wall at x = 4.
/// let d = world.cast_ray([2.0, 1.5], [1.0, 0.0], 10.0).expect("the wall is hit");
/// assert!((d - 2.0).abs() < 1e-5);
/// # Ok::<(), sonarq_sim::SimError>(())
/// ```
pub struct World {
    name: String,
    source: String,
    start: Option<Pose>,
    start_line: usize,
    obstacles: Vec<Obstacle>,
    points: Vec<NamedPoint>,
    /// The grid map's merged-box outlines the world was built with (for [`World::definition`]).
    outlines: Vec<RayOutline>,
    segments: Vec<[f64; 4]>,
    bounds: Bounds,
    scene: Scene,
    grid: FreeGrid,
    /// Moving obstacles (validated).
    movers: Vec<Mover>,
    /// The line each mover was read from (0 when built in memory).
    mover_lines: Vec<usize>,
}

impl fmt::Debug for World {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("World")
            .field("name", &self.name)
            .field("source", &self.source)
            .field("start", &self.start)
            .field("obstacles", &self.obstacles.len())
            .field("colliders", &self.scene.collider_count())
            .field("bounds", &self.bounds)
            .field("movers", &self.movers.len())
            .finish_non_exhaustive()
    }
}

impl World {
    /// Builds a world from obstacles in memory (source label `<memory>`), validating the
    /// geometry exactly as the file loaders do.
    pub fn new(name: impl Into<String>, obstacles: Vec<Obstacle>, start: Option<Pose>) -> Result<Self> {
        Self::from_spec(WorldSpec {
            name: name.into(),
            source: "<memory>".to_owned(),
            start: start.map(|s| (s, 0)),
            obstacles: obstacles.into_iter().map(|o| (o, 0)).collect(),
            points: Vec::new(),
            outlines: Vec::new(),
            movers: Vec::new(),
        })
    }

    /// The same world with `movers` in place of its moving obstacles, validated as a file's
    /// `[[mover]]` tables are (limits, and every path clear of the static obstacles; see
    /// [`crate::movers`]).
    pub fn with_movers(mut self, movers: Vec<Mover>) -> Result<Self> {
        let movers: Vec<(Mover, usize)> = movers.into_iter().map(|m| (m, 0)).collect();
        crate::movers::validate(&movers, &self.source, |core, r| self.scene.clearance_within(core, r, 1.0))?;
        (self.movers, self.mover_lines) = movers.into_iter().unzip();
        Ok(self)
    }

    /// Validates a spec and builds the colliders, the query structure and the free-cell grid,
    /// then checks that the world is closed around its free space (see the module docs).
    pub(crate) fn from_spec(spec: WorldSpec) -> Result<Self> {
        let WorldSpec { name, source, start, obstacles, points, outlines, movers } = spec;
        let geometry_error =
            |line: usize, message: String| SimError::Geometry { file: source.clone(), line, message };
        let built = build::build(&obstacles, &source)?;
        let ray_parts = build::ray_parts(&built, &outlines);
        let build::Built { colliders, parts, segments, bounds, .. } = built;
        for (point, line) in &points {
            let p = point.pose;
            build::check_finite(&format!("point {:?}", point.name), &[p.x, p.y, p.theta])
                .map_err(|msg| geometry_error(*line, msg))?;
        }
        let scene = Scene::new(colliders, parts, ray_parts.as_deref(), bounds);
        let start = match start {
            Some((pose, line)) => {
                build::check_finite("start pose", &[pose.x, pose.y, pose.theta])
                    .map_err(|msg| geometry_error(line, msg))?;
                if scene.point_clearance(pose.x, pose.y) <= build::MIN_SEGMENT_M {
                    return Err(geometry_error(
                        line,
                        format!("start pose (x = {}, y = {}) is inside or on an obstacle", pose.x, pose.y),
                    ));
                }
                Some((pose.wrapped(), line))
            }
            None => None,
        };
        let grid = FreeGrid::over(&scene, bounds, start.map(|(p, _)| [p.x, p.y]), COVERAGE_CELL_M);
        check_closed(&grid, start, &source)?;
        crate::movers::validate(&movers, &source, |core, r| scene.clearance_within(core, r, 1.0))?;
        Ok(Self {
            name,
            source,
            start: start.map(|(p, _)| p),
            start_line: start.map_or(0, |(_, line)| line),
            obstacles: obstacles.into_iter().map(|(o, _)| o).collect(),
            points: points.into_iter().map(|(p, _)| p).collect(),
            outlines,
            segments,
            bounds,
            scene,
            grid,
            movers: movers.iter().map(|(m, _)| m.clone()).collect(),
            mover_lines: movers.iter().map(|(_, line)| *line).collect(),
        })
    }

    /// The world's display name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The file name (or label) the world was read from.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The start pose, if the world defines one.
    pub fn start(&self) -> Option<Pose> {
        self.start
    }

    /// The obstacles, as given.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// Named points of interest (ARIA Goal cairns, TOML `[[point]]`s), in file order.
    pub fn points(&self) -> &[NamedPoint] {
        &self.points
    }

    /// The moving obstacles, in file order (see [`crate::movers`]).
    pub fn movers(&self) -> &[Mover] {
        &self.movers
    }

    /// The bounding box of all obstacles.
    pub fn bounds(&self) -> Bounds {
        self.bounds
    }

    /// The obstacles' outline as segments `[x1, y1, x2, y2]` in metres (circles drawn as
    /// [`CIRCLE_OUTLINE_SEGMENTS`]-gons), for plotting and Python.
    pub fn segments(&self) -> &[[f64; 4]] {
        &self.segments
    }

    /// The coverage grid: 0.5 m cells whose centre is outside every obstacle and reachable
    /// from the start pose (see [`FreeGrid`]).
    pub fn free_grid(&self) -> &FreeGrid {
        &self.grid
    }

    /// The number of rapier colliders the obstacles became.
    pub fn collider_count(&self) -> usize {
        self.scene.collider_count()
    }

    /// The queryable scene (colliders, exact parts, ray sets).
    pub(crate) fn scene(&self) -> &Scene {
        &self.scene
    }

    /// Distance along the ray from `origin` in direction `dir` (normalised here) to the first
    /// obstacle, or `None` when nothing is hit within `max_m` metres. A ray starting inside a
    /// solid obstacle hits at 0.
    pub fn cast_ray(&self, origin: [f64; 2], dir: [f64; 2], max_m: f64) -> Option<f64> {
        let norm = dir[0].hypot(dir[1]);
        if !(norm > 0.0 && norm.is_finite() && max_m.is_finite()) {
            return None;
        }
        self.scene.cast_unit_ray(origin, [dir[0] / norm, dir[1] / norm], max_m)
    }

    /// Distance from the point (`x`, `y`) to the nearest obstacle: 0 inside a solid obstacle
    /// or on a wall.
    pub fn point_clearance(&self, x: f64, y: f64) -> f64 {
        self.scene.point_clearance(x, y)
    }

    /// Distance (metres) between the robot's footprint at `pose` and the nearest obstacle;
    /// 0 when touching or overlapping. Exact (f64), not parry's f32 GJK.
    pub fn footprint_clearance(&self, robot: &Robot, pose: Pose) -> f64 {
        self.scene.footprint_clearance(robot, pose)
    }

    /// Checks that the world's start pose (if any) leaves `robot` clear of every obstacle.
    pub fn check_start(&self, robot: &Robot) -> Result<()> {
        let Some(start) = self.start else {
            return Ok(());
        };
        let clearance = self.footprint_clearance(robot, start);
        if clearance > MIN_CLEARANCE_M {
            Ok(())
        } else {
            Err(SimError::StartBlocked {
                file: self.source.clone(),
                line: self.start_line,
                x: start.x,
                y: start.y,
                theta_deg: start.theta.to_degrees(),
                clearance_m: clearance,
            })
        }
    }

    /// A seeded random pose inside the world's free space (the start pose's reachable region,
    /// see [`FreeGrid`]) where `robot` keeps at least `clearance_m` metres from every obstacle.
    /// Rejection sampling with a bounded number of tries.
    pub fn random_free_pose<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        robot: &Robot,
        clearance_m: f64,
    ) -> Result<Pose> {
        self.random_free_pose_where(rng, robot, clearance_m, |_| true)
    }

    /// [`Self::random_free_pose`] with an extra acceptance test on each candidate.
    pub(crate) fn random_free_pose_where<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        robot: &Robot,
        clearance_m: f64,
        accept: impl FnMut(Pose) -> bool,
    ) -> Result<Pose> {
        self.scene.random_free_pose_where(&self.grid, rng, robot, clearance_m, accept).ok_or_else(|| {
            SimError::NoFreePose { world: self.name.clone(), tries: query::FREE_POSE_TRIES, clearance_m }
        })
    }
}

impl FreeGrid {
    /// Computes the grid of `world` with square cells of `cell_m` metres (the world's own
    /// grid, [`World::free_grid`], has [`COVERAGE_CELL_M`] cells).
    pub fn compute(world: &World, cell_m: f64) -> Self {
        FreeGrid::over(&world.scene, world.bounds, world.start.map(|p| [p.x, p.y]), cell_m)
    }
}

/// Checks that the world read from `source` is closed around its free space: the region of the
/// start pose (with its line) is enclosed and not empty, or, without a start, some free space is
/// enclosed at all.
fn check_closed(grid: &FreeGrid, start: Option<(Pose, usize)>, source: &str) -> Result<()> {
    match start {
        Some((pose, line)) if grid.start_leaks() == Some(true) => {
            Err(SimError::NotClosed { file: source.to_owned(), line, start: Some((pose.x, pose.y)) })
        }
        Some((pose, line)) if grid.free_count() == 0 => {
            Err(SimError::StartOutside { file: source.to_owned(), line, x: pose.x, y: pose.y })
        }
        None if grid.free_count() == 0 => {
            Err(SimError::NotClosed { file: source.to_owned(), line: 0, start: None })
        }
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn room() -> World {
        World::new(
            "room",
            vec![
                Obstacle::Wall { points: vec![[0.0, 0.0], [6.0, 0.0], [6.0, 4.0], [0.0, 4.0]], closed: true },
                Obstacle::Circle { center: [4.0, 2.0], radius: 0.5 },
            ],
            Some(Pose::new(1.0, 2.0, 0.0)),
        )
        .expect("valid room")
    }

    #[test]
    fn rays_hit_walls_and_circles_at_exact_distances() {
        let w = room();
        let d = w.cast_ray([1.0, 2.0], [1.0, 0.0], 10.0).expect("circle hit");
        assert!((d - 2.5).abs() < 1e-5, "circle at 2.5 m, got {d}");
        let d = w.cast_ray([1.0, 2.0], [0.0, 1.0], 10.0).expect("wall hit");
        assert!((d - 2.0).abs() < 1e-5, "top wall at 2 m, got {d}");
        assert!(w.cast_ray([1.0, 2.0], [0.0, 1.0], 1.5).is_none(), "beyond max range");
    }

    #[test]
    fn bounds_and_outline_cover_every_obstacle() {
        let w = room();
        let b = w.bounds();
        assert_eq!((b.min_x, b.min_y, b.max_x, b.max_y), (0.0, 0.0, 6.0, 4.0));
        assert_eq!(w.segments().len(), 4 + CIRCLE_OUTLINE_SEGMENTS);
    }

    #[test]
    fn point_clearance_is_zero_inside_solids_and_euclidean_outside() {
        let w = room();
        assert!(w.point_clearance(4.0, 2.0).abs() < 1e-9, "centre of the circle");
        let c = w.point_clearance(1.0, 2.0);
        assert!((c - 1.0).abs() < 1e-5, "1 m from the left wall, got {c}");
    }

    #[test]
    fn concave_polygons_are_solid_everywhere_inside() {
        let l = vec![[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]];
        let frame =
            Obstacle::Wall { points: vec![[-1.0, -1.0], [3.0, -1.0], [3.0, 3.0], [-1.0, 3.0]], closed: true };
        let w = World::new("l", vec![frame, Obstacle::Polygon { points: l }], None).expect("valid");
        assert_eq!(w.point_clearance(0.5, 1.5), 0.0);
        assert_eq!(w.point_clearance(1.5, 0.5), 0.0);
        let c = w.point_clearance(1.5, 1.5);
        assert!((c - 0.5).abs() < 1e-5, "0.5 m from the inner corner's edges, got {c}");
    }
}
