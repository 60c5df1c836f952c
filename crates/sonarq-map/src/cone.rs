//! The sonar cone's footprint on the grid: [`SonarBeam`] (a transducer in the robot frame) and
//! the row-by-row rasterisation of its cone.
//!
//! A cone with apex A, axis φ and half-width α is the set of points `A + p` with
//! `cross(e₁, p) ≥ −h`, `cross(p, e₂) ≥ −h` and `p · u ≥ 0`, where e₁, e₂ are the unit
//! vectors at φ − α and φ + α, u the one at φ, and h half a cell: the angular sector widened
//! by half a cell on each side, so that a beam narrower than a cell (a single ray) still
//! covers at least one cell in every row and column it crosses. A cell belongs to a region
//! when its centre does. In each row the cone is an interval of x (the intersection of three
//! half-planes), and each disc about A another: the free cells are the cone's cells within
//! the free radius, the occupied ones those within the outer radius but not the free one.
//! Everything is computed in cell units (one cell = 1), so a row costs a few multiplications,
//! two square roots and two contiguous slices of the grid.

use serde::{Deserialize, Serialize};

use crate::error::{MapError, Result};

/// Largest accepted sonar range, in metres.
pub const MAX_SONAR_RANGE_M: f64 = 1.0e4;

/// Widening of the cone on each side, in cells.
const HALF_CELL: f64 = 0.5;

/// One sonar transducer: its pose in the robot frame and its cone.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SonarBeam {
    /// Forward offset from the robot's origin, in metres.
    pub x_m: f64,
    /// Leftward offset from the robot's origin, in metres.
    pub y_m: f64,
    /// Beam axis in radians, counter-clockwise from the robot's x axis.
    pub heading_rad: f64,
    /// Full cone width in radians, within [0, π): 0 is a single ray (one cell wide).
    pub beam_width_rad: f64,
    /// Range in metres, within (0, [`MAX_SONAR_RANGE_M`]]; a reading at or beyond it, or a
    /// non-finite one, is "no echo".
    pub max_range_m: f64,
}

impl SonarBeam {
    /// A beam from a mount given in degrees, as `sonarq-sim`'s `SonarMount` and
    /// `SonarConfig::beam_width_deg` give it.
    pub fn from_degrees(x_m: f64, y_m: f64, heading_deg: f64, beam_width_deg: f64, max_range_m: f64) -> Self {
        Self {
            x_m,
            y_m,
            heading_rad: heading_deg.to_radians(),
            beam_width_rad: beam_width_deg.to_radians(),
            max_range_m,
        }
    }

    /// Checks the beam, naming it `sonars[index]` in the error.
    pub fn validate(&self, index: usize) -> Result<()> {
        let field = |name: &str| format!("sonars[{index}].{name}");
        if !(self.x_m.is_finite() && self.y_m.is_finite() && self.heading_rad.is_finite()) {
            return Err(MapError::input(field("x_m, y_m, heading_rad"), "must be finite"));
        }
        if !(self.beam_width_rad >= 0.0 && self.beam_width_rad < std::f64::consts::PI) {
            return Err(MapError::input(
                field("beam_width_rad"),
                format!("{} must be within [0, π)", self.beam_width_rad),
            ));
        }
        if !(self.max_range_m > 0.0 && self.max_range_m <= MAX_SONAR_RANGE_M) {
            return Err(MapError::input(
                field("max_range_m"),
                format!("{} must be within (0, {MAX_SONAR_RANGE_M}]", self.max_range_m),
            ));
        }
        Ok(())
    }
}

/// The trigonometry of one beam that does not depend on the robot's pose.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BeamTrig {
    /// Axis, right edge (φ − α) and left edge (φ + α) as (cos, sin), robot frame.
    axis: [f64; 2],
    right: [f64; 2],
    left: [f64; 2],
    tan_half: f64,
}

impl BeamTrig {
    pub(crate) fn new(beam: &SonarBeam) -> Self {
        let half = 0.5 * beam.beam_width_rad;
        let dir = |a: f64| {
            let (s, c) = a.sin_cos();
            [c, s]
        };
        Self {
            axis: dir(beam.heading_rad),
            right: dir(beam.heading_rad - half),
            left: dir(beam.heading_rad + half),
            tan_half: half.tan(),
        }
    }
}

#[expect(clippy::inline_always, reason = "compiled for the dispatched instruction set only when inlined")]
#[inline(always)]
/// Rotates `v` by the angle whose (cos, sin) is `r`.
fn rotate(v: [f64; 2], r: [f64; 2]) -> [f64; 2] {
    [r[0] * v[0] - r[1] * v[1], r[1] * v[0] + r[0] * v[1]]
}

/// A half-plane `a·du + c·dv + b ≥ 0` in cell units about the apex.
#[derive(Debug, Clone, Copy)]
struct HalfPlane {
    a: f64,
    c: f64,
    b: f64,
}

impl HalfPlane {
    #[expect(clippy::inline_always, reason = "compiled for the dispatched instruction set only when inlined")]
    #[inline(always)]
    fn contains(self, p: [f64; 2]) -> bool {
        // A little slack: a point on the boundary counts as inside, so that extents computed
        // with it stay conservative whatever the rounding.
        self.a * p[0] + self.c * p[1] + self.b >= -1e-9
    }
}

/// Inclusive cell-index interval of one row, within `[0, width − 1]`, as integer-valued
/// `f32`s (exact below 2²⁴, see `MAX_CELLS`), so that the cell loop compares lanes with them
/// directly; empty when `lo > hi`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Span {
    pub lo: f32,
    pub hi: f32,
}

impl Span {
    pub(crate) const EMPTY: Self = Self { lo: 1.0, hi: 0.0 };

    pub(crate) fn is_empty(self) -> bool {
        self.lo > self.hi
    }
}

/// One row's cells: `free` within the free radius, `outer` within the outer radius (the free
/// span is inside it; the occupied cells are `outer` minus `free`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct RowSpans {
    pub free: Span,
    pub outer: Span,
}

/// What a reading says along one cone, in cell units.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Ranges {
    /// Cells whose centre is within this distance of the apex are free (may be ≤ 0).
    pub free: f64,
    /// Cells beyond `free` and within this are occupied (equal to `free`: none).
    pub outer: f64,
}

/// One cone placed on the grid, in cell units, ready to be walked row by row.
///
/// In row `j` (offset `dv = j + 0.5 − av` from the apex) the cone's cells are the indices `i`
/// with `max_k(lo_m[k]·dv + lo_q[k]) ≤ i ≤ min_k(hi_m[k]·dv + hi_q[k])`: each half-plane with
/// `a ≠ 0` bounds `i` linearly in `dv` from below or above (unused slots are ∓∞), and those
/// with `a = 0` only restrict the rows, which [`Cone::new`] folds into `rows`.
#[derive(Debug, Clone)]
pub(crate) struct Cone {
    /// The apex's column coordinate minus 0.5: the index space of cell centres.
    au: f64,
    /// The apex's row coordinate.
    av: f64,
    lo_m: [f64; 4],
    lo_q: [f64; 4],
    hi_m: [f64; 4],
    hi_q: [f64; 4],
    /// Squared free radius (negative: no free cells).
    free_r2: f64,
    /// Squared outer radius (equal to `free_r2` when there is no echo).
    outer_r2: f64,
    /// Rows `rows.0 ..= rows.1` may hold cells (empty when `rows.0 > rows.1`).
    rows: (usize, usize),
    width: usize,
}

impl Cone {
    /// The cone of `trig`'s beam with its apex at `apex` (cell units), the robot heading given
    /// as (cos θ, sin θ), on a `width × height` grid.
    #[expect(clippy::inline_always, reason = "compiled for the dispatched instruction set only when inlined")]
    #[inline(always)]
    pub(crate) fn new(
        trig: &BeamTrig,
        apex: [f64; 2],
        heading: [f64; 2],
        ranges: Ranges,
        width: usize,
        height: usize,
    ) -> Self {
        let u = rotate(trig.axis, heading);
        let e1 = rotate(trig.right, heading);
        let e2 = rotate(trig.left, heading);
        let planes = [
            // cross(e1, p) + h ≥ 0
            HalfPlane { a: -e1[1], c: e1[0], b: HALF_CELL },
            // cross(p, e2) + h ≥ 0
            HalfPlane { a: e2[1], c: -e2[0], b: HALF_CELL },
            // p · u ≥ 0
            HalfPlane { a: u[0], c: u[1], b: 0.0 },
        ];
        let au = apex[0] - 0.5;
        let mut cone = Self {
            au,
            av: apex[1],
            lo_m: [0.0; 4],
            lo_q: [f64::NEG_INFINITY; 4],
            hi_m: [0.0; 4],
            hi_q: [f64::INFINITY; 4],
            free_r2: if ranges.free > 0.0 { ranges.free * ranges.free } else { -1.0 },
            outer_r2: if ranges.outer > 0.0 { ranges.outer * ranges.outer } else { -1.0 },
            rows: (1, 0),
            width,
        };
        let r = ranges.outer.max(ranges.free);
        if !(r > 0.0 && width > 0 && height > 0) {
            return cone;
        }
        let (mut v_min, mut v_max) = v_extent(&planes, e1, e2, trig.tan_half, r);
        v_min += apex[1];
        v_max += apex[1];
        let (mut n_lo, mut n_hi) = (0, 0);
        for p in planes {
            // i = au + du, and a·du + c·dv + b ≥ 0 ⇔ du ≥ (or ≤) −(c·dv + b)/a.
            if p.a > 0.0 {
                cone.lo_m[n_lo] = -p.c / p.a;
                cone.lo_q[n_lo] = au - p.b / p.a;
                n_lo += 1;
            } else if p.a < 0.0 {
                cone.hi_m[n_hi] = -p.c / p.a;
                cone.hi_q[n_hi] = au - p.b / p.a;
                n_hi += 1;
            } else if p.c > 0.0 {
                v_min = v_min.max(apex[1] - p.b / p.c);
            } else {
                v_max = v_max.min(apex[1] - p.b / p.c);
            }
        }
        let lo = (v_min - 0.5).ceil().max(0.0);
        let hi = (v_max - 0.5).floor().min(height as f64 - 1.0);
        if lo <= hi {
            cone.rows = (lo as usize, hi as usize);
        }
        cone
    }

    /// The rows that may hold cells of the cone, `first ..= last`; `None` when none do.
    #[expect(clippy::inline_always, reason = "compiled for the dispatched instruction set only when inlined")]
    #[inline(always)]
    pub(crate) fn rows(&self) -> Option<(usize, usize)> {
        (self.rows.0 <= self.rows.1).then_some(self.rows)
    }

    /// The cone's cells in row `j`. Straight-line code (selects, no branches), so that the
    /// loop over a cone's rows vectorises.
    #[expect(clippy::inline_always, reason = "compiled for the dispatched instruction set only when inlined")]
    #[inline(always)]
    pub(crate) fn row_spans(&self, j: usize) -> RowSpans {
        let dv = j as f64 + 0.5 - self.av;
        let dv2 = dv * dv;
        let outer2 = self.outer_r2 - dv2;
        let free2 = self.free_r2 - dv2;
        let s_outer = max(outer2, 0.0).sqrt();
        let s_free = max(free2, 0.0).sqrt();
        let mut lo = f64::NEG_INFINITY;
        let mut hi = f64::INFINITY;
        for k in 0..4 {
            lo = max(lo, self.lo_m[k] * dv + self.lo_q[k]);
            hi = min(hi, self.hi_m[k] * dv + self.hi_q[k]);
        }
        // A row beyond a radius gets an upper bound below every index: an empty span.
        let outer_hi = if outer2 < 0.0 { -2.0 } else { min(hi, self.au + s_outer) };
        let free_hi = if free2 < 0.0 { -2.0 } else { min(hi, self.au + s_free) };
        RowSpans {
            free: self.cells(max(lo, self.au - s_free), free_hi),
            outer: self.cells(max(lo, self.au - s_outer), outer_hi),
        }
    }

    /// The cells `i` with `lo ≤ i ≤ hi` (index space), clipped to the row; empty (`lo > hi`)
    /// when there are none.
    #[expect(clippy::inline_always, reason = "compiled for the dispatched instruction set only when inlined")]
    #[inline(always)]
    fn cells(&self, lo: f64, hi: f64) -> Span {
        // ceil and floor are one instruction each where the dispatch enables SSE4.1.
        let w = self.width as f64;
        let first = min(max(lo.ceil(), 0.0), w);
        let last = max(min(hi.floor(), w - 1.0), -1.0);
        Span { lo: first as f32, hi: last as f32 }
    }
}

/// The larger of `a` and `b`, `b` if either is NaN: one `maxsd` / `maxps` lane, unlike
/// `f64::max` and `f32::max`, whose NaN rule costs more (no value here is NaN).
#[expect(clippy::inline_always, reason = "compiled for the dispatched instruction set only when inlined")]
#[inline(always)]
pub(crate) fn max<T: PartialOrd>(a: T, b: T) -> T {
    if a > b { a } else { b }
}

/// The smaller of `a` and `b`, `b` if either is NaN: one `minsd` / `minps` lane.
#[expect(clippy::inline_always, reason = "compiled for the dispatched instruction set only when inlined")]
#[inline(always)]
pub(crate) fn min<T: PartialOrd>(a: T, b: T) -> T {
    if a < b { a } else { b }
}

/// The smallest and largest dv (cell units, relative to the apex) of the cone within radius
/// `r`: over its corners and, when inside the cone, the disc's bottom and top points, within
/// the disc's own extent.
#[expect(clippy::inline_always, reason = "compiled for the dispatched instruction set only when inlined")]
#[inline(always)]
fn v_extent(planes: &[HalfPlane; 3], e1: [f64; 2], e2: [f64; 2], tan_half: f64, r: f64) -> (f64, f64) {
    let h = HALF_CELL;
    // Outward normals of the shifted edges: −perp(e1) and +perp(e2).
    let n1 = [e1[1], -e1[0]];
    let n2 = [-e2[1], e2[0]];
    let corner_r = h * (1.0 + tan_half * tan_half).sqrt();
    if r <= corner_r {
        return (-r, r);
    }
    let near = h * tan_half;
    let far = (r * r - h * h).sqrt();
    let vs = [
        near * e1[1] + h * n1[1],
        near * e2[1] + h * n2[1],
        far * e1[1] + h * n1[1],
        far * e2[1] + h * n2[1],
    ];
    let (mut v_lo, mut v_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vs {
        v_lo = v_lo.min(v);
        v_hi = v_hi.max(v);
    }
    let inside = |p: [f64; 2]| planes.iter().all(|q| q.contains(p));
    let lo = if inside([0.0, -r]) { -r } else { v_lo.max(-r) };
    let hi = if inside([0.0, r]) { r } else { v_hi.min(r) };
    (lo, hi)
}
