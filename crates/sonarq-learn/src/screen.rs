//! A single-precision screen for the winner search: it rules out, cheaply and provably, every
//! cluster that cannot be the exact winner, so that the exact f64 distance is computed for one
//! or two clusters instead of all N.
//!
//! For an input x and a weight row w, `‖x − w‖² = ‖x‖² + (‖w‖² − 2 x·w)`: the nearest cluster
//! has the lowest score `s = ‖w‖² − 2 x·w`. The screen keeps an f32 copy of the weights, column
//! by column (padded to whole [`LANES`] blocks, padding scores +∞), and their squared norms; it
//! scores every cluster in f32 and keeps those within [`Screen::margin`] of the lowest score. The
//! margin bounds twice the f32 rounding error of a score, so the exact winner always survives.

/// Clusters scored side by side: one block of f32 lanes (two SSE or one AVX register).
pub const LANES: usize = 8;

/// Weights or inputs whose squared norm exceeds this are not screened (f32 would overflow); the
/// layer then scans every cluster exactly.
const MAX_SCREENED_NORM2: f64 = 1e30;

/// Absolute slack added to the margin, for weights so small that f32 underflows.
const MARGIN_FLOOR: f64 = 1e-30;

/// One block of [`LANES`] f32 values, one per cluster.
type Lanes = [f32; LANES];

/// f32 copy of an N × L weight matrix in column-major blocks of [`LANES`] clusters.
#[derive(Debug, Clone)]
pub struct Screen {
    n_clusters: usize,
    n_inputs: usize,
    /// Block `b`, input `i` at `[b * L + i]`: input `i`'s weights of clusters `8b..8b + 8`;
    /// padding lanes are 0.
    columns: Vec<Lanes>,
    /// `‖w_j‖²` per cluster, in blocks; padding lanes are +∞ so they never survive.
    norms: Vec<Lanes>,
    /// The largest `‖w_j‖²` ever held (an upper bound, for the margin).
    max_norm2: f64,
    /// Scratch: the scores of the latest search, in blocks.
    scores: Vec<Lanes>,
    /// Scratch: the lowest score of each block in the latest search.
    block_lows: Vec<f32>,
    /// Scratch: the input in f32.
    x32: Vec<f32>,
    /// The SIMD instruction set detected at run time.
    arch: pulp::Arch,
}

/// The f32 value of `v` (the screen is single precision on purpose).
#[expect(clippy::cast_possible_truncation, reason = "the screen is single precision on purpose")]
fn single(v: f64) -> f32 {
    v as f32
}

/// `Σ_i x_i · columns[i]`, lane by lane.
#[expect(clippy::inline_always, reason = "inlined into the SIMD-dispatched pass, or it runs on SSE2")]
#[inline(always)]
fn dot_block(columns: &[Lanes], x: &[f32]) -> Lanes {
    let mut dot = [0.0_f32; LANES];
    for (column, &x) in columns.iter().zip(x) {
        for lane in 0..LANES {
            dot[lane] += x * column[lane];
        }
    }
    dot
}

/// The lower of two scores (no NaN handling: scores are never NaN).
#[expect(clippy::inline_always, reason = "inlined into the SIMD-dispatched pass, or it runs on SSE2")]
#[inline(always)]
fn lower(a: f32, b: f32) -> f32 {
    if a < b { a } else { b }
}

const _: () = assert!(LANES == 8, "lowest_of halves a block of exactly 8 lanes");

/// The lowest score of a block, by halving (so that it vectorises).
#[expect(clippy::inline_always, reason = "inlined into the SIMD-dispatched pass, or it runs on SSE2")]
#[inline(always)]
fn lowest_of(s: &Lanes) -> f32 {
    let four: [f32; 4] = std::array::from_fn(|l| lower(s[l], s[l + 4]));
    lower(lower(four[0], four[2]), lower(four[1], four[3]))
}

/// One scoring pass over every block: fills `scores` and `block_lows`, returns the lowest score.
struct ScoreBlocks<'a> {
    columns: &'a [Lanes],
    norms: &'a [Lanes],
    x32: &'a [f32],
    scores: &'a mut [Lanes],
    block_lows: &'a mut [f32],
}

impl pulp::WithSimd for ScoreBlocks<'_> {
    type Output = f32;

    #[expect(clippy::inline_always, reason = "pulp compiles it per instruction set only when inlined")]
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> f32 {
        let Self { columns, norms, x32, scores, block_lows } = self;
        let mut lowest = f32::INFINITY;
        let blocks = columns.chunks_exact(x32.len()).zip(norms).zip(scores).zip(block_lows);
        for (((columns, norms), scores), block_low) in blocks {
            // The paper's eight sonars get a fully unrolled loop.
            let dot = match (<&[Lanes; 8]>::try_from(columns), <&[f32; 8]>::try_from(x32)) {
                (Ok(columns), Ok(x)) => dot_block(columns, x),
                _ => dot_block(columns, x32),
            };
            *scores = std::array::from_fn(|lane| norms[lane] - 2.0 * dot[lane]);
            *block_low = lowest_of(scores);
            lowest = lower(*block_low, lowest);
        }
        lowest
    }
}

impl Screen {
    /// A screen of `weights` (N rows of length L, row-major in one slice).
    pub fn new(weights: &[f64], n_clusters: usize, n_inputs: usize) -> Self {
        let blocks = n_clusters.div_ceil(LANES);
        let mut norms = vec![[f32::INFINITY; LANES]; blocks];
        for j in 0..n_clusters {
            norms[j / LANES][j % LANES] = 0.0;
        }
        let mut screen = Self {
            n_clusters,
            n_inputs,
            columns: vec![[0.0; LANES]; blocks * n_inputs],
            norms,
            max_norm2: 0.0,
            scores: vec![[0.0; LANES]; blocks],
            block_lows: vec![0.0; blocks],
            x32: vec![0.0; n_inputs],
            arch: pulp::Arch::new(),
        };
        for (j, row) in weights.chunks_exact(n_inputs.max(1)).enumerate().take(n_clusters) {
            screen.set_row(j, row, row.iter().map(|w| w * w).sum());
        }
        screen
    }

    /// Whether the weights and an input with `‖x‖² = x_norm2` are small enough to be screened in
    /// f32 (no overflow); otherwise the caller scans every cluster exactly.
    pub fn accepts(&self, x_norm2: f64) -> bool {
        self.max_norm2 <= MAX_SCREENED_NORM2 && x_norm2 <= MAX_SCREENED_NORM2
    }

    /// Copies row `j` (whose squared norm is `norm2`) into the screen.
    pub fn set_row(&mut self, j: usize, row: &[f64], norm2: f64) {
        let (block, lane) = (j / LANES, j % LANES);
        let columns = &mut self.columns[block * self.n_inputs..(block + 1) * self.n_inputs];
        for (column, &w) in columns.iter_mut().zip(row) {
            column[lane] = single(w);
        }
        self.norms[block][lane] = single(norm2);
        self.max_norm2 = self.max_norm2.max(norm2);
    }

    /// The score slack that provably keeps the exact winner for an input with `‖x‖² = x_norm2`.
    ///
    /// Each f32 score is within `(L + 8)·2⁻²⁴·(‖x‖² + ‖w‖²)` of its exact value (rounding of
    /// the inputs, the L products and sums, the norm and the final subtraction, with
    /// `2‖x‖‖w‖ ≤ ‖x‖² + ‖w‖²`); two scores can err in opposite directions, and the exact f64
    /// distances carry their own (far smaller) error, hence the factor 4.
    pub fn margin(&self, x_norm2: f64) -> f64 {
        let u = f64::from(f32::EPSILON) / 2.0;
        #[expect(clippy::cast_precision_loss, reason = "L is a small count")]
        let terms = (self.n_inputs + 8) as f64;
        4.0 * terms * u * (x_norm2 + self.max_norm2) + MARGIN_FLOOR
    }

    /// Scores every cluster for `x` and returns the clusters whose score is within `margin` of
    /// the lowest, in increasing order, through `survivor`.
    pub fn survivors(&mut self, x: &[f64], margin: f64, mut survivor: impl FnMut(usize)) {
        self.x32.iter_mut().zip(x).for_each(|(x32, &x)| *x32 = single(x));
        // Compiled for the widest SIMD the CPU offers (SSE2 everywhere, AVX2 where present);
        // the f32 arithmetic is the same IEEE arithmetic either way.
        let lowest = self.arch.dispatch(ScoreBlocks {
            columns: &self.columns,
            norms: &self.norms,
            x32: &self.x32,
            scores: &mut self.scores,
            block_lows: &mut self.block_lows,
        });
        let limit = f64::from(lowest) + margin;
        for (block, (scores, &block_low)) in self.scores.iter().zip(&self.block_lows).enumerate() {
            if f64::from(block_low) <= limit {
                for (lane, &score) in scores.iter().enumerate() {
                    // Padding lanes score +∞: they pass only if every real cluster does too.
                    let j = block * LANES + lane;
                    if f64::from(score) <= limit && j < self.n_clusters {
                        survivor(j);
                    }
                }
            }
        }
    }
}
