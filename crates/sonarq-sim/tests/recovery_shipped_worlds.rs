//! On every shipped world, with both robot presets (and the p2dx again with noisy sonars), a
//! uniformly random policy fails often and every failure is recovered by the if-then rules,
//! almost never by an external reset.

mod common;

use sonarq_sim::{Env, EnvConfig, RobotConfig, SonarConfig};

const STEPS: usize = 10_000;

/// Stage-style noise and dropouts on every reading.
fn noisy() -> SonarConfig {
    SonarConfig {
        range_noise_const_m: 0.02,
        range_noise_proportional: 0.05,
        angle_noise_deg: 2.0,
        dropout_prob: 0.02,
        ..SonarConfig::default()
    }
}

#[test]
fn random_policy_failures_are_recovered_by_the_rules_on_every_shipped_world() {
    let mut total_failures = 0;
    let mut total_resets = 0;
    for path in common::shipped_worlds() {
        let name = path.file_name().expect("file").to_string_lossy().into_owned();
        let world = common::shipped(&name);
        for (preset, sonar) in
            [("p2dx", SonarConfig::default()), ("disc", SonarConfig::default()), ("p2dx", noisy())]
        {
            let config = EnvConfig {
                robot: RobotConfig::preset(preset).expect("preset"),
                sonar,
                ..EnvConfig::default()
            };
            let mut env = Env::new(world.clone(), config, 11).expect("env");
            let run = common::random_run(&mut env, STEPS, 5);
            println!("{name:>18} {preset:>5}: {run:?}");
            assert!(run.failures > 10, "{name} {preset}: a random policy fails: {run:?}");
            assert_eq!(run.unsafe_after_recovery, 0, "{name} {preset}: {run:?}");
            assert!(
                run.external_resets * 1000 <= run.failures,
                "{name} {preset}: at most 0.1% of failures need an external reset: {run:?}"
            );
            total_failures += run.failures;
            total_resets += run.external_resets;
        }
    }
    println!("total: {total_failures} failures, {total_resets} external resets");
}
