//! `Env`: failure flags (bumper, danger zone), rewards, the recovery contract, errors on
//! misuse, resets and configuration validation.

mod common;

use std::sync::Arc;

use sonarq_sim::{
    Action, Env, EnvConfig, Footprint, Obstacle, Pose, RobotConfig, RunMetrics, SimError, SonarConfig,
    SonarMount, World,
};

fn disc_config() -> EnvConfig {
    EnvConfig { robot: RobotConfig::disc(), ..EnvConfig::default() }
}

#[test]
fn driving_at_a_wall_fails_in_the_danger_zone_before_the_bumper() {
    // The disc's +-10 deg sonars sit on its edge: the wall enters the 0.15 m danger zone while
    // the body is still clear, so the failure is a danger-zone one with a full 0.1 m move.
    let world = common::room(4.0, 3.0, Some(Pose::new(1.0, 1.5, 0.0)));
    let mut env = Env::new(world, disc_config(), 0).expect("env");
    let mut steps = 0;
    let outcome = loop {
        let o = env.step(0).expect("not failed yet");
        steps += 1;
        if o.failure {
            break o;
        }
        assert_eq!(o.reward, 0.0);
        assert!(env.readings().iter().all(|&r| r >= 0.15), "no failure means no reading under 0.15");
    };
    assert!(outcome.danger && !outcome.bumped, "{outcome:?}");
    assert_eq!(outcome.reward, -1.0);
    assert!((outcome.distance_m - 0.1).abs() < 1e-12);
    assert!(env.readings().iter().any(|&r| r < 0.15), "{:?}", env.readings());
    // The robot centre advanced 0.1 m per step: it stopped between 0.25 and 0.4 m of the wall.
    let gap = 4.0 - env.pose().x - 0.25;
    assert!(gap < 0.15 && gap > 0.0, "body-to-wall gap {gap} after {steps} steps");
}

#[test]
fn with_a_tiny_danger_zone_the_bumper_fires_and_the_move_is_cut_short() {
    let world = common::room(4.0, 3.0, Some(Pose::new(1.0, 1.5, 0.0)));
    let config = EnvConfig { danger_zone_m: 1e-4, safe_margin_m: 0.25, ..disc_config() };
    let mut env = Env::new(world, config, 0).expect("env");
    let outcome = loop {
        let o = env.step(0).expect("not failed yet");
        if o.failure {
            break o;
        }
    };
    assert!(outcome.bumped && outcome.failure, "{outcome:?}");
    assert!(outcome.distance_m < 0.1, "stopped at the contact: {outcome:?}");
    assert_eq!(outcome.reward, -1.0);
    let gap = 4.0 - env.pose().x - 0.25;
    assert!((gap - sonarq_sim::motion::CONTACT_SKIN_M).abs() < 1e-4, "stopped one skin short: gap {gap}");
}

#[test]
fn stepping_while_failed_needs_recovery_and_recovery_ends_in_the_safe_zone() {
    let world = common::shipped("corridor.toml");
    let mut env = Env::new(world, EnvConfig::default(), 3).expect("env");
    let mut recoveries = 0;
    for t in 0..3000 {
        let o = env.step(t % 3).expect("recovered env steps");
        if o.failure {
            assert!(env.is_failed());
            assert!(matches!(env.step(0), Err(SimError::NeedsRecovery)), "a failed env refuses to step");
            let r = env.recover().expect("recovers");
            assert!(!r.external_reset, "the rules suffice here");
            assert!(!env.is_failed());
            let x = env.readings();
            assert!(x.iter().all(|&r| r > 0.25), "every reading above the safe zone: {x:?}");
            assert!(x[2..=5].iter().all(|&r| r > 0.5), "front readings above the front clearance: {x:?}");
            recoveries += 1;
        }
    }
    assert!(recoveries > 10, "{recoveries} recoveries");
}

#[test]
fn recover_when_already_safe_does_nothing() {
    let world = common::shipped("corridor.toml");
    let mut env = Env::new(world, EnvConfig::default(), 0).expect("env");
    let before = env.pose();
    let r = env.recover().expect("nothing to do");
    assert_eq!((r.moves, r.external_reset), (0, false));
    assert_eq!(env.pose(), before);
}

#[test]
fn a_bump_the_sonars_cannot_see_still_moves_the_robot_away() {
    // A robot whose only sonar looks backwards drives into a post ahead-left: the bumper fires
    // while the readings look safe. Recovery backs off and turns away from the contact's side
    // anyway, so the same action does not bump again at once.
    let world = Arc::new(
        World::new(
            "post",
            vec![
                Obstacle::Wall { points: vec![[0.0, 0.0], [8.0, 0.0], [8.0, 6.0], [0.0, 6.0]], closed: true },
                Obstacle::Circle { center: [5.0, 3.15], radius: 0.05 },
            ],
            Some(Pose::new(4.0, 3.0, 0.0)),
        )
        .expect("valid"),
    );
    let robot = RobotConfig { sonars: vec![SonarMount::new(-0.2, 0.0, 180.0)], ..RobotConfig::p2dx() };
    let mut env = Env::new(world, EnvConfig { robot, ..EnvConfig::default() }, 0).expect("env");
    let o = loop {
        let o = env.step(0).expect("steps");
        if o.failure {
            break o;
        }
    };
    assert!(o.bumped && !o.danger, "{o:?} with readings {:?}", env.readings());
    assert!(env.is_safe(env.readings()), "the sonar sees nothing wrong");
    let before = env.pose();
    let r = env.recover().expect("recovers");
    assert_eq!(r.moves, 2, "backed off and turned: {r:?}");
    assert!(env.pose().x < before.x - 0.05, "backed off: {:?} -> {:?}", before, env.pose());
    assert!(env.pose().theta < before.theta - 0.4, "turned right, away from the contact on the left");
    let o = env.step(0).expect("steps");
    assert!(!o.failure, "heading away from the post now: {o:?}");
}

#[test]
fn out_of_range_actions_are_errors() {
    let world = common::shipped("corridor.toml");
    let mut env = Env::new(world, EnvConfig::default(), 0).expect("env");
    let err = env.step(3).expect_err("three actions");
    assert!(matches!(err, SimError::InvalidAction { action: 3, count: 3 }), "{err:?}");
    assert!(err.to_string().contains('3'), "{err}");
}

#[test]
fn custom_action_sets_are_executed_as_configured() {
    let world = common::room(6.0, 6.0, Some(Pose::new(3.0, 3.0, 0.0)));
    let config = EnvConfig { actions: vec![Action::new(90.0, 0.0), Action::new(0.0, -0.2)], ..disc_config() };
    let mut env = Env::new(world, config, 0).expect("env");
    assert_eq!(env.num_actions(), 2);
    env.step(0).expect("turn");
    assert!((env.pose().theta - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    let o = env.step(1).expect("reverse");
    assert!((o.distance_m - 0.2).abs() < 1e-12);
    assert!((env.pose().y - 2.8).abs() < 1e-12, "drove backwards along +y: {:?}", env.pose());
}

#[test]
fn a_zero_length_action_waits_in_place() {
    let world = common::room(6.0, 6.0, Some(Pose::new(3.0, 3.0, 0.5)));
    let config = EnvConfig { actions: vec![Action::new(0.0, 0.0), Action::new(0.0, 0.1)], ..disc_config() };
    let mut env = Env::new(world, config, 0).expect("a wait action is a valid action");
    let (start, readings) = (env.pose(), env.readings().to_vec());
    for _ in 0..100 {
        let o = env.step(0).expect("waiting in free space never fails");
        assert_eq!((o.reward, o.distance_m, o.failure, o.bumped), (0.0, 0.0, false, false));
    }
    assert_eq!(env.pose(), start, "the robot has not moved");
    assert_eq!(env.readings(), &readings[..], "nor have its readings");
    let o = env.step(1).expect("and it can drive on");
    assert!((o.distance_m - 0.1).abs() < 1e-12);
}

#[test]
fn set_pose_rejects_overlaps_and_non_finite_poses() {
    let world = common::room(4.0, 3.0, Some(Pose::new(1.0, 1.5, 0.0)));
    let mut env = Env::new(world, EnvConfig::default(), 0).expect("env");
    let err = env.set_pose(Pose::new(0.05, 1.5, 0.0)).expect_err("the body overlaps the wall");
    assert!(matches!(err, SimError::PoseBlocked { .. }), "{err:?}");
    assert!(env.set_pose(Pose::new(f64::NAN, 1.5, 0.0)).is_err());
    let readings = env.set_pose(Pose::new(2.0, 1.5, 7.0)).expect("free").to_vec();
    assert_eq!(readings, env.readings());
    assert!(env.pose().theta.abs() <= std::f64::consts::PI, "heading wrapped");
}

#[test]
fn reset_returns_to_the_start_and_reset_random_to_a_safe_free_pose() {
    let world = common::shipped("ring.toml");
    let mut env = Env::new(Arc::clone(&world), EnvConfig::default(), 5).expect("env");
    let start = world.start().expect("start");
    for _ in 0..50 {
        env.step(1).expect("steps");
        if env.is_failed() {
            env.recover().expect("recovers");
        }
    }
    env.reset().expect("reset");
    assert_eq!(env.pose(), start);
    for _ in 0..20 {
        let x = env.reset_random().expect("random reset").to_vec();
        assert!(env.is_safe(&x), "random poses are in the safe zone: {x:?}");
        let p = env.pose();
        let cell = world.free_grid().cell_of(p.x, p.y).expect("on the grid");
        assert!(world.free_grid().is_free(cell), "inside the ring corridor: {p:?}");
        let r = (p.x - 7.0).hypot(p.y - 7.0);
        assert!(r > 4.4 && r < 6.0, "between the island and the outer wall: r = {r}");
    }
}

#[test]
fn a_world_without_start_places_the_robot_at_a_seeded_random_pose() {
    let world = common::room(6.0, 5.0, None);
    let a = Env::new(Arc::clone(&world), EnvConfig::default(), 8).expect("env");
    let b = Env::new(Arc::clone(&world), EnvConfig::default(), 8).expect("env");
    let c = Env::new(world, EnvConfig::default(), 9).expect("env");
    assert_eq!(a.pose(), b.pose(), "same seed, same pose");
    assert_ne!(a.pose(), c.pose(), "another seed, another pose");
    assert!(a.is_safe(a.readings()));
}

#[test]
fn invalid_configurations_name_the_field_and_value() {
    let world = common::shipped("corridor.toml");
    let bad_polygon = RobotConfig {
        footprint: Footprint::Polygon { points: vec![[0.0, 0.0], [0.3, 0.0], [0.05, 0.05], [0.0, 0.3]] },
        ..RobotConfig::p2dx()
    };
    let cases: Vec<(EnvConfig, &str)> = vec![
        (EnvConfig { danger_zone_m: 0.0, ..EnvConfig::default() }, "danger_zone_m"),
        (EnvConfig { danger_zone_m: f64::NAN, ..EnvConfig::default() }, "danger_zone_m"),
        (EnvConfig { safe_margin_m: -0.1, ..EnvConfig::default() }, "safe_margin_m"),
        (EnvConfig { safe_margin_m: 6.0, ..EnvConfig::default() }, "safe_margin_m"),
        (EnvConfig { front_clearance_m: 5.0, ..EnvConfig::default() }, "front_clearance_m"),
        (EnvConfig { max_recovery_moves: 0, ..EnvConfig::default() }, "max_recovery_moves"),
        (EnvConfig { recovery_back_off_m: 0.0, ..EnvConfig::default() }, "recovery_back_off_m"),
        (EnvConfig { recovery_turn_deg: 0.0, ..EnvConfig::default() }, "recovery_turn_deg"),
        (EnvConfig { actions: vec![], ..EnvConfig::default() }, "actions"),
        (
            EnvConfig { actions: vec![Action::new(f64::INFINITY, 0.1)], ..EnvConfig::default() },
            "actions[0].turn_deg",
        ),
        (
            EnvConfig { sonar: SonarConfig { rays: 0, ..SonarConfig::default() }, ..EnvConfig::default() },
            "sonar.rays",
        ),
        (EnvConfig { robot: bad_polygon, ..EnvConfig::default() }, "robot.footprint.points"),
    ];
    for (config, field) in cases {
        let err = Env::new(Arc::clone(&world), config, 0).expect_err(field);
        let msg = err.to_string();
        assert!(matches!(err, SimError::Config { .. }), "{field}: {err:?}");
        assert!(msg.contains(field), "{field}: {msg}");
    }
}

#[test]
fn env_config_reads_from_toml_with_defaults_and_rejects_unknown_keys() {
    let config: EnvConfig = toml::from_str(
        r#"
danger_zone_m = 0.2
actions = [{ turn_deg = 0, forward_m = 0.1 }, { turn_deg = 45, forward_m = 0.05 }]
[robot]
preset = "disc"
[sonar]
rays = 3
reduction = "mean"
range_noise_const_m = 0.01
"#,
    )
    .expect("valid TOML config");
    assert_eq!(config.danger_zone_m, 0.2);
    assert_eq!(config.safe_margin_m, 0.10, "unset keys keep their defaults");
    assert_eq!(config.robot, RobotConfig::disc());
    assert_eq!(config.sonar.rays, 3);
    assert_eq!(config.actions.len(), 2);
    config.validate().expect("valid values");
    assert_eq!(toml::from_str::<EnvConfig>("").expect("empty"), EnvConfig::default());
    let err = toml::from_str::<EnvConfig>("danger_zone = 0.2").expect_err("unknown key");
    assert!(err.to_string().contains("danger_zone"), "{err}");
    let err = toml::from_str::<EnvConfig>("[sonar]\nrange = 4").expect_err("unknown sonar key");
    assert!(err.to_string().contains("range"), "{err}");
    let err = toml::from_str::<EnvConfig>("[robot]\npreset = \"roomba\"").expect_err("unknown preset");
    assert!(err.to_string().contains("roomba"), "{err}");
    let text = toml::to_string(&EnvConfig::default()).expect("serialises");
    assert_eq!(toml::from_str::<EnvConfig>(&text).expect("round trip"), EnvConfig::default());
}

#[test]
fn run_metrics_follow_the_env() {
    let world = common::shipped("corridor.toml");
    let mut env = Env::new(Arc::clone(&world), EnvConfig::default(), 2).expect("env");
    let mut metrics = RunMetrics::new(world);
    let mut rng = common::SplitMix(1);
    let (mut failures, mut bumps, mut distance) = (0, 0, 0.0);
    for _ in 0..2000 {
        let o = env.step(rng.below(3)).expect("steps");
        metrics.record_step(&o, env.pose());
        distance += o.distance_m;
        if o.failure {
            failures += 1;
            bumps += u64::from(o.bumped);
            let r = env.recover().expect("recovers");
            metrics.record_recovery(&r, env.pose());
        }
    }
    let s = metrics.summary();
    assert_eq!((s.steps, s.failures, s.collisions), (2000, failures, bumps));
    assert_eq!(s.failures, s.collisions + s.danger_zone);
    assert!((s.distance_m - distance).abs() < 1e-9);
    assert!((s.mean_distance_between_failures_m - distance / failures.max(1) as f64).abs() < 1e-9);
    assert!(s.coverage > 0.0 && s.coverage < 1.0, "coverage {}", s.coverage);
}

/// Every config of `cases` is refused by `Env::new` with a configuration error that names
/// `field = value` and the limit.
fn assert_refused(cases: Vec<(EnvConfig, &str, String)>) {
    let world = common::shipped("corridor.toml");
    for (config, field_value, limit) in cases {
        let err = Env::new(Arc::clone(&world), config, 0).expect_err(field_value);
        let msg = err.to_string();
        assert!(matches!(err, SimError::Config { .. }), "{field_value}: {err:?}");
        assert!(
            msg.contains(field_value) && msg.contains(&limit),
            "{msg:?} should name {field_value:?} and {limit:?}"
        );
    }
}

#[test]
fn recovery_moves_and_zones_are_bounded_and_the_error_names_field_value_and_limit() {
    use sonarq_sim::env::{MAX_RECOVERY_BACK_OFF_M, MAX_RECOVERY_MOVES, MAX_ZONE_M};
    let long_range = SonarConfig { max_range_m: 100.0, ..SonarConfig::default() };
    assert_refused(vec![
        (
            EnvConfig { recovery_back_off_m: 1e300, ..EnvConfig::default() },
            "recovery_back_off_m = 1000000000000000",
            format!("{MAX_RECOVERY_BACK_OFF_M}]"),
        ),
        (
            EnvConfig { recovery_back_off_m: 1.5, ..EnvConfig::default() },
            "recovery_back_off_m = 1.5",
            "1]".into(),
        ),
        (
            EnvConfig { recovery_turn_deg: 181.0, ..EnvConfig::default() },
            "recovery_turn_deg = 181",
            "180]".into(),
        ),
        (
            EnvConfig { danger_zone_m: 11.0, sonar: long_range, ..EnvConfig::default() },
            "danger_zone_m = 11",
            format!("{MAX_ZONE_M}]"),
        ),
        (
            EnvConfig { safe_margin_m: 1e9, ..EnvConfig::default() },
            "safe_margin_m = 1000000000",
            format!("{MAX_ZONE_M}]"),
        ),
        (
            EnvConfig { front_clearance_m: 1e9, ..EnvConfig::default() },
            "front_clearance_m = 1000000000",
            format!("{MAX_ZONE_M}]"),
        ),
        (
            EnvConfig { max_recovery_moves: usize::MAX, ..EnvConfig::default() },
            "max_recovery_moves",
            format!("{MAX_RECOVERY_MOVES}]"),
        ),
        (
            EnvConfig { actions: vec![Action::new(0.0, 101.0)], ..EnvConfig::default() },
            "actions[0].forward_m = 101",
            "100]".into(),
        ),
        (
            EnvConfig { actions: vec![Action::new(361.0, 0.1)], ..EnvConfig::default() },
            "actions[0].turn_deg = 361",
            "360]".into(),
        ),
    ]);
    // At the limits, the robot still runs and recovers.
    let edge = EnvConfig {
        recovery_back_off_m: MAX_RECOVERY_BACK_OFF_M,
        recovery_turn_deg: 180.0,
        ..EnvConfig::default()
    };
    let mut env = Env::new(common::shipped("corridor.toml"), edge, 0).expect("limits are accepted");
    let run = common::random_run(&mut env, 300, 1);
    assert!(run.failures > 0 && run.unsafe_after_recovery == 0, "{run:?}");
}

#[test]
fn sonar_noise_and_robot_sizes_are_bounded_and_the_error_names_field_value_and_limit() {
    use sonarq_sim::robot::{MAX_ROBOT_EXTENT_M, MAX_SONARS};
    use sonarq_sim::sonar::{
        MAX_ANGLE_NOISE_DEG, MAX_RANGE_M, MAX_RANGE_NOISE_CONST_M, MAX_RANGE_NOISE_PROPORTIONAL,
    };
    let sonar = |s: SonarConfig| EnvConfig { sonar: s, ..EnvConfig::default() };
    let robot = |r: RobotConfig| EnvConfig { robot: r, ..EnvConfig::default() };
    let disc = |radius_m: f64| RobotConfig {
        footprint: Footprint::Disc { radius_m, center: [0.0, 0.0] },
        ..RobotConfig::disc()
    };
    let sonars = |mounts: Vec<SonarMount>| RobotConfig { sonars: mounts, ..RobotConfig::disc() };
    assert_refused(vec![
        (
            sonar(SonarConfig { angle_noise_deg: 1e9, ..SonarConfig::default() }),
            "sonar.angle_noise_deg = 1000000000",
            format!("{MAX_ANGLE_NOISE_DEG}]"),
        ),
        (
            sonar(SonarConfig { range_noise_const_m: 1e300, ..SonarConfig::default() }),
            "sonar.range_noise_const_m = 1000000000000000",
            format!("{MAX_RANGE_NOISE_CONST_M}]"),
        ),
        (
            sonar(SonarConfig { range_noise_proportional: 11.0, ..SonarConfig::default() }),
            "sonar.range_noise_proportional = 11",
            format!("{MAX_RANGE_NOISE_PROPORTIONAL}]"),
        ),
        (
            sonar(SonarConfig { max_range_m: 1e5, ..SonarConfig::default() }),
            "sonar.max_range_m = 100000",
            format!("{MAX_RANGE_M}]"),
        ),
        (robot(disc(1e9)), "robot.footprint.radius_m = 1000000000", format!("{MAX_ROBOT_EXTENT_M}]")),
        (
            robot(sonars(vec![SonarMount::new(0.0, 0.0, 0.0); MAX_SONARS + 1])),
            "robot.sonars",
            format!("at most {MAX_SONARS} sonars"),
        ),
        (
            robot(sonars(vec![SonarMount::new(1e6, 0.0, 0.0)])),
            "robot.sonars[0].x_m = 1000000",
            format!("{MAX_ROBOT_EXTENT_M}]"),
        ),
    ]);
}

#[test]
fn a_vec_env_beyond_its_limit_is_refused_before_anything_is_allocated() {
    use sonarq_sim::vec_env::MAX_ENVS;
    let world = common::shipped("corridor.toml");
    let err = sonarq_sim::VecEnv::new(&world, &EnvConfig::default(), 1 << 40, 0).expect_err("too many");
    let msg = err.to_string();
    assert!(msg.contains("count = 1099511627776") && msg.contains(&MAX_ENVS.to_string()), "{msg}");
}
