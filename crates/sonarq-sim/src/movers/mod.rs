//! Moving obstacles ("movers"): solid circles and boxes that follow waypoints or wander, one
//! `step_s` of motion per env step, sensed by the sonars and colliding with the robot.
//!
//! In the native TOML world format:
//! ```toml
//! [[mover]]
//! circle = { radius = 0.3 }          # or box = { size = [0.6, 0.4] } (axis-aligned)
//! waypoints = [[2.0, 1.0], [6.0, 1.0]]
//! speed_mps = 0.3
//! mode = "bounce"                    # "loop" (default) | "bounce" | "wander"
//! ```
//!
//! The rules (DESIGN.md "Moving obstacles"):
//! - **Clock.** Each policy step ([`crate::Env::step`]) lasts `[env] step_s` seconds (default
//!   0.1 s, the log's clock): first every mover moves `speed_mps · step_s` along its path, then
//!   the robot's action runs against the movers where they now are, then the sonars read.
//!   Recovery moves and the escape manoeuvre take no simulated time: movers stand still while
//!   the robot recovers.
//! - **Paths.** `loop` runs the waypoints in order and back to the first; `bounce` runs them
//!   forwards then backwards; one waypoint is a mover standing still. `wander` starts at its
//!   one waypoint heading +x and each step turns by a uniform random angle within
//!   ±[`WANDER_TURN_DEG`], trying up to [`WANDER_TRIES`] fresh random headings when the way
//!   ahead would come within [`MIN_CLEARANCE_M`] of a static obstacle (it stays put if all
//!   are blocked). Its random stream is its own, derived from the env's seed and stream, so a
//!   static world's numbers never depend on it. A step covers at most [`MAX_LEGS_PER_STEP`]
//!   path legs (the rest of its distance is dropped).
//! - **Walls.** A waypoint path must keep the mover more than [`MIN_CLEARANCE_M`] from every
//!   static obstacle along every leg (checked when the world is built), so no mover ever
//!   passes through a wall; movers do not collide with one another.
//! - **Contact.** A mover never enters the robot: a move that would bring it within
//!   [`CONTACT_SKIN_M`] of the footprint (or nearer than it already is) stops
//!   at the last point that does not, and the mover waits there until its way is clear (it
//!   tries again each step). Being stopped by the robot is a *mover collision*: a failure of
//!   that step (the bumper fires; `StepOutcome::mover_collision`), counted in `collisions` and
//!   apart in `mover_collisions`. The robot's own motion is swept against the movers as
//!   against walls, so it cannot tunnel through one.
//! - **Resets.** [`crate::Env::reset`] puts every mover back at its start (their random
//!   stream goes on, as the env's own does); a random-pose reset or placement leaves them
//!   where they are.
//!
//! | module | job |
//! |---|---|
//! | `validate` | the limits and the path-versus-walls check, with errors naming line and field |
//! | `path` | the next position along a waypoint path, and a wander step |
//! | `run` | `Movers`, the movers' running state in an env (stopping short of one robot or several), and [`MoversState`] (serde) |

mod path;
mod run;
mod validate;

use serde::{Deserialize, Serialize};

pub use crate::narrow::{CONTACT_SKIN_M, MIN_CLEARANCE_M};
pub use run::MoversState;
pub(crate) use run::{Movers, Obstruction};
pub(crate) use validate::validate;
pub use validate::{
    MAX_LEGS_PER_STEP, MAX_MOVER_SIZE_M, MAX_MOVER_SPEED_MPS, MAX_MOVERS, MAX_WAYPOINTS, WANDER_TRIES,
    WANDER_TURN_DEG,
};

use crate::geom::P2;
use crate::narrow::Part;

/// A mover's solid shape. Boxes stay axis-aligned as they move.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum MoverShape {
    /// A disc of `radius` metres.
    Circle {
        /// Radius, metres.
        radius: f64,
    },
    /// An axis-aligned rectangle of full size `[width, height]` metres.
    Box {
        /// Full size `[width, height]`, metres.
        size: [f64; 2],
    },
}

/// How a mover runs its waypoints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MoverMode {
    /// In order, then back to the first (default).
    #[default]
    Loop,
    /// Forwards to the last, then backwards to the first, and so on.
    Bounce,
    /// A seeded random walk in free space from its one waypoint.
    Wander,
}

/// One moving obstacle of a world (see the module docs for the rules).
///
/// # Example
/// ```
/// use sonarq_sim::{Mover, MoverMode, MoverShape, Obstacle, Pose, World};
/// let room = vec![Obstacle::Wall {
///     points: vec![[0.0, 0.0], [8.0, 0.0], [8.0, 4.0], [0.0, 4.0]],
///     closed: true,
/// }];
/// let world = World::new("room", room, Some(Pose::new(1.0, 1.0, 0.0)))?.with_movers(vec![Mover {
///     shape: MoverShape::Circle { radius: 0.3 },
///     waypoints: vec![[2.0, 3.0], [6.0, 3.0]],
///     speed_mps: 0.3,
///     mode: MoverMode::Bounce,
/// }])?;
/// assert_eq!(world.movers().len(), 1);
/// # Ok::<(), sonarq_sim::SimError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mover {
    /// The solid shape.
    pub shape: MoverShape,
    /// The path's corners `[x, y]`, metres; the first is where the mover starts (a wanderer
    /// has exactly one).
    pub waypoints: Vec<[f64; 2]>,
    /// Speed along the path, metres per second (0: standing still).
    pub speed_mps: f64,
    /// How the waypoints are run.
    pub mode: MoverMode,
}

impl Mover {
    /// The mover's shape centred at `at`, as a solid part.
    pub(crate) fn part_at(&self, at: P2) -> Part {
        match self.shape {
            MoverShape::Circle { radius } => Part::Disc(at, radius),
            MoverShape::Box { size } => Part::Convex(box_corners(at, size).to_vec()),
        }
    }

    /// Rewrites `part` as [`Mover::part_at`]`(at)`, reusing a box's corner storage.
    pub(crate) fn place_part(&self, at: P2, part: &mut Part) {
        match (self.shape, part) {
            (MoverShape::Box { size }, Part::Convex(corners)) => {
                corners.clear();
                corners.extend(box_corners(at, size));
            }
            (_, part) => *part = self.part_at(at),
        }
    }

    /// The shape centred at `at` as a rounded convex core in `out`: (points, radius).
    pub(crate) fn core_at(&self, at: P2, out: &mut [P2; 4]) -> (usize, f64) {
        match self.shape {
            MoverShape::Circle { radius } => {
                out[0] = at;
                (1, radius)
            }
            MoverShape::Box { size } => {
                *out = box_corners(at, size);
                (4, 0.0)
            }
        }
    }

    /// The legs of the waypoint path, `(from, to)`: consecutive waypoints, and the last back to
    /// the first for a loop of three or more; a lone waypoint (a standing mover, a wanderer's
    /// start) is one leg that goes nowhere.
    pub fn legs(&self) -> impl Iterator<Item = ([f64; 2], [f64; 2])> + '_ {
        let w = &self.waypoints;
        let closing = (self.mode == MoverMode::Loop && w.len() > 2).then(|| (w[w.len() - 1], w[0]));
        let single = (w.len() == 1).then(|| (w[0], w[0]));
        w.windows(2).map(|p| (p[0], p[1])).chain(closing).chain(single)
    }

    /// Radius of the smallest disc around the centre that holds the shape, metres.
    pub fn reach_m(&self) -> f64 {
        match self.shape {
            MoverShape::Circle { radius } => radius,
            MoverShape::Box { size } => 0.5 * size[0].hypot(size[1]),
        }
    }
}

/// The corners of an axis-aligned box of full `size` centred at `at`, counter-clockwise.
fn box_corners(at: P2, size: [f64; 2]) -> [P2; 4] {
    let (hx, hy) = (size[0] / 2.0, size[1] / 2.0);
    [[at[0] - hx, at[1] - hy], [at[0] + hx, at[1] - hy], [at[0] + hx, at[1] + hy], [at[0] - hx, at[1] + hy]]
}
