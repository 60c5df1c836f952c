//! The world: static obstacles turned into rapier2d colliders and queried through rapier's
//! query pipeline (ray casts, shape casts, AABB and point queries). Rapier's physics step is
//! never run: the broad-phase BVH is filled once, directly, with the colliders' AABBs. Each
//! collider has an exact f64 twin (`narrow::Part`) for clearances and the sonar scan.

use std::fmt;
use std::path::Path;

use parry2d::bounding_volume::Aabb;
use parry2d::query::{DefaultQueryDispatcher, Ray};
use rand::{Rng, RngExt};
use rapier2d::dynamics::{IntegrationParameters, RigidBodySet};
use rapier2d::geometry::{BroadPhaseBvh, ColliderBuilder, ColliderSet};
use rapier2d::math::{Pose as Iso, Vector};
use rapier2d::pipeline::{QueryFilter, QueryPipeline};

use crate::error::{Result, SimError};
use crate::geom::{self, P2};
use crate::grid::FreeGrid;
use crate::narrow::{self, Part, RaySet};
use crate::pose::Pose;
use crate::robot::Robot;

/// Side of the coverage grid cells, in metres (DESIGN.md "Training runs").
pub const COVERAGE_CELL_M: f64 = 0.5;

/// Segments a circle's outline is drawn with in [`World::segments`].
const CIRCLE_OUTLINE_SEGMENTS: usize = 32;

/// Shortest accepted wall segment, in metres.
const MIN_SEGMENT_M: f64 = 1e-6;

/// Extra reach (metres) a gathered sonar ray set covers, so it serves several steps.
const RAY_SET_SLACK_M: f64 = 1.0;

/// Source of unique world ids (keys of cached ray sets).
static NEXT_WORLD_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

/// Rejection-sampling budget of [`World::random_free_pose`].
const FREE_POSE_TRIES: usize = 20_000;

/// One static obstacle, in metres and degrees (the native world format's vocabulary).
#[derive(Debug, Clone, PartialEq)]
pub enum Obstacle {
    /// A polyline of wall segments (infinitely thin); `closed` joins the last point to the first.
    Wall {
        /// The polyline's points `[x, y]`.
        points: Vec<[f64; 2]>,
        /// Whether the last point connects back to the first.
        closed: bool,
    },
    /// A solid rectangle.
    Box {
        /// Centre `[x, y]`.
        center: [f64; 2],
        /// Full size `[width, height]` before rotation.
        size: [f64; 2],
        /// Rotation counter-clockwise, in degrees.
        angle_deg: f64,
    },
    /// A solid disc.
    Circle {
        /// Centre `[x, y]`.
        center: [f64; 2],
        /// Radius.
        radius: f64,
    },
    /// A solid simple polygon (convex or not; either orientation).
    Polygon {
        /// The polygon's vertices `[x, y]`, not repeated at the end.
        points: Vec<[f64; 2]>,
    },
}

/// An axis-aligned bounding box in metres.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Bounds {
    /// Smallest x.
    pub min_x: f64,
    /// Smallest y.
    pub min_y: f64,
    /// Largest x.
    pub max_x: f64,
    /// Largest y.
    pub max_y: f64,
}

impl Bounds {
    /// Width (x extent) in metres.
    pub fn width(&self) -> f64 {
        self.max_x - self.min_x
    }

    /// Height (y extent) in metres.
    pub fn height(&self) -> f64 {
        self.max_y - self.min_y
    }

    fn empty() -> Self {
        Self {
            min_x: f64::INFINITY,
            min_y: f64::INFINITY,
            max_x: f64::NEG_INFINITY,
            max_y: f64::NEG_INFINITY,
        }
    }

    fn add(&mut self, x: f64, y: f64) {
        self.min_x = self.min_x.min(x);
        self.min_y = self.min_y.min(y);
        self.max_x = self.max_x.max(x);
        self.max_y = self.max_y.max(y);
    }
}

/// A world description before validation: what every importer produces.
#[derive(Debug, Clone)]
pub(crate) struct WorldSpec {
    /// Display name.
    pub name: String,
    /// File name or label, for error messages.
    pub source: String,
    /// Start pose and the 1-based line it was read from (0 if none).
    pub start: Option<(Pose, usize)>,
    /// Obstacles with the 1-based line each was read from (0 if none).
    pub obstacles: Vec<(Obstacle, usize)>,
    /// Named points (e.g. ARIA Goal cairns) with the line each was read from.
    pub points: Vec<(NamedPoint, usize)>,
}

/// A named point of interest kept from a world file (an ARIA `Goal` cairn, a TOML `[[point]]`):
/// not an obstacle, just a labelled pose.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedPoint {
    /// The point's label (may be empty).
    pub name: String,
    /// Where it is, in metres and radians.
    pub pose: Pose,
}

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
    /// image, are obstacles (default `true`: the robot stays where the map is known).
    pub unknown_is_obstacle: bool,
}

impl Default for ImportOptions {
    fn default() -> Self {
        Self { unknown_is_obstacle: true }
    }
}

/// A world importer: reads the file at the path into a [`WorldSpec`].
type Importer = fn(&Path, &str, ImportOptions) -> Result<WorldSpec>;

/// Supported world formats, by lower-case file extension.
const FORMATS: &[(&str, Importer)] = &[
    ("toml", crate::toml_format::import),
    ("wld", crate::wld_format::import),
    ("map", crate::aria_map::import),
    ("yaml", crate::ros_map::import),
    ("yml", crate::ros_map::import),
];

/// The file extensions [`World::load`] reads, lower-case, without the dot.
pub fn supported_extensions() -> Vec<&'static str> {
    FORMATS.iter().map(|(e, _)| *e).collect()
}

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
    id: u64,
    name: String,
    source: String,
    start: Option<Pose>,
    start_line: usize,
    obstacles: Vec<Obstacle>,
    points: Vec<NamedPoint>,
    segments: Vec<[f64; 4]>,
    bounds: Bounds,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    broad_phase: BroadPhaseBvh,
    /// The exact f64 twin of collider `i` is `parts[colliders[i].user_data]`.
    parts: Vec<Part>,
    /// Every part's bounding box `[min_x, min_y, max_x, max_y]`.
    part_boxes: Vec<[f64; 4]>,
    /// Every part's boundary, ready for the beam-parallel sonar scan.
    rays: RaySet,
    grid: FreeGrid,
}

impl fmt::Debug for World {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("World")
            .field("name", &self.name)
            .field("source", &self.source)
            .field("start", &self.start)
            .field("obstacles", &self.obstacles.len())
            .field("colliders", &self.colliders.len())
            .field("bounds", &self.bounds)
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
        })
    }

    /// Loads a world file, choosing the format by its extension: `.toml` (native), `.wld`
    /// (Saphira), `.map` (ARIA / `MobileSim`), `.yaml` / `.yml` (ROS `map_server`), with default
    /// [`ImportOptions`].
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        Self::load_with(path, ImportOptions::default())
    }

    /// [`Self::load`] with explicit import options.
    pub fn load_with(path: impl AsRef<Path>, options: ImportOptions) -> Result<Self> {
        let path = path.as_ref();
        let extension = path.extension().map(|e| e.to_string_lossy().to_lowercase()).unwrap_or_default();
        let Some((_, import)) = FORMATS.iter().find(|(ext, _)| *ext == extension) else {
            return Err(SimError::UnsupportedFormat {
                path: path.to_path_buf(),
                extension,
                supported: FORMATS.iter().map(|(e, _)| format!(".{e}")).collect::<Vec<_>>().join(", "),
            });
        };
        let label = path.display().to_string();
        Self::from_spec(import(path, &label, options)?)
    }

    /// Parses a world in the native TOML format; `source_label` names it in error messages.
    pub fn from_toml_str(text: &str, source_label: &str) -> Result<Self> {
        Self::from_spec(crate::toml_format::parse(text, source_label)?)
    }

    /// Validates a spec and builds the colliders, the query structure and the free-cell grid.
    pub(crate) fn from_spec(spec: WorldSpec) -> Result<Self> {
        let WorldSpec { name, source, start, obstacles, points } = spec;
        let label = source.clone();
        let geometry_error =
            move |line: usize, message: String| SimError::Geometry { file: label.clone(), line, message };
        if obstacles.is_empty() {
            return Err(geometry_error(
                0,
                "the world has no obstacles (it must be closed so the robot cannot leave)".into(),
            ));
        }
        for (point, line) in &points {
            let p = point.pose;
            check_finite(&format!("point {:?}", point.name), &[p.x, p.y, p.theta])
                .map_err(|msg| geometry_error(*line, msg))?;
        }
        let mut colliders = ColliderSet::new();
        let mut exact: Vec<Part> = Vec::new();
        let mut segments = Vec::new();
        let mut bounds = Bounds::empty();
        for (index, (obstacle, line)) in obstacles.iter().enumerate() {
            let parts = build_obstacle(obstacle).map_err(|msg| {
                let what = if *line == 0 {
                    format!("obstacle {} ({})", index + 1, kind(obstacle))
                } else {
                    kind(obstacle).to_owned()
                };
                geometry_error(*line, format!("{what}: {msg}"))
            })?;
            for (builder, part) in parts {
                colliders.insert(builder.user_data(exact.len() as u128).build());
                exact.push(part);
            }
            outline(obstacle, &mut segments);
        }
        for s in &segments {
            bounds.add(s[0], s[1]);
            bounds.add(s[2], s[3]);
        }
        for (obstacle, _) in &obstacles {
            if let Obstacle::Circle { center, radius } = obstacle {
                bounds.add(center[0] - radius, center[1] - radius);
                bounds.add(center[0] + radius, center[1] + radius);
            }
        }
        let params = IntegrationParameters::default();
        let mut broad_phase = BroadPhaseBvh::new();
        for (handle, collider) in colliders.iter() {
            broad_phase.set_aabb(&params, handle, collider.compute_aabb());
        }
        let mut world = Self {
            id: NEXT_WORLD_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            name,
            source,
            start: None,
            start_line: 0,
            obstacles: obstacles.into_iter().map(|(o, _)| o).collect(),
            points: points.into_iter().map(|(p, _)| p).collect(),
            segments,
            bounds,
            bodies: RigidBodySet::new(),
            colliders,
            broad_phase,
            rays: {
                let mut rays = RaySet::default();
                rays.rebuild(
                    [bounds.min_x + bounds.width() / 2.0, bounds.min_y + bounds.height() / 2.0],
                    &exact,
                );
                rays
            },
            part_boxes: exact.iter().map(narrow::Part::bounding_box).collect(),
            parts: exact,
            grid: FreeGrid::default(),
        };
        if let Some((pose, line)) = start {
            if let Err(msg) = check_finite("start pose", &[pose.x, pose.y, pose.theta]) {
                return Err(geometry_error(line, msg));
            }
            let clearance = world.point_clearance(pose.x, pose.y);
            if clearance <= MIN_SEGMENT_M {
                return Err(geometry_error(
                    line,
                    format!("start pose (x = {}, y = {}) is inside or on an obstacle", pose.x, pose.y),
                ));
            }
            world.start = Some(pose.wrapped());
            world.start_line = line;
        }
        world.grid = FreeGrid::compute(&world, COVERAGE_CELL_M);
        Ok(world)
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

    /// The bounding box of all obstacles.
    pub fn bounds(&self) -> Bounds {
        self.bounds
    }

    /// The obstacles' outline as segments `[x1, y1, x2, y2]` in metres (circles drawn as
    /// 32-gons), for plotting and Python.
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
        self.colliders.len()
    }

    /// The rapier query pipeline over the world's colliders.
    pub(crate) fn query_pipeline(&self) -> QueryPipeline<'_> {
        self.broad_phase.as_query_pipeline(
            &DefaultQueryDispatcher,
            &self.bodies,
            &self.colliders,
            QueryFilter::default(),
        )
    }

    /// Distance along the ray from `origin` in direction `dir` (normalised here) to the first
    /// obstacle, or `None` when nothing is hit within `max_m` metres. A ray starting inside a
    /// solid obstacle hits at 0.
    pub fn cast_ray(&self, origin: [f64; 2], dir: [f64; 2], max_m: f64) -> Option<f64> {
        let norm = dir[0].hypot(dir[1]);
        if !(norm > 0.0 && norm.is_finite() && max_m.is_finite()) {
            return None;
        }
        self.cast_unit_ray(origin, [dir[0] / norm, dir[1] / norm], max_m)
    }

    /// [`Self::cast_ray`] for a direction already of unit length.
    #[inline]
    pub(crate) fn cast_unit_ray(&self, origin: [f64; 2], dir: [f64; 2], max_m: f64) -> Option<f64> {
        let ray = Ray::new(
            Vector::new(origin[0] as f32, origin[1] as f32),
            Vector::new(dir[0] as f32, dir[1] as f32),
        );
        self.query_pipeline().cast_ray(&ray, max_m as f32, true).map(|(_, toi)| f64::from(toi))
    }

    /// Distance from the point (`x`, `y`) to the nearest obstacle: 0 inside a solid obstacle
    /// or on a wall, `f64::INFINITY` when the world is empty.
    pub fn point_clearance(&self, x: f64, y: f64) -> f64 {
        let p = Vector::new(x as f32, y as f32);
        match self.query_pipeline().project_point(p, f32::MAX, true) {
            Some((_, proj)) if proj.is_inside => 0.0,
            Some((_, proj)) => f64::from((proj.point - p).length()),
            None => f64::INFINITY,
        }
    }

    /// Distance between the rounded convex core `(core, radius)` (world coordinates) and the
    /// nearest obstacle, capped at `max_m`: exact below the cap (0 when touching or
    /// overlapping), `max_m` when nothing is that close. Candidates come from rapier's BVH.
    pub(crate) fn clearance_within(&self, core: &[P2], radius: f64, max_m: f64) -> f64 {
        let core_box = points_box(core);
        let mut best = max_m;
        self.visit_parts_near(core_box, radius, max_m, |part, part_box| {
            if cannot_be_nearer(part_box, core_box, radius, best) {
                return true;
            }
            best = best.min(narrow::distance_to_part(core, radius, part));
            best != 0.0
        });
        best
    }

    /// Whether [`Self::clearance_within`] could find anything under `max_m` for a core of
    /// `radius` whose points lie in `core_box`: when not, it returns `max_m` for every such
    /// core, since its query box lies inside this one's and every gap is at least as large.
    pub(crate) fn anything_within(&self, core_box: [P2; 2], radius: f64, max_m: f64) -> bool {
        let mut found = false;
        self.visit_parts_near(core_box, radius, max_m, |_, part_box| {
            found = !cannot_be_nearer(part_box, core_box, radius, max_m);
            !found
        });
        found
    }

    /// Passes each part rapier's BVH finds near `core_box` grown by `radius` and `max_m`, with
    /// its bounding box, to `visit`, until `visit` returns false.
    fn visit_parts_near(
        &self,
        core_box: [P2; 2],
        radius: f64,
        max_m: f64,
        mut visit: impl FnMut(&Part, &[f64; 4]) -> bool,
    ) {
        let [lo, hi] = core_box;
        // Grow by the radius and the cap (plus f32 rounding slack) for a conservative query.
        let grow = radius + max_m.min(1.0e6) + 1e-3;
        let aabb = Aabb::new(
            Vector::new((lo[0] - grow) as f32, (lo[1] - grow) as f32),
            Vector::new((hi[0] + grow) as f32, (hi[1] + grow) as f32),
        );
        for (_, collider) in self.query_pipeline().intersect_aabb_conservative(aabb) {
            let Some(index) = usize::try_from(collider.user_data).ok() else {
                continue;
            };
            let (Some(part), Some(part_box)) = (self.parts.get(index), self.part_boxes.get(index)) else {
                continue;
            };
            if !visit(part, part_box) {
                break;
            }
        }
    }

    /// The boundaries a sonar scan from within `reach` metres of `center` can meet: the whole
    /// world's set when the reach covers the bounds, else `scratch` — reused when it was
    /// gathered for this world and already covers the reach, otherwise refilled with the parts
    /// rapier's BVH finds in the (slightly enlarged) reach's bounding box.
    pub(crate) fn ray_set<'a>(&'a self, center: P2, reach: f64, scratch: &'a mut RaySet) -> &'a RaySet {
        let b = self.bounds;
        let covers = center[0] - reach <= b.min_x
            && center[1] - reach <= b.min_y
            && center[0] + reach >= b.max_x
            && center[1] + reach >= b.max_y;
        if covers || !reach.is_finite() {
            return &self.rays;
        }
        if scratch.covers(self.id, center, reach) {
            return scratch;
        }
        // Gather with some slack so the next readings, taken a few steps away, reuse the set.
        let reach = reach + RAY_SET_SLACK_M;
        let grow = reach + 1e-3;
        let aabb = Aabb::new(
            Vector::new((center[0] - grow) as f32, (center[1] - grow) as f32),
            Vector::new((center[0] + grow) as f32, (center[1] + grow) as f32),
        );
        let pipeline = self.query_pipeline();
        let parts = pipeline.intersect_aabb_conservative(aabb).filter_map(|(_, collider)| {
            usize::try_from(collider.user_data).ok().and_then(|i| self.parts.get(i))
        });
        scratch.rebuild(center, parts);
        scratch.set_key(self.id, center, reach);
        scratch
    }

    /// Whether the point lies inside (or on) a solid obstacle (walls are not solid).
    pub(crate) fn point_in_solid(&self, p: P2) -> bool {
        let v = Vector::new(p[0] as f32, p[1] as f32);
        let aabb = Aabb::new(v - Vector::splat(1e-3), v + Vector::splat(1e-3));
        self.query_pipeline().intersect_aabb_conservative(aabb).any(|(_, collider)| {
            usize::try_from(collider.user_data)
                .ok()
                .and_then(|i| self.parts.get(i))
                .is_some_and(|part| narrow::inside_part(p, part))
        })
    }

    /// Distance between `robot`'s footprint at `pose` and the nearest obstacle, capped at
    /// `max_m`.
    pub(crate) fn footprint_clearance_within(&self, robot: &Robot, pose: Pose, max_m: f64) -> f64 {
        let mut core = [[0.0; 2]; crate::robot::MAX_FOOTPRINT_POINTS];
        let (n, radius) = robot.core_at(pose, &mut core);
        self.clearance_within(&core[..n], radius, max_m)
    }

    /// Distance (metres) between the robot's footprint at `pose` and the nearest obstacle;
    /// 0 when touching or overlapping. Exact (f64), not parry's f32 GJK.
    pub fn footprint_clearance(&self, robot: &Robot, pose: Pose) -> f64 {
        let b = self.bounds;
        let span = (b.width() + b.height()).max(1.0) * 4.0;
        self.footprint_clearance_within(robot, pose, span)
    }

    /// Checks that the world's start pose (if any) leaves `robot` clear of every obstacle.
    pub fn check_start(&self, robot: &Robot) -> Result<()> {
        let Some(start) = self.start else {
            return Ok(());
        };
        let clearance = self.footprint_clearance(robot, start);
        if clearance > crate::motion::MIN_CLEARANCE_M {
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
        mut accept: impl FnMut(Pose) -> bool,
    ) -> Result<Pose> {
        let clearance_m = clearance_m.max(crate::motion::MIN_CLEARANCE_M);
        let cells = self.grid.region_cells();
        if !cells.is_empty() {
            let half = self.grid.cell_m() / 2.0;
            for _ in 0..FREE_POSE_TRIES {
                let cell = cells[rng.random_range(0..cells.len())];
                let (cx, cy) = self.grid.cell_center(cell);
                let x = cx + rng.random_range(-half..half);
                let y = cy + rng.random_range(-half..half);
                let theta = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
                let pose = Pose::new(x, y, theta);
                let (dx, dy) = (x - cx, y - cy);
                let dist = dx.hypot(dy);
                // The candidate must be visible from its cell's (reachable) centre.
                if dist > 0.0 && self.cast_unit_ray([cx, cy], [dx / dist, dy / dist], dist).is_some() {
                    continue;
                }
                if self.footprint_clearance_within(robot, pose, clearance_m) >= clearance_m && accept(pose) {
                    return Ok(pose);
                }
            }
        }
        Err(SimError::NoFreePose { world: self.name.clone(), tries: FREE_POSE_TRIES, clearance_m })
    }
}

/// The bounding box `[lo, hi]` of `points` (empty: `lo` +∞, `hi` −∞).
pub(crate) fn points_box<'a>(points: impl IntoIterator<Item = &'a P2>) -> [P2; 2] {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in points {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    [lo, hi]
}

/// Whether a part with bounding box `[min_x, min_y, max_x, max_y]` is surely no nearer than
/// `best` to a core of `radius` whose points lie in `core_box`: the gap between the boxes
/// bounds their distance from below.
fn cannot_be_nearer(part_box: &[f64; 4], core_box: [P2; 2], radius: f64, best: f64) -> bool {
    let [lo, hi] = core_box;
    let gx = (part_box[0] - hi[0]).max(lo[0] - part_box[2]).max(0.0);
    let gy = (part_box[1] - hi[1]).max(lo[1] - part_box[3]).max(0.0);
    // (A plain square root: coordinates are bounded, and libm's `hypot` is slow here.)
    (gx * gx + gy * gy).sqrt() - radius >= best
}

/// The name of an obstacle's kind, as in the TOML format.
fn kind(obstacle: &Obstacle) -> &'static str {
    match obstacle {
        Obstacle::Wall { .. } => "wall",
        Obstacle::Box { .. } => "box",
        Obstacle::Circle { .. } => "circle",
        Obstacle::Polygon { .. } => "polygon",
    }
}

/// Largest accepted coordinate or size magnitude, metres (rapier works in f32: beyond this its
/// resolution would be coarser than a millimetre).
const MAX_COORD_M: f64 = 1.0e5;

fn check_finite(what: &str, values: &[f64]) -> std::result::Result<(), String> {
    match values.iter().find(|v| !v.is_finite() || v.abs() > MAX_COORD_M) {
        Some(v) if v.is_finite() => Err(format!("{what} is beyond ±{MAX_COORD_M} m ({v})")),
        Some(v) => Err(format!("{what} has a non-finite value ({v})")),
        None => Ok(()),
    }
}

fn check_points(points: &[[f64; 2]]) -> std::result::Result<(), String> {
    for (i, p) in points.iter().enumerate() {
        check_finite(&format!("point {}", i + 1), p)?;
    }
    Ok(())
}

fn v(p: P2) -> Vector {
    Vector::new(p[0] as f32, p[1] as f32)
}

/// A collider to insert and its exact f64 twin.
type Built = Vec<(ColliderBuilder, Part)>;

/// Validates one obstacle and turns it into collider builders and exact parts.
fn build_obstacle(obstacle: &Obstacle) -> std::result::Result<Built, String> {
    match obstacle {
        Obstacle::Wall { points, closed } => {
            check_points(points)?;
            let min = if *closed { 3 } else { 2 };
            if points.len() < min {
                return Err(format!(
                    "a {} wall needs at least {min} points, got {}",
                    if *closed { "closed" } else { "open" },
                    points.len()
                ));
            }
            let n = points.len();
            let count = if *closed { n } else { n - 1 };
            (0..count)
                .map(|i| {
                    let (a, b) = (points[i], points[(i + 1) % n]);
                    if (b[0] - a[0]).hypot(b[1] - a[1]) < MIN_SEGMENT_M {
                        Err(format!(
                            "segment {} from point {} to point {} has zero length",
                            i + 1,
                            i + 1,
                            (i + 1) % n + 1
                        ))
                    } else {
                        Ok((ColliderBuilder::segment(v(a), v(b)), Part::Segment(a, b)))
                    }
                })
                .collect()
        }
        Obstacle::Box { center, size, angle_deg } => {
            check_finite("center", center)?;
            check_finite("size", size)?;
            if !angle_deg.is_finite() {
                return Err(format!("angle_deg has a non-finite value ({angle_deg})"));
            }
            if !(size[0] > 0.0 && size[1] > 0.0) {
                return Err(format!("size must be positive, got [{}, {}]", size[0], size[1]));
            }
            let (s, c) = angle_deg.to_radians().sin_cos();
            let (hx, hy) = (size[0] / 2.0, size[1] / 2.0);
            let corners = [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
                .iter()
                .map(|&(x, y)| [center[0] + c * x - s * y, center[1] + s * x + c * y])
                .collect();
            Ok(vec![(
                ColliderBuilder::cuboid(hx as f32, hy as f32)
                    .position(Iso::new(v(*center), angle_deg.to_radians() as f32)),
                Part::Convex(corners),
            )])
        }
        Obstacle::Circle { center, radius } => {
            check_finite("center", center)?;
            check_finite("radius", &[*radius])?;
            if *radius <= 0.0 {
                return Err(format!("radius must be positive, got {radius}"));
            }
            Ok(vec![(
                ColliderBuilder::ball(*radius as f32).position(Iso::new(v(*center), 0.0)),
                Part::Disc(*center, *radius),
            )])
        }
        Obstacle::Polygon { points } => build_polygon(points),
    }
}

/// Validates a polygon and turns it into one convex collider or a fan of triangles.
fn build_polygon(points: &[[f64; 2]]) -> std::result::Result<Built, String> {
    check_points(points)?;
    if points.len() < 3 {
        return Err(format!("a polygon needs at least 3 points, got {}", points.len()));
    }
    let mut pts = points.to_vec();
    let n = pts.len();
    for i in 0..n {
        let (a, b) = (pts[i], pts[(i + 1) % n]);
        if (b[0] - a[0]).hypot(b[1] - a[1]) < MIN_SEGMENT_M {
            return Err(format!("points {} and {} coincide (zero-length edge)", i + 1, (i + 1) % n + 1));
        }
    }
    if !geom::is_simple(&pts) {
        return Err("the polygon's edges cross or touch each other (it must be simple)".into());
    }
    let area2 = geom::signed_area2(&pts);
    if area2.abs() < 1e-12 {
        return Err("the polygon has zero area (its points are collinear)".into());
    }
    if area2 < 0.0 {
        pts.reverse();
    }
    if geom::is_convex_ccw(&pts) {
        let shape = ColliderBuilder::convex_polyline(pts.iter().map(|p| v(*p)).collect())
            .ok_or_else(|| "the polygon is degenerate".to_owned())?;
        return Ok(vec![(shape, Part::Convex(pts))]);
    }
    let tris = geom::triangulate(&pts).ok_or_else(|| "the polygon could not be triangulated".to_owned())?;
    Ok(tris
        .iter()
        .map(|t| {
            let (a, b, c) = (pts[t[0]], pts[t[1]], pts[t[2]]);
            (ColliderBuilder::triangle(v(a), v(b), v(c)), Part::Convex(vec![a, b, c]))
        })
        .collect())
}

/// Appends an obstacle's outline segments.
fn outline(obstacle: &Obstacle, out: &mut Vec<[f64; 4]>) {
    let mut ring = |pts: &[P2], closed: bool| {
        let n = pts.len();
        let count = if closed { n } else { n.saturating_sub(1) };
        for i in 0..count {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            out.push([a[0], a[1], b[0], b[1]]);
        }
    };
    match obstacle {
        Obstacle::Wall { points, closed } => ring(points, *closed),
        Obstacle::Polygon { points } => ring(points, true),
        Obstacle::Box { center, size, angle_deg } => {
            let (s, c) = angle_deg.to_radians().sin_cos();
            let (hx, hy) = (size[0] / 2.0, size[1] / 2.0);
            let corners: Vec<P2> = [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
                .iter()
                .map(|&(x, y)| [center[0] + c * x - s * y, center[1] + s * x + c * y])
                .collect();
            ring(&corners, true);
        }
        Obstacle::Circle { center, radius } => {
            let corners: Vec<P2> = (0..CIRCLE_OUTLINE_SEGMENTS)
                .map(|i| {
                    let a = std::f64::consts::TAU * i as f64 / CIRCLE_OUTLINE_SEGMENTS as f64;
                    [center[0] + radius * a.cos(), center[1] + radius * a.sin()]
                })
                .collect();
            ring(&corners, true);
        }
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
        let w = World::new("l", vec![Obstacle::Polygon { points: l }], None).expect("valid");
        assert_eq!(w.point_clearance(0.5, 1.5), 0.0);
        assert_eq!(w.point_clearance(1.5, 0.5), 0.0);
        let c = w.point_clearance(1.5, 1.5);
        assert!((c - 0.5).abs() < 1e-5, "0.5 m from the inner corner's edges, got {c}");
    }

    #[test]
    fn unknown_extension_is_a_clear_error() {
        let err = World::load("maps/foo.xyz").expect_err("unsupported");
        let msg = err.to_string();
        assert!(msg.contains(".xyz") || msg.contains("\"xyz\""), "{msg}");
        assert!(msg.contains(".toml"), "{msg}");
    }
}
