//! Line segments to grid cells: every cell a segment passes through (its supercover, by
//! Amanatides and Woo's voxel traversal), clipped to the grid. Shared by the truth's
//! boundary cells and the walls drawn over `map.png`.

use crate::error::{MapError, Result};
use crate::grid::GridSpec;

/// Checks that every segment `[x1, y1, x2, y2]` is finite, naming the first bad one.
pub(crate) fn check_segments(segments: &[[f64; 4]]) -> Result<()> {
    match segments.iter().position(|s| !s.iter().all(|v| v.is_finite())) {
        Some(i) => {
            Err(MapError::input(format!("segments[{i}]"), format!("{:?} must be finite", segments[i])))
        }
        None => Ok(()),
    }
}

/// One flag per cell of `grid`: does one of `segments` pass through it?
pub(crate) fn segments_mask(grid: &GridSpec, segments: &[[f64; 4]]) -> Result<Vec<bool>> {
    check_segments(segments)?;
    let mut mask = vec![false; grid.len()];
    for &s in segments {
        segment_cells(grid, s, |i| mask[i] = true);
    }
    Ok(mask)
}

/// Calls `visit` with the index of every cell of `grid` that `segment` (metres, finite)
/// passes through; a cell may be visited twice where the segment runs along a cell edge.
pub(crate) fn segment_cells(grid: &GridSpec, segment: [f64; 4], mut visit: impl FnMut(usize)) {
    let [x1, y1, x2, y2] = segment;
    let p = grid.cell_coords(x1, y1);
    let q = grid.cell_coords(x2, y2);
    let (w, h) = (grid.width() as f64, grid.height() as f64);
    let Some((p, q)) = clip(p, q, [w, h]) else {
        return;
    };
    let cell = |v: f64, n: f64| v.floor().clamp(0.0, n - 1.0) as i64;
    let (mut ix, mut iy) = (cell(p[0], w), cell(p[1], h));
    let (ex, ey) = (cell(q[0], w), cell(q[1], h));
    let d = [q[0] - p[0], q[1] - p[1]];
    let step = [if d[0] > 0.0 { 1 } else { -1 }, if d[1] > 0.0 { 1 } else { -1 }];
    // Parameter t ∈ [0, 1] along the segment of the next vertical / horizontal cell edge, and
    // the t between two such edges.
    let next_edge = |i: i64, s: i64, start: f64, delta: f64| {
        if delta == 0.0 {
            f64::INFINITY
        } else {
            let edge = if s > 0 { (i + 1) as f64 } else { i as f64 };
            (edge - start) / delta
        }
    };
    let mut t_max = [next_edge(ix, step[0], p[0], d[0]), next_edge(iy, step[1], p[1], d[1])];
    let t_delta = [1.0 / d[0].abs(), 1.0 / d[1].abs()];
    // The walk from (ix, iy) to (ex, ey) takes exactly this many unit steps.
    let steps = (ex - ix).abs() + (ey - iy).abs();
    let mut emit = |ix: i64, iy: i64| {
        if let Some(i) = grid.index(ix, iy) {
            visit(i);
        }
    };
    emit(ix, iy);
    for _ in 0..steps {
        let x_first = if ix == ex {
            false
        } else if iy == ey {
            true
        } else {
            t_max[0] <= t_max[1]
        };
        if x_first {
            ix += step[0];
            t_max[0] += t_delta[0];
        } else {
            iy += step[1];
            t_max[1] += t_delta[1];
        }
        emit(ix, iy);
    }
}

/// Liang–Barsky: the part of segment `p`–`q` inside `[0, size[0]] × [0, size[1]]`.
fn clip(p: [f64; 2], q: [f64; 2], size: [f64; 2]) -> Option<([f64; 2], [f64; 2])> {
    let d = [q[0] - p[0], q[1] - p[1]];
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for axis in 0..2 {
        // Entering and leaving the slab 0 ≤ p + t·d ≤ size along this axis.
        for (num, den) in [(p[axis], -d[axis]), (size[axis] - p[axis], d[axis])] {
            if den == 0.0 {
                if num < 0.0 {
                    return None;
                }
            } else {
                let t = num / den;
                if den < 0.0 {
                    t0 = t0.max(t);
                } else {
                    t1 = t1.min(t);
                }
            }
        }
    }
    (t0 <= t1).then(|| ([p[0] + t0 * d[0], p[1] + t0 * d[1]], [p[0] + t1 * d[0], p[1] + t1 * d[1]]))
}
