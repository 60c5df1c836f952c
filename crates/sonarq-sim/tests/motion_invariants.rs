//! The motion invariant, property-tested: whatever the world (random segments, 1 mm thin boxes,
//! acute corners, discs), the start (random, or touching a wall) and the action sequence, the
//! robot never ends inside an obstacle and never passes through one. Checked against an
//! independent f64 geometry oracle: the end footprint, the swept hull of every translation and
//! finely sampled footprints along every rotation all keep a positive distance.

mod common;

use proptest::prelude::*;
use rand::SeedableRng;
use sonarq_sim::motion::{self, MIN_CLEARANCE_M};
use sonarq_sim::{ChaCha8Rng, Obstacle, Pose, Robot, RobotConfig, World};

type P = [f64; 2];

fn sub(a: P, b: P) -> P {
    [a[0] - b[0], a[1] - b[1]]
}

fn cross(a: P, b: P, c: P) -> f64 {
    let (u, v) = (sub(b, a), sub(c, a));
    u[0] * v[1] - u[1] * v[0]
}

fn point_segment_distance(p: P, a: P, b: P) -> f64 {
    let ab = sub(b, a);
    let len2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if len2 > 0.0 { ((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / len2 } else { 0.0 };
    let t = t.clamp(0.0, 1.0);
    let q = [a[0] + t * ab[0], a[1] + t * ab[1]];
    (p[0] - q[0]).hypot(p[1] - q[1])
}

fn segments_cross(a0: P, a1: P, b0: P, b1: P) -> bool {
    let d1 = cross(b0, b1, a0);
    let d2 = cross(b0, b1, a1);
    let d3 = cross(a0, a1, b0);
    let d4 = cross(a0, a1, b1);
    (d1 > 0.0) != (d2 > 0.0) && (d3 > 0.0) != (d4 > 0.0)
}

fn segment_segment_distance(a0: P, a1: P, b0: P, b1: P) -> f64 {
    if segments_cross(a0, a1, b0, b1) {
        return 0.0;
    }
    point_segment_distance(a0, b0, b1)
        .min(point_segment_distance(a1, b0, b1))
        .min(point_segment_distance(b0, a0, a1))
        .min(point_segment_distance(b1, a0, a1))
}

/// Whether `p` is inside the convex polygon `poly` (either orientation).
fn inside_convex(poly: &[P], p: P) -> bool {
    if poly.len() < 3 {
        return false;
    }
    let n = poly.len();
    let signs: Vec<f64> = (0..n).map(|i| cross(poly[i], poly[(i + 1) % n], p)).collect();
    signs.iter().all(|&s| s > 0.0) || signs.iter().all(|&s| s < 0.0)
}

/// Distance between two convex polygons (a 2-point "polygon" is a segment), 0 if they overlap.
fn convex_distance(a: &[P], b: &[P]) -> f64 {
    if a.iter().any(|&p| inside_convex(b, p)) || b.iter().any(|&p| inside_convex(a, p)) {
        return 0.0;
    }
    let edges = |poly: &[P]| -> Vec<(P, P)> {
        if poly.len() == 2 {
            vec![(poly[0], poly[1])]
        } else {
            (0..poly.len()).map(|i| (poly[i], poly[(i + 1) % poly.len()])).collect()
        }
    };
    let mut best = f64::INFINITY;
    for (a0, a1) in edges(a) {
        for &(b0, b1) in &edges(b) {
            best = best.min(segment_segment_distance(a0, a1, b0, b1));
        }
    }
    best
}

/// Distance from a point to a convex polygon (0 inside).
fn point_convex_distance(p: P, poly: &[P]) -> f64 {
    convex_distance(&[p, p], poly)
}

/// The convex hull of `pts` (Andrew's monotone chain).
fn hull(mut pts: Vec<P>) -> Vec<P> {
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let mut lower: Vec<P> = Vec::new();
    for &p in &pts {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], p) <= 0.0 {
            lower.pop();
        }
        lower.push(p);
    }
    let mut upper: Vec<P> = Vec::new();
    for &p in pts.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], p) <= 0.0 {
            upper.pop();
        }
        upper.push(p);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// An obstacle in oracle form.
enum Solid {
    /// A convex polygon or a segment (2 points).
    Convex(Vec<P>),
    /// A disc.
    Disc(P, f64),
}

fn solids(obstacles: &[Obstacle]) -> Vec<Solid> {
    let mut out = Vec::new();
    for o in obstacles {
        match o {
            Obstacle::Wall { points, closed } => {
                let n = points.len();
                let count = if *closed { n } else { n - 1 };
                for i in 0..count {
                    out.push(Solid::Convex(vec![points[i], points[(i + 1) % n]]));
                }
            }
            Obstacle::Box { center, size, angle_deg } => {
                let (s, c) = angle_deg.to_radians().sin_cos();
                let (hx, hy) = (size[0] / 2.0, size[1] / 2.0);
                out.push(Solid::Convex(
                    [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
                        .iter()
                        .map(|&(x, y)| [center[0] + c * x - s * y, center[1] + s * x + c * y])
                        .collect(),
                ));
            }
            Obstacle::Circle { center, radius } => out.push(Solid::Disc(*center, *radius)),
            Obstacle::Polygon { points } => out.push(Solid::Convex(points.clone())),
        }
    }
    out
}

/// The robot's body at a pose, in oracle form.
enum Body {
    Polygon(Vec<P>),
    Disc(P, f64),
}

fn body(robot: &Robot, pose: Pose) -> Body {
    match &robot.config().footprint {
        sonarq_sim::Footprint::Polygon { .. } => Body::Polygon(robot.outline_at(pose)),
        sonarq_sim::Footprint::Disc { radius_m, center } => {
            let (x, y) = pose.transform_point(center[0], center[1]);
            Body::Disc([x, y], *radius_m)
        }
    }
}

/// Distance between a convex region (polygon, or segment `path` swept by a disc of radius `r`)
/// and every solid.
fn clearance(region: &[P], inflate: f64, world: &[Solid]) -> f64 {
    world
        .iter()
        .map(|s| match s {
            Solid::Convex(poly) => convex_distance(region, poly) - inflate,
            Solid::Disc(c, r) => point_convex_distance(*c, region) - r - inflate,
        })
        .fold(f64::INFINITY, f64::min)
}

fn body_clearance(b: &Body, world: &[Solid]) -> f64 {
    match b {
        Body::Polygon(poly) => clearance(poly, 0.0, world),
        Body::Disc(c, r) => clearance(&[*c, *c], *r, world),
    }
}

/// Clearance of the region swept by translating the body from `a` to `b`.
fn swept_clearance(a: &Body, b: &Body, world: &[Solid]) -> f64 {
    match (a, b) {
        (Body::Polygon(pa), Body::Polygon(pb)) => {
            clearance(&hull(pa.iter().chain(pb.iter()).copied().collect()), 0.0, world)
        }
        (Body::Disc(ca, r), Body::Disc(cb, _)) => clearance(&[*ca, *cb], *r, world),
        _ => unreachable!("the body kind does not change"),
    }
}

/// A world for the property: an 8 m square room with random obstacles inside.
fn arb_obstacle() -> impl Strategy<Value = Obstacle> {
    let pt = || (0.5..7.5f64, 0.5..7.5f64);
    prop_oneof![
        // A random wall segment.
        (pt(), pt())
            .prop_filter("non-degenerate", |(a, b)| (a.0 - b.0).hypot(a.1 - b.1) > 0.05)
            .prop_map(|(a, b)| Obstacle::Wall { points: vec![[a.0, a.1], [b.0, b.1]], closed: false }),
        // A 1 mm thin box.
        (pt(), 0.2..3.0f64, -180.0..180.0f64).prop_map(|(c, len, angle)| Obstacle::Box {
            center: [c.0, c.1],
            size: [len, 0.001],
            angle_deg: angle
        }),
        // An acute corner: two walls meeting at 3-30 degrees.
        (pt(), 0.3..2.5f64, -180.0..180.0f64, 3.0..30.0f64).prop_map(|(v, len, a, delta)| {
            let (a0, a1) = (a.to_radians(), (a + delta).to_radians());
            Obstacle::Wall {
                points: vec![
                    [v.0 + len * a0.cos(), v.1 + len * a0.sin()],
                    [v.0, v.1],
                    [v.0 + len * a1.cos(), v.1 + len * a1.sin()],
                ],
                closed: false,
            }
        }),
        // A pillar.
        (pt(), 0.02..0.5f64).prop_map(|(c, r)| Obstacle::Circle { center: [c.0, c.1], radius: r }),
    ]
}

fn arb_world() -> impl Strategy<Value = Vec<Obstacle>> {
    proptest::collection::vec(arb_obstacle(), 1..7).prop_map(|mut obs| {
        obs.push(Obstacle::Wall {
            points: vec![[0.0, 0.0], [8.0, 0.0], [8.0, 8.0], [0.0, 8.0]],
            closed: true,
        });
        obs
    })
}

fn arb_action() -> impl Strategy<Value = (f64, f64)> {
    prop_oneof![
        3 => prop_oneof![Just((0.0, 0.1)), Just((30.0, 0.1)), Just((-30.0, 0.1))],
        2 => (-180.0..180.0f64, -0.6..0.6f64),
        1 => (-180.0..180.0f64, Just(0.0)),
    ]
}

proptest! {
    // 96 cases keep the debug suite fast; `PROPTEST_CASES=5000` for a deeper run.
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(96),
        ..ProptestConfig::default()
    })]

    #[test]
    fn the_robot_never_ends_inside_or_passes_through_an_obstacle(
        obstacles in arb_world(),
        disc in any::<bool>(),
        seed in any::<u64>(),
        touch_first in any::<bool>(),
        actions in proptest::collection::vec(arb_action(), 1..30),
    ) {
        let world = World::new("random", obstacles.clone(), None).expect("valid random world");
        let robot = Robot::new(&if disc { RobotConfig::disc() } else { RobotConfig::p2dx() })
            .expect("preset");
        let oracle = solids(&obstacles);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let Ok(mut pose) = world.random_free_pose(&mut rng, &robot, 0.01) else {
            return Err(TestCaseError::reject("no free pose in this random world"));
        };
        if touch_first {
            // Start touching a wall: drive straight until the bumper fires.
            let m = motion::drive(&world, &robot, pose, 20.0, None);
            prop_assert!(m.bumped, "a closed 8 m room stops a 20 m drive");
            pose = m.pose;
        }
        let mut hint = None;
        for (turn_deg, forward_m) in actions {
            let start = body(&robot, pose);
            let c0 = body_clearance(&start, &oracle);
            prop_assert!(c0 > 0.0, "start clearance {c0}");
            let turned = motion::turn_in_place(&world, &robot, pose, turn_deg.to_radians(), hint);
            // Sample the rotation actually performed.
            let dphi = sonarq_sim::wrap_angle(turned.pose.theta - pose.theta);
            for k in 1..=64 {
                let p = Pose::new(pose.x, pose.y, pose.theta + dphi * f64::from(k) / 64.0);
                let c = body_clearance(&body(&robot, p), &oracle);
                prop_assert!(c > 1e-5, "rotation sample {k}/64 from {pose:?} by {dphi}: clearance {c}");
            }
            let mut end = turned;
            if !turned.bumped && forward_m != 0.0 {
                end = motion::drive(&world, &robot, turned.pose, forward_m, turned.clearance_m);
                let swept = swept_clearance(&body(&robot, turned.pose), &body(&robot, end.pose), &oracle);
                prop_assert!(
                    swept > 1e-5,
                    "translation from {:?} to {:?} sweeps through an obstacle (clearance {swept})",
                    turned.pose, end.pose
                );
                prop_assert!(end.distance_m <= forward_m.abs() + 1e-12);
                prop_assert!(end.bumped || (end.distance_m - forward_m.abs()).abs() < 1e-9);
            }
            let c = body_clearance(&body(&robot, end.pose), &oracle);
            prop_assert!(c >= MIN_CLEARANCE_M - 1e-5, "end clearance {c} at {:?}", end.pose);
            prop_assert!(
                (world.footprint_clearance(&robot, end.pose) - c).abs() < 1e-4,
                "rapier and the oracle agree on the clearance"
            );
            pose = end.pose;
            hint = end.clearance_m;
        }
    }
}

#[test]
fn a_1mm_thin_wall_stops_a_long_drive() {
    let world = World::new(
        "thin",
        vec![
            Obstacle::Wall { points: vec![[0.0, 0.0], [10.0, 0.0], [10.0, 4.0], [0.0, 4.0]], closed: true },
            Obstacle::Box { center: [5.0, 2.0], size: [0.001, 3.0], angle_deg: 0.0 },
        ],
        None,
    )
    .expect("valid");
    for preset in ["p2dx", "disc"] {
        let robot = Robot::new(&RobotConfig::preset(preset).expect("preset")).expect("robot");
        let m = motion::drive(&world, &robot, Pose::new(2.0, 2.0, 0.0), 6.0, None);
        assert!(m.bumped, "{preset}");
        assert!(m.pose.x < 5.0, "{preset}: stayed on the near side, at x = {}", m.pose.x);
        let front = if preset == "p2dx" { 0.18 } else { 0.25 };
        let want = 5.0 - 0.0005 - front - motion::CONTACT_SKIN_M;
        assert!((m.pose.x - want).abs() < 1e-4, "{preset}: stopped at {} (want {want})", m.pose.x);
    }
}

#[test]
fn a_wall_tip_inside_the_turning_circle_stops_the_turn() {
    // A thin wall whose tip is 1 cm above the p2dx's left side, inside its turning circle.
    let world = World::new(
        "tip",
        vec![
            Obstacle::Wall { points: vec![[-3.0, -3.0], [3.0, -3.0], [3.0, 3.0], [-3.0, 3.0]], closed: true },
            Obstacle::Wall { points: vec![[-0.1, 0.2], [-0.1, 2.0]], closed: false },
        ],
        None,
    )
    .expect("valid");
    let robot = Robot::new(&RobotConfig::p2dx()).expect("p2dx");
    let start = Pose::new(0.0, 0.0, 0.0);
    assert!((world.footprint_clearance(&robot, start) - 0.01).abs() < 1e-9);
    let m = motion::turn_in_place(&world, &robot, start, -std::f64::consts::PI, None);
    assert!(m.bumped, "the rear sweeps through the tip when turning right");
    assert!(world.footprint_clearance(&robot, m.pose) >= MIN_CLEARANCE_M);
    let oracle = solids(world.obstacles());
    let turned = sonarq_sim::wrap_angle(m.pose.theta);
    for k in 0..=200 {
        let p = Pose::new(0.0, 0.0, turned * f64::from(k) / 200.0);
        assert!(body_clearance(&body(&robot, p), &oracle) > 0.0, "sample {k}");
    }
}
