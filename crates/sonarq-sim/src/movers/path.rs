//! One step of a mover's motion: along its waypoint path (`loop`, `bounce`) or a wander step,
//! each straight move cut short where `allow` says (the robot in the way).

use std::f64::consts::PI;

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::validate::{MAX_LEGS_PER_STEP, WANDER_TRIES, WANDER_TURN_DEG};
use super::{Mover, MoverMode};
use crate::geom::P2;

/// Where a mover is on its path: its centre, the waypoint it heads for (and, bouncing,
/// whether it runs the waypoints backwards), and a wanderer's heading.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct Cursor {
    /// The mover's centre, metres.
    pub(crate) pos: P2,
    /// The index of the waypoint it heads for.
    pub(crate) next: usize,
    /// Bouncing: whether it runs the waypoints from last to first.
    pub(crate) backwards: bool,
    /// Wandering: its heading, radians.
    pub(crate) heading_rad: f64,
}

impl Cursor {
    /// A mover at its first waypoint, heading for the second (a wanderer heading +x).
    pub(crate) fn start(m: &Mover) -> Self {
        let pos = m.waypoints.first().copied().unwrap_or_default();
        Self { pos, next: usize::from(m.waypoints.len() > 1), backwards: false, heading_rad: 0.0 }
    }

    /// Heads for the waypoint after `next`, in the mover's mode.
    fn pass_waypoint(&mut self, m: &Mover) {
        let n = m.waypoints.len();
        if n < 2 {
            return;
        }
        match (m.mode, self.backwards) {
            (MoverMode::Bounce, false) if self.next + 1 == n => {
                self.backwards = true;
                self.next -= 1;
            }
            (MoverMode::Bounce, true) if self.next == 0 => {
                self.backwards = false;
                self.next = 1;
            }
            (MoverMode::Bounce, true) => self.next -= 1,
            _ => self.next = (self.next + 1) % n,
        }
    }
}

/// `a + f (b − a)`, exactly `b` at `f = 1`.
fn lerp(a: P2, b: P2, f: f64) -> P2 {
    if f >= 1.0 { b } else { [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])] }
}

/// Moves `c` `distance_m` metres along `m`'s waypoint path (at most [`MAX_LEGS_PER_STEP`]
/// legs). `allow(from, to)` is the fraction of the straight move the mover may make (1: all of
/// it); a move cut short ends the step there. Whether one was.
pub(crate) fn follow(
    m: &Mover,
    c: &mut Cursor,
    distance_m: f64,
    mut allow: impl FnMut(P2, P2) -> f64,
) -> bool {
    let mut left = distance_m;
    for _ in 0..MAX_LEGS_PER_STEP {
        let Some(&target) = m.waypoints.get(c.next) else {
            return false;
        };
        let d = (target[0] - c.pos[0]).hypot(target[1] - c.pos[1]);
        if left <= 0.0 || (d == 0.0 && m.waypoints.len() < 2) {
            return false;
        }
        let f = if d > left { left / d } else { 1.0 };
        let to = lerp(c.pos, target, f);
        let allowed = if d > 0.0 { allow(c.pos, to) } else { 1.0 };
        if allowed < 1.0 {
            c.pos = lerp(c.pos, to, allowed);
            return true;
        }
        c.pos = to;
        left -= d.min(left);
        if f >= 1.0 {
            c.pos = target;
            c.pass_waypoint(m);
        }
    }
    false
}

/// One wander step of `distance_m` metres: the heading turns by a uniform random angle within
/// ±[`WANDER_TURN_DEG`]; while `walls_clear(from, to)` says the move would come too near a
/// static obstacle, up to [`WANDER_TRIES`] fresh uniform headings are tried (none clear: the
/// mover stays). `allow` as in [`follow`]; whether the move was cut short.
pub(crate) fn wander(
    c: &mut Cursor,
    distance_m: f64,
    rng: &mut ChaCha8Rng,
    walls_clear: impl Fn(P2, P2) -> bool,
    allow: impl FnOnce(P2, P2) -> f64,
) -> bool {
    if distance_m <= 0.0 {
        return false;
    }
    let turn = WANDER_TURN_DEG.to_radians();
    c.heading_rad = crate::pose::wrap_angle(c.heading_rad + rng.random_range(-turn..=turn));
    for attempt in 0..=WANDER_TRIES {
        if attempt > 0 {
            c.heading_rad = rng.random_range(-PI..PI);
        }
        let (s, co) = c.heading_rad.sin_cos();
        let to = [c.pos[0] + distance_m * co, c.pos[1] + distance_m * s];
        if walls_clear(c.pos, to) {
            let allowed = allow(c.pos, to);
            c.pos = lerp(c.pos, to, allowed);
            return allowed < 1.0;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::super::MoverShape;
    use super::*;

    fn mover(mode: MoverMode, waypoints: Vec<P2>) -> Mover {
        Mover { shape: MoverShape::Circle { radius: 0.1 }, waypoints, speed_mps: 1.0, mode }
    }

    fn run(m: &Mover, steps: usize, step_m: f64) -> Vec<P2> {
        let mut c = Cursor::start(m);
        (0..steps)
            .map(|_| {
                follow(m, &mut c, step_m, |_, _| 1.0);
                c.pos
            })
            .collect()
    }

    #[test]
    fn bounce_runs_the_waypoints_forwards_then_backwards() {
        let m = mover(MoverMode::Bounce, vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]);
        let xs = run(&m, 6, 0.5);
        let want = [[0.5, 0.0], [1.0, 0.0], [1.0, 0.5], [1.0, 1.0], [1.0, 0.5], [1.0, 0.0]];
        for (got, want) in xs.iter().zip(want) {
            assert!(
                (got[0] - want[0]).abs() < 1e-12 && (got[1] - want[1]).abs() < 1e-12,
                "{got:?} vs {want:?}"
            );
        }
        let back = run(&m, 9, 0.5);
        assert!(
            (back[8][0] - 0.5).abs() < 1e-12 && back[8][1].abs() < 1e-12,
            "back towards the first: {back:?}"
        );
    }

    #[test]
    fn loop_returns_to_the_first_waypoint_and_corners_carry_the_rest_of_a_step() {
        let m = mover(MoverMode::Loop, vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]);
        let xs = run(&m, 4, 0.75);
        assert!((xs[1][0] - 1.0).abs() < 1e-12 && (xs[1][1] - 0.5).abs() < 1e-12, "round the corner: {xs:?}");
        // The closing leg runs from (1, 1) back to (0, 0).
        let lap = 2.0 + 2.0_f64.sqrt();
        let mut c = Cursor::start(&m);
        follow(&m, &mut c, lap + 0.5, |_, _| 1.0);
        assert!(
            (c.pos[0] - 0.5).abs() < 1e-12 && c.pos[1].abs() < 1e-12,
            "a lap and a half leg: {:?}",
            c.pos
        );
        assert_eq!(c.next, 1, "heading for the second waypoint again");
    }

    #[test]
    fn a_lone_waypoint_stands_still_and_a_cut_move_stops_where_allowed() {
        let still = mover(MoverMode::Loop, vec![[2.0, 3.0]]);
        assert_eq!(run(&still, 3, 1.0), vec![[2.0, 3.0]; 3]);
        let m = mover(MoverMode::Loop, vec![[0.0, 0.0], [4.0, 0.0]]);
        let mut c = Cursor::start(&m);
        assert!(follow(&m, &mut c, 2.0, |_, _| 0.25), "cut short");
        assert!((c.pos[0] - 0.5).abs() < 1e-12, "a quarter of the way: {:?}", c.pos);
    }
}
