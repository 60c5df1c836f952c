//! [`Truth`]: the real world on the map's grid — the cells the obstacles' outline passes
//! through, and the free cells — for [`crate::MapMetrics`].

use std::collections::VecDeque;

use crate::error::{MapError, Result};
use crate::grid::GridSpec;
use crate::raster::segments_mask;

/// The true walls and free space on a map's grid, built once per world and reused for every
/// [`crate::MapMetrics`] of maps on that grid.
///
/// Boundary cells are the cells the world's outline segments `[x1, y1, x2, y2]` (metres) pass
/// through, clipped to the grid. Free cells come from the caller, either as one flag per cell
/// ([`Truth::from_free_cells`]) or as a predicate evaluated once at every cell centre
/// ([`Truth::from_free_fn`]). With `sonarq-sim`, the cheap predicate is the world's coverage
/// grid (0.5 m cells, reachable free space):
/// `|x, y| fg.cell_of(x, y).is_some_and(|i| fg.is_free(i))` with `fg = world.free_grid()`, one
/// lookup per map cell; `world.point_clearance(x, y) > 0.0` is exact at the map's resolution but
/// costs a distance query per cell. [`Truth::from_reachable`] needs neither: the free space is
/// what a flood from points known to be free reaches without crossing a boundary cell, exact
/// at the map's resolution for worlds whose walls are outlines (zero-thickness polylines).
#[derive(Debug, Clone)]
pub struct Truth {
    grid: GridSpec,
    boundary: Vec<bool>,
    free: Vec<bool>,
    boundary_cells: u64,
    free_cells: u64,
}

impl Truth {
    /// The truth on `grid` with free space given as `is_free(x, y)` at each cell centre
    /// (metres), called once per cell in cell order.
    ///
    /// # Errors
    /// [`MapError::Input`] for a non-finite segment.
    pub fn from_free_fn(
        grid: &GridSpec,
        segments: &[[f64; 4]],
        mut is_free: impl FnMut(f64, f64) -> bool,
    ) -> Result<Self> {
        let free = (0..grid.len())
            .map(|i| {
                let [x, y] = grid.cell_center(i);
                is_free(x, y)
            })
            .collect();
        Self::from_free_cells(grid, segments, free)
    }

    /// The truth on `grid` whose free space is every cell reached from the cells of `seeds`
    /// (points in metres known to be free, e.g. the centres of a simulator's reachable coverage
    /// cells) by steps to the four side neighbours that never enter a boundary cell. A
    /// segment's cells are a side-connected chain, so the flood never crosses a wall; boundary
    /// cells are not free. Seeds off the grid or on a boundary cell are skipped.
    ///
    /// # Errors
    /// [`MapError::Input`] for a non-finite segment.
    pub fn from_reachable(grid: &GridSpec, segments: &[[f64; 4]], seeds: &[[f64; 2]]) -> Result<Self> {
        let boundary = segments_mask(grid, segments)?;
        let mut free = vec![false; grid.len()];
        let mut queue = VecDeque::new();
        for &[x, y] in seeds {
            if let Some(i) = grid.cell_of(x, y).filter(|&i| !boundary[i] && !free[i]) {
                free[i] = true;
                queue.push_back(i);
            }
        }
        let w = grid.width();
        while let Some(i) = queue.pop_front() {
            let (ix, iy) = ((i % w) as i64, (i / w) as i64);
            for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                if let Some(j) = grid.index(ix + dx, iy + dy).filter(|&j| !boundary[j] && !free[j]) {
                    free[j] = true;
                    queue.push_back(j);
                }
            }
        }
        Ok(Self { grid: *grid, boundary_cells: count(&boundary), free_cells: count(&free), boundary, free })
    }

    /// The truth on `grid` with free space given as one flag per cell, in [`GridSpec`]'s cell
    /// order (row-major from the bottom row, x fastest).
    ///
    /// # Errors
    /// [`MapError::Input`] for a non-finite segment or when `free` does not have
    /// `grid.len()` flags.
    pub fn from_free_cells(grid: &GridSpec, segments: &[[f64; 4]], free: Vec<bool>) -> Result<Self> {
        if free.len() != grid.len() {
            return Err(MapError::input(
                "free",
                format!(
                    "{} flags for a {} x {} grid of {} cells",
                    free.len(),
                    grid.width(),
                    grid.height(),
                    grid.len()
                ),
            ));
        }
        let boundary = segments_mask(grid, segments)?;
        Ok(Self { grid: *grid, boundary_cells: count(&boundary), free_cells: count(&free), boundary, free })
    }

    /// The grid this truth is on.
    pub fn grid(&self) -> &GridSpec {
        &self.grid
    }

    /// One flag per cell: does a true wall pass through it?
    pub fn boundary(&self) -> &[bool] {
        &self.boundary
    }

    /// One flag per cell: is it free space?
    pub fn free(&self) -> &[bool] {
        &self.free
    }

    /// Number of boundary cells.
    pub fn boundary_cells(&self) -> u64 {
        self.boundary_cells
    }

    /// Number of free cells.
    pub fn free_cells(&self) -> u64 {
        self.free_cells
    }
}

/// How many flags are set.
pub(crate) fn count(flags: &[bool]) -> u64 {
    flags.iter().filter(|&&f| f).count() as u64
}
