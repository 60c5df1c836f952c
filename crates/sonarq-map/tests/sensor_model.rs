//! The cone inverse sensor model on hand-made cases.

use sonarq_map::{MapConfig, MapError, Mapper, SonarBeam};

use crate::common::{check_against_reference, p2dx_sonars};

/// A 6 m × 4 m map whose cell centres lie at −0.475 + 0.05·k (default margin and resolution).
fn map() -> Mapper {
    Mapper::new(MapConfig::default(), [0.0, 0.0, 6.0, 4.0]).expect("valid map")
}

fn forward_beam() -> SonarBeam {
    SonarBeam::from_degrees(0.0, 0.0, 0.0, 15.0, 5.0)
}

/// Log-odds of the cell containing (x, y).
fn at(map: &Mapper, x: f64, y: f64) -> f32 {
    map.log_odds()[map.grid().cell_of(x, y).expect("on the map")]
}

/// The robot sits on a cell centre, so the beam's axis runs through centres 0.05 m apart.
const POSE: [f64; 3] = [1.025, 2.025, 0.0];

#[test]
fn a_wall_at_a_known_distance_frees_the_cells_before_it_marks_the_arc_and_nothing_beyond() {
    let mut map = map();
    // Echo at 2.01 m: free below 1.96 m, occupied within [1.96, 2.06] m.
    map.update(POSE, &[forward_beam()], &[2.01]).expect("valid update");
    for k in 1..=39 {
        let x = POSE[0] + 0.05 * f64::from(k);
        assert_eq!(at(&map, x, POSE[1]), -0.4, "cell {k} before the wall at x = {x} is free");
    }
    for k in [40, 41] {
        let x = POSE[0] + 0.05 * f64::from(k);
        assert_eq!(at(&map, x, POSE[1]), 0.85, "cell {k} on the arc at x = {x} is occupied");
    }
    for k in 42..90 {
        let x = POSE[0] + 0.05 * f64::from(k);
        assert_eq!(at(&map, x, POSE[1]), 0.0, "cell {k} beyond the wall at x = {x} is untouched");
    }
    // Off the axis: 0.2 m to the side at 1 m is inside the 7.5° half-width plus half a cell
    // (0.13 + 0.025 m) only up to 0.155 m; behind the sonar nothing changes.
    assert_eq!(at(&map, POSE[0] + 1.0, POSE[1] + 0.1), -0.4, "inside the cone");
    assert_eq!(at(&map, POSE[0] + 1.0, POSE[1] + 0.2), 0.0, "outside the cone");
    assert_eq!(at(&map, POSE[0] - 0.1, POSE[1]), 0.0, "behind the sonar");
    // The arc bends with the range: 7° off the axis at 2.01 m.
    let a = 7.0_f64.to_radians();
    assert_eq!(at(&map, POSE[0] + 2.01 * a.cos(), POSE[1] + 2.01 * a.sin()), 0.85, "arc off the axis");
}

#[test]
fn a_max_range_reading_clears_the_cone_to_max_range_and_marks_nothing() {
    let mut map = map();
    map.update(POSE, &[forward_beam()], &[5.0]).expect("valid update");
    assert!(map.log_odds().iter().all(|&l| l == 0.0 || l == -0.4), "only free updates");
    assert_eq!(at(&map, POSE[0] + 4.45, POSE[1]), -0.4, "4.45 m out is cleared");
    let cleared = map.log_odds().iter().filter(|&&l| l < 0.0).count();
    // The cone's area, 15° of a 5 m disc (clipped by the map's right edge at 6.5 m, 5.475 m
    // from the robot, so nothing is lost), plus half a cell either side: ≈ 3.3 m² = 1300 cells.
    assert!((1250..1450).contains(&cleared), "{cleared} cells cleared");
}

#[test]
fn infinite_and_nan_readings_are_no_echo() {
    let mut max = map();
    max.update(POSE, &[forward_beam()], &[5.0]).expect("valid update");
    for reading in [f64::INFINITY, f64::NAN, 7.5] {
        let mut map = map();
        map.update(POSE, &[forward_beam()], &[reading]).expect("valid update");
        assert_eq!(map.log_odds(), max.log_odds(), "reading {reading} is the same as no echo");
    }
}

#[test]
fn a_negative_reading_changes_nothing() {
    let mut map = map();
    for reading in [-0.5, f64::NEG_INFINITY] {
        map.update(POSE, &[forward_beam()], &[reading]).expect("valid update");
    }
    assert!(map.log_odds().iter().all(|&l| l == 0.0));
    assert_eq!(map.updates(), 2, "the calls still count");
}

#[test]
fn a_zero_reading_marks_only_the_arc_around_the_transducer() {
    let mut map = map();
    // 0.025 m behind a cell centre, so that the centre is inside the 0.05 m arc.
    map.update([1.0, 2.025, 0.0], &[forward_beam()], &[0.0]).expect("valid update");
    assert!(map.log_odds().iter().all(|&l| l == 0.0 || l == 0.85), "nothing freed");
    assert_eq!(at(&map, 1.025, 2.025), 0.85, "the arc within 0.05 m");
    assert_eq!(at(&map, 1.075, 2.025), 0.0, "nothing 0.075 m out");
}

#[test]
fn log_odds_clamp_after_many_updates() {
    let mut map = map();
    for _ in 0..100 {
        map.update(POSE, &[forward_beam()], &[2.01]).expect("valid update");
    }
    assert_eq!(at(&map, POSE[0] + 1.0, POSE[1]), -2.0, "free cells stop at l_min");
    assert_eq!(at(&map, POSE[0] + 2.0, POSE[1]), 3.5, "occupied cells stop at l_max");
    assert!(map.log_odds().iter().all(|&l| (-2.0..=3.5).contains(&l)));
    assert!((0.97..0.971).contains(&map.probability_at(POSE[0] + 2.0, POSE[1]).expect("on the map")));
}

#[test]
fn a_single_ray_updates_one_cell_in_every_row_and_column_it_crosses() {
    let mut map = map();
    let ray = SonarBeam::from_degrees(0.0, 0.0, 0.0, 0.0, 5.0);
    let pose = [0.5, 0.5, 33.0_f64.to_radians()];
    map.update(pose, &[ray], &[3.0]).expect("valid update");
    let grid = *map.grid();
    let touched: Vec<[i64; 2]> = (0..grid.len())
        .filter(|&i| map.log_odds()[i] != 0.0)
        .map(|i| [(i % grid.width()) as i64, (i / grid.width()) as i64])
        .collect();
    let (c0, c1) = (
        grid.cell_of(pose[0], pose[1]).expect("on"),
        grid.cell_of(0.5 + 2.9 * 33f64.to_radians().cos(), 0.5 + 2.9 * 33f64.to_radians().sin()).expect("on"),
    );
    let (w, lo_col, hi_col) =
        (grid.width() as i64, c0 as i64 % grid.width() as i64, c1 as i64 % grid.width() as i64);
    let (lo_row, hi_row) = (c0 as i64 / w, c1 as i64 / w);
    for col in lo_col + 1..hi_col {
        assert!(touched.iter().any(|c| c[0] == col), "column {col} crossed but not updated");
    }
    for row in lo_row + 1..hi_row {
        assert!(touched.iter().any(|c| c[1] == row), "row {row} crossed but not updated");
    }
    assert!(
        touched.len() < 3 * (hi_col - lo_col + hi_row - lo_row) as usize,
        "a thin line: {} cells",
        touched.len()
    );
}

#[test]
fn the_mount_offset_and_robot_heading_place_the_cone() {
    let mut map = map();
    // Facing +y with a sonar 0.2 m ahead and 0.1 m to the left, looking further left (−x).
    let beam = SonarBeam::from_degrees(0.2, 0.1, 90.0, 15.0, 5.0);
    map.update([3.0, 1.0, 90.0_f64.to_radians()], &[beam], &[1.0]).expect("valid update");
    // The transducer is at (2.9, 1.2) and the echo 1 m further along −x.
    assert_eq!(at(&map, 2.4, 1.2), -0.4, "free half-way");
    assert_eq!(at(&map, 1.9, 1.2), 0.85, "the echo at x = 1.9");
    assert_eq!(at(&map, 3.4, 1.2), 0.0, "nothing on the other side");
}

#[test]
fn the_cone_matches_the_brute_force_model_on_every_cell() {
    let config = MapConfig::default();
    let bounds = [0.0, 0.0, 6.0, 4.0];
    let cases = [
        ([1.0, 2.0, 0.0], 2.0),
        ([1.013, 2.07, 0.3], 3.3),
        ([5.0, 3.0, 2.5], 4.2),
        ([3.0, 2.0, -1.9], 1.3),
        ([3.0, 2.0, 1.57], 5.0),
        ([0.2, 0.3, 0.78], f64::NAN),
        ([6.3, 4.2, 3.9], 2.7),
        ([-3.0, 2.0, 0.1], 4.0),
    ];
    for beam in [
        SonarBeam::from_degrees(0.1, -0.05, 20.0, 15.0, 5.0),
        SonarBeam::from_degrees(0.0, 0.0, 0.0, 0.0, 5.0),
        SonarBeam::from_degrees(0.0, 0.0, -45.0, 60.0, 3.0),
    ] {
        for (pose, reading) in cases {
            let (checked, _) = check_against_reference(&config, bounds, pose, beam, reading);
            assert!(checked > 9_000, "{checked} cells checked");
        }
    }
}

#[test]
fn mismatched_lengths_bad_beams_and_non_finite_poses_are_errors_that_change_nothing() {
    let mut map = map();
    let sonars = p2dx_sonars();
    let err = map.update(POSE, &sonars, &[1.0; 7]).expect_err("7 readings for 8 sonars");
    assert!(matches!(&err, MapError::Input { field, .. } if field == "readings"), "{err}");
    assert!(err.to_string().contains("7 readings for 8 sonars"), "{err}");
    let mut bad = forward_beam();
    bad.beam_width_rad = 4.0;
    let err = map.update(POSE, &[bad], &[1.0]).expect_err("a 229° beam");
    assert!(err.to_string().contains("sonars[0].beam_width_rad"), "{err}");
    let err = map.update([f64::NAN, 0.0, 0.0], &sonars, &[1.0; 8]).expect_err("a NaN pose");
    assert!(err.to_string().contains("pose"), "{err}");
    assert!(map.log_odds().iter().all(|&l| l == 0.0));
    assert_eq!(map.updates(), 0);
}

#[test]
fn clear_forgets_the_map() {
    let mut map = map();
    map.update(POSE, &[forward_beam()], &[2.0]).expect("valid update");
    map.clear();
    assert!(map.log_odds().iter().all(|&l| l == 0.0));
    assert_eq!(map.updates(), 0);
}
