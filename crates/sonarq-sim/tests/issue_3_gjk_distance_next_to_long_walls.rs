//! Regression (found by the motion proptest while building issue 3): parry's f32 GJK distance
//! reported 1.09 mm between the p2dx and an 8 m wall it overlapped by 35 µm, so a rotation
//! certified with it ended inside the wall. Clearances are now exact f64 distances.

use sonarq_sim::motion::{self, MIN_CLEARANCE_M};
use sonarq_sim::{Obstacle, Pose, Robot, RobotConfig, World};

#[test]
fn turning_next_to_a_long_wall_never_ends_inside_it() {
    let world = World::new(
        "proptest case",
        vec![
            Obstacle::Wall {
                points: vec![[0.5, 5.407_120_883_647_839], [3.738_880_327_287_857, 6.336_948_064_308_074]],
                closed: false,
            },
            Obstacle::Wall { points: vec![[0.0, 0.0], [8.0, 0.0], [8.0, 8.0], [0.0, 8.0]], closed: true },
        ],
        None,
    )
    .expect("valid");
    let robot = Robot::new(&RobotConfig::p2dx()).expect("p2dx");
    let pose = Pose::new(7.602_575_944_127_513, 5.323_630_370_736_141, -0.199_589_172_175_345_55);
    assert!(world.footprint_clearance(&robot, pose) > 0.2);
    let t = motion::turn_in_place(&world, &robot, pose, 146.964_598_030_291_77_f64.to_radians(), None);
    let d = motion::drive(&world, &robot, t.pose, -0.408_949_387_844_241_34, t.clearance_m);
    assert!(d.bumped, "backed into the right wall");
    let t2 =
        motion::turn_in_place(&world, &robot, d.pose, 65.265_748_671_674_09_f64.to_radians(), d.clearance_m);
    let rightmost = robot.outline_at(t2.pose).iter().map(|p| p[0]).fold(f64::MIN, f64::max);
    assert!(rightmost < 8.0, "the footprint stays left of the wall at x = 8: {rightmost}");
    assert!(world.footprint_clearance(&robot, t2.pose) >= MIN_CLEARANCE_M);
}
