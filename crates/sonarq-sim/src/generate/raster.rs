//! Free space as a union of axis-aligned rectangles, and the solid walls around it.
//!
//! The rectangles' edges (and a frame around them) cut the plane into an irregular grid whose
//! cells are each wholly inside or wholly outside the free space; the outside cells are merged
//! into few solid boxes (`formats::cell_merge`, as the ROS and ARIA importers do). The widths are
//! therefore exact — a 1.4 m corridor is 1.4 m wide, not rounded to a raster — and the world is
//! closed by construction: the frame is solid all round.

use crate::error::{Result, SimError};
use crate::formats::cell_merge::merge_grid;
use crate::pose::Pose;
use crate::world::Obstacle;

/// What a kind of generated world lays out: its obstacles and the start pose.
#[derive(Debug, Clone)]
pub(crate) struct Layout {
    /// The walls and furniture.
    pub obstacles: Vec<Obstacle>,
    /// Where the robot starts.
    pub start: Pose,
}

/// An axis-aligned rectangle `[x0, x1] × [y0, y1]` in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Rect {
    /// Smallest x.
    pub x0: f64,
    /// Smallest y.
    pub y0: f64,
    /// Largest x.
    pub x1: f64,
    /// Largest y.
    pub y1: f64,
}

impl Rect {
    /// The rectangle with corners (`x0`, `y0`) and (`x1`, `y1`), in either order.
    pub fn new(x0: f64, y0: f64, x1: f64, y1: f64) -> Self {
        Self { x0: x0.min(x1), y0: y0.min(y1), x1: x0.max(x1), y1: y0.max(y1) }
    }

    /// Whether the two rectangles overlap with positive area once `self` is grown by `gap_m`
    /// on every side.
    pub fn overlaps_within(&self, other: &Rect, gap_m: f64) -> bool {
        self.x0 - gap_m < other.x1
            && other.x0 < self.x1 + gap_m
            && self.y0 - gap_m < other.y1
            && other.y0 < self.y1 + gap_m
    }
}

/// Wall thickness of the kinds that do not set it (m).
pub(crate) const WALL_M: f64 = 0.2;

/// Squares `side` metres wide at the nodes of a lattice `pitch` apart, the first with its
/// lower-left corner at (`origin`, `origin`): maze cells, rooms, corridor junctions.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Squares {
    /// Where the first square starts, on both axes (m).
    pub origin: f64,
    /// Distance between neighbouring squares' corners (m).
    pub pitch: f64,
    /// Side of a square (m).
    pub side: f64,
}

impl Squares {
    /// The lower-left corner of square (`x`, `y`).
    pub fn corner(&self, (x, y): (usize, usize)) -> [f64; 2] {
        [self.origin + x as f64 * self.pitch, self.origin + y as f64 * self.pitch]
    }

    /// The square (`x`, `y`).
    pub fn square(&self, node: (usize, usize)) -> Rect {
        let [x0, y0] = self.corner(node);
        Rect::new(x0, y0, x0 + self.side, y0 + self.side)
    }

    /// Every square of a `cols × rows` lattice, row by row.
    pub fn all(&self, cols: usize, rows: usize) -> Vec<Rect> {
        (0..rows).flat_map(|y| (0..cols).map(move |x| self.square((x, y)))).collect()
    }

    /// The squares of two lattice nodes in a row or column and everything between them: a
    /// passage of the squares' width.
    pub fn span(&self, (a, b): ((usize, usize), (usize, usize))) -> Rect {
        let [x0, y0] = self.corner((a.0.min(b.0), a.1.min(b.1)));
        let [x1, y1] = self.corner((a.0.max(b.0), a.1.max(b.1)));
        Rect::new(x0, y0, x1 + self.side, y1 + self.side)
    }

    /// The start pose at the centre of square (0, 0), facing `theta`.
    pub fn start(&self, theta: f64) -> Pose {
        let [x, y] = self.corner((0, 0));
        Pose::new(x + self.side / 2.0, y + self.side / 2.0, theta)
    }
}

/// Edges closer than this (metres) are one edge, so rounding leaves no slivers.
const SAME_EDGE_M: f64 = 1e-9;

/// The sorted, deduplicated cut positions of one axis.
fn cuts(mut values: Vec<f64>) -> Vec<f64> {
    values.sort_by(f64::total_cmp);
    values.dedup_by(|b, a| (*b - *a).abs() < SAME_EDGE_M);
    values
}

/// The index of the cut nearest `value` (cuts are sorted).
fn cut_index(cuts: &[f64], value: f64) -> usize {
    let i = cuts.partition_point(|&c| c < value);
    match (i.checked_sub(1), cuts.get(i)) {
        (Some(j), Some(&c)) if (value - cuts[j]).abs() < (c - value).abs() => j,
        (Some(j), None) => j,
        _ => i,
    }
}

/// Solid boxes filling everything within the frame `frame_m` thick around `free` that is not
/// in any of the `free` rectangles (of the world labelled `label`, for errors).
pub(crate) fn walls_around(free: &[Rect], frame_m: f64, label: &str) -> Result<Vec<Obstacle>> {
    let (mut x_min, mut y_min) = (f64::INFINITY, f64::INFINITY);
    let (mut x_max, mut y_max) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for r in free {
        (x_min, y_min, x_max, y_max) = (x_min.min(r.x0), y_min.min(r.y0), x_max.max(r.x1), y_max.max(r.y1));
    }
    let xs = cuts(free.iter().flat_map(|r| [r.x0, r.x1]).chain([x_min - frame_m, x_max + frame_m]).collect());
    let ys = cuts(free.iter().flat_map(|r| [r.y0, r.y1]).chain([y_min - frame_m, y_max + frame_m]).collect());
    let (nx, ny) = (xs.len().saturating_sub(1), ys.len().saturating_sub(1));
    let mut occupied = vec![true; nx * ny];
    for r in free {
        let (i0, i1) = (cut_index(&xs, r.x0), cut_index(&xs, r.x1));
        let (j0, j1) = (cut_index(&ys, r.y0), cut_index(&ys, r.y1));
        for j in j0..j1 {
            occupied[j * nx + i0..j * nx + i1].fill(false);
        }
    }
    let rects = merge_grid(nx, ny, &occupied).map_err(|count| SimError::TooLarge {
        file: label.to_owned(),
        line: 0,
        what: "merged wall boxes".into(),
        count: count as u64,
        limit: crate::formats::MAX_GRID_BOXES as u64,
    })?;
    Ok(rects
        .iter()
        .map(|c| {
            let (x0, x1) = (xs[c.x0 as usize], xs[c.x1 as usize]);
            let (y0, y1) = (ys[c.y0 as usize], ys[c.y1 as usize]);
            Obstacle::Box {
                center: [f64::midpoint(x0, x1), f64::midpoint(y0, y1)],
                size: [x1 - x0, y1 - y0],
                angle_deg: 0.0,
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(obstacles: &[Obstacle]) -> f64 {
        obstacles
            .iter()
            .map(|o| match o {
                Obstacle::Box { size, .. } => size[0] * size[1],
                _ => 0.0,
            })
            .sum()
    }

    #[test]
    fn one_room_is_framed_by_four_boxes_of_the_frame_area() {
        let walls = walls_around(&[Rect::new(0.0, 0.0, 4.0, 3.0)], 0.2, "t").unwrap();
        assert_eq!(walls.len(), 4, "{walls:?}");
        let frame = 4.4 * 3.4 - 4.0 * 3.0;
        assert!((area(&walls) - frame).abs() < 1e-9, "{}", area(&walls));
    }

    #[test]
    fn an_l_of_two_overlapping_rectangles_leaves_its_corner_solid() {
        let free = [Rect::new(0.0, 0.0, 3.0, 1.0), Rect::new(0.0, 0.0, 1.0, 3.0)];
        let walls = walls_around(&free, 0.5, "t").unwrap();
        let free_area = 3.0 + 3.0 - 1.0;
        assert!((area(&walls) - (4.0 * 4.0 - free_area)).abs() < 1e-9, "{}", area(&walls));
    }

    #[test]
    fn grown_rectangles_overlap_within_the_gap_only() {
        let a = Rect::new(0.0, 0.0, 1.0, 1.0);
        let b = Rect::new(1.5, 0.0, 2.0, 1.0);
        assert!(a.overlaps_within(&b, 0.6));
        assert!(!a.overlaps_within(&b, 0.5));
    }
}
