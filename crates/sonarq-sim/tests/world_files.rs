//! The shipped worlds and the TOML loader: every world loads, is closed, has a start pose free
//! for both robot presets and the promised clearances; malformed files give errors naming the
//! file, the line and the problem.

mod common;

use std::io::Write;
use std::sync::Arc;

use sonarq_sim::{Env, EnvConfig, FreeGrid, Obstacle, Robot, RobotConfig, SimError, World};

#[test]
fn at_least_the_six_promised_worlds_are_shipped_and_listed_in_the_readme() {
    let names: Vec<String> = common::shipped_worlds()
        .iter()
        .map(|p| p.file_name().expect("file").to_string_lossy().into_owned())
        .collect();
    for want in [
        "corridor.toml",
        "l_corridor.toml",
        "t_junction.toml",
        "ring.toml",
        "office.toml",
        "pillar_hall.toml",
    ] {
        assert!(names.iter().any(|n| n == want), "{want} is shipped: {names:?}");
    }
    let readme = std::fs::read_to_string(common::worlds_dir().join("README.md")).expect("worlds/README.md");
    for name in &names {
        assert!(readme.contains(&format!("`{name}`")), "worlds/README.md lists {name}");
    }
}

#[test]
fn every_shipped_world_has_a_start_pose_free_for_both_presets() {
    for path in common::shipped_worlds() {
        let world = Arc::new(World::load(&path).expect("loads"));
        let start = world.start().unwrap_or_else(|| panic!("{}: has a start pose", path.display()));
        for preset in ["p2dx", "disc"] {
            let robot = Robot::new(&RobotConfig::preset(preset).expect("preset")).expect("robot");
            world.check_start(&robot).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let clearance = world.footprint_clearance(&robot, start);
            assert!(clearance > 0.2, "{} {preset}: start clearance {clearance}", path.display());
            let config = EnvConfig { robot: robot.config().clone(), ..EnvConfig::default() };
            let env = Env::new(Arc::clone(&world), config, 0).expect("env on the shipped world");
            assert!(
                env.is_safe(env.readings()),
                "{} {preset}: the start is in the safe zone",
                path.display()
            );
        }
    }
}

#[test]
fn every_shipped_world_is_closed_around_its_start() {
    for path in common::shipped_worlds() {
        let world = World::load(&path).expect("loads");
        // A 10 cm grid: any gap wider than that in the walls would let the flood out.
        let fine = FreeGrid::compute(&world, 0.1);
        assert_eq!(fine.start_leaks(), Some(false), "{}: the robot cannot leave", path.display());
        assert!(world.free_grid().free_count() > 20, "{}: has free cells", path.display());
    }
}

/// Closest points between segments `[x1, y1, x2, y2]` that do not cross, and their distance.
fn closest(a: [f64; 4], b: [f64; 4]) -> (f64, [f64; 2], [f64; 2]) {
    fn project(p: [f64; 2], s: [f64; 4]) -> [f64; 2] {
        let (dx, dy) = (s[2] - s[0], s[3] - s[1]);
        let t = (((p[0] - s[0]) * dx + (p[1] - s[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
        [s[0] + t * dx, s[1] + t * dy]
    }
    let dist = |p: [f64; 2], q: [f64; 2]| (p[0] - q[0]).hypot(p[1] - q[1]);
    let mut best = (f64::INFINITY, [0.0; 2], [0.0; 2]);
    for (p, s) in [([a[0], a[1]], b), ([a[2], a[3]], b), ([b[0], b[1]], a), ([b[2], b[3]], a)] {
        let q = project(p, s);
        if dist(p, q) < best.0 {
            best = (dist(p, q), p, q);
        }
    }
    best
}

/// Distance between segments `[x1, y1, x2, y2]`.
fn segment_distance(a: [f64; 4], b: [f64; 4]) -> f64 {
    let cross =
        |o: [f64; 2], p: [f64; 2], q: [f64; 2]| (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0]);
    let (a0, a1, b0, b1) = ([a[0], a[1]], [a[2], a[3]], [b[0], b[1]], [b[2], b[3]]);
    let crosses = (cross(b0, b1, a0) > 0.0) != (cross(b0, b1, a1) > 0.0)
        && (cross(a0, a1, b0) > 0.0) != (cross(a0, a1, b1) > 0.0);
    if crosses { 0.0 } else { closest(a, b).0 }
}

#[test]
fn no_passage_in_a_shipped_world_is_narrower_than_a_doorway() {
    // Any two outline segments either touch (joined walls, furniture against a wall), face each
    // other across solid matter (two sides of a desk), or leave at least 0.9 m of free space.
    for path in common::shipped_worlds() {
        let world = World::load(&path).expect("loads");
        let segs = world.segments();
        for (i, &a) in segs.iter().enumerate() {
            for &b in &segs[i + 1..] {
                let d = segment_distance(a, b);
                if !(1e-9..0.9).contains(&d) {
                    continue;
                }
                let (_, p, q) = closest(a, b);
                let mid = [f64::midpoint(p[0], q[0]), f64::midpoint(p[1], q[1])];
                assert!(
                    world.point_clearance(mid[0], mid[1]) == 0.0,
                    "{}: a {d:.3} m passage between {a:?} and {b:?}",
                    path.display()
                );
            }
        }
    }
}

#[test]
fn the_default_corridor_is_a_loop_of_about_20_walls_at_least_1_2_m_wide() {
    let world = common::shipped("corridor.toml");
    assert!(world.segments().len() >= 20, "{} walls", world.segments().len());
    let [Obstacle::Wall { points: outer, closed: true }, Obstacle::Wall { points: inner, closed: true }] =
        world.obstacles()
    else {
        panic!("corridor.toml is two closed walls: {:?}", world.obstacles());
    };
    let ring = |pts: &[[f64; 2]]| -> Vec<[f64; 4]> {
        (0..pts.len())
            .map(|i| {
                let (a, b) = (pts[i], pts[(i + 1) % pts.len()]);
                [a[0], a[1], b[0], b[1]]
            })
            .collect()
    };
    let width = ring(outer)
        .iter()
        .flat_map(|&a| ring(inner).into_iter().map(move |b| segment_distance(a, b)))
        .fold(f64::INFINITY, f64::min);
    assert!(width >= 1.2, "narrowest corridor width {width} m");
    // A loop: the free region is one ring around the island, so it is much larger than a
    // straight corridor of the same bounds would be and has no cell inside the island.
    let grid = world.free_grid();
    let island = grid.cell_of(5.0, 4.0).expect("on the grid");
    assert!(!grid.is_free(island), "the island is not free space");
}

fn expect_parse_error(text: &str) -> (usize, String) {
    match World::from_toml_str(text, "bad.toml") {
        Err(SimError::Parse { file, line, message, .. }) => {
            assert_eq!(file, "bad.toml");
            (line, message)
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

fn expect_geometry_error(text: &str) -> (usize, String) {
    match World::from_toml_str(text, "bad.toml") {
        Err(e @ SimError::Geometry { .. }) => {
            let SimError::Geometry { file, line, message } = &e else { unreachable!() };
            assert_eq!(file, "bad.toml");
            assert!(e.to_string().starts_with(&format!("bad.toml:{line}:")), "{e}");
            (*line, message.clone())
        }
        other => panic!("expected a geometry error, got {other:?}"),
    }
}

const ROOM: &str = "[[wall]]\npoints = [[0, 0], [5, 0], [5, 5], [0, 5]]\nclosed = true\n";

#[test]
fn a_syntax_error_names_its_line() {
    let text = format!("name = \"x\"\n{ROOM}[[box]]\ncenter = [1, 1\nsize = [1, 1]\n");
    let (line, message) = expect_parse_error(&text);
    assert!((6..=7).contains(&line), "line {line}: {message}");
}

#[test]
fn an_unknown_key_names_its_line_and_the_key() {
    let text = format!("name = \"x\"\n{ROOM}[[circle]]\ncenter = [1, 1]\nradius = 0.2\ncolour = \"red\"\n");
    let (line, message) = expect_parse_error(&text);
    assert_eq!(line, 8, "{message}");
    assert!(message.contains("colour"), "{message}");
    let (line, message) = expect_parse_error("nmae = \"typo\"\n");
    assert_eq!(line, 1, "{message}");
}

#[test]
fn a_wrong_type_is_a_parse_error() {
    let (line, message) = expect_parse_error("[[circle]]\ncenter = [1, 1]\nradius = \"big\"\n");
    assert_eq!(line, 3, "{message}");
}

#[test]
fn degenerate_geometry_names_its_line_and_problem() {
    let cases: [(&str, &str); 10] = [
        ("[[wall]]\npoints = [[1, 1], [1, 1]]\n", "zero length"),
        ("[[wall]]\npoints = [[1, 1]]\n", "at least 2 points"),
        ("[[wall]]\npoints = [[0, 0], [1, 1]]\nclosed = true\n", "at least 3 points"),
        ("[[box]]\ncenter = [1, 1]\nsize = [0, 1]\n", "size must be positive"),
        ("[[box]]\ncenter = [1, 1]\nsize = [1, -2]\n", "size must be positive"),
        ("[[circle]]\ncenter = [1, 1]\nradius = 0\n", "radius must be positive"),
        ("[[polygon]]\npoints = [[0, 0], [1, 0]]\n", "at least 3 points"),
        ("[[polygon]]\npoints = [[0, 0], [1, 1], [1, 0], [0, 1]]\n", "cross"),
        ("[[circle]]\ncenter = [nan, 1]\nradius = 1\n", "non-finite"),
        ("[[wall]]\npoints = [[0, 0], [1e9, 0]]\n", "beyond"),
    ];
    for (item, want) in cases {
        let text = format!("name = \"x\"\n{ROOM}{item}");
        let (line, message) = expect_geometry_error(&text);
        assert_eq!(line, 5, "{item:?}: {message}");
        assert!(message.contains(want), "{item:?}: {message:?} should mention {want:?}");
    }
    let (_, message) = expect_geometry_error("[[polygon]]\npoints = [[0, 0], [1, 1], [2, 2]]\n");
    assert!(message.contains("zero area"), "{message}");
    let (_, message) = expect_geometry_error("name = \"empty\"\n");
    assert!(message.contains("no obstacles"), "{message}");
}

#[test]
fn a_start_inside_an_obstacle_is_rejected_with_the_start_line() {
    let text = format!("{ROOM}[[box]]\ncenter = [2, 2]\nsize = [1, 1]\n[start]\nx = 2.1\ny = 2.0\n");
    let (line, message) = expect_geometry_error(&text);
    assert_eq!(line, 7, "{message}");
    assert!(message.contains("start"), "{message}");
    let text = format!("{ROOM}[start]\nx = 2\ny = 2\ntheta_deg = inf\n");
    let (line, message) = expect_geometry_error(&text);
    assert_eq!(line, 4, "{message}");
}

#[test]
fn a_start_where_the_robot_overlaps_a_wall_is_rejected_by_the_env() {
    // The start point is free but 0.1 m from a wall: the p2dx (0.44 x 0.38 m) overlaps it.
    let text = format!("{ROOM}[start]\nx = 0.1\ny = 2.5\ntheta_deg = 0\n");
    let world = Arc::new(World::from_toml_str(&text, "tight.toml").expect("the point itself is free"));
    let err = Env::new(world, EnvConfig::default(), 0).expect_err("the footprint overlaps the wall");
    assert!(matches!(err, SimError::StartBlocked { line: 4, .. }), "{err:?}");
    let msg = err.to_string();
    assert!(msg.starts_with("tight.toml:4:"), "{msg}");
}

#[test]
fn load_dispatches_on_the_extension_and_names_missing_files() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("room.TOML");
    let mut f = std::fs::File::create(&path).expect("create");
    write!(f, "name = \"room\"\n{ROOM}").expect("write");
    drop(f);
    let world = World::load(&path).expect("upper-case extensions work too");
    assert_eq!(world.name(), "room");
    assert_eq!(world.source(), path.display().to_string());

    let err = World::load(dir.path().join("room.bmp")).expect_err("not a world format");
    assert!(matches!(err, SimError::UnsupportedFormat { .. }), "{err:?}");
    assert!(err.to_string().contains(".toml") && err.to_string().contains(".wld"), "{err}");
    let err = World::load(dir.path().join("room.wld")).expect_err("no such file");
    assert!(matches!(err, SimError::Io { .. }), "{err:?}");
    let err = World::load(dir.path().join("missing.toml")).expect_err("no such file");
    assert!(matches!(err, SimError::Io { .. }), "{err:?}");
    assert!(err.to_string().contains("missing.toml"), "{err}");
    let err = World::load(dir.path().join("noext")).expect_err("no extension");
    assert!(matches!(err, SimError::UnsupportedFormat { .. }), "{err:?}");
}

#[test]
fn a_world_without_a_name_takes_the_file_stem() {
    let world = World::from_toml_str(ROOM, "worlds/my_room.toml").expect("valid");
    assert_eq!(world.name(), "my_room");
}

#[test]
fn outline_segments_and_bounds_describe_the_world() {
    let world = common::shipped("pillar_hall.toml");
    let b = world.bounds();
    assert_eq!((b.min_x, b.min_y, b.max_x, b.max_y), (0.0, 0.0, 14.0, 10.0));
    // 4 walls + 6 circles drawn as 32-gons + 2 boxes.
    assert_eq!(world.segments().len(), 4 + 6 * 32 + 2 * 4);
}

#[test]
fn a_start_pose_outside_the_world_is_an_error_naming_the_pose() {
    let text = format!("{ROOM}[start]\nx = 500\ny = 500\n");
    let err = World::from_toml_str(&text, "far.toml").expect_err("the start is outside the room");
    assert!(matches!(err, SimError::StartOutside { line: 4, x: 500.0, y: 500.0, .. }), "{err:?}");
    let msg = err.to_string();
    assert!(msg.starts_with("far.toml:4:") && msg.contains("x = 500 m, y = 500 m"), "{msg}");
    assert!(msg.contains("outside the world's enclosed free space"), "{msg}");
}

#[test]
fn an_open_world_is_an_error_saying_it_must_be_closed() {
    let must_close = |err: &SimError| {
        let msg = err.to_string();
        assert!(matches!(err, SimError::NotClosed { .. }), "{err:?}");
        assert!(msg.contains("the world must be closed so the robot cannot leave"), "{msg}");
        msg
    };
    // One wall, with a start pose and without.
    let one_wall = "[[wall]]\npoints = [[0, 0], [4, 0]]\n";
    let err =
        World::from_toml_str(&format!("{one_wall}[start]\nx = 1\ny = 1\n"), "wall.toml").expect_err("open");
    let msg = must_close(&err);
    assert!(msg.starts_with("wall.toml:3:") && msg.contains("x = 1 m, y = 1 m"), "{msg}");
    let err = World::from_toml_str(one_wall, "wall.toml").expect_err("open without a start");
    assert!(must_close(&err).contains("no start pose"), "{err}");
    // A 1 m doorway to the outside.
    let door = "[[wall]]\npoints = [[3, 0], [5, 0], [5, 5], [0, 5], [0, 0], [2, 0]]\n[start]\nx = 1\ny = 1\n";
    must_close(&World::from_toml_str(door, "door.toml").expect_err("a doorway to the outside"));
    // A start within the bounds of a closed L-shaped corridor, but outside its walls.
    let l = "[[wall]]\npoints = [[0, 0], [6, 0], [6, 2], [2, 2], [2, 6], [0, 6]]\nclosed = true\n";
    must_close(
        &World::from_toml_str(&format!("{l}[start]\nx = 4\ny = 4\n"), "l.toml").expect_err("outside the L"),
    );
    World::from_toml_str(&format!("{l}[start]\nx = 1\ny = 4\n"), "l.toml").expect("inside the L");
    World::from_toml_str(l, "l.toml").expect("without a start, the L's inside is the free space");
}

#[test]
fn a_toml_world_of_16000_boxes_loads() {
    // Regression: every obstacle's line was counted from the start of the text, so loading took
    // time quadratic in the file (12.8 s for 16,000 boxes in release; now linear).
    use std::fmt::Write as _;
    let mut text = String::from("[start]\nx = -0.5\ny = -0.5\n");
    text.push_str("[[wall]]\npoints = [[-1, -1], [64, -1], [64, 64], [-1, 64]]\nclosed = true\n");
    for i in 0..16_000 {
        let (x, y) = (f64::from(i % 126) * 0.5, f64::from(i / 126) * 0.5);
        write!(text, "[[box]]\ncenter = [{x}, {y}]\nsize = [0.2, 0.2]\n").expect("write to a string");
    }
    let world = World::from_toml_str(&text, "boxes.toml").expect("loads");
    assert_eq!(world.obstacles().len(), 16_001);
    assert_eq!(world.collider_count(), 4 + 16_000, "the room's 4 wall segments and one collider per box");
    // A bad box after them is reported at its own line: 6 header lines, 3 per box.
    text.push_str("[[box]]\ncenter = [70, 70]\nsize = [0, 1]\n");
    let err = World::from_toml_str(&text, "boxes.toml").expect_err("a bad box");
    assert!(err.to_string().starts_with("boxes.toml:48007:"), "{err}");
}
