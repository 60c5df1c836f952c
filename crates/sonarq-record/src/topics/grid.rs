//! `/map`: the occupancy map a run builds, as a `foxglove.Grid` in frame `world` with one `INT8`
//! field `occupancy` (ROS `OccupancyGrid` values), so that Foxglove's 3D panel draws it under the
//! walls and it grows window by window.

use foxglove::messages::packed_element_field::NumericType;
use foxglove::messages::{Grid, PackedElementField, Vector2};

use crate::error::{RecordError, Result};
use crate::input::MapGrid;
use crate::topics::geometry::{planar_pose, timestamp};
use crate::topics::world::FRAME_WORLD;

/// Checks that `grid` describes itself: sizes that fit the message, one value per cell in
/// −1..=100, a finite origin and a positive resolution.
pub(crate) fn validate(grid: &MapGrid<'_>) -> Result<()> {
    let cells = grid.width.checked_mul(grid.height);
    if grid.width == 0 || grid.height == 0 || u32::try_from(grid.width).is_err() || cells.is_none() {
        return Err(RecordError::input(
            "map grid size",
            format!("{} × {} cells: each side must be in 1..=2^32 − 1", grid.width, grid.height),
        ));
    }
    if cells != Some(grid.occupancy.len()) {
        return Err(RecordError::input(
            "map grid occupancy",
            format!("{} values for {} × {} cells", grid.occupancy.len(), grid.width, grid.height),
        ));
    }
    if let Some(v) = grid.occupancy.iter().find(|&&v| !(-1..=100).contains(&v)) {
        return Err(RecordError::input("map grid occupancy", format!("value {v} is outside -1..=100")));
    }
    let finite_origin = grid.origin_m.iter().all(|v| v.is_finite());
    if !(grid.resolution_m.is_finite() && grid.resolution_m > 0.0 && finite_origin) {
        return Err(RecordError::input(
            "map grid geometry",
            format!(
                "origin {:?} m and resolution {} m must be finite, the resolution positive",
                grid.origin_m, grid.resolution_m
            ),
        ));
    }
    Ok(())
}

/// The `foxglove.Grid` of `grid` (validated) at log time `t`.
pub(crate) fn grid_message(grid: &MapGrid<'_>, t: u64) -> Grid {
    let width = u32::try_from(grid.width).unwrap_or(u32::MAX);
    Grid {
        timestamp: Some(timestamp(t)),
        frame_id: FRAME_WORLD.to_owned(),
        pose: Some(planar_pose(grid.origin_m[0], grid.origin_m[1], 0.0, 0.0)),
        column_count: width,
        cell_size: Some(Vector2 { x: grid.resolution_m, y: grid.resolution_m }),
        row_stride: width,
        cell_stride: 1,
        fields: vec![PackedElementField {
            name: "occupancy".to_owned(),
            offset: 0,
            r#type: NumericType::Int8.into(),
        }],
        data: grid.occupancy.iter().map(|&v| v.to_le_bytes()[0]).collect::<Vec<u8>>().into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(occupancy: &[i8]) -> MapGrid<'_> {
        MapGrid { origin_m: [-0.5, -0.25], resolution_m: 0.05, width: 3, height: 2, occupancy }
    }

    #[test]
    fn the_grid_message_lays_the_cells_out_row_by_row_from_the_origin() {
        let cells = [0, 100, -1, 0, 0, 100];
        let g = grid(&cells);
        validate(&g).expect("a valid grid");
        let msg = grid_message(&g, 7);
        assert_eq!((msg.column_count, msg.row_stride, msg.cell_stride), (3, 3, 1));
        assert_eq!(msg.frame_id, FRAME_WORLD);
        let origin = msg.pose.and_then(|p| p.position).expect("a position");
        assert_eq!((origin.x, origin.y), (-0.5, -0.25));
        assert_eq!(msg.data.as_ref(), &[0, 100, 255, 0, 0, 100], "int8 bytes, -1 as 0xff");
        assert_eq!(msg.fields[0].r#type, i32::from(NumericType::Int8));
    }

    #[test]
    fn a_grid_that_does_not_describe_itself_is_refused_naming_the_problem() {
        let short = [0_i8; 5];
        let bad_value = [0, 0, 0, 0, 0, 101];
        for (g, want) in [
            (grid(&short), "5 values for 3 × 2 cells"),
            (grid(&bad_value), "value 101"),
            (MapGrid { resolution_m: 0.0, ..grid(&[0; 6]) }, "resolution 0 m"),
            (MapGrid { width: 0, occupancy: &[], ..grid(&[]) }, "0 × 2 cells"),
        ] {
            let err = validate(&g).expect_err(want).to_string();
            assert!(err.contains(want), "{err}");
        }
    }
}
