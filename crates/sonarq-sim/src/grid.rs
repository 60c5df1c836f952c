//! The free-cell grid of a world: which square cells count as free space for coverage and
//! for random poses.

use std::collections::VecDeque;

use crate::world::World;

/// Upper bound on grid cells; coarser cells are used beyond it so huge maps stay cheap.
const MAX_CELLS: usize = 4_000_000;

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

impl FreeGrid {
    /// Computes the grid of `world` with square cells of `cell_m` metres.
    pub fn compute(world: &World, cell_m: f64) -> Self {
        let b = world.bounds();
        let mut cell_m =
            if cell_m.is_finite() && cell_m > 0.0 { cell_m } else { crate::world::COVERAGE_CELL_M };
        let dims = |c: f64| {
            (
                ((b.width() / c).ceil().max(1.0) as usize).saturating_add(2),
                ((b.height() / c).ceil().max(1.0) as usize).saturating_add(2),
            )
        };
        let (mut nx, mut ny) = dims(cell_m);
        while nx.saturating_mul(ny) > MAX_CELLS {
            cell_m *= 2.0;
            (nx, ny) = dims(cell_m);
        }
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
                world.point_clearance(x, y) > 1e-6
            })
            .collect();
        let mut outside = vec![false; nx * ny];
        let margin: Vec<usize> = (0..nx * ny)
            .filter(|&i| {
                let (ix, iy) = (i % nx, i / nx);
                free[i] && (ix == 0 || iy == 0 || ix == nx - 1 || iy == ny - 1)
            })
            .collect();
        grid.flood(world, &free, margin, &mut outside);
        if let Some(start) = world.start() {
            let seeds = grid.start_seeds(world, &free, start.x, start.y);
            let mut component = vec![false; nx * ny];
            grid.flood(world, &free, seeds, &mut component);
            grid.start_leaks = Some(component.iter().zip(&outside).any(|(&c, &o)| c && o));
            grid.region = component;
        } else {
            grid.region = free.iter().zip(&outside).map(|(&f, &o)| f && !o).collect();
        }
        grid.region_cells = (0..nx * ny).filter(|&i| grid.region[i]).collect();
        grid
    }

    /// Free cells around the start point whose centres it can see.
    fn start_seeds(&self, world: &World, free: &[bool], x: f64, y: f64) -> Vec<usize> {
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
                let visible =
                    d == 0.0 || world.cast_unit_ray([x, y], [(cx - x) / d, (cy - y) / d], d).is_none();
                if free[i] && visible {
                    seeds.push(i);
                }
            }
        }
        seeds
    }

    /// Breadth-first flood from `seeds` over connected free cells, marking `mark`.
    fn flood(&self, world: &World, free: &[bool], seeds: Vec<usize>, mark: &mut [bool]) {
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
                let blocked = world.cast_unit_ray([cx, cy], [dx as f64, dy as f64], self.cell_m).is_some();
                if !blocked {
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
    use crate::{Obstacle, Pose, World};

    fn ring_world(gap: bool) -> World {
        let outer = if gap {
            // An open polyline: a 1 m doorway to the outside in the bottom wall.
            Obstacle::Wall {
                points: vec![[3.0, 0.0], [6.0, 0.0], [6.0, 6.0], [0.0, 6.0], [0.0, 0.0], [2.0, 0.0]],
                closed: false,
            }
        } else {
            Obstacle::Wall { points: vec![[0.0, 0.0], [6.0, 0.0], [6.0, 6.0], [0.0, 6.0]], closed: true }
        };
        let island =
            Obstacle::Wall { points: vec![[2.0, 2.0], [4.0, 2.0], [4.0, 4.0], [2.0, 4.0]], closed: true };
        World::new("ring", vec![outer, island], Some(Pose::new(1.0, 1.0, 0.0))).expect("valid")
    }

    #[test]
    fn region_excludes_enclosed_islands_and_reports_closure() {
        let w = ring_world(false);
        let g = w.free_grid();
        assert_eq!(g.start_leaks(), Some(false));
        // 6 x 6 m of 0.5 m cells, minus the 2 x 2 m island: 144 - 16 = 128.
        assert_eq!(g.free_count(), 128);
        let inside_island = g.cell_of(3.1, 3.1).expect("on the grid");
        assert!(!g.is_free(inside_island));
        let corridor = g.cell_of(1.1, 1.1).expect("on the grid");
        assert!(g.is_free(corridor));
    }

    #[test]
    fn a_gap_in_the_outer_wall_leaks() {
        let w = ring_world(true);
        assert_eq!(w.free_grid().start_leaks(), Some(true));
    }
}
