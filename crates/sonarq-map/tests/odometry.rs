//! Dead reckoning with noisy odometry: exact without noise, deterministic with it.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sonarq_map::{Odometry, OdometryNoise};

/// A square wander: 0.1 m steps, a 90° turn in place every 10 steps, a back-off now and then.
fn true_path() -> Vec<[f64; 3]> {
    let mut pose = [1.0, 1.0, 0.0_f64];
    let mut path = Vec::new();
    for k in 0..200 {
        if k % 10 == 9 {
            pose[2] += std::f64::consts::FRAC_PI_2;
        } else {
            let d = if k % 37 == 0 { -0.1 } else { 0.1 };
            pose[0] += d * pose[2].cos();
            pose[1] += d * pose[2].sin();
        }
        path.push(pose);
    }
    path
}

fn run(noise: OdometryNoise, seed: u64) -> Vec<[f64; 3]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut odometry = Odometry::new(noise, [1.0, 1.0, 0.0]);
    true_path().into_iter().map(|p| odometry.step(p, &mut rng)).collect()
}

fn noisy() -> OdometryNoise {
    OdometryNoise { rot_per_rad: 0.05, rot_per_m: 0.05, trans_per_m: 0.05, trans_per_rad: 0.01 }
}

#[test]
fn without_noise_the_estimate_is_the_true_pose_and_no_randomness_is_used() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut odometry = Odometry::new(OdometryNoise::default(), [1.0, 1.0, 0.0]);
    for p in true_path() {
        assert_eq!(odometry.step(p, &mut rng), p);
    }
    let mut fresh = ChaCha8Rng::seed_from_u64(3);
    assert_eq!(rng.next_u64(), fresh.next_u64(), "the stream is untouched");
}

#[test]
fn the_same_seed_gives_the_same_estimates_bit_for_bit() {
    let bits = |path: Vec<[f64; 3]>| path.iter().flat_map(|p| p.map(f64::to_bits)).collect::<Vec<_>>();
    assert_eq!(bits(run(noisy(), 11)), bits(run(noisy(), 11)));
    assert_ne!(bits(run(noisy(), 11)), bits(run(noisy(), 12)), "another seed, another drift");
}

#[test]
fn noisy_odometry_drifts_a_little() {
    let truth = true_path();
    let estimate = run(noisy(), 5);
    let error = |k: usize| (estimate[k][0] - truth[k][0]).hypot(estimate[k][1] - truth[k][1]);
    let (early, late) = (error(10), error(199));
    assert!(early > 0.0 && early < 0.2, "after 1 m: {early} m");
    assert!(late > 0.0 && late < 2.0, "after 16 m: {late} m");
    assert!(
        estimate.iter().all(|p| (-std::f64::consts::PI..std::f64::consts::PI).contains(&p[2])),
        "headings wrapped"
    );
}

#[test]
fn a_non_finite_true_pose_changes_nothing_and_reset_reanchors() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut odometry = Odometry::new(noisy(), [0.0, 0.0, 0.0]);
    let before = odometry.step([0.1, 0.0, 0.0], &mut rng);
    assert_eq!(odometry.step([f64::NAN, 0.0, 0.0], &mut rng), before);
    odometry.reset([5.0, 5.0, 1.0]);
    assert_eq!(odometry.estimate(), [5.0, 5.0, 1.0]);
}
