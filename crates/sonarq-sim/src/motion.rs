//! Kinematic motion with collision checks: turn in place (a certified rotational sweep), then
//! a translational shape cast along the heading. The robot stops short of any contact and never
//! ends inside an obstacle or passes through one, however thin.

use parry2d::query::ShapeCastOptions;
use rapier2d::math::Vector;
use serde::{Deserialize, Serialize};

use crate::dynamic::{Dynamic, last_clear};
use crate::error::{Result, SimError};
use crate::geom::points_box;
use crate::narrow::{self, MAX_CORE_POINTS};
pub use crate::narrow::{CONTACT_SKIN_M, MIN_CLEARANCE_M};
use crate::pose::Pose;
use crate::robot::{MAX_FOOTPRINT_POINTS, Robot};
use crate::world::World;

/// A rotation stops before the footprint comes closer than this (metres) to an obstacle.
const ROTATION_CLEARANCE_M: f64 = 5e-4;

/// Smallest rotation increment tried near a contact, in radians.
const MIN_ROTATION_STEP_RAD: f64 = 1e-4;

/// Budget of distance queries for one rotation.
const MAX_ROTATION_QUERIES: usize = 200;

/// Longest accepted translation per action, in metres.
pub const MAX_ACTION_FORWARD_M: f64 = 100.0;

/// Largest accepted turn per action, in degrees.
pub const MAX_ACTION_TURN_DEG: f64 = 360.0;

/// Most actions an action set may have.
pub const MAX_ACTIONS: usize = 256;

/// One discrete action: turn in place by `turn_deg` (counter-clockwise positive), then drive
/// `forward_m` along the new heading (negative drives backwards).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Action {
    /// Turn in place, degrees, counter-clockwise positive.
    pub turn_deg: f64,
    /// Then drive this far along the heading, metres.
    pub forward_m: f64,
}

impl Action {
    /// An action turning `turn_deg` then driving `forward_m`.
    pub const fn new(turn_deg: f64, forward_m: f64) -> Self {
        Self { turn_deg, forward_m }
    }
}

/// The paper's action set (M = 3): 0 forward 0.10 m; 1 turn left 30° then forward 0.10 m;
/// 2 turn right 30° then forward 0.10 m.
pub fn default_actions() -> Vec<Action> {
    vec![Action::new(0.0, 0.10), Action::new(30.0, 0.10), Action::new(-30.0, 0.10)]
}

/// Checks an action set: 1 to [`MAX_ACTIONS`] actions, finite, turns within
/// ±[`MAX_ACTION_TURN_DEG`], moves within ±[`MAX_ACTION_FORWARD_M`].
pub fn validate_actions(actions: &[Action]) -> Result<()> {
    if actions.is_empty() {
        return Err(SimError::config("actions", "[]", "at least one action is needed"));
    }
    if actions.len() > MAX_ACTIONS {
        return Err(SimError::config(
            "actions",
            format!("[{} actions]", actions.len()),
            format!("at most {MAX_ACTIONS} actions"),
        ));
    }
    for (i, a) in actions.iter().enumerate() {
        if !(a.turn_deg.is_finite() && a.turn_deg.abs() <= MAX_ACTION_TURN_DEG) {
            return Err(SimError::config(
                format!("actions[{i}].turn_deg"),
                a.turn_deg,
                format!("must be finite and within [-{MAX_ACTION_TURN_DEG}, {MAX_ACTION_TURN_DEG}]"),
            ));
        }
        if !(a.forward_m.is_finite() && a.forward_m.abs() <= MAX_ACTION_FORWARD_M) {
            return Err(SimError::config(
                format!("actions[{i}].forward_m"),
                a.forward_m,
                format!("must be finite and within [-{MAX_ACTION_FORWARD_M}, {MAX_ACTION_FORWARD_M}]"),
            ));
        }
    }
    Ok(())
}

/// The result of a checked motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// Where the robot ended.
    pub pose: Pose,
    /// Whether the motion was stopped by a contact (the bumper fired).
    pub bumped: bool,
    /// Path length of the robot origin, metres (rotation in place adds none).
    pub distance_m: f64,
    /// A lower bound on the footprint's clearance at the end pose, metres, when one is known
    /// from the checks on the way (it speeds up the next motion's checks).
    pub clearance_m: Option<f64>,
    /// For a drive stopped by a contact: where the contact is on the footprint, as the
    /// robot-frame lateral coordinate in metres (positive: left of the axis). The Pioneer's
    /// bumper segments tell the side of a hit the same way.
    pub contact_y_m: Option<f64>,
}

/// Turns the robot in place by `turn_rad` (counter-clockwise positive), stopping at the last
/// certified collision-free angle if the footprint would touch something.
///
/// The sweep is certified with distance queries: the footprint's clearance changes by at most
/// `swept_radius · |Δθ|` over a rotation of `Δθ`, so an interval whose end clearances sum to more
/// than that is free of contact (no thin wall can hide inside it). `clearance_hint` is the
/// clearance at `pose` when already known.
pub fn turn_in_place(
    world: &World,
    robot: &Robot,
    pose: Pose,
    turn_rad: f64,
    clearance_hint: Option<f64>,
) -> Motion {
    turn_among(Around::world(world), robot, pose, turn_rad, clearance_hint)
}

/// What a motion is checked against: a world's static obstacles and, when there are any, the
/// dynamic-obstacle layer's parts where they are now.
#[derive(Clone, Copy)]
pub(crate) struct Around<'a> {
    /// The static world.
    pub(crate) world: &'a World,
    /// The moving parts (`None`: none, the static fast path).
    pub(crate) dynamic: Option<&'a Dynamic>,
}

impl<'a> Around<'a> {
    /// The static world alone.
    pub(crate) fn world(world: &'a World) -> Self {
        Self { world, dynamic: None }
    }

    /// The footprint's clearance at `pose` from everything, capped at `max_m`.
    fn footprint_clearance_within(&self, robot: &Robot, pose: Pose, max_m: f64) -> f64 {
        let c = self.world.scene().footprint_clearance_within(robot, pose, max_m);
        self.dynamic.map_or(c, |d| c.min(d.footprint_clearance_within(robot, pose, max_m)))
    }

    /// [`swept_clearance`] from everything.
    fn swept_clearance(&self, robot: &Robot, (a, b): (Pose, Pose), heading: (f64, f64)) -> f64 {
        let c = swept_clearance(self.world, robot, (a, b), heading);
        self.dynamic.map_or(c, |d| c.min(d.swept_clearance(robot, (a, b), heading, SWEEP_CLEARANCE_CAP_M)))
    }
}

/// [`turn_in_place`] among static and moving obstacles.
pub(crate) fn turn_among(
    around: Around<'_>,
    robot: &Robot,
    pose: Pose,
    turn_rad: f64,
    clearance_hint: Option<f64>,
) -> Motion {
    let at = |phi: f64| Pose::new(pose.x, pose.y, pose.theta + phi).wrapped();
    let total = turn_rad.abs();
    if total == 0.0 || !total.is_finite() {
        return Motion {
            pose,
            bumped: false,
            distance_m: 0.0,
            clearance_m: clearance_hint,
            contact_y_m: None,
        };
    }
    let sign = turn_rad.signum();
    if robot.rotation_is_free() {
        return Motion {
            pose: at(turn_rad),
            bumped: false,
            distance_m: 0.0,
            clearance_m: clearance_hint,
            contact_y_m: None,
        };
    }
    let r = robot.swept_radius_m();
    // Clearances beyond what the whole turn can use are capped (a lower bound suffices).
    let cap = r * total + 0.01;
    let f0 = clearance_hint.unwrap_or_else(|| around.footprint_clearance_within(robot, pose, cap));
    let lower_bound = f0 - r * total;
    if lower_bound >= ROTATION_CLEARANCE_M {
        return Motion {
            pose: at(turn_rad),
            bumped: false,
            distance_m: 0.0,
            clearance_m: Some(lower_bound),
            contact_y_m: None,
        };
    }
    let (mut phi, mut f_phi, mut step) = (0.0_f64, f0, total);
    for _ in 0..MAX_ROTATION_QUERIES {
        let b = (phi + step).min(total);
        let fb = around.footprint_clearance_within(robot, at(sign * b), cap);
        if fb >= ROTATION_CLEARANCE_M && f_phi + fb > r * (b - phi) + 2.0 * MIN_CLEARANCE_M {
            phi = b;
            f_phi = fb;
            if phi >= total {
                return Motion {
                    pose: at(turn_rad),
                    bumped: false,
                    distance_m: 0.0,
                    clearance_m: Some(fb),
                    contact_y_m: None,
                };
            }
            step *= 2.0;
        } else {
            step /= 2.0;
            if step < MIN_ROTATION_STEP_RAD {
                break;
            }
        }
    }
    Motion {
        pose: at(sign * phi),
        bumped: true,
        distance_m: 0.0,
        clearance_m: Some(f_phi),
        contact_y_m: None,
    }
}

/// Drives the robot `distance_m` metres along its heading (negative: backwards) with a shape
/// cast of the footprint through rapier's query pipeline; on a hit it stops
/// [`CONTACT_SKIN_M`] short of the contact and the bumper fires. (When an exact test of the
/// region the whole move sweeps finds nothing within the skin, the cast is skipped.) The end pose is verified to keep [`MIN_CLEARANCE_M`]. `clearance_hint` is a
/// lower bound on the clearance at `pose` when one is known.
///
/// Starting closer than the skin to an obstacle (after a stopped turn), the cast's target
/// distance shrinks to half the current clearance, so that sliding along or away from the
/// contact is free while any approach still stops.
pub fn drive(
    world: &World,
    robot: &Robot,
    pose: Pose,
    distance_m: f64,
    clearance_hint: Option<f64>,
) -> Motion {
    drive_among(Around::world(world), robot, pose, distance_m, clearance_hint)
}

/// [`drive`] among static and moving obstacles: a drive the moving parts would stop ends where
/// their sweep first comes within [`CONTACT_SKIN_M`] of them (or nearer than it starts), found
/// by bisection, and the contact's side is the nearest part's centre's.
pub(crate) fn drive_among(
    around: Around<'_>,
    robot: &Robot,
    pose: Pose,
    distance_m: f64,
    clearance_hint: Option<f64>,
) -> Motion {
    let world = around.world;
    let len = distance_m.abs();
    if len == 0.0 || !len.is_finite() {
        return Motion { pose, bumped: false, distance_m: 0.0, clearance_m: None, contact_y_m: None };
    }
    let sign = distance_m.signum();
    let (s, c) = pose.theta.sin_cos();
    let dir = [sign * c, sign * s];
    let at = |t: f64| Pose::new(pose.x + t * dir[0], pose.y + t * dir[1], pose.theta);
    // Free motion: when the exact sweep of the whole move keeps more than the skin from every
    // obstacle, no contact is possible and the shape cast is not needed.
    let full = around.swept_clearance(robot, (pose, at(len)), (s, c));
    if full > CONTACT_SKIN_M {
        return Motion {
            pose: at(len),
            bumped: false,
            distance_m: len,
            clearance_m: Some(full),
            contact_y_m: None,
        };
    }
    let start_clearance = match clearance_hint {
        Some(c) if c >= 2.0 * CONTACT_SKIN_M => c,
        _ => world.scene().footprint_clearance_within(robot, pose, 2.0 * CONTACT_SKIN_M),
    };
    let options = ShapeCastOptions {
        max_time_of_impact: len as f32,
        target_distance: CONTACT_SKIN_M.min(start_clearance * 0.5) as f32,
        stop_at_penetration: false,
        compute_impact_geometry_on_penetration: true,
    };
    let hit = world.scene().query_pipeline().cast_shape(
        &robot.shape_iso(pose),
        Vector::new(dir[0] as f32, dir[1] as f32),
        robot.shape(),
        options,
    );
    let mut bumped = hit.is_some();
    let mut contact_y_m = hit.map(|(_, h)| f64::from(h.witness2.y) + robot.shape_offset_y());
    let mut t = hit.map_or(len, |(_, h)| f64::from(h.time_of_impact).clamp(0.0, len));
    if let Some(d) = around.dynamic
        && let Some((t_dyn, side)) = dynamic_stop(d, robot, pose, (len, (s, c)))
        && t_dyn < t
    {
        (t, bumped, contact_y_m) = (t_dyn, true, Some(side));
    }
    let mut end = at(t);
    // Verify the swept region exactly (f64): a shape cast that reported too late an impact, or
    // missed one, is caught here; back off along the path until the sweep is clear.
    let mut clearance = around.swept_clearance(robot, (pose, end), (s, c));
    while clearance < MIN_CLEARANCE_M && t > 0.0 {
        bumped = true;
        t = if t > 1e-6 { t * 0.5 } else { 0.0 };
        end = at(t);
        clearance = around.swept_clearance(robot, (pose, end), (s, c));
    }
    Motion { pose: end, bumped, distance_m: t, clearance_m: Some(clearance), contact_y_m }
}

/// How far (metres) a drive of `len` along the heading of `(sin, cos)` `heading` from `pose`
/// may go before the footprint's sweep comes within [`CONTACT_SKIN_M`] of the moving parts
/// `d` (or nearer than it starts), with the robot-frame lateral coordinate of the nearest part's
/// centre (the contact's side); `None` when the whole drive is clear of them. The end is found
/// by bisection ([`last_clear`]).
fn dynamic_stop(
    d: &Dynamic,
    robot: &Robot,
    pose: Pose,
    (len, heading): (f64, (f64, f64)),
) -> Option<(f64, f64)> {
    let (s, c) = heading;
    let sign = if len < 0.0 { -1.0 } else { 1.0 };
    let at = |t: f64| Pose::new(pose.x + sign * t * c, pose.y + sign * t * s, pose.theta);
    let len = len.abs();
    let cap = SWEEP_CLEARANCE_CAP_M;
    let bound = CONTACT_SKIN_M.min(d.footprint_clearance_within(robot, pose, cap));
    let clear = |t: f64| d.swept_clearance(robot, (pose, at(t)), heading, cap) >= bound;
    if clear(len) {
        return None;
    }
    let lo = last_clear(len, clear);
    let end = at(lo);
    let side = d.nearest_centre(robot, end).map_or(0.0, |p| -s * (p[0] - end.x) + c * (p[1] - end.y));
    Some((lo, side))
}

/// Clearance cap of a drive's sweep check: enough for the next turn's fast path after a drive
/// (a p2dx turning 30° needs 0.145 m).
const SWEEP_CLEARANCE_CAP_M: f64 = 0.2;

/// The clearance of the region the footprint sweeps translating from `a` to `b` (same heading,
/// of `(sin, cos)` `heading`), capped at [`SWEEP_CLEARANCE_CAP_M`]; also a lower bound on the
/// clearance at `b`.
fn swept_clearance(world: &World, robot: &Robot, (a, b): (Pose, Pose), heading: (f64, f64)) -> f64 {
    let mut ca = [[0.0; 2]; MAX_FOOTPRINT_POINTS];
    let mut cb = [[0.0; 2]; MAX_FOOTPRINT_POINTS];
    let (na, radius) = robot.core_at_heading(a, heading, &mut ca);
    let (nb, _) = robot.core_at_heading(b, heading, &mut cb);
    let scene = world.scene();
    if na == 1 {
        // A disc: its sweep is the capsule around the centre's path.
        return scene.clearance_within(&[ca[0], cb[0]], radius, SWEEP_CLEARANCE_CAP_M);
    }
    // Nothing near the box of both copies: nothing near the sweep's hull, which lies inside it.
    let copies_box = points_box(ca[..na].iter().chain(&cb[..nb]));
    if !scene.anything_within(copies_box, radius, SWEEP_CLEARANCE_CAP_M) {
        return SWEEP_CLEARANCE_CAP_M;
    }
    let mut hull = [[0.0; 2]; MAX_CORE_POINTS];
    let h = narrow::translation_hull(&ca[..na], &cb[..nb], &mut hull);
    scene.clearance_within(&hull[..h], radius, SWEEP_CLEARANCE_CAP_M)
}

/// What a turn stopped by the footprint means for the drive after it in [`turn_then_drive`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AfterStoppedTurn {
    /// The move ends where the turn stopped (a policy action: the bumper fired).
    Stop,
    /// The drive still follows, along the heading the turn reached (a recovery veer: turn as
    /// far as the footprint allows, then drive).
    Drive,
}

/// A turn-then-drive: where it ended, and which part of it the footprint stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurnThenDrive {
    /// The whole move: end pose, path length, clearance, contact; `bumped` when either part was
    /// stopped.
    pub motion: Motion,
    /// Whether the turn was stopped.
    pub turn_bumped: bool,
    /// Whether the drive was stopped (false when there was none).
    pub drive_bumped: bool,
}

/// Turns in place by `turn_rad` ([`turn_in_place`]), then drives `forward_m` along the new
/// heading ([`drive`]; none when `forward_m` is 0, or when the turn was stopped and `after` is
/// [`AfterStoppedTurn::Stop`]). Every action and recovery move of an [`crate::Env`] is one of
/// these; `clearance_hint` is the clearance at `pose` when known.
pub fn turn_then_drive(
    world: &World,
    robot: &Robot,
    pose: Pose,
    turn_forward: (f64, f64),
    clearance_hint: Option<f64>,
    after: AfterStoppedTurn,
) -> TurnThenDrive {
    turn_then_drive_among(Around::world(world), robot, pose, turn_forward, clearance_hint, after)
}

/// [`turn_then_drive`] among static and moving obstacles.
pub(crate) fn turn_then_drive_among(
    around: Around<'_>,
    robot: &Robot,
    pose: Pose,
    (turn_rad, forward_m): (f64, f64),
    clearance_hint: Option<f64>,
    after: AfterStoppedTurn,
) -> TurnThenDrive {
    let turned = turn_among(around, robot, pose, turn_rad, clearance_hint);
    if forward_m == 0.0 || (turned.bumped && after == AfterStoppedTurn::Stop) {
        return TurnThenDrive { motion: turned, turn_bumped: turned.bumped, drive_bumped: false };
    }
    let driven = drive_among(around, robot, turned.pose, forward_m, turned.clearance_m);
    TurnThenDrive {
        motion: Motion { bumped: turned.bumped || driven.bumped, ..driven },
        turn_bumped: turned.bumped,
        drive_bumped: driven.bumped,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Obstacle, RobotConfig};

    fn corridor() -> World {
        World::new(
            "box",
            vec![Obstacle::Wall {
                points: vec![[0.0, 0.0], [4.0, 0.0], [4.0, 2.0], [0.0, 2.0]],
                closed: true,
            }],
            None,
        )
        .expect("valid")
    }

    #[test]
    fn drive_stops_one_skin_short_of_a_wall_and_bumps() {
        let w = corridor();
        let robot = Robot::new(&RobotConfig::disc()).expect("disc");
        let m = drive(&w, &robot, Pose::new(3.0, 1.0, 0.0), 2.0, None);
        assert!(m.bumped);
        let want = 4.0 - 0.25 - CONTACT_SKIN_M;
        assert!((m.pose.x - want).abs() < 1e-4, "stopped at {} (want {want})", m.pose.x);
        assert!((m.distance_m - (want - 3.0)).abs() < 1e-4);
    }

    #[test]
    fn free_drive_goes_the_full_distance_without_bump() {
        let w = corridor();
        let robot = Robot::new(&RobotConfig::p2dx()).expect("p2dx");
        let m = drive(&w, &robot, Pose::new(1.0, 1.0, 0.0), 0.1, None);
        assert!(!m.bumped);
        assert!((m.pose.x - 1.1).abs() < 1e-12 && m.distance_m == 0.1);
        let back = drive(&w, &robot, m.pose, -0.1, m.clearance_m);
        assert!((back.pose.x - 1.0).abs() < 1e-12, "drives backwards");
    }

    #[test]
    fn rotation_near_a_wall_is_stopped_by_the_rear_corner() {
        let w = corridor();
        let robot = Robot::new(&RobotConfig::p2dx()).expect("p2dx");
        // Facing +y with the back (x = -0.26 in the robot frame) 5 mm above the bottom wall:
        // facing +y means the rear points to -y.
        let start = Pose::new(2.0, 0.26 + 0.005, std::f64::consts::FRAC_PI_2);
        assert!(w.footprint_clearance(&robot, start) > 0.004);
        let m = turn_in_place(&w, &robot, start, 30f64.to_radians(), None);
        assert!(m.bumped, "the rear corner swings into the wall");
        assert!(w.footprint_clearance(&robot, m.pose) >= MIN_CLEARANCE_M);
        assert!(m.pose.theta > start.theta, "turned part of the way");
        assert!(m.pose.theta < start.theta + 30f64.to_radians());
    }

    #[test]
    fn rotation_in_the_open_is_complete() {
        let w = corridor();
        let robot = Robot::new(&RobotConfig::p2dx()).expect("p2dx");
        let m = turn_in_place(&w, &robot, Pose::new(2.0, 1.0, 0.0), -1.0, None);
        assert!(!m.bumped);
        assert!((m.pose.theta + 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_stopped_turn_ends_an_action_but_a_veer_still_drives() {
        let w = corridor();
        let robot = Robot::new(&RobotConfig::p2dx()).expect("p2dx");
        // The rear corner swings into the bottom wall (as above).
        let start = Pose::new(2.0, 0.26 + 0.005, std::f64::consts::FRAC_PI_2);
        let turn_forward = (30f64.to_radians(), 0.1);
        let stop = turn_then_drive(&w, &robot, start, turn_forward, None, AfterStoppedTurn::Stop);
        assert!(stop.turn_bumped && !stop.drive_bumped && stop.motion.bumped, "{stop:?}");
        assert_eq!(stop.motion.distance_m, 0.0, "no drive after the stopped turn");
        let veer = turn_then_drive(&w, &robot, start, turn_forward, None, AfterStoppedTurn::Drive);
        assert!(veer.turn_bumped && !veer.drive_bumped && veer.motion.bumped, "{veer:?}");
        assert!((veer.motion.distance_m - 0.1).abs() < 1e-12, "drives away from the wall: {veer:?}");
        assert_eq!(veer.motion.pose.theta, stop.motion.pose.theta, "along the heading the turn reached");
        // No turn: exactly the drive.
        let pose = Pose::new(1.0, 1.0, 0.0);
        let plain = turn_then_drive(&w, &robot, pose, (0.0, -0.1), Some(0.5), AfterStoppedTurn::Stop);
        assert_eq!(plain.motion, drive(&w, &robot, pose, -0.1, Some(0.5)));
        let turn_only = turn_then_drive(&w, &robot, pose, (1.0, 0.0), None, AfterStoppedTurn::Drive);
        assert_eq!(turn_only.motion, turn_in_place(&w, &robot, pose, 1.0, None));
    }

    #[test]
    fn invalid_action_sets_are_rejected() {
        assert!(validate_actions(&[]).is_err());
        assert!(validate_actions(&[Action::new(f64::NAN, 0.1)]).is_err());
        assert!(validate_actions(&[Action::new(0.0, 1e9)]).is_err());
        let many = validate_actions(&vec![Action::new(0.0, 0.1); MAX_ACTIONS + 1]).expect_err("too many");
        assert!(many.to_string().contains("at most 256 actions"), "{many}");
        assert!(validate_actions(&default_actions()).is_ok());
    }
}
