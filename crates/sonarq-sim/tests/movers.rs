//! Moving obstacles (issue 20): the `[[mover]]` TOML tables and their errors, sonars that see
//! movers, motion that cannot pass through them, a mover that runs into a waiting robot, the
//! paths, wandering in free space, determinism and the state round trip.

use std::sync::Arc;

use proptest::prelude::*;
use sonarq_sim::{
    Action, Env, EnvConfig, Mover, MoverMode, MoverShape, Pose, RobotConfig, RunMetrics, SimError, World,
};

/// A closed 10 m × 4 m room with the robot at (1, 2) facing +x, and `movers` (TOML tables).
fn room_toml(movers: &str) -> String {
    format!(
        "name = \"room\"\n[start]\nx = 1.0\ny = 2.0\ntheta_deg = 0\n\
         [[wall]]\npoints = [[0, 0], [10, 0], [10, 4], [0, 4]]\nclosed = true\n{movers}"
    )
}

fn room(movers: &str) -> Arc<World> {
    Arc::new(World::from_toml_str(&room_toml(movers), "room.toml").expect("the room loads"))
}

fn load_error(movers: &str) -> String {
    World::from_toml_str(&room_toml(movers), "room.toml").expect_err("refused").to_string()
}

/// The disc robot, whose sonars sit on its edge; `actions` replace the paper's three.
fn disc(actions: Vec<Action>) -> EnvConfig {
    EnvConfig { robot: RobotConfig::disc(), actions, ..EnvConfig::default() }
}

const WAIT: Action = Action::new(0.0, 0.0);

#[test]
fn movers_load_from_toml_with_their_shapes_modes_and_defaults_and_write_back() {
    let world = room(
        "[[mover]]\ncircle = { radius = 0.3 }\nwaypoints = [[3, 1], [6, 1]]\nspeed_mps = 0.3\nmode = \"bounce\"\n\
         [[mover]]\nbox = { size = [0.6, 0.4] }\nwaypoints = [[8, 3], [8, 1], [5, 3]]\nspeed_mps = 0.5\n\
         [[mover]]\ncircle = { radius = 0.2 }\nwaypoints = [[5, 2]]\nspeed_mps = 0.4\nmode = \"wander\"\n",
    );
    let m = world.movers();
    assert_eq!(m.len(), 3);
    assert_eq!(m[0].shape, MoverShape::Circle { radius: 0.3 });
    assert_eq!((m[0].mode, m[0].speed_mps), (MoverMode::Bounce, 0.3));
    assert_eq!(m[1].shape, MoverShape::Box { size: [0.6, 0.4] });
    assert_eq!(m[1].mode, MoverMode::Loop, "loop is the default mode");
    assert_eq!(m[2].mode, MoverMode::Wander);
    let again =
        World::from_toml_str(&sonarq_sim::formats::toml::write(&world), "again.toml").expect("reloads");
    assert_eq!(again.movers(), world.movers(), "the TOML writer keeps every mover bit for bit");
    let rebuilt = World::from_definition(world.definition()).expect("rebuilds");
    assert_eq!(rebuilt.movers(), world.movers(), "a WorldDef carries the movers");
}

#[test]
fn bad_movers_are_refused_naming_line_field_value_and_limit() {
    let cases = [
        ("[[mover]]\nwaypoints = [[3, 1]]\nspeed_mps = 0.3\n", "room.toml:9: mover 1: a mover needs a shape"),
        (
            "[[mover]]\ncircle = { radius = 0.3 }\nbox = { size = [1, 1] }\nwaypoints = [[3, 1]]\nspeed_mps = 0.3\n",
            "not both",
        ),
        (
            "[[mover]]\ncircle = { radius = 0.3 }\nwaypoints = [[3, 1]]\nspeed_mps = 11\n",
            "room.toml:9: mover 1: speed_mps = 11 is outside [0, 10]",
        ),
        (
            "[[mover]]\ncircle = { radius = -1 }\nwaypoints = [[3, 1]]\nspeed_mps = 1\n",
            "circle.radius = -1 is outside (0, 10]",
        ),
        (
            "[[mover]]\nbox = { size = [1, 0] }\nwaypoints = [[3, 1]]\nspeed_mps = 1\n",
            "box.size[1] = 0 is outside (0, 10]",
        ),
        ("[[mover]]\ncircle = { radius = 0.3 }\nwaypoints = []\nspeed_mps = 1\n", "waypoints has 0 points"),
        (
            "[[mover]]\ncircle = { radius = 0.3 }\nwaypoints = [[3, 1], [4, 1]]\nspeed_mps = 1\nmode = \"wander\"\n",
            "a wanderer takes exactly 1",
        ),
        (
            "[[mover]]\ncircle = { radius = 0.3 }\nwaypoints = [[3, 1], [3, 5]]\nspeed_mps = 1\n",
            "the mover from [3.0, 1.0] to [3.0, 5.0] comes 0.0000 m from a static obstacle",
        ),
        (
            "[[mover]]\ncircle = { radius = 0.3 }\nwaypoints = [[3, 0.2]]\nspeed_mps = 1\n",
            "the mover at [3.0, 0.2]",
        ),
        (
            "[[mover]]\ncircle = { radius = 0.3 }\nwaypoints = [[3, 1]]\nspeed_mps = 1\nmode = \"zigzag\"\n",
            "zigzag",
        ),
        ("[[mover]]\ncircle = { radius = 0.3 }\nwaypoints = [[3, 1]]\nspeed_mps = 1\nspin = 2\n", "spin"),
    ];
    for (movers, want) in cases {
        let e = load_error(movers);
        assert!(e.contains(want), "{movers:?}: {e:?} should contain {want:?}");
    }
    let second = load_error(
        "[[mover]]\ncircle = { radius = 0.3 }\nwaypoints = [[3, 1]]\nspeed_mps = 1\n\
         [[mover]]\ncircle = { radius = 0.3 }\nwaypoints = [[3, 1]]\nspeed_mps = 1e9\n",
    );
    assert!(second.starts_with("room.toml:13: mover 2: speed_mps"), "{second}");
    let in_memory = World::from_toml_str(&room_toml(""), "r.toml").expect("room").with_movers(vec![Mover {
        shape: MoverShape::Circle { radius: 0.3 },
        waypoints: vec![[f64::NAN, 1.0]],
        speed_mps: 1.0,
        mode: MoverMode::Loop,
    }]);
    let e = in_memory.expect_err("NaN refused").to_string();
    assert!(e.contains("waypoints[0][0] = NaN"), "{e}");
}

#[test]
fn a_start_pose_on_a_mover_is_refused() {
    let world = room("[[mover]]\ncircle = { radius = 0.3 }\nwaypoints = [[1.2, 2]]\nspeed_mps = 0\n");
    let e = Env::new(world, disc(vec![WAIT]), 0).expect_err("blocked start").to_string();
    assert!(e.contains("from a mover at its start"), "{e}");
}

#[test]
fn the_sonars_see_a_mover_as_they_see_the_same_static_disc() {
    let mover = room("[[mover]]\ncircle = { radius = 0.5 }\nwaypoints = [[4, 2]]\nspeed_mps = 0\n");
    let disc_obstacle = room("[[circle]]\ncenter = [4, 2]\nradius = 0.5\n");
    let bare = Env::new(room(""), disc(vec![WAIT]), 0).expect("env");
    for caster in [sonarq_sim::Caster::Scan, sonarq_sim::Caster::QueryPipeline] {
        let mut config = disc(vec![WAIT]);
        config.sonar.caster = caster;
        let with = Env::new(Arc::clone(&mover), config.clone(), 0).expect("env");
        let fixed = Env::new(Arc::clone(&disc_obstacle), config, 0).expect("env");
        for (i, (a, b)) in with.readings().iter().zip(fixed.readings()).enumerate() {
            assert!((a - b).abs() < 1e-5, "{caster:?} sonar {i}: mover {a} vs static disc {b}");
        }
        // The ±10° sonars sit on the disc's edge near x = 1.25; the mover's near side is at 3.5.
        let front = with.readings()[3].min(with.readings()[4]);
        assert!(front > 2.2 && front < 2.3, "{caster:?}: front reading {front}");
        assert!(
            bare.readings()[3] > 8.0 - 1e-9 || bare.readings()[3] >= 5.0 - 1e-9,
            "no echo ahead without it"
        );
    }
}

#[test]
fn the_robot_cannot_drive_through_a_mover_however_long_the_step() {
    let world = room("[[mover]]\nbox = { size = [0.2, 3.0] }\nwaypoints = [[5, 2]]\nspeed_mps = 0\n");
    let mut env = Env::new(world, disc(vec![Action::new(0.0, 8.0)]), 0).expect("env");
    let o = env.step(0).expect("step");
    assert!(o.failure && o.bumped && !o.mover_collision, "the robot ran into it: {o:?}");
    let gap = 4.9 - (env.pose().x + 0.25);
    assert!(gap > 0.0 && gap < 2e-3, "stopped one skin short of the box: gap {gap}");
    let mut env = Env::new(env.world().clone(), disc(vec![Action::new(0.0, -0.5), Action::new(0.0, 8.0)]), 0)
        .expect("env");
    env.set_pose(Pose::new(6.0, 2.0, std::f64::consts::PI)).expect("free pose beyond the box");
    let o = env.step(1).expect("step");
    assert!(o.bumped && env.pose().x - 0.25 > 5.1, "stopped on its own side coming back: {:?}", env.pose());
}

#[test]
fn a_mover_running_into_a_waiting_robot_is_one_mover_collision() {
    // 1 m a step: clear of the danger zone two steps in, touching the robot on the third.
    let world =
        room("[[mover]]\ncircle = { radius = 0.3 }\nwaypoints = [[4, 2], [1, 2.5]]\nspeed_mps = 10\n");
    let mut env = Env::new(Arc::clone(&world), disc(vec![WAIT]), 0).expect("env");
    let mut metrics = RunMetrics::new(world);
    let mut steps = 0;
    let outcome = loop {
        let o = env.step(0).expect("step");
        metrics.record_step(&o, env.pose());
        if o.failure {
            break o;
        }
        assert!(steps < 3, "the mover reaches the robot on the third step");
        steps += 1;
    };
    assert!(outcome.mover_collision && outcome.bumped && outcome.reward == -1.0, "{outcome:?}");
    assert_eq!(env.pose(), Pose::new(1.0, 2.0, 0.0), "the waiting robot did not move");
    let m = env.mover_positions()[0];
    let gap = (m[0] - 1.0).hypot(m[1] - 2.0) - 0.55;
    assert!((0.0..2e-3).contains(&gap), "the mover stopped at the robot's skin: gap {gap}");
    let s = metrics.summary();
    assert_eq!((s.failures, s.collisions, s.mover_collisions), (1, 1, 1), "{s:?}");
    assert!(matches!(env.step(0), Err(SimError::NeedsRecovery)));
    env.recover().expect("recovers");
    assert!(env.is_safe(env.readings()), "recovery moved the robot away from the mover");
}

#[test]
fn movers_run_their_paths_at_speed_times_step_s() {
    let world = room(
        "[[mover]]\ncircle = { radius = 0.2 }\nwaypoints = [[3, 1], [6, 1]]\nspeed_mps = 0.5\nmode = \"bounce\"\n\
         [[mover]]\ncircle = { radius = 0.2 }\nwaypoints = [[3, 3], [6, 3], [6, 2]]\nspeed_mps = 0.5\n",
    );
    let config = EnvConfig { step_s: 0.2, ..disc(vec![WAIT]) };
    let mut env = Env::new(world, config, 0).expect("env");
    let mut at = Vec::new();
    for _ in 0..80 {
        env.step(0).expect("waiting never fails here");
        at.push(env.mover_positions());
    }
    // 0.1 m a step: the bouncer reaches x = 6 after 30 steps and is back at 3 after 60.
    let close = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9;
    assert!(close(at[29][0], [6.0, 1.0]) && close(at[59][0], [3.0, 1.0]), "{:?} {:?}", at[29][0], at[59][0]);
    assert!(close(at[69][0], [4.0, 1.0]), "and out again: {:?}", at[69][0]);
    // The loop: 3 m, 1 m, then the closing leg (√10 m) back to (3, 3).
    assert!(close(at[39][1], [6.0, 2.0]), "{:?}", at[39][1]);
    let lap = 40 + (10f64.sqrt() / 0.1).ceil() as usize;
    let again = at[lap - 1][1];
    assert!(again[1] == 3.0 && again[0] > 3.0 && again[0] < 3.1, "round again on the first leg: {again:?}");
    env.reset().expect("reset");
    assert_eq!(env.mover_positions(), vec![[3.0, 1.0], [3.0, 3.0]], "a reset puts the movers back");
}

fn wander_world() -> Arc<World> {
    room(
        "[[circle]]\ncenter = [5, 2]\nradius = 0.6\n\
         [[mover]]\ncircle = { radius = 0.25 }\nwaypoints = [[3, 1]]\nspeed_mps = 1.5\nmode = \"wander\"\n\
         [[mover]]\nbox = { size = [0.5, 0.3] }\nwaypoints = [[8, 3]]\nspeed_mps = 1.5\nmode = \"wander\"\n",
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]
    #[test]
    fn wanderers_stay_in_free_space(seed in 0u64..1_000_000) {
        let world = wander_world();
        let mut env = Env::new(Arc::clone(&world), disc(vec![WAIT, Action::new(25.0, 0.1)]), seed).expect("env");
        for t in 0..300 {
            if env.step(t % 2).expect("step").failure {
                env.recover().expect("recovers");
            }
            for (m, p) in world.movers().iter().zip(env.mover_positions()) {
                let probes: Vec<[f64; 2]> = match m.shape {
                    MoverShape::Circle { radius } => {
                        let clear = world.point_clearance(p[0], p[1]) - radius;
                        prop_assert!(clear > 0.0, "the disc at {p:?} touches an obstacle ({clear} m)");
                        vec![p]
                    }
                    MoverShape::Box { size: [w, h] } => (0..9)
                        .map(|k| [p[0] + w / 2.0 * f64::from(k % 3 - 1), p[1] + h / 2.0 * f64::from(k / 3 - 1)])
                        .collect(),
                };
                for q in probes {
                    prop_assert!(world.point_clearance(q[0], q[1]) > 0.0, "{q:?} of the mover at {p:?} is in a solid");
                    prop_assert!(q[0] > 0.0 && q[0] < 10.0 && q[1] > 0.0 && q[1] < 4.0, "{q:?} left the room");
                }
            }
        }
    }
}

#[test]
fn wanderers_are_exact_per_seed_and_keep_the_robots_stream() {
    let run = |seed: u64| {
        let mut env = Env::new(wander_world(), disc(crate_actions()), seed).expect("env");
        let mut trace = Vec::new();
        for t in 0..400 {
            let o = env.step(t % 3).expect("step");
            if o.failure {
                env.recover().expect("recovers");
            }
            trace.extend(env.mover_positions().iter().flatten().map(|v| v.to_bits()));
            trace.extend(env.readings().iter().map(|v| v.to_bits()));
        }
        trace
    };
    assert_eq!(run(3), run(3), "the same seed, bit for bit");
    assert_ne!(run(3), run(4), "another seed, another walk");
    let noisy = EnvConfig {
        sonar: sonarq_sim::SonarConfig { range_noise_const_m: 0.01, ..Default::default() },
        ..disc(vec![WAIT])
    };
    let mut with = Env::new(wander_world(), noisy.clone(), 9).expect("env");
    let mut without = Env::new(room(""), noisy, 9).expect("env");
    with.step(0).expect("step");
    without.step(0).expect("step");
    let draw = |e: &Env| serde_json::to_value(e.state()).expect("json")["rng"].clone();
    assert_eq!(draw(&with), draw(&without), "wanderers draw from their own stream, not the env's");
}

fn crate_actions() -> Vec<Action> {
    sonarq_sim::default_actions()
}

#[test]
fn a_restored_state_continues_the_movers_bit_for_bit() {
    let world = wander_world();
    let mut a = Env::new(Arc::clone(&world), disc(crate_actions()), 5).expect("env");
    for t in 0..57 {
        if a.step(t % 3).expect("step").failure {
            a.recover().expect("recovers");
        }
    }
    // (JSON has no infinity for the no-echo rays; the bindings pickle states as CBOR.)
    let state = a.state();
    let mut b = Env::new(world, disc(crate_actions()), 99).expect("env");
    b.step(1).expect("a different history before the restore");
    b.set_state(state).expect("restores");
    assert_eq!(b.mover_positions(), a.mover_positions());
    for t in 0..200 {
        let (x, y) = (a.step(t % 3).expect("a"), b.step(t % 3).expect("b"));
        assert_eq!(x, y, "step {t}");
        if x.failure {
            assert_eq!(a.recover().expect("a"), b.recover().expect("b"));
        }
        assert_eq!(a.mover_positions(), b.mover_positions(), "step {t}");
    }
    let mut other = Env::new(room(""), disc(crate_actions()), 0).expect("env");
    let e = other.set_state(a.state()).expect_err("a state with movers does not fit a world without");
    assert!(e.to_string().contains("movers"), "{e}");
}
