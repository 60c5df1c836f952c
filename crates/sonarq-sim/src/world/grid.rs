//! The free-cell grid of a world: which square cells count as free space for coverage and
//! for random poses, and whether the world is closed around them.

use std::collections::VecDeque;

use super::spec::Bounds;
use crate::geom::P2;

/// Side of the coverage grid cells, in metres (DESIGN.md "Training runs").
pub const COVERAGE_CELL_M: f64 = 0.5;

/// Most cells a grid may have; coarser cells are used beyond it so huge maps stay cheap.
pub const MAX_GRID_CELLS: usize = 4_000_000;

/// The two questions the grid asks of a world's geometry.
pub(crate) trait FreeSpace {
    /// Distance from (`x`, `y`) to the nearest obstacle: 0 inside a solid or on a wall.
    fn point_clearance(&self, x: f64, y: f64) -> f64;

    /// Whether the segment from `origin` along the unit vector `dir` for `len` metres meets an
    /// obstacle.
    fn blocked(&self, origin: P2, dir: P2, len: f64) -> bool;
}

/// A square grid over a world's bounds (plus one margin cell on every side).
///
/// A cell is *free* when its centre lies outside every obstacle (DESIGN.md "Training runs").
/// Of the free cells, the grid keeps the *region* the robot can actually be in: the cells
/// connected to the start pose — neighbours are connected when the segment between their
/// centres crosses no obstacle — or, for a world without a start pose, every free cell not
/// connected to the margin outside the bounds. Cells outside a closed corridor, or inside an
/// island enclosed by walls, are therefore not counted.
#[derive(Debug, Clone, Default)]
pub struct FreeGrid {
    origin: [f64; 2],
    cell_m: f64,
    nx: usize,
    ny: usize,
    region: Vec<bool>,
    region_cells: Vec<usize>,
    start_leaks: Option<bool>,
}

/// The cell side and cell counts of a grid over `b` with `cell_m`-metre cells plus `margin`
/// cells in each direction, the side doubled until at most `max_cells` cells remain.
pub(crate) fn grid_dims(b: Bounds, mut cell_m: f64, margin: usize, max_cells: usize) -> (f64, usize, usize) {
    let dims = |c: f64| {
        (
            ((b.width() / c).ceil().max(1.0) as usize).saturating_add(margin),
            ((b.height() / c).ceil().max(1.0) as usize).saturating_add(margin),
        )
    };
    let (mut nx, mut ny) = dims(cell_m);
    while nx.saturating_mul(ny) > max_cells {
        cell_m *= 2.0;
        (nx, ny) = dims(cell_m);
    }
    (cell_m, nx, ny)
}

impl FreeGrid {
    /// The grid over `bounds` of the geometry `space` with square cells of `cell_m` metres
    /// (coarser if it would have more than [`MAX_GRID_CELLS`] cells), the region being the
    /// cells reachable from `start` when there is one.
    pub(crate) fn over(space: &impl FreeSpace, b: Bounds, start: Option<P2>, cell_m: f64) -> Self {
        let cell_m = if cell_m.is_finite() && cell_m > 0.0 { cell_m } else { COVERAGE_CELL_M };
        let (cell_m, nx, ny) = grid_dims(b, cell_m, 2, MAX_GRID_CELLS);
        let mut grid = Self {
            origin: [b.min_x - cell_m, b.min_y - cell_m],
            cell_m,
            nx,
            ny,
            region: vec![false; nx * ny],
            region_cells: Vec::new(),
            start_leaks: None,
        };
        let free: Vec<bool> = (0..nx * ny)
            .map(|i| {
                let (x, y) = grid.cell_center(i);
                space.point_clearance(x, y) > 1e-6
            })
            .collect();
        let mut outside = vec![false; nx * ny];
        let margin: Vec<usize> = (0..nx * ny)
            .filter(|&i| {
                let (ix, iy) = (i % nx, i / nx);
                free[i] && (ix == 0 || iy == 0 || ix == nx - 1 || iy == ny - 1)
            })
            .collect();
        grid.flood(space, &free, margin, &mut outside);
        if let Some([x, y]) = start {
            let seeds = grid.start_seeds(space, &free, x, y);
            let mut component = vec![false; nx * ny];
            grid.flood(space, &free, seeds, &mut component);
            grid.start_leaks = Some(component.iter().zip(&outside).any(|(&c, &o)| c && o));
            grid.region = component;
        } else {
            grid.region = free.iter().zip(&outside).map(|(&f, &o)| f && !o).collect();
        }
        grid.region_cells = (0..nx * ny).filter(|&i| grid.region[i]).collect();
        grid
    }

    /// Free cells around the start point whose centres it can see.
    fn start_seeds(&self, space: &impl FreeSpace, free: &[bool], x: f64, y: f64) -> Vec<usize> {
        let ix = ((x - self.origin[0]) / self.cell_m).floor() as i64;
        let iy = ((y - self.origin[1]) / self.cell_m).floor() as i64;
        let mut seeds = Vec::new();
        for dy in -1..=1 {
            for dx in -1..=1 {
                let Some(i) = self.index(ix + dx, iy + dy) else {
                    continue;
                };
                let (cx, cy) = self.cell_center(i);
                let d = (cx - x).hypot(cy - y);
                let visible = d == 0.0 || !space.blocked([x, y], [(cx - x) / d, (cy - y) / d], d);
                if free[i] && visible {
                    seeds.push(i);
                }
            }
        }
        seeds
    }

    /// Breadth-first flood from `seeds` over connected free cells, marking `mark`.
    fn flood(&self, space: &impl FreeSpace, free: &[bool], seeds: Vec<usize>, mark: &mut [bool]) {
        let mut queue: VecDeque<usize> = VecDeque::new();
        for s in seeds {
            if !mark[s] {
                mark[s] = true;
                queue.push_back(s);
            }
        }
        while let Some(i) = queue.pop_front() {
            let (ix, iy) = ((i % self.nx) as i64, (i / self.nx) as i64);
            let (cx, cy) = self.cell_center(i);
            for (dx, dy) in [(1_i64, 0_i64), (-1, 0), (0, 1), (0, -1)] {
                let Some(j) = self.index(ix + dx, iy + dy) else {
                    continue;
                };
                if mark[j] || !free[j] {
                    continue;
                }
                if !space.blocked([cx, cy], [dx as f64, dy as f64], self.cell_m) {
                    mark[j] = true;
                    queue.push_back(j);
                }
            }
        }
    }

    fn index(&self, ix: i64, iy: i64) -> Option<usize> {
        let (ix, iy) = (usize::try_from(ix).ok()?, usize::try_from(iy).ok()?);
        (ix < self.nx && iy < self.ny).then_some(iy * self.nx + ix)
    }

    /// Side of a cell in metres.
    pub fn cell_m(&self) -> f64 {
        self.cell_m
    }

    /// Number of cells along x and y (margin included).
    pub fn dims(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    /// World coordinates of the lower-left corner of cell 0.
    pub fn origin(&self) -> [f64; 2] {
        self.origin
    }

    /// The centre of cell `index` (row-major, x fastest).
    pub fn cell_center(&self, index: usize) -> (f64, f64) {
        let (ix, iy) = (index % self.nx.max(1), index / self.nx.max(1));
        (self.origin[0] + (ix as f64 + 0.5) * self.cell_m, self.origin[1] + (iy as f64 + 0.5) * self.cell_m)
    }

    /// The index of the cell containing (`x`, `y`), if it lies on the grid.
    pub fn cell_of(&self, x: f64, y: f64) -> Option<usize> {
        if !(x.is_finite() && y.is_finite()) || self.cell_m <= 0.0 {
            return None;
        }
        let ix = ((x - self.origin[0]) / self.cell_m).floor();
        let iy = ((y - self.origin[1]) / self.cell_m).floor();
        if ix < 0.0 || iy < 0.0 {
            return None;
        }
        self.index(ix as i64, iy as i64)
    }

    /// Whether cell `index` belongs to the free region.
    pub fn is_free(&self, index: usize) -> bool {
        self.region.get(index).copied().unwrap_or(false)
    }

    /// Indices of the free-region cells, ascending.
    pub fn region_cells(&self) -> &[usize] {
        &self.region_cells
    }

    /// Number of free-region cells.
    pub fn free_count(&self) -> usize {
        self.region_cells.len()
    }

    /// For a world with a start pose: `Some(true)` if the start's region connects to the
    /// outside of the bounds (the world is not closed around the start), `Some(false)` if it
    /// is enclosed. `None` without a start pose.
    pub fn start_leaks(&self) -> Option<bool> {
        self.start_leaks
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{Obstacle, Scene, build};

    /// A 6 x 6 m ring corridor around a 2 x 2 m island, with or without a 1 m doorway to the
    /// outside in the bottom wall, as a scene (an open one is no valid `World`).
    fn ring_scene(gap: bool) -> (Scene, Bounds) {
        let outer = if gap {
            Obstacle::Wall {
                points: vec![[3.0, 0.0], [6.0, 0.0], [6.0, 6.0], [0.0, 6.0], [0.0, 0.0], [2.0, 0.0]],
                closed: false,
            }
        } else {
            Obstacle::Wall { points: vec![[0.0, 0.0], [6.0, 0.0], [6.0, 6.0], [0.0, 6.0]], closed: true }
        };
        let island =
            Obstacle::Wall { points: vec![[2.0, 2.0], [4.0, 2.0], [4.0, 4.0], [2.0, 4.0]], closed: true };
        let built = build::build(&[(outer, 0), (island, 0)], "ring").expect("valid obstacles");
        (Scene::new(built.colliders, built.parts, None, built.bounds), built.bounds)
    }

    #[test]
    fn region_excludes_enclosed_islands_and_reports_closure() {
        let (scene, bounds) = ring_scene(false);
        let g = FreeGrid::over(&scene, bounds, Some([1.0, 1.0]), COVERAGE_CELL_M);
        assert_eq!(g.start_leaks(), Some(false));
        // 6 x 6 m of 0.5 m cells, minus the 2 x 2 m island: 144 - 16 = 128.
        assert_eq!(g.free_count(), 128);
        let inside_island = g.cell_of(3.1, 3.1).expect("on the grid");
        assert!(!g.is_free(inside_island));
        let corridor = g.cell_of(1.1, 1.1).expect("on the grid");
        assert!(g.is_free(corridor));
        let no_start = FreeGrid::over(&scene, bounds, None, COVERAGE_CELL_M);
        assert_eq!(no_start.free_count(), 128 + 16, "without a start, the island's inside counts too");
    }

    #[test]
    fn a_gap_in_the_outer_wall_leaks() {
        let (scene, bounds) = ring_scene(true);
        let g = FreeGrid::over(&scene, bounds, Some([1.0, 1.0]), COVERAGE_CELL_M);
        assert_eq!(g.start_leaks(), Some(true));
        let off = FreeGrid::over(&scene, bounds, Some([500.0, 500.0]), COVERAGE_CELL_M);
        assert_eq!((off.start_leaks(), off.free_count()), (Some(false), 0), "a start off the grid");
    }
}
