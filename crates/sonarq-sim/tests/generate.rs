//! Generated worlds: one seed gives one world bit for bit; every kind and seed is closed,
//! connected and starts free for both robot presets; parameters are respected and bad ones
//! give errors naming the parameter, the value and the limit.

use std::sync::Arc;

use proptest::prelude::*;
use sonarq_sim::{
    Env, EnvConfig, FreeGrid, GenKind, GenParams, GenSpec, Robot, RobotConfig, SimError, World,
};

fn generate(kind: GenKind, seed: u64, params: &GenParams) -> World {
    World::generate(kind, seed, params).unwrap_or_else(|e| panic!("{kind} seed {seed} {params}: {e}"))
}

/// Every coverage cell inside the bounds whose centre is outside every obstacle belongs to the
/// region reachable from the start; returns how many there are.
fn assert_connected(world: &World) -> usize {
    let grid: &FreeGrid = world.free_grid();
    let b = world.bounds();
    let (nx, ny) = grid.dims();
    let mut free = 0;
    for i in 0..nx * ny {
        let (x, y) = grid.cell_center(i);
        let inside = x > b.min_x && x < b.max_x && y > b.min_y && y < b.max_y;
        if inside && world.point_clearance(x, y) > 1e-6 {
            free += 1;
            assert!(
                grid.is_free(i),
                "{}: free cell at ({x}, {y}) is not reachable from the start",
                world.name()
            );
        }
    }
    assert_eq!(free, grid.free_count(), "{}: the region is the free cells", world.name());
    assert!(free > 8, "{}: only {free} free cells", world.name());
    free
}

/// The start pose passes the check `Env::reset_random` makes of a random pose, for both
/// presets: the footprint keeps 5 cm from every obstacle and the noiseless readings are in the
/// safe zone.
fn assert_start_free(world: World) {
    let name = world.name().to_owned();
    let world = Arc::new(world);
    let start = world.start().expect("a generated world has a start pose");
    for preset in ["p2dx", "disc"] {
        let robot_config = RobotConfig::preset(preset).expect("preset");
        let robot = Robot::new(&robot_config).expect("robot");
        let clearance = world.footprint_clearance(&robot, start);
        assert!(clearance >= 0.05, "{name} ({preset}): start clearance {clearance}");
        let config = EnvConfig { robot: robot_config, ..EnvConfig::default() };
        let env =
            Env::new(Arc::clone(&world), config, 0).unwrap_or_else(|e| panic!("{name} ({preset}): {e}"));
        assert!(env.is_safe(env.readings()), "{name} ({preset}): start readings {:?}", env.readings());
    }
}

#[test]
fn one_seed_gives_the_same_world_and_other_seeds_other_worlds() {
    for kind in GenKind::ALL {
        let params = GenParams::new();
        let (a, b) = (generate(kind, 5, &params), generate(kind, 5, &params));
        assert_eq!(a.obstacles(), b.obstacles(), "{kind}");
        assert_eq!(a.segments(), b.segments(), "{kind}");
        assert_eq!(a.start(), b.start(), "{kind}");
        assert_eq!(a.name(), format!("gen:{kind}:5"));
        assert_eq!(a.source(), a.name());
        let c = generate(kind, 6, &params);
        assert_ne!(a.obstacles(), c.obstacles(), "{kind}: seeds 5 and 6 differ");
    }
}

/// FNV-1a of the obstacles' debug text (every f64 in its exact shortest form): no trigonometry,
/// so the same on every platform.
fn fingerprint(world: &World) -> u64 {
    format!("{:?}{:?}", world.obstacles(), world.start())
        .bytes()
        .fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

#[test]
fn generation_is_pinned_bit_for_bit() {
    // Each kind's seed-0 world pins the RNG stream and the layout: a change to either (or a
    // platform that drew differently) fails here.
    let pinned: [(GenKind, usize, u64); 4] = [
        (GenKind::Maze, 19, 7_787_900_545_114_774_719),
        (GenKind::Rooms, 20, 4_453_543_126_036_207_721),
        (GenKind::Hall, 18, 17_961_316_167_180_955_341),
        (GenKind::Network, 7, 5_774_741_317_543_943_101),
    ];
    let got: Vec<(GenKind, usize, u64)> = pinned
        .iter()
        .map(|&(kind, _, _)| {
            let world = generate(kind, 0, &GenParams::new());
            (kind, world.obstacles().len(), fingerprint(&world))
        })
        .collect();
    assert_eq!(got, pinned);
}

#[test]
fn every_kind_and_seed_is_closed_connected_and_starts_free() {
    for kind in GenKind::ALL {
        for seed in 0..20 {
            let world = generate(kind, seed, &GenParams::new());
            assert_connected(&world);
            assert_start_free(world);
        }
    }
}

#[test]
fn narrow_corridors_are_accepted_and_built() {
    for (kind, key) in [(GenKind::Maze, "width"), (GenKind::Network, "width")] {
        for seed in 0..5 {
            let world = generate(kind, seed, &GenParams::new().with(key, 1.4));
            assert_connected(&world);
            assert_start_free(world);
        }
    }
}

/// The narrowest free extent along x or y through any free coverage cell's centre (the sum of
/// the distances to the walls in opposite directions).
fn narrowest_passage_m(world: &World) -> f64 {
    let grid = world.free_grid();
    let extent = |x: f64, y: f64, dir: [f64; 2]| {
        let hit = |d: [f64; 2]| world.cast_ray([x, y], d, 1e3).unwrap_or(f64::INFINITY);
        hit(dir) + hit([-dir[0], -dir[1]])
    };
    grid.region_cells()
        .iter()
        .map(|&i| {
            let (x, y) = grid.cell_center(i);
            extent(x, y, [1.0, 0.0]).min(extent(x, y, [0.0, 1.0]))
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn corridors_are_exactly_as_wide_as_the_width_parameter() {
    for (kind, width) in
        [(GenKind::Maze, 1.4), (GenKind::Maze, 2.0), (GenKind::Maze, 3.3), (GenKind::Network, 1.7)]
    {
        for seed in 0..3 {
            let world = generate(kind, seed, &GenParams::new().with("width", width));
            let narrowest = narrowest_passage_m(&world);
            assert!(
                (narrowest - width).abs() < 1e-4,
                "{kind} seed {seed}: narrowest {narrowest}, width {width}"
            );
        }
    }
}

#[test]
fn counts_set_the_size_of_the_world() {
    let small = generate(GenKind::Maze, 1, &GenParams::new().with("cols", 2.0).with("rows", 2.0));
    let large = generate(GenKind::Maze, 1, &GenParams::new().with("cols", 12.0).with("rows", 9.0));
    let b = large.bounds();
    // 12 cells of 2 m plus 13 walls of 0.2 m.
    assert!((b.width() - 26.6).abs() < 1e-9 && (b.height() - 20.0).abs() < 1e-9, "{b:?}");
    assert!(large.free_grid().free_count() > 10 * small.free_grid().free_count());
    let hall = generate(GenKind::Hall, 2, &GenParams::new().with("count", 0.0));
    assert_eq!(hall.obstacles().len(), 4, "an empty hall is its four walls");
    let hall = generate(GenKind::Hall, 2, &GenParams::new().with("count", 10.0));
    assert_eq!(hall.obstacles().len(), 14, "ten pillars and boxes fit a 12 x 9 m hall");
}

fn config_error(kind: GenKind, params: &GenParams) -> (String, String, String) {
    match World::generate(kind, 0, params) {
        Err(SimError::Config { field, value, reason }) => (field, value, reason),
        other => panic!("{kind} {params}: expected a config error, got {other:?}"),
    }
}

#[test]
fn bad_parameters_give_errors_naming_parameter_value_and_limit() {
    let (field, value, reason) = config_error(GenKind::Maze, &GenParams::new().with("width", 0.5));
    assert_eq!((field.as_str(), value.as_str()), ("maze.width", "0.5"));
    assert!(reason.contains("[1, 5]"), "{reason}");
    let (field, _, reason) = config_error(GenKind::Maze, &GenParams::new().with("cols", 41.0));
    assert_eq!(field, "maze.cols");
    assert!(reason.contains("[2, 40]"), "{reason}");
    let (field, _, reason) = config_error(GenKind::Hall, &GenParams::new().with("count", 2.5));
    assert_eq!(field, "hall.count");
    assert!(reason.contains("whole number"), "{reason}");
    let (field, value, reason) = config_error(GenKind::Rooms, &GenParams::new().with("door", 3.5));
    assert_eq!((field.as_str(), value.as_str()), ("rooms.door", "3.5"));
    assert!(reason.contains("at most 3"), "{reason}");
    let (field, _, reason) = config_error(GenKind::Network, &GenParams::new().with("width", 4.8));
    assert_eq!(field, "network.width");
    assert!(reason.contains("at most 4.5"), "{reason}");
    let (field, _, reason) = config_error(GenKind::Hall, &GenParams::new().with("depth", 1.0));
    assert_eq!(field, "hall.depth");
    assert!(reason.contains("width, height, count"), "{reason}");
}

#[test]
fn a_spec_names_the_world_it_generates() {
    let spec: GenSpec = "gen:maze:3:width=1.4".parse().unwrap();
    let world = spec.generate().unwrap();
    assert_eq!(world.name(), "gen:maze:3:width=1.4");
    let same = World::generate(GenKind::Maze, 3, &GenParams::new().with("width", 1.4)).unwrap();
    assert_eq!(world.obstacles(), same.obstacles());
    let family = GenSpec::parse_family("gen:hall:0..3:count=5").unwrap();
    let names: Vec<String> = family.iter().map(|s| s.generate().unwrap().name().to_owned()).collect();
    assert_eq!(names, ["gen:hall:0:count=5", "gen:hall:1:count=5", "gen:hall:2:count=5"]);
}

fn kind_strategy() -> impl Strategy<Value = GenKind> {
    prop::sample::select(GenKind::ALL.to_vec())
}

/// Parameters within each kind's limits (sizes kept moderate so that a case stays fast).
fn params_strategy(kind: GenKind) -> BoxedStrategy<GenParams> {
    match kind {
        GenKind::Maze => (1.0..3.5_f64, 0.05..0.5_f64, 2..10_u32, 2..10_u32, 0.0..1.0_f64)
            .prop_map(|(w, t, c, r, l)| {
                GenParams::new()
                    .with("width", w)
                    .with("wall", t)
                    .with("cols", c.into())
                    .with("rows", r.into())
                    .with("loops", l)
            })
            .boxed(),
        GenKind::Rooms => (1..5_u32, 1..5_u32, 2.5..7.0_f64, 0.0..1.0_f64, 0..12_u32, 0.0..1.0_f64)
            .prop_map(|(c, r, size, door, boxes, extra)| {
                GenParams::new()
                    .with("cols", c.into())
                    .with("rows", r.into())
                    .with("size", size)
                    .with("door", 0.8 + door * (size - 1.8))
                    .with("boxes", boxes.into())
                    .with("extra", extra)
            })
            .boxed(),
        GenKind::Hall => (4.0..25.0_f64, 4.0..25.0_f64, 0..60_u32)
            .prop_map(|(w, h, n)| GenParams::new().with("width", w).with("height", h).with("count", n.into()))
            .boxed(),
        GenKind::Network => (2..7_u32, 2..7_u32, 2.0..9.0_f64, 0.0..1.0_f64, 0.0..1.0_f64)
            .prop_map(|(c, r, spacing, width, extra)| {
                GenParams::new()
                    .with("cols", c.into())
                    .with("rows", r.into())
                    .with("spacing", spacing)
                    .with("width", 1.0 + width * (spacing - 1.5).min(4.0))
                    .with("extra", extra)
            })
            .boxed(),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn any_seed_and_parameters_give_a_closed_connected_world_that_starts_free(
        (kind, params) in kind_strategy().prop_flat_map(|k| (Just(k), params_strategy(k))),
        seed in any::<u64>(),
    ) {
        let world = generate(kind, seed, &params);
        assert_connected(&world);
        let again = generate(kind, seed, &params);
        prop_assert_eq!(world.obstacles(), again.obstacles());
        assert_start_free(world);
    }

    #[test]
    fn a_spec_parses_back_from_its_text(
        (kind, params) in kind_strategy().prop_flat_map(|k| (Just(k), params_strategy(k))),
        seed in any::<u64>(),
    ) {
        let spec = GenSpec { kind, seed, params };
        let parsed: GenSpec = spec.to_string().parse().unwrap();
        prop_assert_eq!(parsed, spec);
    }
}
