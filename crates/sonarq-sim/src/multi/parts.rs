//! The robots of a `MultiEnv` as parts of one another's dynamic-obstacle layer: a footprint as
//! a solid part, what counts as running into another robot, and how many footprints a world's
//! free space could hold at all.

use crate::dynamic::Dynamic;
use crate::geom::{self, P2};
use crate::narrow::Part;
use crate::pose::Pose;
use crate::robot::{MAX_FOOTPRINT_POINTS, Robot};
use crate::world::World;

/// A bump is a robot collision when it leaves the footprint within this many metres of another
/// robot (and no nearer to a wall or mover): the motion stops a bumping robot within a
/// millimetre of what it hit, far inside this band.
pub const ROBOT_CONTACT_M: f64 = 0.01;

/// `robot`'s footprint at `pose` as a solid part: its polygon, or its disc.
pub(crate) fn robot_part(robot: &Robot, pose: Pose) -> Part {
    let mut core = [[0.0; 2]; MAX_FOOTPRINT_POINTS];
    let (n, radius) = robot.core_at(pose, &mut core);
    if radius > 0.0 { Part::Disc(core[0], radius) } else { Part::Convex(core[..n].to_vec()) }
}

/// Whether `robot` at `pose`, just bumped, ran into one of `others` (the other robots' parts):
/// it is within [`ROBOT_CONTACT_M`] of one, and no nearer to the static obstacles or the
/// `movers` layer.
pub(crate) fn ran_into_robot(
    (world, movers): (&World, Option<&Dynamic>),
    (robot, pose): (&Robot, Pose),
    others: &Dynamic,
) -> bool {
    let to_robots = others.footprint_clearance_within(robot, pose, ROBOT_CONTACT_M);
    if to_robots >= ROBOT_CONTACT_M {
        return false;
    }
    let walls = world.footprint_clearance(robot, pose);
    let to_movers = movers.map_or(f64::INFINITY, |d| d.footprint_clearance_within(robot, pose, walls));
    to_robots <= walls.min(to_movers)
}

/// The area of `robot`'s footprint, square metres.
pub(crate) fn footprint_area_m2(robot: &Robot) -> f64 {
    let outline: &[P2] = robot.outline();
    match robot.config().footprint {
        crate::robot::Footprint::Disc { radius_m, .. } => std::f64::consts::PI * radius_m * radius_m,
        crate::robot::Footprint::Polygon { .. } => 0.5 * geom::signed_area2(outline).abs(),
    }
}

/// The most footprints of `robot` the free region of `world` could hold even packed without a
/// gap: its free cells' area over the footprint's area (rounded down).
pub(crate) fn most_robots(world: &World, robot: &Robot) -> usize {
    let grid = world.free_grid();
    let free_m2 = grid.free_count() as f64 * grid.cell_m() * grid.cell_m();
    #[expect(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "a non-negative count, floored"
    )]
    let most = (free_m2 / footprint_area_m2(robot)).floor() as usize;
    most
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::RobotConfig;

    #[test]
    fn a_footprint_part_has_the_footprint_area_and_place() {
        let p2dx = Robot::new(&RobotConfig::p2dx()).expect("preset");
        let Part::Convex(points) = robot_part(&p2dx, Pose::new(2.0, 1.0, 0.0)) else {
            panic!("a polygon footprint is a convex part");
        };
        let area = 0.5 * geom::signed_area2(&points);
        assert!(area > 0.0, "counter-clockwise");
        assert!((area - footprint_area_m2(&p2dx)).abs() < 1e-12, "the same area where it stands");
        let disc = Robot::new(&RobotConfig::disc()).expect("preset");
        assert_eq!(robot_part(&disc, Pose::new(2.0, 1.0, 0.3)), Part::Disc([2.0, 1.0], 0.25));
        assert!((footprint_area_m2(&disc) - std::f64::consts::PI * 0.0625).abs() < 1e-12);
    }
}
