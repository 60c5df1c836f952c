//! `map.png`: grey levels, row order, and the true walls in colour.

use sonarq_map::{MapConfig, Mapper, SonarBeam, TRUE_WALL_ALPHA, TRUE_WALL_RGB};

#[test]
fn the_png_is_one_pixel_per_cell_top_row_first_with_the_walls_blended_in() {
    let config = MapConfig { margin_m: 0.0, ..MapConfig::default() };
    let mut map = Mapper::new(config, [0.0, 0.0, 2.0, 1.0]).expect("valid map");
    let sonar = SonarBeam::from_degrees(0.0, 0.0, 0.0, 10.0, 5.0);
    for _ in 0..10 {
        map.update([0.2, 0.825, 0.0], &[sonar], &[1.0]).expect("valid update");
    }
    // A true wall along the bottom row's centres (y = 0.025).
    let bytes = map.png_bytes(&[[0.0, 0.025, 2.0, 0.025]]).expect("renders");
    let image = image::load_from_memory(&bytes).expect("a PNG").to_rgb8();
    assert_eq!((image.width(), image.height()), (40, 20));
    // Row 0 of the image is the top of the map: the beam at y = 0.825 is image row 3.
    assert_eq!(
        image.get_pixel(10, 3).0,
        [225, 225, 225],
        "free after ten passes: l = l_min, p = 0.12, 255 · 0.88"
    );
    assert_eq!(image.get_pixel(24, 3).0, [7, 7, 7], "the echo at x = 1.2: l = l_max, p = 0.971, 255 · 0.029");
    assert_eq!(image.get_pixel(35, 10).0, [128, 128, 128], "unknown: p = 0.5");
    // The wall's bottom row, blended over unknown grey.
    let blend = |c: u8| (TRUE_WALL_ALPHA * f32::from(c) + (1.0 - TRUE_WALL_ALPHA) * 127.5).round() as u8;
    assert_eq!(image.get_pixel(35, 19).0, TRUE_WALL_RGB.map(blend), "true wall over unknown");
}

#[test]
fn write_png_writes_the_same_bytes_and_rejects_non_finite_walls() {
    let map = Mapper::new(MapConfig::default(), [0.0, 0.0, 1.0, 1.0]).expect("valid map");
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("map.png");
    let walls = [[0.0, 0.0, 1.0, 0.0]];
    map.write_png(&path, &walls).expect("written");
    assert_eq!(std::fs::read(&path).expect("file"), map.png_bytes(&walls).expect("bytes"));
    let err = map.write_png(&path, &[[0.0, 0.0, f64::INFINITY, 0.0]]).expect_err("infinite wall");
    assert!(err.to_string().contains("segments[0]"), "{err}");
}
