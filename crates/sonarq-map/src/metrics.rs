//! [`MapMetrics`]: how well a map matches the [`Truth`].

use serde::{Deserialize, Serialize};

use crate::error::{MapError, Result};
use crate::grid::GridSpec;
use crate::mapper::Mapper;
use crate::occupancy::Occupancy;
use crate::truth::{Truth, count};

/// A map scored against the truth. "Within one cell" means in the 3 × 3 block around a cell
/// (Chebyshev distance ≤ 1). A ratio is `None` (JSON `null`) when its denominator is 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapMetrics {
    /// `matched_occupied_cells / mapped_occupied_cells`: the share of mapped-occupied cells
    /// within one cell of a true boundary cell.
    pub occupied_precision: Option<f64>,
    /// `matched_boundary_cells / true_boundary_cells`: the share of true boundary cells within
    /// one cell of a mapped-occupied cell.
    pub occupied_recall: Option<f64>,
    /// `explored_free_cells / true_free_cells`: the share of the true free space the map knows
    /// (mapped free or occupied).
    pub explored_free_fraction: Option<f64>,
    /// Cells the map calls occupied.
    pub mapped_occupied_cells: u64,
    /// Cells the map calls free.
    pub mapped_free_cells: u64,
    /// Mapped-occupied cells within one cell of a true boundary cell.
    pub matched_occupied_cells: u64,
    /// Cells a true wall passes through.
    pub true_boundary_cells: u64,
    /// True boundary cells within one cell of a mapped-occupied cell.
    pub matched_boundary_cells: u64,
    /// Cells of the true free space.
    pub true_free_cells: u64,
    /// True free cells the map knows (free or occupied).
    pub explored_free_cells: u64,
}

impl MapMetrics {
    /// Scores `cells` (one [`Occupancy`] per cell of `truth`'s grid, e.g. from
    /// [`Mapper::to_trinary`]) against `truth`. Costs a few passes over the grid.
    ///
    /// # Errors
    /// [`MapError::Input`] when `cells` does not have one entry per cell of the truth's grid.
    pub fn compute(truth: &Truth, cells: &[Occupancy]) -> Result<Self> {
        let grid = truth.grid();
        if cells.len() != grid.len() {
            return Err(MapError::input(
                "cells",
                format!("{} cells for a truth on a grid of {} cells", cells.len(), grid.len()),
            ));
        }
        let occupied: Vec<bool> = cells.iter().map(|&c| c == Occupancy::Occupied).collect();
        let near_truth = dilate(grid, truth.boundary());
        let near_occupied = dilate(grid, &occupied);
        let both = |a: &[bool], b: &[bool]| a.iter().zip(b).filter(|&(&x, &y)| x && y).count() as u64;
        let mapped_occupied_cells = count(&occupied);
        let matched_occupied_cells = both(&occupied, &near_truth);
        let matched_boundary_cells = both(truth.boundary(), &near_occupied);
        let explored_free_cells =
            cells.iter().zip(truth.free()).filter(|&(c, &f)| f && c.is_known()).count() as u64;
        let ratio = |n: u64, d: u64| (d > 0).then(|| n as f64 / d as f64);
        Ok(Self {
            occupied_precision: ratio(matched_occupied_cells, mapped_occupied_cells),
            occupied_recall: ratio(matched_boundary_cells, truth.boundary_cells()),
            explored_free_fraction: ratio(explored_free_cells, truth.free_cells()),
            mapped_occupied_cells,
            mapped_free_cells: cells.iter().filter(|&&c| c == Occupancy::Free).count() as u64,
            matched_occupied_cells,
            true_boundary_cells: truth.boundary_cells(),
            matched_boundary_cells,
            true_free_cells: truth.free_cells(),
            explored_free_cells,
        })
    }
}

impl Mapper {
    /// This map, classified with the configured thresholds, scored against `truth`.
    ///
    /// # Errors
    /// [`MapError::Input`] when `truth` is on a different grid.
    pub fn metrics(&self, truth: &Truth) -> Result<MapMetrics> {
        if truth.grid() != self.grid() {
            return Err(MapError::input(
                "truth",
                format!("its grid {:?} is not the map's {:?}", truth.grid(), self.grid()),
            ));
        }
        MapMetrics::compute(truth, &self.trinary())
    }
}

/// `flags` grown by one cell in all eight directions (a 3 × 3 maximum filter).
fn dilate(grid: &GridSpec, flags: &[bool]) -> Vec<bool> {
    let (w, h) = (grid.width(), grid.height());
    let mut rows = vec![false; flags.len()];
    for (src, dst) in flags.chunks_exact(w).zip(rows.chunks_exact_mut(w)) {
        for (i, d) in dst.iter_mut().enumerate() {
            *d = src[i.saturating_sub(1)..=(i + 1).min(w - 1)].iter().any(|&f| f);
        }
    }
    let mut out = vec![false; flags.len()];
    for j in 0..h {
        let (lo, hi) = (j.saturating_sub(1), (j + 1).min(h - 1));
        for i in 0..w {
            out[j * w + i] = (lo..=hi).any(|k| rows[k * w + i]);
        }
    }
    out
}
