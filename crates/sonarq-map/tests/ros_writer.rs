//! ROS `map_saver` output: the exact bytes of the PGM and YAML, and a round trip.

use sonarq_map::{GridSpec, MapConfig, MapError, Mapper, Occupancy, ros_pgm_bytes, ros_yaml_text};

use crate::common::scanned_box_room;

#[test]
fn the_pgm_has_map_saver_header_and_starts_with_the_top_row() {
    // 3 × 2 cells at 0.05 m with no margin.
    use Occupancy::{Free, Occupied, Unknown};
    let grid = GridSpec::covering([0.0, 0.0, 0.15, 0.1], 0.05, 0.0).expect("valid grid");
    assert_eq!((grid.width(), grid.height()), (3, 2));
    // Bottom row (y = 0 … 0.05) first in cell order, then the top row.
    let cells = [Free, Occupied, Unknown, Occupied, Unknown, Free];
    let bytes = ros_pgm_bytes(&grid, &cells).expect("one cell each");
    let mut want = b"P5\n# CREATOR: map_saver.cpp 0.050 m/pix\n3 2\n255\n".to_vec();
    want.extend([0, 205, 254]); // top row: Occupied, Unknown, Free
    want.extend([254, 0, 205]); // bottom row: Free, Occupied, Unknown
    assert_eq!(bytes, want);
}

#[test]
fn the_yaml_is_map_saver_text() {
    let grid = GridSpec::covering([-1.0, 2.0, 3.0, 4.0], 0.05, 0.5).expect("valid grid");
    assert_eq!(
        ros_yaml_text(&grid, "map"),
        "image: map.pgm\nresolution: 0.050000\norigin: [-1.500000, 1.500000, 0.000000]\nnegate: 0\n\
         occupied_thresh: 0.65\nfree_thresh: 0.196\n\n"
    );
}

#[test]
fn the_pgm_length_must_match_the_grid() {
    let grid = GridSpec::covering([0.0, 0.0, 0.15, 0.1], 0.05, 0.0).expect("valid grid");
    let err = ros_pgm_bytes(&grid, &[Occupancy::Free; 5]).expect_err("5 cells for 6");
    assert!(err.to_string().contains("5 cells for a grid of 6 cells"), "{err}");
}

#[test]
fn write_ros_map_writes_the_pgm_and_yaml_it_describes() {
    let dir = tempfile::tempdir().expect("temp dir");
    let map = Mapper::new(MapConfig::default(), [0.0, 0.0, 1.0, 1.0]).expect("valid map");
    let files = map.write_ros_map(dir.path(), "built_map").expect("written");
    assert_eq!(files.pgm, dir.path().join("built_map.pgm"));
    assert_eq!(files.yaml, dir.path().join("built_map.yaml"));
    let pgm = std::fs::read(&files.pgm).expect("pgm");
    assert_eq!(pgm, ros_pgm_bytes(map.grid(), &map.trinary()).expect("bytes"));
    assert!(pgm[pgm.len() - 400..].iter().all(|&b| b == 205), "an empty map is unknown");
    let yaml = std::fs::read_to_string(&files.yaml).expect("yaml");
    assert_eq!(yaml, ros_yaml_text(map.grid(), "built_map"));
}

#[test]
fn a_stem_that_is_not_a_plain_file_name_is_rejected() {
    let dir = tempfile::tempdir().expect("temp dir");
    let map = Mapper::new(MapConfig::default(), [0.0, 0.0, 1.0, 1.0]).expect("valid map");
    for stem in ["", "..", "a/b", "map: x", "m\n", "é"] {
        let err = map.write_ros_map(dir.path(), stem).expect_err(stem);
        assert!(matches!(&err, MapError::Input { field, .. } if field == "stem"), "{stem:?}: {err}");
    }
    assert_eq!(std::fs::read_dir(dir.path()).expect("dir").count(), 0, "nothing written");
}

#[test]
fn a_box_room_round_trips_through_the_pgm_with_its_walls_in_place() {
    // A 4 m × 3 m room scanned from its lower-left quarter only: the bottom and left walls
    // are seen from close up, the top-right corner hardly; a y flip would move them.
    let config = MapConfig::default();
    let (map, _) = scanned_box_room(&config, 4.0, 3.0, &[[1.0, 1.0], [1.5, 0.8], [0.8, 1.4]]);
    let dir = tempfile::tempdir().expect("temp dir");
    let files = map.write_ros_map(dir.path(), "room").expect("written");
    let image = image::open(&files.pgm).expect("the image crate reads map_saver's PGM").to_luma8();
    let grid = *map.grid();
    assert_eq!((image.width() as usize, image.height() as usize), (grid.width(), grid.height()));
    // The pixel of world point (x, y): column from the left, row from the top.
    let pixel = |x: f64, y: f64| {
        let [ox, oy] = grid.origin();
        let col = ((x - ox) / grid.resolution_m()) as u32;
        let row = grid.height() as u32 - 1 - ((y - oy) / grid.resolution_m()) as u32;
        image.get_pixel(col, row)[0]
    };
    // Along the bottom wall y = 0 and the left wall x = 0, within the sonars' reach: black.
    let bottom = (2..30).filter(|&k| pixel(0.1 * f64::from(k), 0.01) == 0).count();
    let left = (2..25).filter(|&k| pixel(0.01, 0.1 * f64::from(k)) == 0).count();
    assert!(bottom >= 24, "{bottom} of 28 bottom-wall samples occupied");
    assert!(left >= 20, "{left} of 23 left-wall samples occupied");
    // The room's inside near the robot is free, outside the walls unknown.
    assert_eq!(pixel(1.2, 1.1), 254, "inside is free");
    assert_eq!(pixel(-0.3, 1.0), 205, "behind the left wall is unknown");
    assert_eq!(pixel(2.0, -0.3), 205, "behind the bottom wall is unknown");
    // The YAML's origin places pixel (0, height − 1) at the grid's origin.
    let yaml = std::fs::read_to_string(&files.yaml).expect("yaml");
    assert!(yaml.contains("origin: [-0.500000, -0.500000, 0.000000]"), "{yaml}");
}
