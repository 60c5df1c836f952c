//! [`GridSpec`]: where the map's square cells lie in the world, and the cell-count limit.

use serde::{Deserialize, Serialize};

use crate::error::{MapError, Result};

/// Most cells a map may have: 2²⁴ = 16 777 216 (4096 × 4096; 64 MiB of `f32` log-odds). A
/// 100 m × 100 m world at 0.05 m with the default 0.5 m margin is 2020 × 2020 = 4.1 M cells.
pub const MAX_CELLS: usize = 1 << 24;

/// Slack when dividing an extent by the cell size, so that 10 m / 0.05 m is 200 cells and not
/// 201 because of the quotient's rounding.
const CEIL_SLACK: f64 = 1e-9;

/// The geometry of a map: `width × height` square cells of `resolution_m`, cell 0's lower-left
/// corner at `origin`. Cells are stored row-major from the bottom row (smallest y), x fastest:
/// cell `(ix, iy)` has index `iy · width + ix` and centre
/// `origin + ((ix + 0.5) · resolution_m, (iy + 0.5) · resolution_m)` — the order of ROS's
/// `nav_msgs/OccupancyGrid` and of `foxglove.Grid` with a positive row stride.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GridSpec {
    origin: [f64; 2],
    resolution_m: f64,
    width: usize,
    height: usize,
}

impl GridSpec {
    /// The grid of `resolution_m` cells covering `bounds` = `[min_x, min_y, max_x, max_y]`
    /// (metres) widened by `margin_m` on every side, with at least one cell each way.
    ///
    /// # Errors
    /// [`MapError::Bounds`] for non-finite or reversed bounds, [`MapError::Config`] for a cell
    /// size or margin that is not a positive (non-negative) finite number, and
    /// [`MapError::GridTooLarge`] beyond [`MAX_CELLS`] cells (checked before any allocation).
    pub fn covering(bounds: [f64; 4], resolution_m: f64, margin_m: f64) -> Result<Self> {
        let [min_x, min_y, max_x, max_y] = bounds;
        let bad = |reason| MapError::Bounds { min_x, min_y, max_x, max_y, reason };
        if !bounds.iter().all(|v| v.is_finite()) {
            return Err(bad("every coordinate must be finite"));
        }
        if min_x > max_x || min_y > max_y {
            return Err(bad("min_x must not exceed max_x, nor min_y max_y"));
        }
        crate::error::check("map.resolution_m", resolution_m, resolution_m > 0.0, "must be positive")?;
        crate::error::check("map.margin_m", margin_m, margin_m >= 0.0, "must not be negative")?;
        let cells = |extent: f64| ((extent + 2.0 * margin_m) / resolution_m - CEIL_SLACK).ceil().max(1.0);
        let (w, h) = (cells(max_x - min_x), cells(max_y - min_y));
        let limit = MAX_CELLS as f64;
        if w * h > limit {
            return Err(MapError::GridTooLarge {
                width: w as u64,
                height: h as u64,
                cells: (w * h) as u64,
                limit: MAX_CELLS as u64,
                resolution_m,
            });
        }
        Ok(Self {
            origin: [min_x - margin_m, min_y - margin_m],
            resolution_m,
            width: w as usize,
            height: h as usize,
        })
    }

    /// World coordinates (metres) of the lower-left corner of cell 0.
    pub fn origin(&self) -> [f64; 2] {
        self.origin
    }

    /// Side of a cell in metres.
    pub fn resolution_m(&self) -> f64 {
        self.resolution_m
    }

    /// Cells along x.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Cells along y.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Number of cells, `width × height`.
    pub fn len(&self) -> usize {
        self.width * self.height
    }

    /// Always false: a grid has at least one cell.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The mapped rectangle `[min_x, min_y, max_x, max_y]` in metres.
    pub fn extent(&self) -> [f64; 4] {
        let [x, y] = self.origin;
        let r = self.resolution_m;
        [x, y, x + self.width as f64 * r, y + self.height as f64 * r]
    }

    /// The centre `[x, y]` (metres) of cell `index`.
    pub fn cell_center(&self, index: usize) -> [f64; 2] {
        let (ix, iy) = (index % self.width, index / self.width);
        [
            self.origin[0] + (ix as f64 + 0.5) * self.resolution_m,
            self.origin[1] + (iy as f64 + 0.5) * self.resolution_m,
        ]
    }

    /// The index of cell (`ix`, `iy`), if it is on the grid.
    pub fn index(&self, ix: i64, iy: i64) -> Option<usize> {
        let (ix, iy) = (usize::try_from(ix).ok()?, usize::try_from(iy).ok()?);
        (ix < self.width && iy < self.height).then(|| iy * self.width + ix)
    }

    /// The index of the cell containing the point (`x`, `y`) in metres, if it is on the grid
    /// (a point on a shared edge belongs to the cell above or to the right of it).
    pub fn cell_of(&self, x: f64, y: f64) -> Option<usize> {
        let [u, v] = self.cell_coords(x, y);
        if !(u >= 0.0 && v >= 0.0) {
            return None;
        }
        self.index(u.floor() as i64, v.floor() as i64)
    }

    /// The point (`x`, `y`) in metres in cell units: cell (`ix`, `iy`) spans
    /// `[ix, ix + 1) × [iy, iy + 1)`.
    pub(crate) fn cell_coords(self, x: f64, y: f64) -> [f64; 2] {
        [(x - self.origin[0]) / self.resolution_m, (y - self.origin[1]) / self.resolution_m]
    }
}
