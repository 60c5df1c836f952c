//! Map metrics against the truth, and the truth's rasterised walls.

use sonarq_map::{GridSpec, MapConfig, MapMetrics, Mapper, Occupancy, Truth};

use crate::common::{box_walls, scanned_box_room};

fn room_grid() -> GridSpec {
    GridSpec::covering([0.0, 0.0, 4.0, 3.0], 0.05, 0.5).expect("valid grid")
}

fn inside_room(x: f64, y: f64) -> bool {
    (0.0..4.0).contains(&x) && (0.0..3.0).contains(&y)
}

#[test]
fn a_map_that_is_the_truth_scores_one_everywhere() {
    let grid = room_grid();
    let truth = Truth::from_free_fn(&grid, &box_walls(0.0, 0.0, 4.0, 3.0), inside_room).expect("truth");
    let cells: Vec<Occupancy> =
        truth.boundary().iter().map(|&b| if b { Occupancy::Occupied } else { Occupancy::Free }).collect();
    let m = MapMetrics::compute(&truth, &cells).expect("same grid");
    assert_eq!(m.occupied_precision, Some(1.0));
    assert_eq!(m.occupied_recall, Some(1.0));
    assert_eq!(m.explored_free_fraction, Some(1.0));
    assert_eq!(m.mapped_occupied_cells, truth.boundary_cells());
    assert_eq!(m.true_free_cells, 80 * 60, "the 4 m × 3 m room's cells");
    // The walls' cells: two rows of 80 and two columns of 60 cells, sharing corners, plus the
    // cells on the far side of the walls that lie on the room's edges (x = 4 and y = 3 are cell
    // boundaries, and a segment on a boundary touches the cells on both sides).
    assert!((276..=290).contains(&truth.boundary_cells()), "{} boundary cells", truth.boundary_cells());
}

#[test]
fn an_empty_map_has_no_precision_no_recall_and_nothing_explored() {
    let map = Mapper::new(MapConfig::default(), [0.0, 0.0, 4.0, 3.0]).expect("valid map");
    let truth = Truth::from_free_fn(map.grid(), &box_walls(0.0, 0.0, 4.0, 3.0), inside_room).expect("truth");
    let m = map.metrics(&truth).expect("same grid");
    assert_eq!(m.occupied_precision, None, "no occupied cell: precision undefined");
    assert_eq!(m.occupied_recall, Some(0.0));
    assert_eq!(m.explored_free_fraction, Some(0.0));
    assert_eq!((m.mapped_occupied_cells, m.mapped_free_cells, m.explored_free_cells), (0, 0, 0));
    let json = serde_json::to_string(&m).expect("serialises");
    assert!(json.contains("\"occupied_precision\":null"), "{json}");
}

#[test]
fn occupied_cells_one_cell_off_still_match_and_two_off_do_not() {
    let grid = GridSpec::covering([0.0, 0.0, 2.0, 2.0], 0.05, 0.0).expect("valid grid");
    // A horizontal wall along the middle of row 20: y = 1.025.
    let truth =
        Truth::from_free_cells(&grid, &[[0.0, 1.025, 2.0, 1.025]], vec![true; grid.len()]).expect("truth");
    assert_eq!(truth.boundary_cells(), 40);
    let row = |r: usize| -> Vec<Occupancy> {
        (0..grid.len()).map(|i| if i / 40 == r { Occupancy::Occupied } else { Occupancy::Unknown }).collect()
    };
    let near = MapMetrics::compute(&truth, &row(21)).expect("same grid");
    assert_eq!((near.occupied_precision, near.occupied_recall), (Some(1.0), Some(1.0)));
    let far = MapMetrics::compute(&truth, &row(22)).expect("same grid");
    assert_eq!((far.occupied_precision, far.occupied_recall), (Some(0.0), Some(0.0)));
    assert_eq!(far.explored_free_fraction, Some(40.0 / 1600.0), "one known row of 40 cells");
}

#[test]
fn a_scanned_box_room_finds_every_wall_and_most_occupied_cells_are_on_one() {
    // The p2dx ring turning in place on a 6 × 4 lattice of poses in a 4 m × 3 m room.
    let poses: Vec<[f64; 2]> = (0..6)
        .flat_map(|i| (0..4).map(move |j| [0.5 + 0.6 * f64::from(i), 0.5 + 0.65 * f64::from(j)]))
        .collect();
    let (map, walls) = scanned_box_room(&MapConfig::default(), 4.0, 3.0, &poses);
    let truth = Truth::from_free_fn(map.grid(), &walls, inside_room).expect("truth");
    let m = map.metrics(&truth).expect("same grid");
    let (p, r, e) = (
        m.occupied_precision.expect("p"),
        m.occupied_recall.expect("r"),
        m.explored_free_fraction.expect("e"),
    );
    // A 15° cone marks its whole arc at the nearest echo, so walls seen obliquely leave arcs in
    // the room that only later free passes erase: sonar maps are blurrier than the truth.
    assert!(p > 0.6, "precision {p}: {m:?}");
    assert!(r > 0.95, "recall {r}: {m:?}");
    assert!(e > 0.95, "explored {e}: {m:?}");
}

#[test]
fn truth_and_metrics_reject_mismatched_inputs() {
    let grid = room_grid();
    let err = Truth::from_free_cells(&grid, &[], vec![true; 3]).expect_err("3 flags");
    assert!(err.to_string().contains("3 flags for a 100 x 80 grid of 8000 cells"), "{err}");
    let err =
        Truth::from_free_cells(&grid, &[[0.0, f64::NAN, 1.0, 1.0]], vec![true; grid.len()]).expect_err("NaN");
    assert!(err.to_string().contains("segments[0]"), "{err}");
    let truth = Truth::from_free_cells(&grid, &[], vec![true; grid.len()]).expect("truth");
    let other = Mapper::new(MapConfig::default(), [0.0, 0.0, 1.0, 1.0]).expect("valid map");
    let err = other.metrics(&truth).expect_err("different grids");
    assert!(err.to_string().contains("truth"), "{err}");
    let err = MapMetrics::compute(&truth, &[Occupancy::Free; 2]).expect_err("2 cells");
    assert!(err.to_string().contains("2 cells"), "{err}");
}

#[test]
fn segments_are_clipped_to_the_grid_and_diagonals_stay_connected() {
    let grid = GridSpec::covering([0.0, 0.0, 1.0, 1.0], 0.1, 0.0).expect("valid grid");
    let free = vec![true; grid.len()];
    // Far outside: nothing. Crossing the whole grid diagonally and beyond: a connected staircase.
    let outside = Truth::from_free_cells(&grid, &[[5.0, 5.0, 9.0, 7.0]], free.clone()).expect("truth");
    assert_eq!(outside.boundary_cells(), 0);
    let diagonal = Truth::from_free_cells(&grid, &[[-1.0, -0.73, 2.0, 1.61]], free).expect("truth");
    let cells: Vec<[i64; 2]> = (0..grid.len())
        .filter(|&i| diagonal.boundary()[i])
        .map(|i| [(i % 10) as i64, (i / 10) as i64])
        .collect();
    assert!(cells.len() >= 10, "{cells:?}");
    for c in &cells {
        let neighbours = cells.iter().filter(|d| (d[0] - c[0]).abs() + (d[1] - c[1]).abs() == 1).count();
        assert!(neighbours >= 1, "{c:?} is isolated in {cells:?}");
    }
}

#[test]
fn the_reachable_truth_floods_the_room_and_stops_at_its_walls() {
    let grid = room_grid();
    let walls = box_walls(0.0, 0.0, 4.0, 3.0);
    let truth = Truth::from_reachable(&grid, &walls, &[[2.0, 1.5]]).expect("truth");
    let by_fn = Truth::from_free_fn(&grid, &walls, inside_room).expect("truth");
    let inside_not_wall =
        by_fn.free().iter().zip(by_fn.boundary()).filter(|&(&f, &b)| f && !b).count() as u64;
    assert_eq!(truth.free_cells(), inside_not_wall, "the room's cells but its wall cells");
    assert!(truth.free().iter().zip(truth.boundary()).all(|(&f, &b)| !(f && b)), "no wall cell is free");
    let [x, y] = [4.3, 1.5];
    let outside = grid.cell_of(x, y).expect("on the map");
    assert!(!truth.free()[outside], "the flood does not cross the wall to ({x}, {y})");
    let none = Truth::from_reachable(&grid, &walls, &[[-9.0, 0.0], [0.0, 0.0]]).expect("truth");
    assert_eq!(none.free_cells(), 0, "seeds off the map or on a wall are skipped");
}
