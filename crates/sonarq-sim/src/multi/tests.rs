//! `MultiEnv`'s rules: robots see and stop at one another, the order and seed fix a run, one
//! robot is exactly an `Env`, placements are clear of the other robots, and bad input errs.

use std::sync::Arc;

use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::parts::robot_part;
use super::*;
use crate::dynamic::Dynamic;
use crate::env::{Env, EnvConfig};
use crate::error::SimError;
use crate::escape::EscapeConfig;
use crate::motion::{Action, MIN_CLEARANCE_M};
use crate::movers::{Mover, MoverMode, MoverShape};
use crate::pose::Pose;
use crate::robot::RobotConfig;
use crate::world::{Obstacle, World};

const WAIT: Action = Action::new(0.0, 0.0);

/// A closed `w` × `h` m room, robot 0's start at (1, h/2) facing +x (none when `start` is false).
fn room(w: f64, h: f64, start: bool) -> World {
    let walls = vec![Obstacle::Wall { points: vec![[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]], closed: true }];
    World::new("room", walls, start.then(|| Pose::new(1.0, h / 2.0, 0.0))).expect("the room builds")
}

/// A room with a pillar and three movers (a loop, a bounce, a wanderer).
fn busy_room(start: bool) -> Arc<World> {
    let mut walls =
        vec![Obstacle::Wall { points: vec![[0.0, 0.0], [10.0, 0.0], [10.0, 6.0], [0.0, 6.0]], closed: true }];
    walls.push(Obstacle::Circle { center: [5.0, 3.0], radius: 0.5 });
    let world = World::new("busy", walls, start.then(|| Pose::new(1.0, 3.0, 0.0))).expect("builds");
    let circle = |radius| MoverShape::Circle { radius };
    let movers = vec![
        Mover {
            shape: circle(0.3),
            waypoints: vec![[2.0, 1.0], [8.0, 1.0], [8.0, 2.0]],
            speed_mps: 0.4,
            mode: MoverMode::Loop,
        },
        Mover {
            shape: MoverShape::Box { size: [0.5, 0.4] },
            waypoints: vec![[2.0, 5.0], [8.0, 5.0]],
            speed_mps: 0.3,
            mode: MoverMode::Bounce,
        },
        Mover { shape: circle(0.25), waypoints: vec![[7.0, 3.0]], speed_mps: 0.5, mode: MoverMode::Wander },
    ];
    Arc::new(world.with_movers(movers).expect("movers fit"))
}

fn disc(actions: Vec<Action>) -> EnvConfig {
    EnvConfig { robot: RobotConfig::disc(), actions, ..EnvConfig::default() }
}

/// The smallest distance between any two robots' footprints.
fn closest_pair_m(multi: &MultiEnv) -> f64 {
    let robots = multi.robots();
    let mut best = f64::INFINITY;
    for (i, a) in robots.iter().enumerate() {
        let mut others = Dynamic::default();
        others.set(
            robots.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, b)| robot_part(b.robot(), b.pose())),
        );
        best = best.min(others.footprint_clearance_within(a.robot(), a.pose(), 10.0));
    }
    best
}

#[test]
fn two_robots_facing_each_other_see_each_other_as_a_standing_disc_at_the_gap() {
    let world = Arc::new(room(10.0, 6.0, true));
    let mut multi = MultiEnv::new(&world, &disc(vec![WAIT]), 2, 0).expect("two robots");
    multi.set_pose(0, Pose::new(3.0, 3.0, 0.0)).expect("clear");
    multi.set_pose(1, Pose::new(5.0, 3.0, std::f64::consts::PI)).expect("clear");
    let seen = multi.robots()[0].readings().to_vec();
    let front = seen[3].min(seen[4]);
    assert!((1.5..1.55).contains(&front), "the other disc is 1.5 m ahead (centres 2 m apart), read {front}");
    let back = multi.robots()[1].readings();
    assert!((back[3] - seen[4]).abs() < 1e-12, "facing each other, the views mirror");
    // The same as a standing disc mover of the robot's size where robot 1 stands.
    let standing = Mover {
        shape: MoverShape::Circle { radius: 0.25 },
        waypoints: vec![[5.0, 3.0]],
        speed_mps: 0.0,
        mode: MoverMode::Loop,
    };
    let with_mover = Arc::new(room(10.0, 6.0, true).with_movers(vec![standing]).expect("fits"));
    let mut env = Env::new(with_mover, disc(vec![WAIT]), 0).expect("env");
    env.set_pose(Pose::new(3.0, 3.0, 0.0)).expect("clear");
    let bits = |r: &[f64]| r.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&seen), bits(env.readings()), "one narrow phase: a robot reads as a mover would");
    multi.set_pose(1, Pose::new(5.0, 5.0, 0.0)).expect("clear");
    let open = multi.robots()[0].readings();
    assert!(open[3] > 4.0, "with robot 1 gone the front reads the far wall (7 m, max 5), got {}", open[3]);
}

#[test]
fn a_robot_driving_into_a_standing_robot_fails_and_cannot_pass_through_it() {
    let world = Arc::new(room(10.0, 6.0, true));
    // 2.6 m from x = 2 would end at x = 4.6, clear past the other disc at x = 4: only the swept
    // motion can stop it.
    let config = disc(vec![WAIT, Action::new(0.0, 2.6)]);
    let mut multi = MultiEnv::new(&world, &config, 2, 3).expect("two robots");
    multi.set_pose(0, Pose::new(4.0, 3.0, 0.0)).expect("clear");
    multi.set_pose(1, Pose::new(2.0, 3.0, 0.0)).expect("clear");
    let steps = multi.step(&[0, 1]).expect("steps").to_vec();
    let (waiter, driver) = (steps[0], steps[1]);
    assert!(driver.robot_collision && driver.outcome.bumped && driver.outcome.failure, "{driver:?}");
    assert!(!driver.outcome.mover_collision, "no mover here");
    assert!(!waiter.outcome.failure && !waiter.robot_collision, "the robot hit is not failed: {waiter:?}");
    let x = multi.robots()[1].pose().x;
    assert!(x <= 3.5 && x > 3.49, "the driver stops at the other's disc (touching at x = 3.5), at {x}");
    assert_eq!(multi.robots()[0].pose(), Pose::new(4.0, 3.0, 0.0), "the waiter did not move");
    assert!(multi.robots()[1].is_failed(), "the driver recovers before its next action");
    for _ in 0..60 {
        multi.step(&[0, 1]).expect("steps");
        assert!(closest_pair_m(&multi) >= MIN_CLEARANCE_M, "never inside one another: {:?}", multi.poses());
    }
}

/// Runs `multi` `steps` steps on seeded random actions; a digest of every reading and pose.
fn run_digest(multi: &mut MultiEnv, steps: usize, seed: u64) -> Vec<u64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut digest = Vec::new();
    let n = multi.num_actions();
    for _ in 0..steps {
        let actions: Vec<usize> = (0..multi.len()).map(|_| rng.random_range(0..n)).collect();
        let steps = multi.step(&actions).expect("steps");
        digest.extend(steps.iter().map(|s| u64::from(s.outcome.failure) + 2 * u64::from(s.robot_collision)));
        digest.extend(multi.readings().iter().map(|r| r.to_bits()));
        digest.extend(multi.poses().iter().flat_map(|p| [p.x.to_bits(), p.y.to_bits(), p.theta.to_bits()]));
    }
    digest
}

#[test]
fn one_seed_fixes_a_run_of_three_robots_among_movers_bit_for_bit() {
    let world = busy_room(true);
    let config = EnvConfig::default();
    let run = |seed| {
        let mut multi = MultiEnv::new(&world, &config, 3, seed).expect("three robots");
        run_digest(&mut multi, 300, 9)
    };
    let first = run(5);
    assert_eq!(first, run(5), "the same seed, the same run");
    assert_ne!(first, run(6), "another seed, another run");
}

#[test]
fn one_robot_is_bit_for_bit_an_env_stepped_and_recovered_in_turn() {
    let escape = EscapeConfig { enabled: true, ..EscapeConfig::default() };
    for (world, config) in [
        (busy_room(true), EnvConfig::default()),
        (busy_room(false), EnvConfig { escape, ..EnvConfig::default() }),
        (Arc::new(room(6.0, 4.0, true)), EnvConfig::default()),
    ] {
        let mut env = Env::new(Arc::clone(&world), config.clone(), 11).expect("env");
        let mut multi = MultiEnv::new(&world, &config, 1, 11).expect("one robot");
        let bits = |r: &[f64]| r.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(env.readings()), bits(multi.readings()), "the same start");
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut failures = 0;
        for t in 0..600 {
            let action = rng.random_range(0..env.num_actions());
            let recovery = if env.is_failed() { Some(env.recover().expect("recovers")) } else { None };
            // Half the time the caller recovers, half the time the step does.
            if t % 4 < 2 && multi.robots()[0].is_failed() {
                assert_eq!(Some(multi.recover(0).expect("recovers")), recovery, "step {t}: recovered alike");
                assert_eq!(bits(env.readings()), bits(multi.readings()), "step {t}: recovered readings");
            }
            let outcome = env.step(action).expect("steps");
            let step = multi.step(&[action]).expect("steps")[0];
            assert_eq!(step.outcome, outcome, "step {t} in {}", world.name());
            assert!(!step.robot_collision, "no other robot");
            if multi.recoveries()[0].is_some() {
                assert_eq!(multi.recoveries()[0], recovery, "step {t}: the same recovery");
            }
            assert_eq!(bits(env.readings()), bits(multi.readings()), "step {t}: the same readings");
            assert_eq!(env.pose(), multi.poses()[0], "step {t}: the same pose");
            assert_eq!(env.mover_positions(), multi.mover_positions(), "step {t}: the movers alike");
            failures += usize::from(outcome.failure);
        }
        assert!(failures > 5, "the run fails now and then ({failures}), so recovery is compared too");
        let (a, b) = (env.reset().expect("resets").to_vec(), multi.reset().expect("resets").to_vec());
        assert_eq!(bits(&a), bits(&b), "a reset alike");
    }
}

#[test]
fn a_mover_stopped_by_a_robot_is_that_robots_mover_collision_alone() {
    // A disc mover running down the room's left half at y = 1 meets robot 1 standing in its way;
    // robot 0 waits far off.
    let runner = Mover {
        shape: MoverShape::Circle { radius: 0.2 },
        waypoints: vec![[1.0, 1.0], [9.0, 1.0]],
        speed_mps: 1.0,
        mode: MoverMode::Bounce,
    };
    let world = Arc::new(room(10.0, 6.0, true).with_movers(vec![runner]).expect("fits"));
    let mut multi = MultiEnv::new(&world, &disc(vec![WAIT]), 2, 1).expect("two robots");
    multi.set_pose(0, Pose::new(8.0, 4.5, 0.0)).expect("clear");
    multi.set_pose(1, Pose::new(2.0, 1.0, 0.0)).expect("clear");
    let mut hits = [0, 0];
    for _ in 0..20 {
        let steps = multi.step(&[0, 0]).expect("steps");
        for (h, s) in hits.iter_mut().zip(steps) {
            *h += usize::from(s.outcome.mover_collision);
        }
    }
    assert!(hits[1] > 0, "robot 1 stood in the mover's way: {hits:?}");
    assert_eq!(hits[0], 0, "robot 0 was never near it");
}

#[test]
fn bad_robot_counts_and_actions_are_clear_errors() {
    let world = Arc::new(room(6.0, 4.0, true));
    let config = EnvConfig::default();
    let err = |r: Result<MultiEnv, SimError>| r.expect_err("refused").to_string();
    for count in [0, MAX_ROBOTS + 1] {
        let msg = err(MultiEnv::new(&world, &config, count, 0));
        assert!(msg.contains("robots") && msg.contains("[1, 64]"), "{msg}");
    }
    let tiny = Arc::new(room(1.5, 1.5, true));
    let msg = err(MultiEnv::new(&tiny, &config, 40, 0));
    assert!(msg.contains("holds at most") && msg.contains("robot footprints"), "{msg}");
    let msg = err(MultiEnv::new(&tiny, &config, 4, 0));
    assert!(msg.contains("found no free pose") && msg.contains("robots before it"), "{msg}");
    let mut multi = MultiEnv::new(&world, &config, 2, 0).expect("two fit");
    let msg = multi.step(&[0]).expect_err("one action short").to_string();
    assert!(msg.contains("expected 2 actions, got 1"), "{msg}");
    let msg = multi.step(&[0, 3]).expect_err("no action 3").to_string();
    assert!(msg.contains('3'), "{msg}");
    let msg = multi.set_pose(2, Pose::new(1.0, 1.0, 0.0)).expect_err("no robot 2").to_string();
    assert!(msg.contains("robots 0 to 1"), "{msg}");
    let msg = multi.recover(5).expect_err("no robot 5").to_string();
    assert!(msg.contains("robots 0 to 1"), "{msg}");
    let on_top = multi.poses()[1];
    let msg = multi.set_pose(0, on_top).expect_err("onto robot 1").to_string();
    assert!(msg.contains("from an obstacle"), "{msg}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn placements_resets_and_recoveries_keep_every_robot_clear_of_the_others(
        seed in 0u64..1_000_000,
        count in 2usize..6,
        start in any::<bool>(),
    ) {
        let world = busy_room(start);
        let mut multi = MultiEnv::new(&world, &EnvConfig::default(), count, seed).expect("robots fit");
        prop_assert!(closest_pair_m(&multi) >= 0.05, "placed clear: {:?}", multi.poses());
        multi.reset().expect("resets");
        prop_assert!(closest_pair_m(&multi) >= 0.05, "reset clear: {:?}", multi.poses());
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for _ in 0..80 {
            let actions: Vec<usize> = (0..count).map(|_| rng.random_range(0..3)).collect();
            multi.step(&actions).expect("steps");
            prop_assert!(closest_pair_m(&multi) >= MIN_CLEARANCE_M, "never inside: {:?}", multi.poses());
        }
    }
}

#[test]
fn a_reset_step_recovers_a_failed_robot_and_otherwise_stands_still() {
    let world = Arc::new(room(10.0, 6.0, true));
    let config = disc(vec![WAIT, Action::new(0.0, 2.6)]);
    let mut multi = MultiEnv::new(&world, &config, 2, 3).expect("two robots");
    multi.set_pose(0, Pose::new(4.0, 3.0, 0.0)).expect("clear");
    multi.set_pose(1, Pose::new(2.0, 3.0, 0.0)).expect("clear");
    assert!(multi.step(&[0, 1]).expect("steps")[1].robot_collision, "robot 1 runs into robot 0");
    let before = multi.poses()[0];
    let steps = multi.step_or_reset(&[None, None]).expect("reset steps").to_vec();
    assert_eq!(steps, vec![RobotStep::default(); 2], "a reset step does nothing but recover");
    assert!(multi.recoveries()[1].is_some() && multi.recoveries()[0].is_none(), "only the failed one");
    assert!(!multi.robots()[1].is_failed(), "recovered");
    assert_eq!(multi.poses()[0], before, "the standing robot stayed");
    let msg = multi.step_or_reset(&[Some(2), None]).expect_err("no action 2").to_string();
    assert!(msg.contains('2'), "{msg}");
}
