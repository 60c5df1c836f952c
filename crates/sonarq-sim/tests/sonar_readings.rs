//! Sonar readings from known poses in hand-built worlds equal the analytic distances (to
//! 1e-4 m): every sonar of both presets, cone reductions, max range, and the noise model.

mod common;

use std::sync::Arc;

use sonarq_sim::sonar::Caster;
use sonarq_sim::{Env, EnvConfig, Pose, Reduction, Robot, RobotConfig, SonarArray, SonarConfig, World};

const TOL: f64 = 1e-4;

/// Distance along the ray `o + t d` to the boundary of the box `[0, w] x [0, h]` it starts in.
fn exit_distance(o: [f64; 2], d: [f64; 2], w: f64, h: f64) -> f64 {
    let mut t = f64::INFINITY;
    if d[0] > 0.0 {
        t = t.min((w - o[0]) / d[0]);
    }
    if d[0] < 0.0 {
        t = t.min(-o[0] / d[0]);
    }
    if d[1] > 0.0 {
        t = t.min((h - o[1]) / d[1]);
    }
    if d[1] < 0.0 {
        t = t.min(-o[1] / d[1]);
    }
    t
}

/// The analytic reading of every sonar of `robot` at `pose` in the room, one ray per sonar at
/// heading offset `offset_deg`.
fn analytic(robot: &Robot, pose: Pose, w: f64, h: f64, offset_deg: f64, max: f64) -> Vec<f64> {
    robot
        .sonars()
        .iter()
        .map(|m| {
            let o = pose.transform_point(m.x_m, m.y_m);
            let a = pose.theta + (m.heading_deg + offset_deg).to_radians();
            exit_distance([o.0, o.1], [a.cos(), a.sin()], w, h).min(max)
        })
        .collect()
}

fn sense(world: &World, robot: &Robot, config: &SonarConfig, pose: Pose) -> Vec<f64> {
    let mut sonar = SonarArray::new(robot, config).expect("valid sonar config");
    let mut out = vec![0.0; sonar.len()];
    sonar.sense_exact(world, pose, &mut out);
    out
}

#[test]
fn each_single_ray_sonar_of_both_presets_reads_its_analytic_wall_distance() {
    let (w, h) = (6.0, 4.0);
    let world = common::room(w, h, None);
    for (preset, caster) in [("p2dx", Caster::Scan), ("disc", Caster::Scan), ("p2dx", Caster::QueryPipeline)]
    {
        let robot = Robot::new(&RobotConfig::preset(preset).expect("preset")).expect("robot");
        let config = SonarConfig { caster, ..SonarConfig::single_ray() };
        for pose in [
            Pose::new(3.0, 2.0, 0.0),
            Pose::from_degrees(2.2, 1.3, 20.0),
            Pose::from_degrees(4.5, 2.9, -135.0),
        ] {
            let got = sense(&world, &robot, &config, pose);
            let want = analytic(&robot, pose, w, h, 0.0, 5.0);
            for (i, (g, e)) in got.iter().zip(&want).enumerate() {
                assert!(
                    (g - e).abs() < TOL,
                    "{preset} {caster:?} at {pose:?}: sonar {i} read {g}, analytic {e}"
                );
            }
        }
    }
}

#[test]
fn robot_facing_a_wall_at_a_known_distance() {
    // The p2dx at x = 2 facing +x in a 3 m wide room: the +10 deg sonar sits at
    // (0.170, 0.025) and looks 10 deg left, so it reads (3 - 2.17) / cos(10 deg).
    let world = common::room(3.0, 4.0, None);
    let robot = Robot::new(&RobotConfig::p2dx()).expect("p2dx");
    let got = sense(&world, &robot, &SonarConfig::single_ray(), Pose::new(2.0, 2.0, 0.0));
    let want = 0.83 / 10f64.to_radians().cos();
    assert!((got[3] - want).abs() < TOL, "+10 deg sonar read {}, want {want}", got[3]);
    assert!((got[4] - want).abs() < TOL, "-10 deg sonar read {}, want {want}", got[4]);
    // The side sonars look straight at the side walls: 2 - 0.130 m each.
    assert!((got[0] - 1.87).abs() < TOL && (got[7] - 1.87).abs() < TOL, "{got:?}");
}

#[test]
fn cone_reductions_nearest_single_and_mean() {
    let (w, h) = (8.0, 6.0);
    let world = common::room(w, h, None);
    let robot = Robot::new(&RobotConfig::p2dx()).expect("p2dx");
    let pose = Pose::new(6.0, 3.0, 0.0);
    let offsets = [-7.5, -3.75, 0.0, 3.75, 7.5];
    let per_ray: Vec<Vec<f64>> = offsets.iter().map(|&o| analytic(&robot, pose, w, h, o, 5.0)).collect();
    let cone = |reduction| SonarConfig { reduction, ..SonarConfig::default() };
    let nearest = sense(&world, &robot, &cone(Reduction::Nearest), pose);
    let single = sense(&world, &robot, &cone(Reduction::Single), pose);
    let mean = sense(&world, &robot, &cone(Reduction::Mean), pose);
    for i in 0..8 {
        let rays: Vec<f64> = per_ray.iter().map(|r| r[i]).collect();
        let want_nearest = rays.iter().copied().fold(f64::INFINITY, f64::min);
        let want_mean = rays.iter().sum::<f64>() / 5.0;
        assert!(
            (nearest[i] - want_nearest).abs() < TOL,
            "sonar {i}: nearest {} vs {want_nearest}",
            nearest[i]
        );
        assert!((single[i] - rays[2]).abs() < TOL, "sonar {i}: single {} vs {}", single[i], rays[2]);
        assert!((mean[i] - want_mean).abs() < TOL, "sonar {i}: mean {} vs {want_mean}", mean[i]);
    }
    // Facing the wall 2 m ahead, the +10 deg cone's nearest ray is its rightmost (2.5 deg).
    let want = (8.0 - 6.17) / 2.5f64.to_radians().cos();
    assert!((nearest[3] - want).abs() < TOL, "{} vs {want}", nearest[3]);
    assert!(nearest[3] < mean[3] && mean[3] < single[3] + 0.01, "{nearest:?} {mean:?} {single:?}");
}

#[test]
fn k_rays_spread_edge_to_edge_and_one_ray_is_the_centre() {
    let (w, h) = (8.0, 6.0);
    let world = common::room(w, h, None);
    let robot = Robot::new(&RobotConfig::disc()).expect("disc");
    let pose = Pose::from_degrees(5.0, 2.0, 10.0);
    let three = SonarConfig { rays: 3, beam_width_deg: 20.0, ..SonarConfig::default() };
    let got = sense(&world, &robot, &three, pose);
    let per_ray: Vec<Vec<f64>> =
        [-10.0, 0.0, 10.0].iter().map(|&o| analytic(&robot, pose, w, h, o, 5.0)).collect();
    for (i, g) in got.iter().enumerate() {
        let want = per_ray.iter().map(|r| r[i]).fold(f64::INFINITY, f64::min);
        assert!((g - want).abs() < TOL, "sonar {i}: {g} vs {want}");
    }
    let one = SonarConfig { rays: 1, ..SonarConfig::default() };
    let got = sense(&world, &robot, &one, pose);
    let want = analytic(&robot, pose, w, h, 0.0, 5.0);
    for (i, (g, e)) in got.iter().zip(&want).enumerate() {
        assert!((g - e).abs() < TOL, "sonar {i}: {g} vs {e}");
    }
}

#[test]
fn no_echo_within_range_reads_max_range() {
    let world = common::room(20.0, 20.0, None);
    let robot = Robot::new(&RobotConfig::disc()).expect("disc");
    let pose = Pose::new(10.0, 10.0, 0.0);
    assert_eq!(sense(&world, &robot, &SonarConfig::default(), pose), vec![5.0; 8]);
    let short = SonarConfig { max_range_m: 2.0, ..SonarConfig::default() };
    assert_eq!(sense(&world, &robot, &short, pose), vec![2.0; 8]);
}

#[test]
fn the_footprint_is_not_an_obstacle_for_its_own_sonars() {
    // Pushed against a wall, the p2dx's front transducers (1 cm behind its front face) read the
    // wall a centimetre away, not zero.
    let world = common::room(3.0, 4.0, None);
    let robot = Robot::new(&RobotConfig::p2dx()).expect("p2dx");
    let m = sonarq_sim::motion::drive(&world, &robot, Pose::new(1.5, 2.0, 0.0), 5.0, None);
    assert!(m.bumped);
    let got = sense(&world, &robot, &SonarConfig::single_ray(), m.pose);
    let want = (0.18 + sonarq_sim::motion::CONTACT_SKIN_M - 0.17) / 10f64.to_radians().cos();
    assert!((got[3] - want).abs() < TOL, "{} vs {want}", got[3]);
}

fn noisy_env(sonar: SonarConfig, seed: u64) -> Env {
    let world: Arc<World> = common::room(6.0, 4.0, Some(Pose::new(3.0, 2.0, 0.0)));
    Env::new(world, EnvConfig { robot: RobotConfig::disc(), sonar, ..EnvConfig::default() }, seed)
        .expect("valid env")
}

/// Mean and standard deviation of sonar `i` over `n` re-senses at the start pose.
fn stats(env: &mut Env, i: usize, n: usize) -> (f64, f64) {
    let start = env.pose();
    let xs: Vec<f64> = (0..n)
        .map(|_| {
            env.set_pose(start).expect("free");
            env.readings()[i]
        })
        .collect();
    let mean = xs.iter().sum::<f64>() / n as f64;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    (mean, var.sqrt())
}

#[test]
fn range_noise_has_the_configured_constant_and_proportional_spread() {
    let exact = {
        let world = common::room(6.0, 4.0, None);
        let robot = Robot::new(&RobotConfig::disc()).expect("disc");
        sense(&world, &robot, &SonarConfig::default(), Pose::new(3.0, 2.0, 0.0))
    };
    let mut env = noisy_env(SonarConfig { range_noise_const_m: 0.05, ..SonarConfig::default() }, 1);
    let (mean, std) = stats(&mut env, 0, 4000);
    assert!((mean - exact[0]).abs() < 0.005, "mean {mean} vs {}", exact[0]);
    assert!((std - 0.05).abs() < 0.005, "std {std}");
    let mut env = noisy_env(SonarConfig { range_noise_proportional: 0.1, ..SonarConfig::default() }, 2);
    let (mean, std) = stats(&mut env, 0, 4000);
    assert!((mean - exact[0]).abs() < 0.01, "mean {mean} vs {}", exact[0]);
    assert!((std - 0.1 * exact[0]).abs() < 0.01 * exact[0] + 0.005, "std {std} vs {}", 0.1 * exact[0]);
}

#[test]
fn angular_noise_perturbs_the_rays_and_dropouts_read_max_range() {
    let mut env = noisy_env(SonarConfig { angle_noise_deg: 5.0, ..SonarConfig::default() }, 3);
    let (_, std) = stats(&mut env, 3, 500);
    assert!(std > 1e-3, "oblique rays change length with their heading: std {std}");
    let env = noisy_env(SonarConfig { dropout_prob: 1.0, ..SonarConfig::default() }, 4);
    assert_eq!(env.readings(), &[5.0; 8], "every sonar drops out");
    let mut env = noisy_env(SonarConfig { dropout_prob: 0.25, ..SonarConfig::default() }, 5);
    let start = env.pose();
    let mut dropped = 0;
    for _ in 0..1000 {
        env.set_pose(start).expect("free");
        dropped += env.readings().iter().filter(|&&r| r == 5.0).count();
    }
    let rate = dropped as f64 / 8000.0;
    assert!((rate - 0.25).abs() < 0.03, "dropout rate {rate}");
}

#[test]
fn readings_stay_within_zero_and_max_range_under_huge_noise() {
    let mut env = noisy_env(
        SonarConfig { range_noise_const_m: 10.0, range_noise_proportional: 3.0, ..SonarConfig::default() },
        6,
    );
    let start = env.pose();
    let (mut zeros, mut maxes) = (0, 0);
    for _ in 0..500 {
        env.set_pose(start).expect("free");
        for &r in env.readings() {
            assert!((0.0..=5.0).contains(&r), "reading {r}");
            zeros += usize::from(r == 0.0);
            maxes += usize::from(r == 5.0);
        }
    }
    assert!(zeros > 0 && maxes > 0, "both clamps are hit: {zeros} zeros, {maxes} maxes");
}

#[test]
fn invalid_sonar_configs_name_the_field() {
    let robot = Robot::new(&RobotConfig::p2dx()).expect("p2dx");
    let cases = [
        (SonarConfig { rays: 0, ..SonarConfig::default() }, "sonar.rays"),
        (SonarConfig { beam_width_deg: 200.0, ..SonarConfig::default() }, "sonar.beam_width_deg"),
        (SonarConfig { max_range_m: 0.0, ..SonarConfig::default() }, "sonar.max_range_m"),
        (SonarConfig { max_range_m: f64::NAN, ..SonarConfig::default() }, "sonar.max_range_m"),
        (SonarConfig { range_noise_const_m: -1.0, ..SonarConfig::default() }, "sonar.range_noise_const_m"),
        (SonarConfig { angle_noise_deg: f64::INFINITY, ..SonarConfig::default() }, "sonar.angle_noise_deg"),
        (SonarConfig { dropout_prob: 1.5, ..SonarConfig::default() }, "sonar.dropout_prob"),
    ];
    for (config, field) in cases {
        let err = SonarArray::new(&robot, &config).expect_err(field);
        assert!(err.to_string().contains(field), "{err}");
    }
}

#[test]
fn the_scan_and_rapier_query_pipeline_casters_agree_on_every_shipped_world() {
    use rand::SeedableRng;
    use sonarq_sim::ChaCha8Rng;
    for path in common::shipped_worlds() {
        let world = World::load(&path).expect("loads");
        for preset in ["p2dx", "disc"] {
            let robot = Robot::new(&RobotConfig::preset(preset).expect("preset")).expect("robot");
            let mut scan = SonarArray::new(&robot, &SonarConfig::default()).expect("scan");
            let mut rapier = SonarArray::new(
                &robot,
                &SonarConfig { caster: Caster::QueryPipeline, ..SonarConfig::default() },
            )
            .expect("query pipeline");
            let mut rng = ChaCha8Rng::seed_from_u64(9);
            let (mut a, mut b) = (vec![0.0; 8], vec![0.0; 8]);
            let mut diffs = Vec::new();
            for _ in 0..200 {
                let pose = world.random_free_pose(&mut rng, &robot, 0.0).expect("free pose");
                scan.sense_exact(&world, pose, &mut a);
                rapier.sense_exact(&world, pose, &mut b);
                for i in 0..8 {
                    diffs.push((a[i] - b[i]).abs());
                    // rapier works in f32: at grazing incidence its error grows past 1e-4 m.
                    assert!(
                        (a[i] - b[i]).abs() < 1e-3,
                        "{} {preset} at {pose:?}: sonar {i} scan {} vs rapier {}",
                        path.display(),
                        a[i],
                        b[i]
                    );
                }
            }
            diffs.sort_by(f64::total_cmp);
            let median = diffs[diffs.len() / 2];
            assert!(median < 1e-5, "{} {preset}: median difference {median}", path.display());
        }
    }
}

#[test]
fn a_transducer_mounted_outside_the_footprint_inside_an_obstacle_reads_zero() {
    use sonarq_sim::SonarMount;
    let world = World::new(
        "pillar",
        vec![
            sonarq_sim::Obstacle::Wall {
                points: vec![[0.0, 0.0], [6.0, 0.0], [6.0, 4.0], [0.0, 4.0]],
                closed: true,
            },
            sonarq_sim::Obstacle::Circle { center: [3.6, 2.0], radius: 0.2 },
        ],
        None,
    )
    .expect("valid");
    let mut config = RobotConfig::disc();
    config.sonars = vec![SonarMount::new(0.6, 0.0, 0.0), SonarMount::new(0.0, 0.0, 90.0)];
    let robot = Robot::new(&config).expect("custom sonars");
    for caster in [Caster::Scan, Caster::QueryPipeline] {
        let got = sense(
            &world,
            &robot,
            &SonarConfig { caster, ..SonarConfig::default() },
            Pose::new(3.0, 2.0, 0.0),
        );
        assert_eq!(got[0], 0.0, "{caster:?}: the transducer at x = 3.6 is inside the pillar");
        assert!((got[1] - 2.0).abs() < TOL, "{caster:?}: {got:?}");
    }
}

/// The documented rule that turns one cone's sensed rays into its reading: each infinite ray
/// read as max range, the cone's reduction, then the clamp to `[0, max]`.
fn reading_of(rays: &[f64], reduction: Reduction, max: f64) -> f64 {
    let ranges = rays.iter().map(|&d| if d == f64::INFINITY { max } else { d });
    let r = match reduction {
        Reduction::Nearest | Reduction::Single => ranges.fold(max, f64::min),
        Reduction::Mean => ranges.sum::<f64>() / rays.len() as f64,
    };
    r.clamp(0.0, max)
}

/// Runs `steps` seeded random actions on `env` (recovering after failures), calling `check`
/// after every step and every recovery.
fn walk(env: &mut Env, steps: usize, seed: u64, mut check: impl FnMut(&Env)) {
    let mut rng = common::SplitMix(seed);
    for _ in 0..steps {
        if env.step(rng.below(env.num_actions())).expect("valid action").failure {
            check(env);
            env.recover().expect("recovers");
        }
        check(env);
    }
}

#[test]
fn with_every_sonar_dropped_out_every_ray_is_infinite_and_every_reading_max() {
    let sonar = SonarConfig { dropout_prob: 1.0, max_range_m: 3.0, ..SonarConfig::default() };
    let config = EnvConfig { sonar, ..EnvConfig::default() };
    let mut env = Env::new(common::shipped("office.toml"), config, 3).expect("env");
    assert_eq!(env.sensed_rays().len(), 8 * 5, "8 sonars of 5 rays");
    walk(&mut env, 300, 1, |env| {
        assert!(env.sensed_rays().iter().all(|&d| d == f64::INFINITY), "{:?}", env.sensed_rays());
        assert!(env.readings().iter().all(|&r| r == 3.0), "{:?}", env.readings());
    });
}

#[test]
fn the_sensed_rays_reduce_to_the_readings_bit_for_bit_under_noise() {
    for reduction in [Reduction::Nearest, Reduction::Mean, Reduction::Single] {
        let sonar = SonarConfig {
            reduction,
            max_range_m: 3.0,
            range_noise_const_m: 0.05,
            range_noise_proportional: 0.05,
            angle_noise_deg: 3.0,
            dropout_prob: 0.1,
            ..SonarConfig::default()
        };
        let config = EnvConfig { sonar, ..EnvConfig::default() };
        let mut env = Env::new(common::shipped("office.toml"), config, 5).expect("env");
        let k = env.sonar().rays_per_sonar();
        assert_eq!(
            k,
            if reduction == Reduction::Single { 1 } else { 5 },
            "{reduction:?}: rays actually cast"
        );
        let (mut no_echo, mut echoes, mut beyond_max) = (0, 0, 0);
        walk(&mut env, 1500, 2, |env| {
            let rays = env.sensed_rays();
            assert_eq!(rays.len(), env.num_sonars() * k);
            for (i, (cone, &reading)) in rays.chunks_exact(k).zip(env.readings()).enumerate() {
                let want = reading_of(cone, reduction, 3.0);
                assert_eq!(
                    want.to_bits(),
                    reading.to_bits(),
                    "{reduction:?} sonar {i}: rays {cone:?} read {reading}"
                );
            }
            no_echo += rays.iter().filter(|d| d.is_infinite()).count();
            echoes += rays.iter().filter(|d| d.is_finite()).count();
            beyond_max += rays.iter().filter(|&&d| d.is_finite() && d > 3.0).count();
        });
        assert!(no_echo > 100 && echoes > 100, "{reduction:?}: {no_echo} rays without echo, {echoes} with");
        assert!(beyond_max > 0, "{reduction:?}: range noise shifts some echoes past max range");
    }
}

#[test]
fn noiseless_rays_equal_a_fresh_noiseless_cast() {
    for caster in [Caster::Scan, Caster::QueryPipeline] {
        let sonar = SonarConfig { caster, max_range_m: 3.0, ..SonarConfig::default() };
        let config = EnvConfig { sonar: sonar.clone(), ..EnvConfig::default() };
        let world = common::shipped("office.toml");
        let mut env = Env::new(world.clone(), config, 8).expect("env");
        let mut fresh = SonarArray::new(env.robot(), &sonar).expect("sonar");
        let mut out = vec![0.0; fresh.len()];
        let (k, beam) = (fresh.rays_per_sonar(), 15f64.to_radians());
        walk(&mut env, 400, 4, |env| {
            let pose = env.pose();
            fresh.sense_exact(&world, pose, &mut out);
            // (The two scans may gather the boundaries in another order: ties can move an ulp.)
            let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x == y || (x - y).abs() < 1e-9);
            assert!(same(fresh.sensed_rays(), env.sensed_rays()), "{caster:?}: the same cast again");
            assert!(same(&out, env.readings()), "{caster:?}: {out:?} vs {:?}", env.readings());
            for (i, (mount, cone)) in
                env.robot().sonars().iter().zip(env.sensed_rays().chunks_exact(k)).enumerate()
            {
                let (ox, oy) = pose.transform_point(mount.x_m, mount.y_m);
                for (j, &ray) in cone.iter().enumerate() {
                    let a = pose.theta + mount.heading_deg.to_radians() - beam / 2.0
                        + beam * j as f64 / (k - 1) as f64;
                    match world.cast_ray([ox, oy], [a.cos(), a.sin()], 3.0) {
                        None => assert!(
                            ray == f64::INFINITY || ray > 3.0 - 1e-3,
                            "{caster:?} sonar {i} ray {j}: {ray}"
                        ),
                        Some(d) => assert!(
                            (ray - d).abs() < 1e-3 || (ray.is_infinite() && d > 3.0 - 1e-3),
                            "{caster:?} sonar {i} ray {j}: {ray} vs {d}"
                        ),
                    }
                }
            }
        });
    }
}
