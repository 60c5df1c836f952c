//! `MapConfig`: defaults, validation naming `map.<field>`, TOML, and the grid-size limit.

use sonarq_map::{MAX_CELLS, MapConfig, MapError, Mapper, OdometryNoise};

#[test]
fn the_default_config_is_valid_and_documented_values_hold() {
    let c = MapConfig::default();
    c.validate().expect("defaults are valid");
    assert_eq!((c.resolution_m, c.l_free, c.l_occ, c.l_min, c.l_max), (0.05, -0.4, 0.85, -2.0, 3.5));
    assert_eq!(
        (c.occupied_thickness_m, c.occupied_thresh, c.free_thresh, c.margin_m),
        (0.1, 0.65, 0.25, 0.5)
    );
    assert!(c.odometry.is_zero());
}

#[test]
fn each_bad_field_is_named_with_its_value_and_limit() {
    type Case = (fn(&mut MapConfig), &'static str, &'static str);
    let cases: [Case; 14] = [
        (|c| c.resolution_m = 0.0, "map.resolution_m = 0", "[0.001, 10]"),
        (|c| c.resolution_m = f64::NAN, "map.resolution_m = NaN", "[0.001, 10]"),
        (|c| c.margin_m = -1.0, "map.margin_m = -1", "[0, 100]"),
        (|c| c.l_free = 0.4, "map.l_free = 0.4", "negative"),
        (|c| c.l_occ = -0.1, "map.l_occ = -0.1", "positive"),
        (|c| c.l_occ = 30.0, "map.l_occ = 30", "at most 20"),
        (|c| c.l_min = 0.0, "map.l_min = 0", "negative"),
        (|c| c.l_max = f64::INFINITY, "map.l_max = inf", "positive"),
        (|c| c.occupied_thickness_m = 0.01, "map.occupied_thickness_m = 0.01", "map.resolution_m = 0.05"),
        (|c| c.occupied_thresh = 1.0, "map.occupied_thresh = 1", "(0, 1)"),
        (|c| c.free_thresh = 0.7, "map.free_thresh = 0.7", "map.occupied_thresh = 0.65"),
        (|c| c.odometry.rot_per_rad = -0.1, "map.odometry.rot_per_rad = -0.1", "[0, 10]"),
        (|c| c.odometry.trans_per_m = 11.0, "map.odometry.trans_per_m = 11", "[0, 10]"),
        (|c| c.odometry.trans_per_rad = f64::NAN, "map.odometry.trans_per_rad = NaN", "[0, 10]"),
    ];
    for (set, field, limit) in cases {
        let mut c = MapConfig::default();
        set(&mut c);
        let err = c.validate().expect_err(field);
        let text = err.to_string();
        assert!(matches!(err, MapError::Config { .. }), "{text}");
        assert!(text.contains(field) && text.contains(limit), "{field} / {limit}: {text}");
        let err = Mapper::new(c, [0.0, 0.0, 1.0, 1.0]).expect_err("Mapper::new validates too");
        assert!(err.to_string().contains(field), "{err}");
    }
}

#[test]
fn toml_fills_defaults_and_rejects_unknown_keys() {
    let c: MapConfig =
        toml::from_str("resolution_m = 0.1\n[odometry]\ntrans_per_m = 0.02\n").expect("parses");
    assert_eq!(c.resolution_m, 0.1);
    assert_eq!(c.odometry, OdometryNoise { trans_per_m: 0.02, ..OdometryNoise::default() });
    assert_eq!(c.l_occ, MapConfig::default().l_occ);
    let err = toml::from_str::<MapConfig>("resolution = 0.1\n").expect_err("unknown key");
    assert!(err.to_string().contains("unknown field `resolution`"), "{err}");
    let back: MapConfig = toml::from_str(&toml::to_string(&c).expect("serialises")).expect("parses");
    assert_eq!(back, c, "round trip");
}

#[test]
fn a_100_m_square_world_at_5_cm_fits_and_a_1_km_one_is_refused() {
    let map = Mapper::new(MapConfig::default(), [0.0, 0.0, 100.0, 100.0]).expect("100 m × 100 m at 0.05 m");
    assert_eq!((map.grid().width(), map.grid().height()), (2020, 2020));
    assert_eq!(map.log_odds().len(), 2020 * 2020);
    let err = Mapper::new(MapConfig::default(), [0.0, 0.0, 1000.0, 1000.0]).expect_err("1 km at 0.05 m");
    let text = err.to_string();
    assert!(matches!(err, MapError::GridTooLarge { .. }), "{text}");
    assert!(text.contains("20020 x 20020") && text.contains(&MAX_CELLS.to_string()), "{text}");
    assert!(text.contains("map.resolution_m"), "says what to change: {text}");
}

#[test]
fn bad_bounds_are_refused() {
    for bounds in [[0.0, 0.0, f64::NAN, 1.0], [1.0, 0.0, 0.0, 1.0], [0.0, f64::NEG_INFINITY, 1.0, 1.0]] {
        let err = Mapper::new(MapConfig::default(), bounds).expect_err("bad bounds");
        assert!(matches!(err, MapError::Bounds { .. }), "{bounds:?}: {err}");
    }
    let point = Mapper::new(MapConfig { margin_m: 0.0, ..MapConfig::default() }, [1.0, 1.0, 1.0, 1.0])
        .expect("a point");
    assert_eq!(point.grid().len(), 1, "at least one cell");
}

#[test]
fn an_extent_that_is_a_whole_number_of_cells_gets_exactly_that_many() {
    let map = Mapper::new(MapConfig { margin_m: 0.0, ..MapConfig::default() }, [0.0, 0.0, 10.0, 0.3])
        .expect("valid");
    assert_eq!((map.grid().width(), map.grid().height()), (200, 6));
    assert_eq!(map.grid().extent()[2], 10.0);
}
