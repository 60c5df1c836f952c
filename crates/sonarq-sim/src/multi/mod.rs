//! Several robots in one world: [`MultiEnv`] steps K robots that see one another in their sonars
//! and collide with one another, among the world's walls and movers.
//!
//! Each robot is an [`Env`](crate::Env) of its own (its RNG stream [`env_rng`](crate::env_rng)
//! `(seed, i)`, its recovery and failure-loop escape); its dynamic-obstacle layer holds the
//! world's movers and the footprints of all the other robots, so the same narrow phase that
//! keeps a robot out of a mover keeps it out of another robot, and its sonars see them alike.
//!
//! The rules:
//! - **Order.** A step takes one action per robot. First every robot that failed in the last
//!   step recovers (robot 0 first; recovery takes no simulated time and sees the others where
//!   they stand); then every mover moves once (`[env] step_s`), stopping short of every robot;
//!   then robot 0 acts, then robot 1 against robot 0's new pose, and so on; last, every robot
//!   but the last senses again, so each robot's readings see where all the others ended the
//!   step. One seed therefore fixes a run bit for bit.
//! - **Robot collisions.** A robot whose motion bumps and ends within [`ROBOT_CONTACT_M`] of
//!   another robot (and no nearer to a wall or a mover) ran into it: a failure for it
//!   ([`RobotStep::robot_collision`], counted apart as `robot_collisions`, and as a collision).
//!   The robot that was hit is not failed by it: it did not move; it sees the other in its
//!   re-sensed readings, and its next action is judged as usual (a reading under the danger
//!   zone after that action is its failure).
//! - **Movers.** A mover that a robot stops is a mover collision of the robot nearest the
//!   mover where it stopped (the lowest index on a tie).
//! - **Start poses.** Robot 0 starts at the world's start (or a seeded random free pose when
//!   the world has none); robot `i ≥ 1` at a seeded random free pose with safe readings, clear
//!   of robots `0..i` (their readings may then see a later robot inside their safe zone). A
//!   reset does the same; a recovery's or escape's random placement is clear of every other
//!   robot. More robots than [`MAX_ROBOTS`], or than the world's free area holds footprints,
//!   are refused, and so is a robot that finds no free pose.
//! - **One robot** is exactly an [`Env`](crate::Env) stepped and recovered in turn, reading for
//!   reading.
//!
//! | module | job |
//! |---|---|
//! | `parts` | a robot's footprint as a part of the others' layer; what a robot collision is |
//! | `env` | [`MultiEnv`] and [`RobotStep`] |

mod env;
mod parts;
#[cfg(test)]
mod tests;

pub use env::{MAX_ROBOTS, MultiEnv, RobotStep};
pub use parts::ROBOT_CONTACT_M;
