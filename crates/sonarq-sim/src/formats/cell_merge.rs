//! Occupied grid cells merged into few axis-aligned rectangles, shared by the ARIA `.map` DATA
//! points and the ROS occupancy grids.
//!
//! Cells are given sorted by row, then column. Each row is cut into runs of adjacent cells; a run
//! that spans exactly the columns of a rectangle open in the row below extends it, any other run
//! opens a new rectangle. The same is done column by column, and the decomposition with fewer
//! rectangles wins. The rectangles partition the cells exactly (no overlap, nothing added), in
//! time linear in the number of cells (plus a sort for unsorted input). At most
//! [`MAX_GRID_BOXES`] rectangles are kept: beyond them the merge only counts, so that a
//! hostile grid (a checkerboard) fails with its count in bounded memory.

/// Most boxes the cells of one grid (ARIA DATA points of one lattice, or a ROS occupancy image)
/// may merge into (columbia's ARIA map needs 19,160, willow's ROS map 3,518).
pub const MAX_GRID_BOXES: usize = 200_000;

/// A rectangle of cells: columns `x0..x1` and rows `y0..y1`, half-open, in cell units.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct CellRect {
    /// First column.
    pub x0: i64,
    /// One past the last column.
    pub x1: i64,
    /// First row.
    pub y0: i64,
    /// One past the last row.
    pub y1: i64,
}

/// The rectangles of a merge, or how many there would have been when more than
/// [`MAX_GRID_BOXES`].
pub(crate) type Merged = std::result::Result<Vec<CellRect>, usize>;

/// Rectangles as they are closed: kept up to [`MAX_GRID_BOXES`], counted beyond.
#[derive(Default)]
struct Closed {
    rects: Vec<CellRect>,
    count: usize,
}

impl Closed {
    fn push(&mut self, rect: CellRect) {
        self.count += 1;
        if self.count <= MAX_GRID_BOXES {
            self.rects.push(rect);
        } else if self.count == MAX_GRID_BOXES + 1 {
            // Over the limit: the kept rectangles are of no use any more.
            self.rects = Vec::new();
        }
    }

    fn finish(self) -> Merged {
        if self.count <= MAX_GRID_BOXES { Ok(self.rects) } else { Err(self.count) }
    }
}

/// Merges cells sorted by `(major, minor)` (duplicates allowed) into rectangles, in
/// `(major, minor)` coordinates: `x` is the minor axis, `y` the major one.
fn merge_sorted(cells: impl IntoIterator<Item = (i64, i64)>) -> Merged {
    let mut done = Closed::default();
    // Rectangles open in the previous major row: (x0, x1, y0), sorted by x0.
    let mut open: Vec<(i64, i64, i64)> = Vec::new();
    let mut next_open: Vec<(i64, i64, i64)> = Vec::new();
    let mut runs: Vec<(i64, i64)> = Vec::new();
    let mut row: Option<i64> = None;
    let mut flush =
        |y: i64, runs: &mut Vec<(i64, i64)>, open: &mut Vec<(i64, i64, i64)>, next: &mut Vec<_>| {
            // Two-pointer walk over the open rectangles and this row's runs, both sorted by x0.
            let mut i = 0;
            for &(x0, x1) in runs.iter() {
                while i < open.len() && open[i].0 < x0 {
                    let (ox0, ox1, oy0) = open[i];
                    done.push(CellRect { x0: ox0, x1: ox1, y0: oy0, y1: y });
                    i += 1;
                }
                if i < open.len() && open[i].0 == x0 && open[i].1 == x1 {
                    next.push(open[i]);
                    i += 1;
                } else {
                    next.push((x0, x1, y));
                }
            }
            for &(ox0, ox1, oy0) in &open[i..] {
                done.push(CellRect { x0: ox0, x1: ox1, y0: oy0, y1: y });
            }
            runs.clear();
            std::mem::swap(open, next);
            next.clear();
        };
    for (y, x) in cells {
        if row != Some(y) {
            if let Some(r) = row {
                flush(r, &mut runs, &mut open, &mut next_open);
                if y != r + 1 {
                    // A gap of empty rows closes everything still open.
                    flush(r + 1, &mut runs, &mut open, &mut next_open);
                }
            }
            row = Some(y);
        }
        match runs.last_mut() {
            Some(last) if x < last.1 => {} // a duplicate cell (input is sorted)
            Some(last) if x == last.1 => last.1 = x + 1,
            _ => runs.push((x, x + 1)),
        }
    }
    if let Some(r) = row {
        flush(r, &mut runs, &mut open, &mut next_open);
        flush(r + 1, &mut runs, &mut open, &mut next_open);
    }
    done.finish()
}

/// Merges occupied cells `(column, row)` (any order, duplicates allowed) into rectangles.
pub(crate) fn merge_cells(cells: &mut Vec<(i64, i64)>) -> Merged {
    cells.sort_unstable_by_key(|&(x, y)| (y, x));
    cells.dedup();
    let by_rows = merge_sorted(cells.iter().map(|&(x, y)| (y, x)));
    cells.sort_unstable();
    let by_cols = merge_sorted(cells.iter().copied());
    pick(by_rows, by_cols)
}

/// Merges the occupied cells of a dense `width` × `height` grid (`occupied[row * width + col]`).
pub(crate) fn merge_grid(width: usize, height: usize, occupied: &[bool]) -> Merged {
    let (w, h) = (width as i64, height as i64);
    let at = |x: i64, y: i64| occupied.get((y * w + x) as usize).copied().unwrap_or(false);
    let by_rows = merge_sorted((0..h).flat_map(|y| (0..w).filter(move |&x| at(x, y)).map(move |x| (y, x))));
    let by_cols = merge_sorted((0..w).flat_map(|x| (0..h).filter(move |&y| at(x, y)).map(move |y| (x, y))));
    pick(by_rows, by_cols)
}

/// The row-major decomposition, or the column-major one (transposed back) when it is smaller;
/// the smaller count when both are over the limit.
fn pick(by_rows: Merged, by_cols: Merged) -> Merged {
    match (by_rows, by_cols) {
        (Ok(rows), Ok(cols)) if cols.len() < rows.len() => Ok(transpose(cols)),
        (Ok(rows), _) => Ok(rows),
        (Err(_), Ok(cols)) => Ok(transpose(cols)),
        (Err(rows), Err(cols)) => Err(rows.min(cols)),
    }
}

fn transpose(rects: Vec<CellRect>) -> Vec<CellRect> {
    rects.into_iter().map(|r| CellRect { x0: r.y0, x1: r.y1, y0: r.x0, y1: r.x1 }).collect()
}

/// The outline of the union of `rects` (disjoint, as a merge gives them): the segments
/// `[x0, y0, x1, y1]` (cell units) that separate occupied cells from free ones, collinear
/// neighbours joined, so that the edges two abutting rectangles share are gone and a straight
/// run of wall is one segment. A ray from free space meets this outline exactly where it meets
/// the first rectangle.
pub(crate) fn outline(rects: &[CellRect]) -> Vec<[i64; 4]> {
    // Along each horizontal line y: +1 where a rectangle's bottom edge starts (cells above
    // occupied), -1 where it ends; likewise for top edges (cells below). Vertical lines alike.
    let mut rows: Vec<(i64, i64, i8, i8)> = Vec::with_capacity(rects.len() * 4);
    let mut cols: Vec<(i64, i64, i8, i8)> = Vec::with_capacity(rects.len() * 4);
    for r in rects {
        rows.extend([(r.y0, r.x0, 1, 0), (r.y0, r.x1, -1, 0), (r.y1, r.x0, 0, 1), (r.y1, r.x1, 0, -1)]);
        cols.extend([(r.x0, r.y0, 1, 0), (r.x0, r.y1, -1, 0), (r.x1, r.y0, 0, 1), (r.x1, r.y1, 0, -1)]);
    }
    let mut out = Vec::new();
    boundary_runs(&mut rows, |y, x0, x1| out.push([x0, y, x1, y]));
    boundary_runs(&mut cols, |x, y0, y1| out.push([x, y0, x, y1]));
    out
}

/// Sweeps the `(line, position, Δ one side, Δ other side)` events of rectangle edges on each
/// line and calls `emit(line, from, to)` for every maximal run where exactly one side is
/// occupied.
fn boundary_runs(events: &mut [(i64, i64, i8, i8)], mut emit: impl FnMut(i64, i64, i64)) {
    events.sort_unstable_by_key(|&(line, at, ..)| (line, at));
    let mut i = 0;
    while i < events.len() {
        let line = events[i].0;
        let (mut one, mut other) = (0_i32, 0_i32);
        let mut run_from: Option<i64> = None;
        while i < events.len() && events[i].0 == line {
            let at = events[i].1;
            while i < events.len() && events[i].0 == line && events[i].1 == at {
                one += i32::from(events[i].2);
                other += i32::from(events[i].3);
                i += 1;
            }
            let boundary = (one > 0) != (other > 0);
            match (run_from, boundary) {
                (None, true) => run_from = Some(at),
                (Some(from), false) => {
                    emit(line, from, at);
                    run_from = None;
                }
                _ => {}
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(rects: &[CellRect]) -> i64 {
        rects.iter().map(|r| (r.x1 - r.x0) * (r.y1 - r.y0)).sum()
    }

    fn covers(rects: &[CellRect], x: i64, y: i64) -> usize {
        rects.iter().filter(|r| r.x0 <= x && x < r.x1 && r.y0 <= y && y < r.y1).count()
    }

    #[test]
    fn a_filled_block_becomes_one_rectangle() {
        let mut cells: Vec<_> = (0..5).flat_map(|x| (0..3).map(move |y| (x, y))).collect();
        let rects = merge_cells(&mut cells).expect("under the limit");
        assert_eq!(rects, vec![CellRect { x0: 0, x1: 5, y0: 0, y1: 3 }]);
    }

    #[test]
    fn an_l_shape_takes_two_rectangles_and_covers_each_cell_once() {
        // A 4-cell bar along x plus a 3-cell bar up from its left end.
        let mut cells = vec![(0, 0), (1, 0), (2, 0), (3, 0), (0, 1), (0, 2), (0, 3)];
        let rects = merge_cells(&mut cells).expect("under the limit");
        assert_eq!(rects.len(), 2, "{rects:?}");
        assert_eq!(area(&rects), 7);
        for &(x, y) in &cells {
            assert_eq!(covers(&rects, x, y), 1, "cell ({x}, {y})");
        }
    }

    #[test]
    fn rows_separated_by_a_gap_do_not_merge() {
        let mut cells = vec![(0, 0), (1, 0), (0, 2), (1, 2), (1, 2)];
        let rects = merge_cells(&mut cells).expect("under the limit");
        assert_eq!(rects.len(), 2, "{rects:?}");
        assert_eq!(area(&rects), 4);
    }

    #[test]
    fn dense_and_sparse_inputs_agree_on_the_cells() {
        let (w, h) = (7, 5);
        let occ: Vec<bool> = (0..w * h).map(|i| (i * 7 + i / 3) % 5 < 2).collect();
        let rects = merge_grid(w, h, &occ).expect("under the limit");
        for y in 0..h {
            for x in 0..w {
                let want = usize::from(occ[y * w + x]);
                assert_eq!(covers(&rects, x as i64, y as i64), want, "cell ({x}, {y})");
            }
        }
        let mut cells: Vec<_> =
            (0..w * h).filter(|&i| occ[i]).map(|i| ((i % w) as i64, (i / w) as i64)).collect();
        assert_eq!(area(&merge_cells(&mut cells).expect("under the limit")), area(&rects));
    }

    #[test]
    fn a_checkerboard_over_the_limit_reports_its_box_count() {
        // Isolated cells merge into nothing: a 700 x 700 checkerboard needs 245,000 boxes.
        let (w, h) = (700, 700);
        let occ: Vec<bool> = (0..w * h).map(|i| (i % w + i / w) % 2 == 0).collect();
        assert_eq!(merge_grid(w, h, &occ), Err(245_000));
        let small: Vec<bool> = (0..100 * 100).map(|i| (i % 100 + i / 100) % 2 == 0).collect();
        assert_eq!(merge_grid(100, 100, &small).map(|r| r.len()), Ok(5_000));
    }

    /// Whether the point (in cell units) lies on one of the segments.
    fn on_outline(segments: &[[i64; 4]], x2: i64, y2: i64) -> bool {
        // Coordinates doubled, so that cell-edge midpoints are integers.
        segments.iter().any(|s| {
            let (lo_x, hi_x) = (2 * s[0].min(s[2]), 2 * s[0].max(s[2]));
            let (lo_y, hi_y) = (2 * s[1].min(s[3]), 2 * s[1].max(s[3]));
            (lo_x..=hi_x).contains(&x2) && (lo_y..=hi_y).contains(&y2)
        })
    }

    #[test]
    fn the_outline_of_a_ring_is_its_eight_sides() {
        // A 6 x 5 block with a 2 x 1 hole: many rectangles, one outer and one inner outline.
        let (w, h) = (6, 5);
        let occ: Vec<bool> = (0..w * h).map(|i| !((2..4).contains(&(i % w)) && i / w == 2)).collect();
        let rects = merge_grid(w, h, &occ).expect("under the limit");
        assert!(rects.len() >= 3, "{rects:?}");
        let mut segments = outline(&rects);
        segments.sort_unstable();
        assert_eq!(
            segments,
            vec![
                [0, 0, 0, 5],
                [0, 0, 6, 0],
                [0, 5, 6, 5],
                [2, 2, 2, 3],
                [2, 2, 4, 2],
                [2, 3, 4, 3],
                [4, 2, 4, 3],
                [6, 0, 6, 5]
            ]
        );
    }

    #[test]
    fn every_cell_edge_between_occupied_and_free_lies_on_the_outline_and_no_other() {
        let (w, h) = (23, 17);
        let occ: Vec<bool> = (0..w * h).map(|i| (i * 7 + i / 3 + (i * i) % 11) % 5 < 2).collect();
        let at = |x: i64, y: i64| {
            (0..w as i64).contains(&x) && (0..h as i64).contains(&y) && occ[y as usize * w + x as usize]
        };
        let rects = merge_grid(w, h, &occ).expect("under the limit");
        let segments = outline(&rects);
        assert!(segments.len() < rects.len() * 4, "{} segments for {} boxes", segments.len(), rects.len());
        for y in -1..=h as i64 {
            for x in -1..=w as i64 {
                // The midpoints of the cell's right and top edges.
                assert_eq!(
                    on_outline(&segments, 2 * x + 2, 2 * y + 1),
                    at(x, y) != at(x + 1, y),
                    "right of ({x}, {y})"
                );
                assert_eq!(
                    on_outline(&segments, 2 * x + 1, 2 * y + 2),
                    at(x, y) != at(x, y + 1),
                    "top of ({x}, {y})"
                );
            }
        }
    }

    #[test]
    fn rays_from_free_cells_meet_the_outline_where_they_meet_the_first_box() {
        use crate::narrow::{Part, RaySet};
        let (w, h) = (40, 30);
        let occ: Vec<bool> = (0..w * h).map(|i| (i * 13 + i / 7 + (i * i) % 17) % 6 < 2).collect();
        let rects = merge_grid(w, h, &occ).expect("under the limit");
        let boxes: Vec<Part> = rects
            .iter()
            .map(|r| {
                let (x0, x1, y0, y1) = (r.x0 as f64, r.x1 as f64, r.y0 as f64, r.y1 as f64);
                Part::Convex(vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
            })
            .collect();
        let segments: Vec<Part> = outline(&rects)
            .iter()
            .map(|s| Part::Segment([s[0] as f64, s[1] as f64], [s[2] as f64, s[3] as f64]))
            .collect();
        assert!(segments.len() < boxes.len() * 4, "{} segments for {} boxes", segments.len(), boxes.len());
        let (mut by_boxes, mut by_outline) = (RaySet::default(), RaySet::default());
        by_boxes.rebuild([20.0, 15.0], &boxes);
        by_outline.rebuild([20.0, 15.0], &segments);
        let mut rays = 0;
        for i in (0..w * h).filter(|&i| !occ[i]) {
            let o = [(i % w) as f64 + 0.37, (i / w) as f64 + 0.61];
            for k in 0..24 {
                let a = f64::from(k) * std::f64::consts::TAU / 24.0 + 0.05;
                let d = [a.cos(), a.sin()];
                let (got, want) = (by_outline.nearest(o, d, 60.0), by_boxes.nearest(o, d, 60.0));
                assert!((got - want).abs() < 1e-9, "from {o:?} along {d:?}: outline {got}, boxes {want}");
                rays += 1;
            }
        }
        assert!(rays > 10_000);
    }
}
