//! The queryable scene of a world: its colliders in rapier's query pipeline (ray casts, shape
//! casts, AABB and point queries) and their exact f64 twins, with the clearances, sonar ray
//! sets and random free poses built on them. Rapier's physics step is never run: the
//! broad-phase BVH is filled once, directly, with the colliders' AABBs.

use parry2d::bounding_volume::Aabb;
use parry2d::query::{DefaultQueryDispatcher, Ray};
use rand::{Rng, RngExt};
use rapier2d::dynamics::{IntegrationParameters, RigidBodySet};
use rapier2d::geometry::{BroadPhaseBvh, ColliderSet};
use rapier2d::math::Vector;
use rapier2d::pipeline::{QueryFilter, QueryPipeline};

use super::edge_grid::{EdgeGrid, GRID_MIN_EDGES};
use super::grid::{FreeGrid, FreeSpace};
use super::spec::Bounds;
use crate::geom::{P2, points_box};
use crate::narrow::{self, MIN_CLEARANCE_M, Part, RaySet, cannot_be_nearer};
use crate::pose::Pose;
use crate::robot::{MAX_FOOTPRINT_POINTS, Robot};

/// Extra reach (metres) a gathered sonar ray set covers, so it serves several steps.
const RAY_SET_SLACK_M: f64 = 1.0;

/// Source of unique scene ids (keys of cached ray sets).
static NEXT_SCENE_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

/// Rejection-sampling budget of [`Scene::random_free_pose_where`].
pub(crate) const FREE_POSE_TRIES: usize = 20_000;

/// A world's colliders, ready for queries.
pub(crate) struct Scene {
    id: u64,
    bounds: Bounds,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    broad_phase: BroadPhaseBvh,
    /// The exact f64 twin of collider `i` is `parts[colliders[i].user_data]`.
    parts: Vec<Part>,
    /// Every part's bounding box `[min_x, min_y, max_x, max_y]`.
    part_boxes: Vec<[f64; 4]>,
    /// Every part's boundary, ready for the beam-parallel sonar scan (empty when `index` is
    /// used instead).
    rays: RaySet,
    /// For a scene of more than [`GRID_MIN_EDGES`] edges: the grid its sonar rays walk.
    index: Option<EdgeGrid>,
}

/// Where a sonar reading's rays are cast: a gathered set of boundaries (the beam-parallel
/// scan), or the scene's edge grid.
#[derive(Clone, Copy)]
pub(crate) enum Rays<'a> {
    /// The boundaries within the reading's reach, scanned nearest first.
    Scan(&'a RaySet),
    /// The whole scene's edge grid, walked along each ray.
    Grid(&'a EdgeGrid),
}

impl Rays<'_> {
    /// Casts the unit rays `o + t dirs[i]` and writes into `out[i]` the distance to the first
    /// boundary each meets, or `max` when none is closer (see `RaySet::cast_fan`). (Inlined,
    /// so that the scan inlines into the sonar's loop as it did before the grid existed.)
    #[inline]
    pub(crate) fn cast_fan(&self, o: P2, dirs: &[P2], max: f64, out: &mut [f64]) {
        match self {
            Rays::Scan(set) => set.cast_fan(o, dirs, max, out),
            Rays::Grid(grid) => grid.cast_fan(o, dirs, max, out),
        }
    }
}

impl Scene {
    /// The scene of `colliders` (collider `i`'s `user_data` the index of its exact twin in
    /// `parts`) within `bounds`: the BVH over the colliders, and the ray set (or edge grid) of
    /// `ray_parts` — the boundaries sonar rays are cast against, `parts` themselves when `None`.
    pub(crate) fn new(
        colliders: ColliderSet,
        parts: Vec<Part>,
        ray_parts: Option<&[Part]>,
        bounds: Bounds,
    ) -> Self {
        let params = IntegrationParameters::default();
        let mut broad_phase = BroadPhaseBvh::new();
        for (handle, collider) in colliders.iter() {
            broad_phase.set_aabb(&params, handle, collider.compute_aabb());
        }
        let ray_parts = ray_parts.unwrap_or(&parts);
        let mut edges = 0_usize;
        for part in ray_parts {
            part.for_each_edge(|_, _| edges += 1);
        }
        let mut rays = RaySet::default();
        let index = if edges > GRID_MIN_EDGES {
            Some(EdgeGrid::new(ray_parts, [bounds.min_x, bounds.min_y], [bounds.max_x, bounds.max_y]))
        } else {
            let center = [bounds.min_x + bounds.width() / 2.0, bounds.min_y + bounds.height() / 2.0];
            rays.rebuild(center, ray_parts);
            None
        };
        Self {
            id: NEXT_SCENE_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            bounds,
            bodies: RigidBodySet::new(),
            colliders,
            broad_phase,
            part_boxes: parts.iter().map(narrow::Part::bounding_box).collect(),
            parts,
            rays,
            index,
        }
    }

    /// The number of rapier colliders.
    pub(crate) fn collider_count(&self) -> usize {
        self.colliders.len()
    }

    /// The rapier query pipeline over the colliders.
    pub(crate) fn query_pipeline(&self) -> QueryPipeline<'_> {
        self.broad_phase.as_query_pipeline(
            &DefaultQueryDispatcher,
            &self.bodies,
            &self.colliders,
            QueryFilter::default(),
        )
    }

    /// Distance along the unit ray from `origin` in direction `dir` to the first obstacle, or
    /// `None` when nothing is hit within `max_m` metres. A ray starting inside a solid
    /// obstacle hits at 0.
    #[inline]
    pub(crate) fn cast_unit_ray(&self, origin: P2, dir: P2, max_m: f64) -> Option<f64> {
        let ray = Ray::new(
            Vector::new(origin[0] as f32, origin[1] as f32),
            Vector::new(dir[0] as f32, dir[1] as f32),
        );
        self.query_pipeline().cast_ray(&ray, max_m as f32, true).map(|(_, toi)| f64::from(toi))
    }

    /// Distance from the point (`x`, `y`) to the nearest obstacle: 0 inside a solid obstacle
    /// or on a wall, `f64::INFINITY` when there is none.
    pub(crate) fn point_clearance(&self, x: f64, y: f64) -> f64 {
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

    /// Where a sonar reading from within `reach` metres of `center` casts its rays: the scene's
    /// edge grid when it has one; else the whole scene's set when the reach covers the bounds,
    /// else `scratch` — reused when it was
    /// gathered for this scene and already covers the reach, otherwise refilled with the parts
    /// rapier's BVH finds in the (slightly enlarged) reach's bounding box.
    pub(crate) fn ray_set<'a>(&'a self, center: P2, reach: f64, scratch: &'a mut RaySet) -> Rays<'a> {
        if let Some(index) = &self.index {
            return Rays::Grid(index);
        }
        let b = self.bounds;
        let covers = center[0] - reach <= b.min_x
            && center[1] - reach <= b.min_y
            && center[0] + reach >= b.max_x
            && center[1] + reach >= b.max_y;
        if covers || !reach.is_finite() {
            return Rays::Scan(&self.rays);
        }
        if scratch.covers(self.id, center, reach) {
            return Rays::Scan(scratch);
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
        Rays::Scan(scratch)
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
        let mut core = [[0.0; 2]; MAX_FOOTPRINT_POINTS];
        let (n, radius) = robot.core_at(pose, &mut core);
        self.clearance_within(&core[..n], radius, max_m)
    }

    /// Distance between `robot`'s footprint at `pose` and the nearest obstacle (0 when
    /// touching or overlapping), exact, capped far beyond the scene's size.
    pub(crate) fn footprint_clearance(&self, robot: &Robot, pose: Pose) -> f64 {
        let b = self.bounds;
        let span = (b.width() + b.height()).max(1.0) * 4.0;
        self.footprint_clearance_within(robot, pose, span)
    }

    /// A seeded random pose in `grid`'s region where `robot` keeps at least `clearance_m`
    /// metres (and [`MIN_CLEARANCE_M`]) from every obstacle and `accept` holds; `None` after
    /// [`FREE_POSE_TRIES`] rejected candidates.
    pub(crate) fn random_free_pose_where<R: Rng + ?Sized>(
        &self,
        grid: &FreeGrid,
        rng: &mut R,
        robot: &Robot,
        clearance_m: f64,
        mut accept: impl FnMut(Pose) -> bool,
    ) -> Option<Pose> {
        let clearance_m = clearance_m.max(MIN_CLEARANCE_M);
        let cells = grid.region_cells();
        if cells.is_empty() {
            return None;
        }
        let half = grid.cell_m() / 2.0;
        for _ in 0..FREE_POSE_TRIES {
            let cell = cells[rng.random_range(0..cells.len())];
            let (cx, cy) = grid.cell_center(cell);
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
                return Some(pose);
            }
        }
        None
    }
}

impl FreeSpace for Scene {
    fn point_clearance(&self, x: f64, y: f64) -> f64 {
        Scene::point_clearance(self, x, y)
    }

    fn blocked(&self, origin: P2, dir: P2, len: f64) -> bool {
        self.cast_unit_ray(origin, dir, len).is_some()
    }
}
