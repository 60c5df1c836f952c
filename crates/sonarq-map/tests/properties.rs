//! Invariants of the sensor model, for any pose, beam and reading.

use proptest::prelude::*;
use sonarq_map::{MapConfig, Mapper, SonarBeam};

use crate::common::{check_against_reference, p2dx_sonars};

const BOUNDS: [f64; 4] = [0.0, 0.0, 4.0, 3.0];

fn beam() -> impl Strategy<Value = SonarBeam> {
    (-0.3..0.3_f64, -0.3..0.3_f64, -4.0..4.0_f64, 0.0..2.0_f64, 0.2..6.0_f64).prop_map(
        |(x_m, y_m, heading_rad, beam_width_rad, max_range_m)| SonarBeam {
            x_m,
            y_m,
            heading_rad,
            beam_width_rad,
            max_range_m,
        },
    )
}

fn pose() -> impl Strategy<Value = [f64; 3]> {
    [-2.0..6.0_f64, -2.0..5.0_f64, -10.0..10.0_f64]
}

fn reading() -> impl Strategy<Value = f64> {
    prop_oneof![4 => -0.5..7.0_f64, 1 => Just(f64::INFINITY), 1 => Just(f64::NAN), 1 => Just(0.0)]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn log_odds_stay_within_the_clamps(steps in prop::collection::vec((pose(), prop::collection::vec(0.1..6.0_f64, 8)), 1..40)) {
        let config = MapConfig { l_occ: 2.0, l_free: -1.5, ..MapConfig::default() };
        let (lo, hi) = (config.l_min as f32, config.l_max as f32);
        let mut map = Mapper::new(config, BOUNDS).expect("valid map");
        let sonars = p2dx_sonars();
        for (pose, readings) in &steps {
            map.update(*pose, &sonars, readings).expect("valid update");
        }
        for &l in map.log_odds() {
            prop_assert!((lo..=hi).contains(&l), "{l} outside [{lo}, {hi}]");
        }
    }

    #[test]
    fn one_update_changes_only_cells_inside_its_cone(pose in pose(), beam in beam(), reading in reading()) {
        let config = MapConfig::default();
        let mut map = Mapper::new(config.clone(), BOUNDS).expect("valid map");
        map.update(pose, &[beam], &[reading]).expect("valid update");
        let grid = *map.grid();
        let (s, c) = pose[2].sin_cos();
        let apex = [pose[0] + c * beam.x_m - s * beam.y_m, pose[1] + s * beam.x_m + c * beam.y_m];
        let echo = reading.is_finite() && reading < beam.max_range_m;
        let reach = if echo { reading + 0.5 * config.occupied_thickness_m } else { beam.max_range_m };
        let phi = pose[2] + beam.heading_rad;
        let half = 0.5 * beam.beam_width_rad;
        let h = 0.5 * config.resolution_m;
        for (i, &l) in map.log_odds().iter().enumerate() {
            if l == 0.0 {
                continue;
            }
            prop_assert!(l == -0.4 || l == 0.85, "one update adds one increment: {l}");
            let [x, y] = grid.cell_center(i);
            let p = [x - apex[0], y - apex[1]];
            let d = p[0].hypot(p[1]);
            // Inside the cone's bounding box and its disc.
            prop_assert!(x >= apex[0] - reach - 1e-9 && x <= apex[0] + reach + 1e-9, "x {x} outside the box");
            prop_assert!(y >= apex[1] - reach - 1e-9 && y <= apex[1] + reach + 1e-9, "y {y} outside the box");
            prop_assert!(d <= reach + 1e-9, "cell at {d} m beyond {reach} m");
            // Inside the widened wedge, in front of the transducer.
            let cross = |a: f64| a.cos() * p[1] - a.sin() * p[0];
            prop_assert!(cross(phi - half) >= -h - 1e-9 && -cross(phi + half) >= -h - 1e-9, "cell {p:?} outside the wedge");
            prop_assert!(p[0] * phi.cos() + p[1] * phi.sin() >= -1e-9, "cell {p:?} behind the transducer");
            if l > 0.0 {
                prop_assert!(echo && d >= reading - 0.5 * config.occupied_thickness_m - 1e-9, "occupied at {d} m before the arc");
            }
        }
    }

    #[test]
    fn every_cell_matches_the_brute_force_model(pose in pose(), beam in beam(), reading in reading()) {
        check_against_reference(&MapConfig::default(), BOUNDS, pose, beam, reading);
    }

    #[test]
    fn no_pose_or_reading_panics(pose in prop::array::uniform3(any::<f64>()), readings in prop::collection::vec(any::<f64>(), 8)) {
        let mut map = Mapper::new(MapConfig::default(), BOUNDS).expect("valid map");
        let result = map.update(pose, &p2dx_sonars(), &readings);
        prop_assert_eq!(result.is_ok(), pose.iter().all(|v| v.is_finite()), "an error only for a non-finite pose");
    }
}
