//! The update's hot loop: every cone of one update rasterised and added to the grid,
//! compiled for AVX2 + FMA where the CPU has them (pulp's runtime dispatch; no `unsafe` here).

use crate::cone::{BeamTrig, Cone, Ranges, RowSpans, Span, max, min};

/// One cone of an update: its beam's trigonometry, its apex (cell units) and its radii
/// (cell units).
#[derive(Debug, Clone, Copy)]
pub(crate) struct ConeInput {
    pub trig: BeamTrig,
    pub apex: [f64; 2],
    pub ranges: Ranges,
}

/// The log-odds increments and clamps, as stored.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Increments {
    pub free: f32,
    pub occ: f32,
    pub min: f32,
    pub max: f32,
}

/// Adds `cones` (placed with the robot heading `heading` = (cos θ, sin θ)) to `log_odds`, a
/// `width × height` grid; `spans` is scratch.
pub(crate) struct ApplyCones<'a> {
    pub log_odds: &'a mut [f32],
    pub spans: &'a mut Vec<RowSpans>,
    pub cones: &'a [ConeInput],
    pub heading: [f64; 2],
    pub width: usize,
    pub height: usize,
    pub inc: Increments,
}

impl pulp::WithSimd for ApplyCones<'_> {
    type Output = ();

    #[expect(clippy::inline_always, reason = "pulp compiles it per instruction set only when inlined")]
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        let Self { log_odds, spans, cones, heading, width, height, inc } = self;
        for c in cones {
            let cone = Cone::new(&c.trig, c.apex, heading, c.ranges, width, height);
            apply(log_odds, spans, &cone, width, inc);
        }
    }
}

/// Cells per block in [`apply`]: one AVX register of `f32`.
pub(crate) const LANES: usize = 8;

/// Cells of padding the storage needs past the last cell: a row's first two blocks are
/// processed unconditionally and may start up to `LANES − 1` cells before the row's span.
pub(crate) const PADDING: usize = 2 * LANES;

/// Adds `inc.free` to the cone's free cells and `inc.occ` to its occupied ones, clamped.
///
/// Two passes: the rows' spans first (straight-line code, vectorised across rows), then the
/// cells, in blocks of [`LANES`] aligned in the whole array: each lane gets `inc.free`,
/// `inc.occ` or 0 by comparing its position with the spans, then the clamps. A lane outside
/// the cone adds 0 and its clamp is a no-op (every value is already within the clamps), so a
/// block may overhang its row: a row is one loop, not three, and its first two blocks (most
/// rows have fewer than 16 cells) are done without a branch on its length, which varies from
/// row to row and would be mispredicted.
#[expect(clippy::inline_always, reason = "compiled for the dispatched instruction set only when inlined")]
#[inline(always)]
fn apply(log_odds: &mut [f32], spans: &mut Vec<RowSpans>, cone: &Cone, width: usize, inc: Increments) {
    let Some((first, last)) = cone.rows() else {
        return;
    };
    spans.clear();
    spans.resize(last + 1 - first, RowSpans { free: Span::EMPTY, outer: Span::EMPTY });
    for (k, s) in spans.iter_mut().enumerate() {
        *s = cone.row_spans(first + k);
    }
    let lane: [f32; LANES] = std::array::from_fn(|k| k as f32);
    let block = |cells: &mut [f32], pos: f32, s: RowSpans| {
        for (v, &k) in cells.iter_mut().zip(&lane) {
            let p = pos + k;
            let l = if p >= s.outer.lo && p <= s.outer.hi { inc.occ } else { 0.0 };
            let l = if p >= s.free.lo && p <= s.free.hi { inc.free } else { l };
            *v = min(max(*v + l, inc.min), inc.max);
        }
    };
    for (j, &s) in (first..=last).zip(spans.iter()) {
        if s.outer.is_empty() {
            continue;
        }
        // Spans are within [0, width − 1] and the grid has at most MAX_CELLS cells, so these
        // conversions are exact (i32 ones are the cheap kind).
        let base = j * width;
        let start = (base + s.outer.lo as i32 as usize) & !(LANES - 1);
        let end = base + s.outer.hi as i32 as usize;
        // The block's position in the row; negative when it starts in the row below.
        let pos = |b: usize| (b as i64 - base as i64) as f32;
        let Some(head) = log_odds.get_mut(start..start + 2 * LANES) else {
            continue;
        };
        let (b0, b1) = head.split_at_mut(LANES);
        block(b0, pos(start), s);
        block(b1, pos(start + LANES), s);
        let mut b = start + 2 * LANES;
        while b <= end {
            let Some(cells) = log_odds.get_mut(b..b + LANES) else {
                break;
            };
            block(cells, pos(b), s);
            b += LANES;
        }
    }
}
