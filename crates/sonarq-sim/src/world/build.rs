//! Validation of a world's obstacles and their construction: each obstacle becomes rapier2d
//! collider builders, their exact f64 twins (`narrow::Part`), and outline segments. The size
//! limits are checked before anything is built.

use rapier2d::geometry::{ColliderBuilder, ColliderSet};
use rapier2d::math::{Pose as Iso, Vector};

use super::spec::{Bounds, Obstacle, RayOutline};
use crate::error::{Result, SimError};
use crate::geom::{self, P2};
use crate::narrow::Part;

/// Most obstacles one world may have (columbia's ARIA map has 19,631).
pub const MAX_OBSTACLES: usize = 250_000;

/// Most outline segments one world may have: a wall segment, a polygon edge and a box side
/// count one, a circle [`CIRCLE_OUTLINE_SEGMENTS`]. Every collider part has at least one
/// segment, so this bounds the parts too (columbia's ARIA map has 77,114 segments).
pub const MAX_SEGMENTS: usize = 1_000_000;

/// Most vertices one polygon obstacle may have (its validation and triangulation take time
/// quadratic to cubic in them).
pub const MAX_POLYGON_POINTS: usize = 1_000;

/// Segments a circle's outline is drawn with in `World::segments`.
pub const CIRCLE_OUTLINE_SEGMENTS: usize = 32;

pub use crate::geom::MAX_COORD_M;

/// Shortest accepted wall segment or polygon edge, in metres.
pub(crate) const MIN_SEGMENT_M: f64 = 1e-6;

/// A world's obstacles, built.
pub(crate) struct Built {
    /// One collider per part; collider `i`'s `user_data` is the index of its part.
    pub colliders: ColliderSet,
    /// The exact f64 twin of every collider.
    pub parts: Vec<Part>,
    /// Where each obstacle's parts begin in `parts` (in obstacle order).
    pub first_part: Vec<usize>,
    /// The outline as segments `[x1, y1, x2, y2]`.
    pub segments: Vec<[f64; 4]>,
    /// The bounding box of every obstacle.
    pub bounds: Bounds,
}

/// Validates `obstacles` (each with its 1-based source line, 0 if none) of the world read from
/// `label` and builds their colliders, parts and outline.
pub(crate) fn build(obstacles: &[(Obstacle, usize)], label: &str) -> Result<Built> {
    let geometry_error =
        |line: usize, message: String| SimError::Geometry { file: label.to_owned(), line, message };
    let too_large = |what: &str, count: usize, limit: usize| SimError::TooLarge {
        file: label.to_owned(),
        line: 0,
        what: what.to_owned(),
        count: count as u64,
        limit: limit as u64,
    };
    if obstacles.is_empty() {
        return Err(geometry_error(
            0,
            "the world has no obstacles (it must be closed so the robot cannot leave)".into(),
        ));
    }
    if obstacles.len() > MAX_OBSTACLES {
        return Err(too_large("obstacles", obstacles.len(), MAX_OBSTACLES));
    }
    let segment_count = obstacles.iter().map(|(o, _)| outline_len(o)).fold(0_usize, usize::saturating_add);
    if segment_count > MAX_SEGMENTS {
        return Err(too_large("outline segments", segment_count, MAX_SEGMENTS));
    }
    let mut colliders = ColliderSet::new();
    let mut parts: Vec<Part> = Vec::new();
    let mut first_part = Vec::with_capacity(obstacles.len());
    let mut segments = Vec::with_capacity(segment_count);
    let mut bounds = Bounds::empty();
    for (index, (obstacle, line)) in obstacles.iter().enumerate() {
        let built = build_obstacle(obstacle).map_err(|msg| {
            let what = if *line == 0 {
                format!("obstacle {} ({})", index + 1, obstacle.kind())
            } else {
                obstacle.kind().to_owned()
            };
            geometry_error(*line, format!("{what}: {msg}"))
        })?;
        first_part.push(parts.len());
        for (builder, part) in built {
            colliders.insert(builder.user_data(parts.len() as u128).build());
            parts.push(part);
        }
        outline(obstacle, &mut segments);
        if let Obstacle::Circle { center, radius } = obstacle {
            bounds.add(center[0] - radius, center[1] - radius);
            bounds.add(center[0] + radius, center[1] + radius);
        }
    }
    for s in &segments {
        bounds.add(s[0], s[1]);
        bounds.add(s[2], s[3]);
    }
    Ok(Built { colliders, parts, first_part, segments, bounds })
}

/// The parts sonar rays are cast against when `outlines` replace some obstacles' edges: the
/// parts of every other obstacle, then each outline segment; `None` without outlines (the rays
/// then meet `built.parts` themselves).
pub(crate) fn ray_parts(built: &Built, outlines: &[RayOutline]) -> Option<Vec<Part>> {
    if outlines.is_empty() {
        return None;
    }
    let mut replaced = vec![false; built.first_part.len()];
    for outline in outlines {
        replaced.get_mut(outline.obstacles.clone()).into_iter().flatten().for_each(|r| *r = true);
    }
    let ends = built.first_part.iter().skip(1).copied().chain([built.parts.len()]);
    let mut rays = Vec::new();
    for ((&start, end), replaced) in built.first_part.iter().zip(ends).zip(replaced) {
        if !replaced {
            rays.extend(built.parts[start..end].iter().cloned());
        }
    }
    let segments = outlines.iter().flat_map(|o| &o.segments);
    rays.extend(segments.map(|s| Part::Segment([s[0], s[1]], [s[2], s[3]])));
    Some(rays)
}

/// Checks that every value is finite and within ±[`MAX_COORD_M`].
pub(crate) fn check_finite(what: &str, values: &[f64]) -> std::result::Result<(), String> {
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

/// How many outline segments [`outline`] draws for `obstacle` (counted before anything is built).
fn outline_len(obstacle: &Obstacle) -> usize {
    match obstacle {
        Obstacle::Wall { points, closed: true } | Obstacle::Polygon { points } => points.len(),
        Obstacle::Wall { points, closed: false } => points.len().saturating_sub(1),
        Obstacle::Box { .. } => 4,
        Obstacle::Circle { .. } => CIRCLE_OUTLINE_SEGMENTS,
    }
}

fn v(p: P2) -> Vector {
    Vector::new(p[0] as f32, p[1] as f32)
}

/// A collider to insert and its exact f64 twin.
type Parts = Vec<(ColliderBuilder, Part)>;

/// Validates one obstacle and turns it into collider builders and exact parts.
fn build_obstacle(obstacle: &Obstacle) -> std::result::Result<Parts, String> {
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
            let (hx, hy) = (size[0] / 2.0, size[1] / 2.0);
            Ok(vec![(
                ColliderBuilder::cuboid(hx as f32, hy as f32)
                    .position(Iso::new(v(*center), angle_deg.to_radians() as f32)),
                Part::Convex(box_corners(*center, *size, *angle_deg)),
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

/// The corners of a box, counter-clockwise.
fn box_corners(center: P2, size: [f64; 2], angle_deg: f64) -> Vec<P2> {
    let (s, c) = angle_deg.to_radians().sin_cos();
    let (hx, hy) = (size[0] / 2.0, size[1] / 2.0);
    [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
        .iter()
        .map(|&(x, y)| [center[0] + c * x - s * y, center[1] + s * x + c * y])
        .collect()
}

/// Validates a polygon and turns it into one convex collider or a fan of triangles.
fn build_polygon(points: &[[f64; 2]]) -> std::result::Result<Parts, String> {
    if points.len() > MAX_POLYGON_POINTS {
        return Err(format!("a polygon may have at most {MAX_POLYGON_POINTS} points, got {}", points.len()));
    }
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
        Obstacle::Box { center, size, angle_deg } => ring(&box_corners(*center, *size, *angle_deg), true),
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
