//! A uniform grid over a scene's obstacle edges, walked cell by cell along each sonar ray in ray
//! order (Amanatides–Woo DDA), so that a cast tests only the edges near the ray up to its first
//! hit: sub-linear in the number of edges, where the beam-parallel scan of a [`RaySet`] tests
//! every edge within reach. Used for scenes of more than [`GRID_MIN_EDGES`] edges (grid maps);
//! below that the vectorised scan is faster.
//!
//! Exact: each edge is tested by the same expression as the scan's (`t = (w × e)·(1/(d × e))`,
//! with the same inclusive bounds), every cell an edge passes within [`CELL_PAD_M`] of holds
//! it, and the walk stops only once the next cell begins [`STOP_SLACK_M`] beyond the nearest
//! hit, so no nearer edge is skipped. Discs (few in any world) are tested linearly, as in the
//! scan.
//!
//! [`RaySet`]: crate::narrow::RaySet

use crate::geom::P2;
use crate::narrow::{self, Part};

/// Scenes with more obstacle edges than this get an [`EdgeGrid`] for their sonar rays.
pub(crate) const GRID_MIN_EDGES: usize = 512;

/// Cells per edge the grid aims at (its side then follows from the scene's area). Measured on
/// willow and columbia: 0.25 to 4 run within 10 % of each other, 0.5 the fastest.
const CELLS_PER_EDGE: f64 = 0.5;

/// Most cells an index may have.
const MAX_INDEX_CELLS: usize = 1 << 20;

/// An edge is held by every cell it passes within this distance of (metres): rounding of the
/// walk's cell boundaries (ulps of coordinates within ±1e5 m) cannot skip it.
const CELL_PAD_M: f64 = 1e-6;

/// The walk stops once the next cell begins this far beyond the nearest hit so far (metres).
const STOP_SLACK_M: f64 = 1e-9;

/// Obstacle edges bucketed by the square cells they pass through.
#[derive(Debug, Clone)]
pub(crate) struct EdgeGrid {
    /// Lower-left corner of cell (0, 0).
    origin: P2,
    cell_m: f64,
    /// `1 / cell_m`.
    inv_cell_m: f64,
    nx: usize,
    ny: usize,
    /// Cell `i` holds `edges[starts[i]..starts[i + 1]]` (`i = iy · nx + ix`).
    starts: Vec<u32>,
    /// Every cell's edges `[ax, ay, ex, ey]` (`a + s e`, s in [0, 1]), copied per cell.
    edges: Vec<[f64; 4]>,
    /// Every disc `[cx, cy, r²]`.
    discs: Vec<[f64; 3]>,
}

/// The hit of the unit ray `o + t d` on the edge `a + s e` (`edge = [ax, ay, ex, ey]`), if it is
/// nearer than `best`: the scan's arithmetic (see `narrow::ScanLanes`) in scalar form.
#[inline]
fn edge_hit(o: P2, d: P2, edge: &[f64; 4], best: f64) -> Option<f64> {
    let [ax, ay, ex, ey] = *edge;
    let (wx, wy) = (ax - o[0], ay - o[1]);
    let den = d[0] * ey - d[1] * ex;
    let (t_num, s_num) = if den < 0.0 {
        (-(wx * ey - wy * ex), -(wx * d[1] - wy * d[0]))
    } else {
        (wx * ey - wy * ex, wx * d[1] - wy * d[0])
    };
    let den = den.abs();
    // (The last test skips the division for a hit surely beyond `best`: it rejects only what
    // `t < best` below would, the margin covering the rounding of both sides.)
    if !(den > 0.0
        && t_num >= 0.0
        && s_num >= 0.0
        && s_num <= den
        && t_num <= best * den * (1.0 + 8.0 * f64::EPSILON))
    {
        return None;
    }
    let t = t_num * (1.0 / den);
    (t < best).then_some(t)
}

impl EdgeGrid {
    /// The grid over the boundaries of `parts`, every one within the box `[lo, hi]`.
    pub(crate) fn new<'a>(parts: impl IntoIterator<Item = &'a Part>, lo: P2, hi: P2) -> Self {
        let mut segments: Vec<(P2, P2)> = Vec::new();
        let mut discs = Vec::new();
        for part in parts {
            match part {
                Part::Disc(c, r) => discs.push([c[0], c[1], r * r]),
                _ => part.for_each_edge(|a, b| segments.push((a, b))),
            }
        }
        let (w, h) = ((hi[0] - lo[0]).max(0.0), (hi[1] - lo[1]).max(0.0));
        let target = (segments.len() as f64 * CELLS_PER_EDGE).clamp(1.0, MAX_INDEX_CELLS as f64 / 4.0);
        let mut cell_m = ((w * h) / target).sqrt().max(w.max(h) / target).max(1e-3);
        let dims = |c: f64| ((w / c).ceil() as usize + 2, (h / c).ceil() as usize + 2);
        let (mut nx, mut ny) = dims(cell_m);
        while nx * ny > MAX_INDEX_CELLS {
            cell_m *= 1.5;
            (nx, ny) = dims(cell_m);
        }
        let mut grid = Self {
            origin: [lo[0] - cell_m, lo[1] - cell_m],
            cell_m,
            inv_cell_m: 1.0 / cell_m,
            nx,
            ny,
            starts: vec![0; nx * ny + 1],
            edges: Vec::new(),
            discs,
        };
        // Two passes over the cells each edge passes through: count, then fill.
        let mut counts = vec![0_u32; nx * ny];
        for &(a, b) in &segments {
            grid.cells_of_segment(a, b, |i| counts[i] += 1);
        }
        let mut total = 0_u32;
        for (start, &count) in grid.starts.iter_mut().zip(&counts) {
            *start = total;
            total += count;
        }
        grid.starts[nx * ny] = total;
        let mut fill: Vec<u32> = grid.starts[..nx * ny].to_vec();
        grid.edges = vec![[0.0; 4]; total as usize];
        let mut edges = std::mem::take(&mut grid.edges);
        for &(a, b) in &segments {
            let edge = [a[0], a[1], b[0] - a[0], b[1] - a[1]];
            grid.cells_of_segment(a, b, |i| {
                edges[fill[i] as usize] = edge;
                fill[i] += 1;
            });
        }
        grid.edges = edges;
        grid
    }

    /// The column (or row, `axis` 1) of coordinate `v`, clamped to the grid.
    fn index_along(&self, axis: usize, v: f64) -> usize {
        let n = if axis == 0 { self.nx } else { self.ny };
        // (Truncation is the floor here: negative positions clamp to 0 anyway.)
        let i = (v - self.origin[axis]) * self.inv_cell_m;
        if i <= 0.0 { 0 } else { (i as usize).min(n - 1) }
    }

    /// Calls `add` with every cell the segment `a b` passes within [`CELL_PAD_M`] of, once each:
    /// column by column, the rows of the part of the segment over that column.
    fn cells_of_segment(&self, a: P2, b: P2, mut add: impl FnMut(usize)) {
        let (x_lo, x_hi) = (a[0].min(b[0]), a[0].max(b[0]));
        let (y_lo, y_hi) = (a[1].min(b[1]), a[1].max(b[1]));
        let slope = (b[1] - a[1]) / (b[0] - a[0]);
        let y_at = |x: f64| {
            if slope.is_finite() { (a[1] + (x - a[0]) * slope).clamp(y_lo, y_hi) } else { y_lo }
        };
        for ix in self.index_along(0, x_lo - CELL_PAD_M)..=self.index_along(0, x_hi + CELL_PAD_M) {
            let left = self.origin[0] + ix as f64 * self.cell_m;
            let (xl, xr) = ((left - CELL_PAD_M).max(x_lo), (left + self.cell_m + CELL_PAD_M).min(x_hi));
            let (ya, yb) = if slope.is_finite() { (y_at(xl), y_at(xr)) } else { (y_lo, y_hi) };
            let (row_lo, row_hi) =
                (self.index_along(1, ya.min(yb) - CELL_PAD_M), self.index_along(1, ya.max(yb) + CELL_PAD_M));
            for iy in row_lo..=row_hi {
                add(iy * self.nx + ix);
            }
        }
    }

    /// Casts the unit rays `o + t dirs[i]` and writes into `out[i]` the distance to the first
    /// boundary each meets, or `max` when none is closer (as `RaySet::cast_fan`).
    #[inline(never)]
    pub(crate) fn cast_fan(&self, o: P2, dirs: &[P2], max: f64, out: &mut [f64]) {
        for (d, slot) in dirs.iter().zip(out) {
            *slot = self.cast(o, *d, max);
        }
    }

    /// Distance along the unit ray `o + t d` to the first boundary it meets, or `max`.
    pub(crate) fn cast(&self, o: P2, d: P2, max: f64) -> f64 {
        let best = self.cast_edges(o, d, max);
        narrow::nearest_disc(&self.discs, o, d, best)
    }

    /// The nearest edge hit along the unit ray `o + t d` under `max` (else `max`): the walk
    /// through the cells the ray crosses, nearest first.
    fn cast_edges(&self, o: P2, d: P2, max: f64) -> f64 {
        let mut best = max;
        let hi =
            [self.origin[0] + self.nx as f64 * self.cell_m, self.origin[1] + self.ny as f64 * self.cell_m];
        // Clip the ray to the grid: [t0, t1].
        // (The cell arithmetic multiplies by 1/d: the cells' padding absorbs its rounding.)
        let inv_d = [1.0 / d[0], 1.0 / d[1]];
        let (mut t0, mut t1) = (0.0_f64, max);
        for k in 0..2 {
            if d[k] == 0.0 {
                if o[k] < self.origin[k] || o[k] > hi[k] {
                    return best;
                }
            } else {
                let (ta, tb) = ((self.origin[k] - o[k]) * inv_d[k], (hi[k] - o[k]) * inv_d[k]);
                t0 = t0.max(ta.min(tb));
                t1 = t1.min(ta.max(tb));
            }
        }
        if t0 > t1 || t0.is_nan() || t1.is_nan() {
            return best;
        }
        let mut cell = [0_usize; 2];
        let mut step = [0_isize; 2];
        let mut t_next = [f64::INFINITY; 2];
        let mut t_delta = [f64::INFINITY; 2];
        for k in 0..2 {
            cell[k] = self.index_along(k, o[k] + t0 * d[k]);
            if d[k] != 0.0 {
                let positive = d[k] > 0.0;
                let boundary = self.origin[k] + (cell[k] + usize::from(positive)) as f64 * self.cell_m;
                step[k] = if positive { 1 } else { -1 };
                t_next[k] = (boundary - o[k]) * inv_d[k];
                t_delta[k] = self.cell_m * inv_d[k].abs();
            }
        }
        loop {
            let i = cell[1] * self.nx + cell[0];
            let (start, end) = (self.starts[i] as usize, self.starts[i + 1] as usize);
            for edge in &self.edges[start..end] {
                if let Some(t) = edge_hit(o, d, edge, best) {
                    best = t;
                }
            }
            // The next cell begins where the ray leaves this one.
            let k = usize::from(t_next[1] < t_next[0]);
            let t_exit = t_next[k];
            if t_exit - STOP_SLACK_M >= best || t_exit > t1 {
                return best;
            }
            let n = if k == 0 { self.nx } else { self.ny };
            match cell[k].checked_add_signed(step[k]) {
                Some(c) if c < n => cell[k] = c,
                _ => return best,
            }
            t_next[k] += t_delta[k];
        }
    }

    /// Number of edge copies the cells hold (an edge counts once per cell it passes through).
    #[cfg(test)]
    pub(crate) fn edge_copies(&self) -> usize {
        self.edges.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::narrow::RaySet;

    #[test]
    fn a_single_edge_is_hit_where_the_scan_hits_it() {
        let parts = [Part::Segment([2.0, -1.0], [2.0, 1.0]), Part::Disc([0.0, 3.0], 0.5)];
        let grid = EdgeGrid::new(&parts, [-1.0, -1.0], [2.0, 3.5]);
        let mut set = RaySet::default();
        set.rebuild([0.0, 0.0], &parts);
        for (o, d) in [([0.0, 0.0], [1.0, 0.0]), ([0.0, 0.0], [0.0, 1.0]), ([0.5, 0.2], [0.6, 0.8])] {
            assert_eq!(grid.cast(o, d, 10.0), set.nearest(o, d, 10.0), "from {o:?} along {d:?}");
        }
        assert_eq!(grid.cast([0.0, 0.0], [-1.0, 0.0], 10.0), 10.0, "nothing behind");
        assert_eq!(grid.cast([0.0, 0.0], [1.0, 0.0], 1.5), 1.5, "beyond max");
        assert_eq!(grid.cast([50.0, 50.0], [1.0, 0.0], 10.0), 10.0, "from outside the grid, away");
        assert_eq!(grid.cast([-9.0, 0.5], [1.0, 0.0], 20.0), 11.0, "from outside the grid, towards");
    }

    #[test]
    fn a_long_diagonal_edge_is_held_by_the_cells_it_crosses_only() {
        // Short edges everywhere, plus either a diagonal across the whole world or one more
        // short edge (the same count, so the same cells).
        let short: Vec<Part> = (0..10_000)
            .map(|i| {
                let (x, y) = (f64::from(i % 100), f64::from(i / 100));
                Part::Segment([x, y + 0.5], [x + 0.1, y + 0.5])
            })
            .collect();
        let with = |extra: Part| {
            let parts: Vec<Part> = short.iter().cloned().chain([extra]).collect();
            EdgeGrid::new(&parts, [0.0, 0.0], [100.0, 100.0])
        };
        let diagonal = with(Part::Segment([0.0, 0.0], [100.0, 100.0]));
        let plain = with(Part::Segment([0.2, 0.2], [0.3, 0.2]));
        assert_eq!((diagonal.nx, diagonal.cell_m), (plain.nx, plain.cell_m));
        // The diagonal crosses about 2 cells per column, not the whole column of its bounding box.
        let copies = diagonal.edge_copies() - plain.edge_copies();
        assert!(
            copies >= diagonal.nx - 2 && copies <= 3 * diagonal.nx,
            "{copies} copies, {} columns",
            diagonal.nx
        );
    }
}
