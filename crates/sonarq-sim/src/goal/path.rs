//! [`PathGrid`]: the shortest path between two points of a world for a robot that keeps a
//! clearance from every obstacle — A* on a fine grid of the cells whose centre has that
//! clearance (8-connected, a diagonal move also needing both side cells), then shortened by
//! pulling the string (each waypoint joined to the furthest later one in straight line of sight
//! over clear cells). The length is that of the pulled path, so in open space it is the
//! straight-line distance.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use crate::world::{World, grid_dims};

/// Most cells a path grid may have; coarser cells are used beyond it (huge maps stay cheap).
pub const MAX_PATH_CELLS: usize = 4_000_000;

/// The clear cells of a world at one clearance, and A* over them.
#[derive(Debug, Clone)]
pub struct PathGrid {
    origin: [f64; 2],
    /// How many cells around an unclear cell [`PathGrid::nearest_clear`] looks.
    reach_cells: i64,
    cell_m: f64,
    nx: usize,
    ny: usize,
    clear: Vec<bool>,
    /// Each clear cell's centre's distance to the nearest obstacle, metres (0 for others).
    room_m: Vec<f64>,
}

/// An A* queue entry: f-cost in fixed point (so the heap orders integers), then the cell.
type Entry = Reverse<(u64, usize)>;

/// f-costs are kept in units of 1 µm so that the heap orders integers exactly.
const COST_SCALE: f64 = 1e6;

impl PathGrid {
    /// The grid of `world` with cells of `cell_m` metres (coarser past [`MAX_PATH_CELLS`]), a cell
    /// being clear when its centre is at least `clearance_m` from every obstacle.
    pub fn new(world: &World, cell_m: f64, clearance_m: f64) -> Self {
        let b = world.bounds();
        let cell_m = if cell_m.is_finite() && cell_m > 0.0 { cell_m } else { 0.1 };
        let (cell_m, nx, ny) = grid_dims(b, cell_m, 1, MAX_PATH_CELLS);
        let reach_cells = (clearance_m / cell_m).ceil() as i64 + 1;
        let mut grid = Self {
            origin: [b.min_x, b.min_y],
            reach_cells,
            cell_m,
            nx,
            ny,
            clear: Vec::new(),
            room_m: Vec::new(),
        };
        let free_region = world.free_grid();
        (grid.clear, grid.room_m) = (0..nx * ny)
            .map(|i| {
                let (x, y) = grid.center(i);
                let in_region = free_region.cell_of(x, y).is_some_and(|c| free_region.is_free(c));
                let room_m = if in_region { world.point_clearance(x, y) } else { 0.0 };
                if in_region && room_m >= clearance_m { (true, room_m) } else { (false, 0.0) }
            })
            .unzip();
        grid
    }

    /// Side of a cell, metres.
    pub fn cell_m(&self) -> f64 {
        self.cell_m
    }

    /// Number of cells along x and y.
    pub fn dims(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    /// The centre of cell `index` (row-major, x fastest).
    pub fn center(&self, index: usize) -> (f64, f64) {
        let (ix, iy) = (index % self.nx, index / self.nx);
        (self.origin[0] + (ix as f64 + 0.5) * self.cell_m, self.origin[1] + (iy as f64 + 0.5) * self.cell_m)
    }

    /// The cell containing (`x`, `y`), if on the grid.
    pub fn cell_of(&self, x: f64, y: f64) -> Option<usize> {
        let fx = ((x - self.origin[0]) / self.cell_m).floor();
        let fy = ((y - self.origin[1]) / self.cell_m).floor();
        if !(fx.is_finite() && fy.is_finite()) || fx < 0.0 || fy < 0.0 {
            return None;
        }
        let (ix, iy) = (fx as usize, fy as usize);
        (ix < self.nx && iy < self.ny).then_some(iy * self.nx + ix)
    }

    /// Whether cell `index` keeps the clearance (and lies in the world's free region).
    pub fn is_clear(&self, index: usize) -> bool {
        self.clear.get(index).copied().unwrap_or(false)
    }

    /// The clear cell nearest to (`x`, `y`) within the clearance plus one cell of it (a robot a
    /// little closer to a wall than the clearance still starts a path), if any.
    pub fn nearest_clear(&self, x: f64, y: f64) -> Option<usize> {
        let c = self.cell_of(x, y)?;
        if self.is_clear(c) {
            return Some(c);
        }
        let (ix, iy) = ((c % self.nx) as i64, (c / self.nx) as i64);
        let r = self.reach_cells;
        let dist = |i: usize| {
            let (cx, cy) = self.center(i);
            (cx - x).hypot(cy - y)
        };
        (-r..=r)
            .flat_map(|dy| (-r..=r).map(move |dx| (dx, dy)))
            .filter_map(|(dx, dy)| self.index(ix + dx, iy + dy))
            .filter(|&j| self.is_clear(j))
            .min_by(|&a, &b| dist(a).total_cmp(&dist(b)).then(a.cmp(&b)))
    }

    /// Every cell clear and connected to the cell `from` (itself included), ascending.
    pub fn reachable_from(&self, from: usize) -> Vec<usize> {
        if !self.is_clear(from) {
            return Vec::new();
        }
        let mut seen = vec![false; self.clear.len()];
        seen[from] = true;
        let mut stack = vec![from];
        while let Some(i) = stack.pop() {
            for (j, _) in self.moves(i) {
                if !seen[j] {
                    seen[j] = true;
                    stack.push(j);
                }
            }
        }
        (0..seen.len()).filter(|&i| seen[i]).collect()
    }

    /// The shortest path length (metres) from `from` to `to` over clear cells, the ends joined
    /// to their cells' centres; `None` when either end has no clear cell or no path joins them.
    pub fn shortest_m(&self, from: [f64; 2], to: [f64; 2]) -> Option<f64> {
        let path = self.shortest_path(from, to)?;
        Some(path.windows(2).map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])).sum())
    }

    /// The pulled shortest path from `from` to `to` as waypoints (both ends included).
    pub fn shortest_path(&self, from: [f64; 2], to: [f64; 2]) -> Option<Vec<[f64; 2]>> {
        let (s, g) = (self.nearest_clear(from[0], from[1])?, self.nearest_clear(to[0], to[1])?);
        let cells = self.astar(s, g)?;
        let mut points = Vec::with_capacity(cells.len() + 2);
        points.push(from);
        points.extend(cells.iter().map(|&c| {
            let (x, y) = self.center(c);
            [x, y]
        }));
        points.push(to);
        Some(self.pull(&points))
    }

    /// A* from cell `s` to cell `g` with the octile heuristic; the cells of the path.
    fn astar(&self, s: usize, g: usize) -> Option<Vec<usize>> {
        let (gx, gy) = self.center(g);
        let h = |i: usize| {
            let (x, y) = self.center(i);
            let (dx, dy) = ((x - gx).abs(), (y - gy).abs());
            dx.max(dy) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dy)
        };
        let (_, came) = self.search(s, Some(g), h, |_| 1.0);
        if s != g && came[g] == usize::MAX {
            return None;
        }
        let mut path = vec![g];
        let mut c = g;
        while c != s {
            c = came[c];
            path.push(c);
        }
        path.reverse();
        Some(path)
    }

    /// The grid path distance (metres, 8-connected over clear cells) from every cell to the
    /// clear cell nearest `to` (Dijkstra); infinite where no path leads. `None` when `to` has no
    /// clear cell near it.
    pub fn distance_field(&self, to: [f64; 2]) -> Option<Vec<f64>> {
        self.field(to, |_| 1.0)
    }

    /// [`PathGrid::distance_field`] with each step into a cell whose centre lies closer than
    /// `inflation_m` to an obstacle made dearer, by up to 3× at the wall (a costmap's inflation:
    /// `1 + 2 · (1 − room / inflation_m)`), so that descending it keeps to the middle of
    /// corridors and doorways; `inflation_m = 0` gives the distance field.
    pub fn inflated_field(&self, to: [f64; 2], inflation_m: f64) -> Option<Vec<f64>> {
        if inflation_m <= 0.0 {
            return self.distance_field(to);
        }
        self.field(to, |j| 1.0 + 2.0 * (1.0 - self.room_m[j] / inflation_m).max(0.0))
    }

    /// The cost field to `to`'s clear cell with step weights `weight` (offset by `to`'s
    /// distance to that cell's centre).
    fn field(&self, to: [f64; 2], weight: impl Fn(usize) -> f64) -> Option<Vec<f64>> {
        let g = self.nearest_clear(to[0], to[1])?;
        let (gx, gy) = self.center(g);
        let (mut cost, _) = self.search(g, None, |_| 0.0, weight);
        let offset = (gx - to[0]).hypot(gy - to[1]);
        for c in &mut cost {
            *c += offset;
        }
        Some(cost)
    }

    /// The point a robot at `from` should head for to follow the shortest path to `to`: `to`
    /// itself when it is in clear sight, else the furthest point down `field` (a cost field to
    /// `to`: [`PathGrid::distance_field`], [`PathGrid::inflated_field`]) from `from`'s clear cell, at most `lookahead_m` of path
    /// away, that is still in clear sight of `from` (at least the first step down). `None`
    /// when `from` has no clear cell or no path leads from it.
    pub fn carrot(&self, field: &[f64], from: [f64; 2], to: [f64; 2], lookahead_m: f64) -> Option<[f64; 2]> {
        if self.in_sight(from, to) {
            return Some(to);
        }
        let mut at = self.nearest_clear(from[0], from[1])?;
        if !field.get(at).is_some_and(|d| d.is_finite()) {
            return None;
        }
        let point = |c: usize| {
            let (x, y) = self.center(c);
            [x, y]
        };
        let mut carrot = point(at);
        let mut walked_m = 0.0;
        loop {
            // Steepest descent; ties go to the lower index, so the walk is deterministic.
            let down = self
                .moves(at)
                .filter(|&(j, _)| field[j] < field[at])
                .min_by(|a, b| field[a.0].total_cmp(&field[b.0]).then(a.0.cmp(&b.0)));
            let Some((next, step_m)) = down else { break };
            let first = walked_m == 0.0;
            if !first && (walked_m + step_m > lookahead_m || !self.in_sight(from, point(next))) {
                break;
            }
            (at, walked_m, carrot) = (next, walked_m + step_m, point(next));
        }
        Some(carrot)
    }

    /// Best-first search from `s` with heuristic `h` (A*; Dijkstra with `h = 0`), stopping at
    /// `goal` when given: the cost of every settled cell and the cell each was reached from. A
    /// step into cell `j` costs its length times `weight(j)`.
    fn search(
        &self,
        s: usize,
        goal: Option<usize>,
        h: impl Fn(usize) -> f64,
        weight: impl Fn(usize) -> f64,
    ) -> (Vec<f64>, Vec<usize>) {
        let n = self.clear.len();
        let mut cost = vec![f64::INFINITY; n];
        let mut came = vec![usize::MAX; n];
        let mut done = vec![false; n];
        let key = |f: f64| (f * COST_SCALE) as u64;
        let mut open: BinaryHeap<Entry> = BinaryHeap::new();
        cost[s] = 0.0;
        open.push(Reverse((key(h(s)), s)));
        while let Some(Reverse((_, i))) = open.pop() {
            if done[i] {
                continue;
            }
            if Some(i) == goal {
                break;
            }
            done[i] = true;
            for (j, step_m) in self.moves(i) {
                let c = cost[i] + step_m * weight(j);
                if c < cost[j] {
                    cost[j] = c;
                    came[j] = i;
                    open.push(Reverse((key(c + h(j)), j)));
                }
            }
        }
        (cost, came)
    }

    /// The 8 neighbours of cell `i` on the grid, with the step length in metres.
    fn neighbours(&self, i: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let (ix, iy) = ((i % self.nx) as i64, (i / self.nx) as i64);
        let diag = self.cell_m * std::f64::consts::SQRT_2;
        [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)].into_iter().filter_map(
            move |(dx, dy)| {
                let j = self.index(ix + dx, iy + dy)?;
                Some((j, if dx != 0 && dy != 0 { diag } else { self.cell_m }))
            },
        )
    }

    /// The clear neighbours of cell `i` a path may step to (a diagonal needs both side cells).
    fn moves(&self, i: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let (ix, iy) = ((i % self.nx) as i64, (i / self.nx) as i64);
        self.neighbours(i).filter(move |&(j, _)| {
            let (jx, jy) = ((j % self.nx) as i64, (j / self.nx) as i64);
            let side_clear = |x: i64, y: i64| self.index(x, y).is_some_and(|k| self.is_clear(k));
            self.is_clear(j) && (jx == ix || jy == iy || (side_clear(jx, iy) && side_clear(ix, jy)))
        })
    }

    fn index(&self, ix: i64, iy: i64) -> Option<usize> {
        let (ix, iy) = (usize::try_from(ix).ok()?, usize::try_from(iy).ok()?);
        (ix < self.nx && iy < self.ny).then_some(iy * self.nx + ix)
    }

    /// String pulling: from each kept waypoint, jump to the furthest later one in clear sight.
    fn pull(&self, points: &[[f64; 2]]) -> Vec<[f64; 2]> {
        let mut out = vec![points[0]];
        let mut at = 0;
        while at + 1 < points.len() {
            let next =
                (at + 1..points.len()).rev().find(|&k| k == at + 1 || self.in_sight(points[at], points[k]));
            let next = next.unwrap_or(at + 1);
            out.push(points[next]);
            at = next;
        }
        out
    }

    /// Whether every sample of the segment `a`–`b`, a quarter cell apart, lies in a clear cell
    /// (the two ends may lie in an unclear cell next to a clear one, as path ends do).
    fn in_sight(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        let samples = (len / (self.cell_m / 4.0)).ceil().max(1.0) as usize;
        let (ca, cb) = (self.cell_of(a[0], a[1]), self.cell_of(b[0], b[1]));
        (0..=samples).all(|k| {
            let t = k as f64 / samples as f64;
            let c = self.cell_of(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]));
            c.is_some_and(|c| self.is_clear(c) || Some(c) == ca || Some(c) == cb)
        })
    }
}
