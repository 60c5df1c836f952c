//! `hall`: one rectangular hall `width × height` metres with up to `count` pillars (discs) and
//! boxes scattered in it, every one at least 1 m from the walls and from each other (measured
//! between bounding circles) and 1.5 m from the start.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use super::params::{ParamDef, table_mismatch};
use super::raster::{Layout, Rect, WALL_M, walls_around};
use crate::error::Result;
use crate::pose::Pose;
use crate::world::Obstacle;

/// Least free gap between two obstacles, or an obstacle and a wall (m).
const GAP_M: f64 = 1.0;

/// Least free gap between an obstacle and the start point (m).
const START_GAP_M: f64 = 1.5;

/// The start's distance from the hall's left wall (m).
const START_FROM_WALL_M: f64 = 0.8;

/// Candidates drawn in all before the hall is left with fewer obstacles than `count`.
const TRIES: usize = 5_000;

/// A pillar or a box, before it is placed.
#[derive(Clone, Copy)]
enum Shape {
    Disc { radius: f64 },
    Box { size: [f64; 2], angle_deg: f64 },
}

impl Shape {
    /// The radius of the smallest circle around the shape's centre that holds it.
    fn bounding_radius(self) -> f64 {
        match self {
            Shape::Disc { radius } => radius,
            Shape::Box { size, .. } => 0.5 * size[0].hypot(size[1]),
        }
    }

    /// The obstacle with its centre at `center`.
    fn at(self, center: [f64; 2]) -> Obstacle {
        match self {
            Shape::Disc { radius } => Obstacle::Circle { center, radius },
            Shape::Box { size, angle_deg } => Obstacle::Box { center, size, angle_deg },
        }
    }
}

/// The hall's parameters, in the order [`layout`] takes them.
pub(super) const PARAMS: &[ParamDef] = &[
    ParamDef::real("width", 12.0, 4.0, 60.0, "hall extent along x (m)"),
    ParamDef::real("height", 9.0, 4.0, 60.0, "hall extent along y (m)"),
    ParamDef::count("count", 14.0, 0.0, 200.0, "pillars and boxes (fewer when they do not fit)"),
];

/// The hall for the values of [`PARAMS`]; the start is 0.8 m from the left wall at half
/// height, facing +x.
pub(super) fn layout(values: &[f64], rng: &mut ChaCha8Rng, label: &str) -> Result<Layout> {
    let &[width, height, count] = values else {
        return Err(table_mismatch("hall"));
    };
    let count = count as usize;
    let mut obstacles =
        walls_around(&[Rect::new(WALL_M, WALL_M, WALL_M + width, WALL_M + height)], WALL_M, label)?;
    let start = Pose::new(WALL_M + START_FROM_WALL_M, WALL_M + height / 2.0, 0.0);
    // (centre, bounding radius) of every obstacle placed.
    let mut placed: Vec<([f64; 2], f64)> = Vec::with_capacity(count);
    for _ in 0..TRIES {
        if placed.len() >= count {
            break;
        }
        let shape = if rng.random_bool(0.6) {
            Shape::Disc { radius: rng.random_range(0.15..0.4) }
        } else {
            let size = [rng.random_range(0.3..1.0), rng.random_range(0.3..1.0)];
            Shape::Box { size, angle_deg: rng.random_range(0.0..90.0) }
        };
        let radius = shape.bounding_radius();
        let margin = radius + GAP_M;
        if width < 2.0 * margin || height < 2.0 * margin {
            continue;
        }
        let c = [
            WALL_M + rng.random_range(margin..=width - margin),
            WALL_M + rng.random_range(margin..=height - margin),
        ];
        let near_start = (c[0] - start.x).hypot(c[1] - start.y) < radius + START_GAP_M;
        let near_other = placed.iter().any(|(o, r)| (c[0] - o[0]).hypot(c[1] - o[1]) < radius + r + GAP_M);
        if near_start || near_other {
            continue;
        }
        placed.push((c, radius));
        obstacles.push(shape.at(c));
    }
    Ok(Layout { obstacles, start })
}
