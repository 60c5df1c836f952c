//! The world importers (`.wld`, `.map`, ROS `.yaml`) on small hand-made files: counts, bounds,
//! start poses, and sonar readings equal to an independent ray/segment intersection against
//! the geometry each file describes (worked out by hand below, not read by the importers).
//! Every format also survives a round trip through the native TOML writer.

mod common;

use std::path::PathBuf;
use std::sync::Arc;

use sonarq_sim::{
    Env, EnvConfig, ImportOptions, Obstacle, Pose, Robot, RobotConfig, SonarArray, SonarConfig, World,
};

const TOL: f64 = 1e-4;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)
}

fn load(name: &str) -> World {
    World::load(data(name)).unwrap_or_else(|e| panic!("{name} loads: {e}"))
}

/// The four edges of the axis-aligned rectangle `[x0, x1] x [y0, y1]`.
fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<[f64; 4]> {
    vec![[x0, y0, x1, y0], [x1, y0, x1, y1], [x1, y1, x0, y1], [x0, y1, x0, y0]]
}

fn p2dx() -> Robot {
    Robot::new(&RobotConfig::preset("p2dx").expect("preset")).expect("robot")
}

/// Checks every single-ray sonar reading at each pose against `segs`.
fn check_sonar(world: &World, segs: &[[f64; 4]], poses: &[Pose]) {
    let robot = p2dx();
    let config = SonarConfig::single_ray();
    let mut sonar = SonarArray::new(&robot, &config).expect("sonar");
    let mut got = vec![0.0; sonar.len()];
    for &pose in poses {
        sonar.sense_exact(world, pose, &mut got);
        for (m, &g) in robot.sonars().iter().zip(&got) {
            let o = pose.transform_point(m.x_m, m.y_m);
            let a = pose.theta + m.heading_deg.to_radians();
            let want = common::ray_to_segments([o.0, o.1], [a.cos(), a.sin()], segs, config.max_range_m);
            assert!(
                (g - want).abs() < TOL,
                "{}: sonar at heading {} from {pose:?}: read {g}, geometry says {want}",
                world.source(),
                m.heading_deg
            );
        }
    }
}

fn room_poses() -> Vec<Pose> {
    vec![
        Pose::from_degrees(1.0, 2.0, 0.0),
        Pose::from_degrees(2.5, 1.0, 90.0),
        Pose::from_degrees(3.0, 3.1, 200.0),
        Pose::from_degrees(5.4, 0.8, 135.0),
        Pose::from_degrees(3.2, 2.0, -15.0),
    ]
}

fn assert_bounds(world: &World, want: [f64; 4]) {
    let b = world.bounds();
    let got = [b.min_x, b.min_y, b.max_x, b.max_y];
    assert!(got.iter().zip(&want).all(|(g, w)| (g - w).abs() < 1e-9), "{}: bounds {got:?}", world.source());
}

fn assert_start(world: &World, x: f64, y: f64, theta_deg: f64) {
    let s = world.start().unwrap_or_else(|| panic!("{} has a start", world.source()));
    assert!(
        (s.x - x).abs() < 1e-9 && (s.y - y).abs() < 1e-9 && (s.theta - theta_deg.to_radians()).abs() < 1e-9,
        "{}: start {s:?}",
        world.source()
    );
}

#[test]
fn wld_fixture_composes_nested_frames_and_reads_like_its_geometry() {
    let world = load("room.wld");
    assert_eq!(world.obstacles().len(), 8, "4 walls + the pillar's 4 lines");
    assert_eq!(world.segments().len(), 8);
    assert_bounds(&world, [0.0, 0.0, 6.0, 4.0]);
    assert_start(&world, 1.0, 2.0, 0.0);
    assert_eq!(world.name(), "room");
    let mut segs = rect(0.0, 0.0, 6.0, 4.0);
    segs.extend(rect(4.0, 1.5, 5.0, 2.5));
    check_sonar(&world, &segs, &room_poses());
}

#[test]
fn aria_map_fixture_merges_data_squares_and_keeps_cairns() {
    let world = load("room.map");
    assert_eq!(world.obstacles().len(), 6, "4 LINES + the 121 DATA squares merged into one box + the frame");
    assert!(matches!(world.obstacles()[4], Obstacle::Box { .. }));
    assert!(
        matches!(world.obstacles()[5], Obstacle::Wall { closed: true, .. }),
        "the frame along the bounds"
    );
    assert_eq!(world.segments().len(), 12);
    assert_bounds(&world, [0.0, 0.0, 6.0, 4.0]);
    assert_start(&world, 1.0, 2.0, 0.0);
    let goals: Vec<_> = world.points().iter().map(|p| (p.name.as_str(), p.pose.x, p.pose.y)).collect();
    assert_eq!(goals, vec![("Window", 3.0, 3.0)], "Goal cairns kept; forbidden lines are not obstacles");
    let mut segs = rect(0.0, 0.0, 6.0, 4.0);
    segs.extend(rect(3.95, 1.45, 5.05, 2.55));
    check_sonar(&world, &segs, &room_poses());
}

/// What the test grid holds (see `tests/data/room.pgm`): 0.5 m walls around `[0, 6] x [0, 4]`, the
/// pillar, and an unknown block in the top-left corner.
fn grid_segments(unknown_is_obstacle: bool) -> Vec<[f64; 4]> {
    let mut segs = rect(0.0, 0.0, 6.0, 4.0);
    segs.extend(rect(4.0, 1.5, 5.0, 2.5));
    if unknown_is_obstacle {
        segs.extend(rect(0.0, 3.5, 0.5, 4.0));
    }
    segs
}

#[test]
fn ros_grids_in_p5_p2_negated_and_png_give_the_same_world() {
    let p5 = load("room.yaml");
    assert!(p5.start().is_none(), "grids have no start pose");
    assert_bounds(&p5, [-0.5, -0.5, 6.5, 4.5]);
    // 0.5 m walls, pillar and unknown block as few boxes, plus the frame around the image.
    let boxes = p5.obstacles().iter().filter(|o| matches!(o, Obstacle::Box { .. })).count();
    assert_eq!(boxes, 6, "merged rectangles: 2 full rows of wall, 3 side strips, the pillar");
    assert_eq!(p5.segments().len(), 4 * 6 + 4);
    check_sonar(&p5, &grid_segments(true), &room_poses());
    let p2 = load("room_ascii.yaml");
    assert_eq!(p2.obstacles(), p5.obstacles(), "P2 with negate 1 = P5");
    let png_world = World::load(data("room_rotated.yaml")).expect("png loads");
    assert_eq!(png_world.obstacles().len(), p5.obstacles().len(), "the PNG holds the same cells");
}

#[test]
fn a_rotated_origin_turns_the_grid_about_the_origin() {
    // origin (2, 1), yaw 90°: grid-local (lx, ly) lands at (2 - ly, 1 + lx); the unrotated
    // world point (x, y) = (lx - 0.5, ly - 0.5) therefore lands at (1.5 - y, 1.5 + x).
    let world = load("room_rotated.yaml");
    let turn = |x: f64, y: f64| (1.5 - y, 1.5 + x);
    let segs: Vec<[f64; 4]> = grid_segments(true)
        .iter()
        .map(|s| {
            let (a, b) = (turn(s[0], s[1]), turn(s[2], s[3]));
            [a.0, a.1, b.0, b.1]
        })
        .collect();
    let poses: Vec<Pose> = room_poses()
        .iter()
        .map(|p| {
            let (x, y) = turn(p.x, p.y);
            Pose::new(x, y, p.theta + std::f64::consts::FRAC_PI_2)
        })
        .collect();
    check_sonar(&world, &segs, &poses);
    assert_bounds(&world, [-3.0, 1.0, 2.0, 8.0]);
}

#[test]
fn unknown_cells_are_obstacles_unless_asked_otherwise() {
    let strict = load("room.yaml");
    let lax =
        World::load_with(data("room.yaml"), ImportOptions { unknown_is_obstacle: false }).expect("loads");
    assert!(lax.obstacles().len() < strict.obstacles().len(), "no unknown block, no frame");
    assert!(!lax.obstacles().iter().any(|o| matches!(o, Obstacle::Wall { .. })), "no frame");
    check_sonar(&lax, &grid_segments(false), &room_poses());
    // Facing the corner block from below: 0.3 m away when unknown is an obstacle, else the wall.
    let o = [0.25, 3.0];
    assert!((strict.cast_ray(o, [0.0, 1.0], 5.0).expect("hit") - 0.5).abs() < TOL);
    assert!((lax.cast_ray(o, [0.0, 1.0], 5.0).expect("hit") - 1.0).abs() < TOL);
}

#[test]
fn a_grid_without_start_gets_a_seeded_random_free_pose_inside_the_room() {
    let world = Arc::new(load("room.yaml"));
    let pose_for = |seed| {
        let mut env = Env::new(world.clone(), EnvConfig::default(), seed).expect("env");
        env.reset().expect("a free pose exists");
        env.pose()
    };
    let a = pose_for(7);
    assert_eq!(a, pose_for(7), "same seed, same pose");
    assert_ne!(a, pose_for(8), "another seed, another pose");
    for seed in 0..20 {
        let p = pose_for(seed);
        assert!(p.x > 0.0 && p.x < 6.0 && p.y > 0.0 && p.y < 4.0, "inside the room: {p:?}");
        let in_pillar = p.x > 4.0 && p.x < 5.0 && p.y > 1.5 && p.y < 2.5;
        let in_unknown = p.x < 0.5 && p.y > 3.5;
        assert!(!in_pillar && !in_unknown, "in free space: {p:?}");
    }
}

#[test]
fn every_format_survives_a_round_trip_through_native_toml() {
    for name in ["room.wld", "room.map", "room.yaml", "room_ascii.yaml", "room_rotated.yaml"] {
        let world = load(name);
        let text = world.to_toml();
        let again =
            World::from_toml_str(&text, "again.toml").unwrap_or_else(|e| panic!("{name}: {e}\n{text}"));
        assert_eq!(again.obstacles(), world.obstacles(), "{name}: same obstacles, bit for bit");
        assert_eq!(again.segments(), world.segments(), "{name}: same segments");
        assert_eq!(again.name(), world.name());
        assert_eq!(again.points().len(), world.points().len());
        match (world.start(), again.start()) {
            (None, None) => {}
            (Some(a), Some(b)) => {
                assert!(
                    (a.x - b.x).abs() < 1e-12
                        && (a.y - b.y).abs() < 1e-12
                        && (a.theta - b.theta).abs() < 1e-12
                );
            }
            other => panic!("{name}: start poses differ: {other:?}"),
        }
    }
}

#[test]
fn bad_files_name_the_file_the_line_and_the_problem() {
    let dir = tempfile::tempdir().expect("tempdir");
    let write = |name: &str, bytes: &[u8]| {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).expect("write");
        p
    };
    let cases: Vec<(PathBuf, &[&str])> = vec![
        (write("a.wld", b"width 100\n0 0 10 ten\n"), &["a.wld:2:", "ten"]),
        (write("b.wld", b"push 0 0 0\npop\npop\n"), &["b.wld:3:", "pop"]),
        (write("c.map", b"2D-Map\nLINES\n0 0 1000\n"), &["c.map:3:", "4 numbers"]),
        (write("d.map", b"GIF89a"), &["d.map:1:", "2D-Map"]),
        (write("e.yaml", b"image: nothere.pgm\nresolution: 0.1\n"), &["e.yaml:1:", "nothere.pgm"]),
        (write("f.yaml", b"image: f.pgm\nresolution: -1\n"), &["f.yaml:2:", "resolution"]),
        (write("g.yaml", b"resolution: 0.1\n"), &["g.yaml", "image"]),
        (write("h.yaml", b"image: h.pgm\nresolution: 0.1\nmode: fuzzy\n"), &["h.yaml:3:", "mode"]),
    ];
    write("h.pgm", b"P5 1 1 255\n\x00");
    write("f.pgm", b"P5 1 1 255\n\x00");
    let i = write("i.yaml", b"image: i.pgm\nresolution: 0.1\n");
    write("i.pgm", b"P5\n# big\n100000 100000\n255\n");
    let j = write("j.yaml", b"image: j.pgm\nresolution: 0.1\n");
    write("j.pgm", b"P5\n3 3\n255\n\x00\x00");
    let mut cases = cases;
    cases.push((i, &["i.pgm:3:", "more than"]));
    cases.push((j, &["j.pgm", "truncated"]));
    for (path, needles) in cases {
        let msg = World::load(&path).expect_err("an error, not a world").to_string();
        for n in needles {
            assert!(msg.contains(n), "{}: {msg:?} should mention {n:?}", path.display());
        }
    }
}

#[test]
fn supported_extensions_are_listed_in_the_unsupported_format_error() {
    let msg = World::load("x.bmp").expect_err("unsupported").to_string();
    for ext in [".toml", ".wld", ".map", ".yaml", ".yml"] {
        assert!(msg.contains(ext), "{msg}");
    }
    let _ = common::worlds_dir();
}

#[test]
fn an_open_aria_map_is_closed_by_the_frame_along_its_bounds() {
    // A room whose bottom wall has a 2 m doorway to unmapped space: framed, it loads and the
    // robot cannot leave; the frame lies on the bounds, which do not move.
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("open.map");
    let lines = "0 0 2000 0\n4000 0 6000 0\n6000 0 6000 4000\n6000 4000 0 4000\n0 4000 0 0\n";
    std::fs::write(&path, format!("2D-Map\nCairn: RobotHome 3000 2000 0 \"\" ICON \"Home\"\nLINES\n{lines}"))
        .expect("write");
    let world = World::load(&path).expect("the frame closes it");
    assert_bounds(&world, [0.0, 0.0, 6.0, 4.0]);
    assert_eq!(world.free_grid().start_leaks(), Some(false));
    let frame = world.obstacles().last().expect("obstacles");
    assert!(matches!(frame, Obstacle::Wall { closed: true, points } if points.len() == 4), "{frame:?}");
    // Straight down through the doorway: the frame, 2 m below the start.
    let d = world.cast_ray([3.0, 2.0], [0.0, -1.0], 5.0).expect("the frame is hit");
    assert!((d - 2.0).abs() < TOL, "{d}");
}

#[test]
fn a_grid_whose_free_cells_reach_the_image_border_is_open_when_unknown_is_free() {
    // 10 x 10 free pixels with an occupied block in the middle: no wall encloses anything.
    let dir = tempfile::tempdir().expect("tempdir");
    let mut pgm = b"P5\n10 10\n255\n".to_vec();
    pgm.extend(
        (0..100).map(|i| if (3..7).contains(&(i % 10)) && (3..7).contains(&(i / 10)) { 0_u8 } else { 254 }),
    );
    std::fs::write(dir.path().join("open.pgm"), &pgm).expect("write");
    let yaml = dir.path().join("open.yaml");
    std::fs::write(&yaml, "image: open.pgm\nresolution: 0.5\n").expect("write");
    let framed = World::load(&yaml).expect("unknown as obstacle frames the image");
    assert!(framed.free_grid().free_count() > 0);
    let err = World::load_with(&yaml, ImportOptions { unknown_is_obstacle: false }).expect_err("open");
    let msg = err.to_string();
    assert!(msg.contains("open.yaml") && msg.contains("must be closed so the robot cannot leave"), "{msg}");
}
