//! Drawing a goal: a seeded, uniform choice among the clear cells the robot can reach that lie
//! at least a given straight-line distance away.

use rand::{Rng, RngExt};

use super::path::PathGrid;

/// A goal (a clear cell's centre, metres) drawn with `rng` uniformly among the cells of `grid`
/// reachable from `from` that lie at least `min_distance_m` from it; `None` when there is none.
pub fn draw_goal<R: Rng + ?Sized>(
    grid: &PathGrid,
    from: [f64; 2],
    min_distance_m: f64,
    rng: &mut R,
) -> Option<[f64; 2]> {
    let start = grid.nearest_clear(from[0], from[1])?;
    let far: Vec<usize> = grid
        .reachable_from(start)
        .into_iter()
        .filter(|&c| {
            let (x, y) = grid.center(c);
            (x - from[0]).hypot(y - from[1]) >= min_distance_m
        })
        .collect();
    if far.is_empty() {
        return None;
    }
    let (x, y) = grid.center(far[rng.random_range(0..far.len())]);
    Some([x, y])
}
