//! Issue 14: a robot pinned at a wall or doorway jamb failed on nearly every step, because each
//! recovery passed after one back-off and the recovery's move limit never tripped (an eval had
//! 9,904 failures and 0 external resets). The failure-loop escape (`EnvConfig::escape`) breaks
//! such loops: a scripted manoeuvre after K failures within D metres of policy driving, a random
//! free pose at the 3rd escape within D.

mod common;

use std::sync::Arc;

use proptest::prelude::*;
use sonarq_sim::{
    Env, EnvConfig, EscapeConfig, MetricsSummary, Pose, RecoveryOutcome, RunMetrics, SimError, SonarConfig,
    World,
};

/// A 5 x 4 m room split by a wall at x = 2.5 with a 0.8 m doorway (y 1.6 to 2.4).
const DOORWAY: &str = include_str!("data/doorway.toml");

/// Facing the lower jamb of the doorway, 0.5 m from it.
const AT_THE_JAMB: Pose = Pose::new(2.0, 1.3, 0.0);

fn doorway() -> Arc<World> {
    Arc::new(World::from_toml_str(DOORWAY, "doorway.toml").expect("valid world"))
}

fn escape(escape: EscapeConfig) -> EnvConfig {
    EnvConfig { escape: EscapeConfig { enabled: true, ..escape }, ..EnvConfig::default() }
}

/// A policy that pins the robot: steer towards the nearer side (the sum of the two left
/// readings against the two right ones), as a Q table gone wrong near a wall does.
fn wall_seeker(readings: &[f64]) -> usize {
    if readings[0] + readings[1] < readings[6] + readings[7] { 1 } else { 2 }
}

/// `steps` steps of `wall_seeker` from `start` with recovery after each failure: the figures and
/// every recovery's outcome.
fn run(config: &EnvConfig, start: Pose, seed: u64, steps: usize) -> (MetricsSummary, Vec<RecoveryOutcome>) {
    let world = doorway();
    let mut env = Env::new(Arc::clone(&world), config.clone(), seed).expect("env");
    env.set_pose(start).expect("free start");
    let mut metrics = RunMetrics::new(world);
    let mut recoveries = Vec::new();
    for _ in 0..steps {
        let o = env.step(wall_seeker(env.readings())).expect("steps");
        metrics.record_step(&o, env.pose());
        if o.failure {
            let r = env.recover().expect("recovers");
            metrics.record_recovery(&r, env.pose());
            recoveries.push(r);
        }
    }
    (metrics.summary(), recoveries)
}

#[test]
fn without_the_escape_a_pinned_robot_fails_on_every_other_step_and_no_reset_trips() {
    let (s, _) = run(&EnvConfig::default(), AT_THE_JAMB, 3, 3000);
    assert!(s.failures_per_1000_steps > 400.0, "a failure loop: {s:?}");
    assert_eq!(s.external_resets, 0, "each recovery passes: the move limit never trips");
    assert!(s.visited_cells <= 6, "pinned in place: {s:?}");
    assert_eq!(
        (s.escapes, s.escape_resets, s.escape_failures, s.escape_moves),
        (0, 0, 0, 0),
        "off by default"
    );
}

#[test]
fn the_escape_breaks_the_failure_loop() {
    let (off, _) = run(&EnvConfig::default(), AT_THE_JAMB, 3, 3000);
    let (on, recoveries) = run(&escape(EscapeConfig::default()), AT_THE_JAMB, 3, 3000);
    assert!(on.escapes > 0, "{on:?}");
    assert!(
        2 * on.failures < off.failures,
        "failures per step at least halve: {} with the escape, {} without",
        on.failures,
        off.failures
    );
    assert!(on.visited_cells > 3 * off.visited_cells, "the robot gets about: {on:?} vs {off:?}");
    assert_eq!(on.failures, on.collisions + on.danger_zone, "escape failures are failures too");
    let moves: usize = recoveries.iter().map(|r| r.escape_moves).sum();
    assert_eq!(on.escape_moves, moves as u64);
    assert!(
        recoveries.iter().filter(|r| r.escaped).all(|r| r.escape_moves >= 12 || r.escape_failures == 1),
        "a manoeuvre scans 12 headings unless a move fails"
    );
}

#[test]
fn the_third_escape_within_d_metres_places_the_robot_at_a_random_free_pose() {
    // With D = 1000 m every escape falls within D of the previous ones.
    let config = escape(EscapeConfig { within_m: 1000.0, ..EscapeConfig::default() });
    let (s, recoveries) = run(&config, AT_THE_JAMB, 3, 3000);
    let kinds: Vec<char> = recoveries
        .iter()
        .filter_map(|r| match (r.escaped, r.escape_reset) {
            (true, false) => Some('m'),
            (false, true) => Some('r'),
            (false, false) => None,
            (true, true) => panic!("a manoeuvre and a reset at once: {r:?}"),
        })
        .collect();
    assert!(s.escape_resets >= 2, "{s:?}");
    assert_eq!(s.external_resets, 0);
    for (i, kind) in kinds.iter().enumerate() {
        let want = if i % 3 == 2 { 'r' } else { 'm' };
        assert_eq!(*kind, want, "escape {i} of {kinds:?}: two manoeuvres, then a reset");
    }
}

#[test]
fn the_same_seed_gives_the_same_escapes_with_noise() {
    let config = EnvConfig {
        sonar: SonarConfig { range_noise_proportional: 0.02, dropout_prob: 0.05, ..SonarConfig::default() },
        ..escape(EscapeConfig::default())
    };
    let digest = |seed| {
        let (s, recoveries) = run(&config, AT_THE_JAMB, seed, 1500);
        let counts = recoveries.iter().flat_map(|r| {
            [r.moves, r.escape_moves, r.escape_failures, usize::from(r.escaped), usize::from(r.escape_reset)]
        });
        (common::digest(counts.map(|c| c as f64).chain([s.distance_m, s.coverage])), s)
    };
    let (a, s) = digest(8);
    assert!(s.escapes > 0, "the noisy run escapes too: {s:?}");
    assert_eq!(a, digest(8).0, "same seed, same bits");
    assert_ne!(a, digest(9).0, "seeds matter");
}

#[test]
fn escape_settings_read_from_toml_and_bad_ones_name_the_field() {
    let config: EnvConfig =
        toml::from_str("[escape]\nenabled = true\nfailures = 4\nwithin_m = 0.5").expect("valid TOML");
    assert_eq!(
        config.escape,
        EscapeConfig { enabled: true, failures: 4, within_m: 0.5, ..EscapeConfig::default() },
        "unset keys keep their defaults"
    );
    let err = toml::from_str::<EnvConfig>("[escape]\nfailure = 4").expect_err("unknown key");
    assert!(err.to_string().contains("failure"), "{err}");
    for (text, field) in [
        ("[escape]\nfailures = 0", "escape.failures = 0"),
        ("[escape]\nwithin_m = -1.0", "escape.within_m = -1"),
        ("[escape]\nresets_after = 0", "escape.resets_after = 0"),
        ("[escape]\nscan_turns = 1", "escape.scan_turns = 1"),
        ("[escape]\ndrive_move_m = 0.0", "escape.drive_move_m = 0"),
        ("[escape]\ndrive_clearance_m = 5.0", "escape.drive_clearance_m = 5"),
    ] {
        let config: EnvConfig = toml::from_str(text).expect("well-formed");
        let err = Env::new(doorway(), config, 0).expect_err(field);
        assert!(matches!(err, SimError::Config { .. }), "{field}: {err:?}");
        let msg = err.to_string();
        assert!(msg.contains(field) && msg.contains("must be within"), "{msg:?} should name {field:?}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, ..ProptestConfig::default() })]

    /// Whatever the settings, the pose and the policy, a recovery (escape included) leaves the
    /// robot clear of every obstacle and in the safe zone.
    #[test]
    fn an_escape_always_ends_clear_and_safe(
        seed in 0u64..1000,
        failures in 1usize..5,
        within_m in 0.1f64..3.0,
        resets_after in 1usize..4,
        scan_turns in 2usize..16,
        drive_moves in 0usize..15,
        seek in any::<bool>(),
    ) {
        let config = escape(EscapeConfig {
            failures, within_m, resets_after, scan_turns, drive_moves, ..EscapeConfig::default()
        });
        let world = doorway();
        let mut env = Env::new(Arc::clone(&world), config, seed).expect("env");
        env.reset_random().expect("a free pose");
        let mut rng = common::SplitMix(seed);
        for step in 0..400 {
            let action = if seek { wall_seeker(env.readings()) } else { rng.below(3) };
            if env.step(action).expect("steps").failure {
                let r = env.recover().expect("recovers");
                let clearance = world.footprint_clearance(env.robot(), env.pose());
                prop_assert!(clearance >= sonarq_sim::motion::MIN_CLEARANCE_M, "step {step}: {clearance} after {r:?}");
                prop_assert!(env.is_safe(env.readings()), "step {step}: unsafe after {r:?}: {:?}", env.readings());
                prop_assert!(!env.is_failed());
                prop_assert!(r.escape_failures <= 1, "a failing move ends the manoeuvre: {r:?}");
            }
        }
    }
}
