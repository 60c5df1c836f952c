//! Determinism: the same seed gives bit-identical readings and poses (digests of `to_bits`),
//! with noise on; `VecEnv` gives the same results at 1 and 2 rayon threads and as stepping its
//! environments one by one.

mod common;

use std::sync::Arc;

use sonarq_sim::{Env, EnvConfig, RobotConfig, SonarConfig, VecEnv, World, env_rng};

fn noisy() -> EnvConfig {
    EnvConfig {
        sonar: SonarConfig {
            range_noise_const_m: 0.01,
            range_noise_proportional: 0.02,
            angle_noise_deg: 1.0,
            dropout_prob: 0.01,
            ..SonarConfig::default()
        },
        ..EnvConfig::default()
    }
}

/// A digest of poses, readings and outcomes over `steps` random-policy steps with recovery.
fn run_digest(world: &Arc<World>, config: &EnvConfig, seed: u64, steps: usize) -> u64 {
    let mut env = Env::new(Arc::clone(world), config.clone(), seed).expect("env");
    let mut rng = common::SplitMix(seed ^ 0xabcd);
    let mut values = Vec::new();
    for _ in 0..steps {
        let o = env.step(rng.below(3)).expect("steps");
        if o.failure {
            let r = env.recover().expect("recovers");
            values.push(r.moves as f64);
        }
        let p = env.pose();
        values.extend([p.x, p.y, p.theta, o.reward, o.distance_m]);
        values.extend_from_slice(env.readings());
    }
    common::digest(values)
}

#[test]
fn the_same_seed_gives_bit_identical_runs() {
    let world = common::shipped("corridor.toml");
    for config in [EnvConfig::default(), noisy(), EnvConfig { robot: RobotConfig::disc(), ..noisy() }] {
        let a = run_digest(&world, &config, 17, 1500);
        let b = run_digest(&world, &config, 17, 1500);
        assert_eq!(a, b, "same seed, same bits");
    }
    assert_ne!(run_digest(&world, &noisy(), 17, 500), run_digest(&world, &noisy(), 18, 500), "seeds matter");
}

#[test]
fn random_resets_are_seeded() {
    let world = common::shipped("office.toml");
    let poses = |seed| {
        let mut env = Env::new(Arc::clone(&world), EnvConfig::default(), seed).expect("env");
        (0..10)
            .map(|_| {
                env.reset_random().expect("reset");
                env.pose()
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(poses(4), poses(4));
    assert_ne!(poses(4), poses(5));
}

/// Steps a `VecEnv` of `n` environments for `steps` steps inside a pool of `threads` threads.
fn vec_digest(world: &Arc<World>, n: usize, threads: usize, steps: usize) -> u64 {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
    pool.install(|| {
        let mut envs = VecEnv::new(world, &noisy(), n, 99).expect("vec env");
        let mut rng = common::SplitMix(7);
        let mut values = Vec::new();
        for _ in 0..steps {
            let actions: Vec<usize> = (0..n).map(|_| rng.below(3)).collect();
            let outcomes = envs.step(&actions).expect("steps").to_vec();
            values.extend(outcomes.iter().flat_map(|o| [o.reward, o.distance_m]));
            values.extend_from_slice(envs.readings());
            values.extend(envs.recoveries().iter().map(|r| r.map_or(-1.0, |r| r.moves as f64)));
            values.extend(envs.envs().iter().flat_map(|e| [e.pose().x, e.pose().y, e.pose().theta]));
        }
        common::digest(values)
    })
}

#[test]
fn vec_env_is_identical_at_one_and_two_threads() {
    let world = common::shipped("corridor.toml");
    assert_eq!(vec_digest(&world, 6, 1, 300), vec_digest(&world, 6, 2, 300));
}

#[test]
fn vec_env_equals_stepping_its_environments_one_by_one() {
    let world = common::shipped("t_junction.toml");
    let n = 4;
    let mut batch = VecEnv::new(&world, &noisy(), n, 5).expect("vec env");
    let mut singles: Vec<Env> =
        (0..n).map(|i| Env::with_rng(Arc::clone(&world), noisy(), env_rng(5, i)).expect("env")).collect();
    assert_eq!(batch.readings().len(), n * 8);
    let mut rng = common::SplitMix(3);
    let mut failures = 0;
    for _ in 0..400 {
        let actions: Vec<usize> = (0..n).map(|_| rng.below(3)).collect();
        let outcomes = batch.step(&actions).expect("steps").to_vec();
        for (i, env) in singles.iter_mut().enumerate() {
            let recovery = if env.is_failed() { Some(env.recover().expect("recovers")) } else { None };
            assert_eq!(batch.recoveries()[i], recovery, "env {i}: the automatic recovery");
            let o = env.step(actions[i]).expect("steps");
            failures += usize::from(o.failure);
            assert_eq!(outcomes[i], o, "env {i}");
            assert_eq!(&batch.readings()[i * 8..(i + 1) * 8], env.readings(), "env {i}: readings");
            assert_eq!(batch.envs()[i].pose(), env.pose(), "env {i}: pose");
        }
    }
    assert!(failures > 0, "the comparison covered recoveries");
    // Environment 0 of a batch is `Env::new` with the same seed.
    let single = Env::new(Arc::clone(&world), noisy(), 5).expect("env");
    let fresh = VecEnv::new(&world, &noisy(), 2, 5).expect("vec env");
    assert_eq!(&fresh.readings()[..8], single.readings());
}

#[test]
fn vec_env_rejects_bad_batches() {
    let world = common::shipped("corridor.toml");
    let mut envs = VecEnv::new(&world, &EnvConfig::default(), 3, 0).expect("vec env");
    assert!(matches!(envs.step(&[0, 1]), Err(sonarq_sim::SimError::BatchSize { expected: 3, got: 2, .. })));
    assert!(matches!(envs.step(&[0, 1, 7]), Err(sonarq_sim::SimError::InvalidAction { action: 7, .. })));
    assert!(VecEnv::new(&world, &EnvConfig::default(), 0, 0).is_err(), "an empty batch");
    envs.reset().expect("reset");
    let start = world.start().expect("start");
    assert!(envs.envs().iter().all(|e| e.pose() == start));
}

/// `digest` of `steps` random-policy steps of `env` (recovering after failures), from `seed`.
fn continue_digest(env: &mut Env, steps: usize, seed: u64) -> u64 {
    let mut rng = common::SplitMix(seed);
    let mut values = Vec::new();
    for _ in 0..steps {
        if env.is_failed() {
            let r = env.recover().expect("recovers");
            values.extend([r.moves as f64, f64::from(u8::from(r.escaped))]);
        }
        let o = env.step(rng.below(3)).expect("steps");
        let p = env.pose();
        values.extend([p.x, p.y, p.theta, o.reward, o.distance_m]);
        values.extend_from_slice(env.readings());
        values.extend_from_slice(env.sensed_rays());
    }
    common::digest(values)
}

#[test]
fn a_restored_state_continues_bit_for_bit_mid_run() {
    let world = common::shipped("office.toml");
    let config =
        EnvConfig { escape: sonarq_sim::EscapeConfig { enabled: true, ..Default::default() }, ..noisy() };
    let mut env = Env::new(Arc::clone(&world), config.clone(), 5).expect("env");
    continue_digest(&mut env, 400, 1);
    let state = env.state();
    let mut copy = Env::new(Arc::clone(&world), config, 99).expect("env");
    copy.set_state(state.clone()).expect("the state fits");
    assert_eq!(copy.state(), state, "set_state puts back exactly what state took");
    assert_eq!(continue_digest(&mut copy, 400, 2), continue_digest(&mut env, 400, 2));
}

#[test]
fn a_state_of_another_sonar_ring_is_refused_and_changes_nothing() {
    let world = common::shipped("corridor.toml");
    let eight = Env::new(Arc::clone(&world), EnvConfig::default(), 1).expect("env");
    let mut robot = RobotConfig::default();
    robot.sonars.truncate(4);
    let mut other =
        Env::new(Arc::clone(&world), EnvConfig { robot, ..EnvConfig::default() }, 1).expect("env");
    let before = other.state();
    let err = other.set_state(eight.state()).expect_err("readings of another length");
    assert!(err.to_string().contains("readings"), "{err}");
    let rays = EnvConfig { sonar: SonarConfig { rays: 3, ..SonarConfig::default() }, ..EnvConfig::default() };
    let mut three = Env::new(world, rays, 1).expect("env");
    let err = three.set_state(eight.state()).expect_err("rays of another count");
    assert!(err.to_string().contains("sensed rays"), "{err}");
    assert_eq!(other.state(), before);
}

#[test]
fn a_reset_step_recovers_a_failed_env_and_holds_the_others() {
    let world = common::shipped("corridor.toml");
    let mut envs = VecEnv::new(&world, &noisy(), 2, 3).expect("envs");
    let mut failed = None;
    for _ in 0..2000 {
        let outcomes = envs.step(&[0, 1]).expect("steps");
        if let Some(i) = outcomes.iter().position(|o| o.failure) {
            failed = Some(i);
            break;
        }
    }
    let i = failed.expect("driving on in a corridor fails");
    let other = 1 - i;
    let (held_pose, held) = (envs.envs()[other].pose(), envs.envs()[other].state());
    let mut actions = [Some(0), Some(0)];
    actions[i] = None;
    actions[other] = if envs.envs()[other].is_failed() { Some(0) } else { None };
    let outcomes = envs.step_or_reset(&actions).expect("steps").to_vec();
    assert!(envs.recoveries()[i].is_some(), "the failed env recovered");
    assert!(!envs.envs()[i].is_failed());
    assert_eq!(outcomes[i], sonarq_sim::StepOutcome::default(), "a reset step drives nothing");
    if actions[other].is_none() {
        assert_eq!(envs.envs()[other].pose(), held_pose, "a reset step of a healthy env holds it");
        assert_eq!(envs.envs()[other].state(), held);
        assert!(envs.recoveries()[other].is_none());
    }
    let n = envs.num_sonars();
    assert_eq!(&envs.readings()[i * n..(i + 1) * n], envs.envs()[i].readings());
}

#[test]
fn reseeded_batch_draws_as_lone_envs_so_seeded() {
    let world = common::shipped("office.toml");
    let mut envs = VecEnv::new(&world, &noisy(), 3, 0).expect("envs");
    envs.reseed(&[10, 11, 12]).expect("one seed each");
    envs.reset().expect("resets");
    envs.reset_random().expect("random poses");
    for (i, seed) in (10..13).enumerate() {
        let mut lone = Env::new(Arc::clone(&world), noisy(), 0).expect("env");
        lone.reseed(seed);
        lone.reset().expect("resets");
        lone.reset_random().expect("random pose");
        assert_eq!(envs.envs()[i].state(), lone.state(), "env {i}");
    }
    assert!(envs.reseed(&[1]).is_err(), "one seed per environment");
    let states = envs.states();
    let mut copy = VecEnv::new(&world, &noisy(), 3, 7).expect("envs");
    copy.set_states(states).expect("the states fit");
    assert_eq!(copy.readings(), envs.readings());
    for _ in 0..50 {
        let a = envs.step(&[0, 1, 2]).expect("steps").to_vec();
        assert_eq!(copy.step(&[0, 1, 2]).expect("steps"), a.as_slice());
    }
}
