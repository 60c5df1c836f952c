//! A single-precision screen for the winner search: it rules out, cheaply and provably, every
//! cluster that cannot be the exact winner, so that the exact f64 distance is computed for one
//! or two clusters instead of all N.
//!
//! For an input x and a weight row w, `‖x − w‖² = ‖x‖² + (‖w‖² − 2 x·w)`: the nearest cluster
//! has the lowest score `s = ‖w‖² − 2 x·w`. The screen keeps an f32 copy of the weights, column
//! by column (padded to whole [`LANES`] blocks, padding scores +∞), and their squared norms; it
//! scores every cluster in f32 and keeps those within a margin of the lowest score. The
//! margin bounds twice the f32 rounding error of a score, so the exact winner always survives.
//! On x86-64 with AVX2 and FMA the paper's L = 8 takes the explicit-vector pass in `avx2`;
//! everywhere else a portable pass, compiled for the widest SIMD found at run time.

#[cfg(target_arch = "x86_64")]
mod avx2;

use crate::config::PAPER_INPUTS;

/// Clusters scored side by side: one block of f32 lanes (two SSE or one AVX register).
pub const LANES: usize = 8;

/// Weights or inputs whose squared norm exceeds this are not screened (f32 would overflow); the
/// layer then scans every cluster exactly.
const MAX_SCREENED_NORM2: f64 = 1e30;

/// Absolute slack added to the margin, for weights so small that f32 underflows.
const MARGIN_FLOOR: f64 = 1e-30;

/// One block of [`LANES`] f32 values, one per cluster.
type Lanes = [f32; LANES];

/// What the screen's margin depends on besides the input.
#[derive(Debug, Clone, Copy)]
struct MarginBound {
    /// `4·(L + 8)·2⁻²⁴`.
    scale: f64,
    /// The largest `‖w_j‖²` ever held.
    max_norm2: f64,
}

impl MarginBound {
    /// The score slack that provably keeps the exact winner for an input with `‖x‖² = x_norm2`,
    /// or `None` if the input or the weights are too large to screen (f32 would overflow).
    ///
    /// Each f32 score is within `(L + 8)·2⁻²⁴·(‖x‖² + ‖w‖²)` of its exact value (rounding of
    /// the inputs, the L products and sums, the norm and the final subtraction, with
    /// `2‖x‖‖w‖ ≤ ‖x‖² + ‖w‖²`); two scores can err in opposite directions, and the exact f64
    /// distances carry their own (far smaller) error, hence the factor 4, which also covers
    /// `x_norm2` being summed in any order.
    #[expect(clippy::inline_always, reason = "inlined into the SIMD-dispatched pass, or it runs on SSE2")]
    #[inline(always)]
    fn margin(self, x_norm2: f64) -> Option<f64> {
        let screenable = self.max_norm2 <= MAX_SCREENED_NORM2 && x_norm2 <= MAX_SCREENED_NORM2;
        screenable.then_some(self.scale * (x_norm2 + self.max_norm2) + MARGIN_FLOOR)
    }
}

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
    /// `4·(L + 8)·2⁻²⁴`: see [`MarginBound::margin`].
    margin_scale: f64,
    /// Scratch: the scores of the latest search, in blocks.
    scores: Vec<Lanes>,
    /// Scratch: the input in f32.
    x32: Vec<f32>,
    /// The SIMD instruction set detected at run time.
    arch: pulp::Arch,
    /// AVX2 and FMA, when the CPU has them (the explicit-vector path for L = 8).
    #[cfg(target_arch = "x86_64")]
    avx2: Option<pulp::x86::V3>,
}

/// The f32 value of `v` (the screen is single precision on purpose).
#[expect(clippy::cast_possible_truncation, reason = "the screen is single precision on purpose")]
fn single(v: f64) -> f32 {
    v as f32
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

/// The smallest f32 that is at least `v` (so that an f32 comparison with it keeps everything an
/// f64 comparison with `v` keeps).
fn single_at_least(v: f64) -> f32 {
    let rounded = single(v);
    // The next f32 up (finite `rounded`; for +∞ it is never needed); the sign of the values is
    // predictable, whether rounding went down is not, hence the select at the end.
    let up = if rounded == 0.0 {
        1
    } else if rounded > 0.0 {
        rounded.to_bits() + 1
    } else {
        rounded.to_bits() - 1
    };
    let needs_up = u32::from(f64::from(rounded) < v);
    // An arithmetic select, which the compiler cannot turn back into a branch.
    f32::from_bits(rounded.to_bits().wrapping_add(up.wrapping_sub(rounded.to_bits()).wrapping_mul(needs_up)))
}

/// `Σ_i x_i · columns[i]`, lane by lane, for any L.
#[expect(clippy::inline_always, reason = "inlined into the SIMD-dispatched pass, or it runs on SSE2")]
#[inline(always)]
fn dot_any(columns: &[Lanes], x: &[f32]) -> Lanes {
    let mut dot = [0.0_f32; LANES];
    for (column, &x) in columns.iter().zip(x) {
        for lane in 0..LANES {
            dot[lane] += x * column[lane];
        }
    }
    dot
}

/// `Σ_i x_i · columns[i]`, lane by lane, for L = 8 with x already broadcast to every lane.
#[expect(clippy::inline_always, reason = "inlined into the SIMD-dispatched pass, or it runs on SSE2")]
#[inline(always)]
fn dot_paper(columns: &[Lanes; PAPER_INPUTS], x: &[Lanes; PAPER_INPUTS]) -> Lanes {
    let mut dot = [0.0_f32; LANES];
    for (column, x) in columns.iter().zip(x) {
        for lane in 0..LANES {
            dot[lane] += x[lane] * column[lane];
        }
    }
    dot
}

/// The lowest score of all blocks, with each block's scores in `scores`; `dot` gives a block's
/// L columns dotted with x.
#[expect(clippy::inline_always, reason = "inlined into the SIMD-dispatched pass, or it runs on SSE2")]
#[inline(always)]
fn score_blocks(
    columns: &[Lanes],
    width: usize,
    norms: &[Lanes],
    scores: &mut [Lanes],
    dot: impl Fn(&[Lanes]) -> Lanes,
) -> f32 {
    let mut lowest = f32::INFINITY;
    for ((columns, norms), scores) in columns.chunks_exact(width).zip(norms).zip(scores) {
        let dot = dot(columns);
        *scores = std::array::from_fn(|lane| norms[lane] - 2.0 * dot[lane]);
        lowest = lower(lowest_of(scores), lowest);
    }
    lowest
}

/// Clusters per survivor word: the lane masks of eight blocks side by side.
const WORD_CLUSTERS: usize = 64;

/// The lane masks of the blocks in `scores` (by `lanes`: bit `l` set if lane `l` survives),
/// eight blocks to a word, so that bit `b` of word `w` stands for cluster `64w + b`.
#[expect(clippy::inline_always, reason = "inlined into the SIMD-dispatched pass, or it runs on SSE2")]
#[inline(always)]
fn survivor_words(scores: &[Lanes], lanes: impl Fn(&Lanes) -> u64) -> impl Iterator<Item = u64> {
    scores.chunks(WORD_CLUSTERS / LANES).map(move |blocks| {
        blocks.iter().enumerate().fold(0, |word, (b, block)| word | lanes(block) << (b * LANES))
    })
}

/// The survivor in `words` (see [`survivor_words`]) with the lowest exact `distance`, ties to
/// the lowest index; a lone survivor is the winner without a comparison. Padding lanes
/// (clusters `n_clusters` and up) are ignored.
///
/// The survivors are read from whole words, so finding them does not branch on which block
/// holds them (that is different every step).
#[expect(clippy::inline_always, reason = "inlined into the SIMD-dispatched pass, or it runs on SSE2")]
#[inline(always)]
fn nearest_survivor(
    words: impl Iterator<Item = u64>,
    n_clusters: usize,
    distance: impl Fn(usize) -> f64,
) -> usize {
    let mut best = (0, f64::INFINITY);
    let mut survivors = 0;
    for (word, mut mask) in words.enumerate() {
        while mask != 0 {
            let j = word * WORD_CLUSTERS + mask.trailing_zeros() as usize;
            mask &= mask - 1;
            // Padding lanes score +∞: they pass only if every real cluster does too.
            if j >= n_clusters {
                break;
            }
            if survivors == 0 {
                // Compared exactly only if another cluster survives too.
                best.0 = j;
            } else {
                if survivors == 1 {
                    best.1 = distance(best.0);
                }
                let d = distance(j);
                if d < best.1 {
                    best = (j, d);
                }
            }
            survivors += 1;
        }
    }
    best.0
}

/// The whole screened search in one SIMD-dispatched pass: score every block, then compare
/// the survivors exactly.
struct Nearest<'a, D> {
    screen: &'a mut Screen,
    x: &'a [f64],
    margin: f64,
    distance: D,
}

impl<D: Fn(usize) -> f64> pulp::WithSimd for Nearest<'_, D> {
    type Output = usize;

    #[expect(clippy::inline_always, reason = "pulp compiles it per instruction set only when inlined")]
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> usize {
        let Self { screen, x, margin, distance } = self;
        let Screen { n_clusters, columns, norms, scores, x32, .. } = screen;
        let lowest = if let Ok(x) = <&[f64; PAPER_INPUTS]>::try_from(x) {
            // Every block multiplies by the same x: broadcast it once, not once per block.
            let broadcast: [Lanes; PAPER_INPUTS] = std::array::from_fn(|i| [single(x[i]); LANES]);
            let dot = |block: &[Lanes]| match <&[Lanes; PAPER_INPUTS]>::try_from(block) {
                Ok(block) => dot_paper(block, &broadcast),
                Err(_) => unreachable!("blocks of the paper's L are {PAPER_INPUTS} columns"),
            };
            score_blocks(columns, PAPER_INPUTS, norms, scores, dot)
        } else {
            x32.iter_mut().zip(x).for_each(|(x32, &x)| *x32 = single(x));
            score_blocks(columns, x32.len(), norms, scores, |block| dot_any(block, x32))
        };
        // Rounded up, so the f32 comparisons keep every score within the f64 margin.
        let limit = single_at_least(f64::from(lowest) + margin);
        let lanes = |block: &Lanes| {
            block.iter().enumerate().fold(0, |mask, (lane, &s)| mask | u64::from(s <= limit) << lane)
        };
        nearest_survivor(survivor_words(scores, lanes), *n_clusters, distance)
    }
}

/// `4·(L + 8)·2⁻²⁴`: see [`MarginBound::margin`].
fn margin_scale(n_inputs: usize) -> f64 {
    let u = f64::from(f32::EPSILON) / 2.0;
    #[expect(clippy::cast_precision_loss, reason = "L is a small count")]
    let terms = (n_inputs + 8) as f64;
    4.0 * terms * u
}

impl Screen {
    /// A screen of `weights`: N = `weights.len() / n_inputs` rows of length L = `n_inputs`,
    /// row-major in one slice (so that its size is bounded by the weights it screens).
    pub fn new(weights: &[f64], n_inputs: usize) -> Self {
        let mut screen = Self {
            n_clusters: 0,
            n_inputs,
            columns: Vec::new(),
            norms: Vec::new(),
            max_norm2: 0.0,
            margin_scale: margin_scale(n_inputs),
            scores: Vec::new(),
            x32: vec![0.0; n_inputs],
            arch: pulp::Arch::new(),
            #[cfg(target_arch = "x86_64")]
            avx2: pulp::x86::V3::try_new(),
        };
        let n_clusters = weights.len().checked_div(n_inputs).unwrap_or(0);
        let blocks = n_clusters.div_ceil(LANES);
        screen.columns.reserve_exact(blocks * n_inputs);
        screen.norms.reserve_exact(blocks);
        screen.scores.reserve_exact(blocks);
        for row in weights.chunks_exact(n_inputs.max(1)).take(n_clusters) {
            screen.push_row(row, row.iter().map(|w| w * w).sum());
        }
        screen
    }

    /// Appends a cluster with weight row `row` (whose squared norm is `norm2`).
    pub fn push_row(&mut self, row: &[f64], norm2: f64) {
        let j = self.n_clusters;
        if j.is_multiple_of(LANES) {
            // A new block: padding lanes score +∞ and never survive.
            self.columns.extend(std::iter::repeat_n([0.0; LANES], self.n_inputs));
            self.norms.push([f32::INFINITY; LANES]);
            self.scores.push([0.0; LANES]);
        }
        self.n_clusters += 1;
        self.set_row(j, row, norm2);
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

    /// The cluster with the lowest `distance` (ties to the lowest index), where `distance(j)`
    /// is cluster `j`'s exact squared distance to `x`: the screen rules out the clusters that
    /// cannot win, and `distance` is called only for the others, in increasing order. `None`
    /// when the weights or `x` are too large to screen in f32: the caller then compares every
    /// cluster exactly.
    #[inline]
    pub fn nearest(&mut self, x: &[f64], distance: impl Fn(usize) -> f64) -> Option<usize> {
        let bound = MarginBound { scale: self.margin_scale, max_norm2: self.max_norm2 };
        #[cfg(target_arch = "x86_64")]
        if let (Some(simd), Ok(x)) = (self.avx2, <&[f64; PAPER_INPUTS]>::try_from(x)) {
            return simd.vectorize(avx2::Search {
                simd,
                n_clusters: self.n_clusters,
                columns: &self.columns,
                norms: &self.norms,
                scores: &mut self.scores,
                x,
                bound,
                distance,
            });
        }
        let margin = bound.margin(x.iter().map(|x| x * x).sum())?;
        // Compiled for the widest SIMD the CPU offers (SSE2 everywhere, AVX2 where present);
        // the f32 arithmetic is the same IEEE arithmetic either way.
        let arch = self.arch;
        Some(arch.dispatch(Nearest { screen: self, x, margin, distance }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limit_rounds_up_to_the_nearest_f32() {
        let tenth = 0.1_f32; // 0.100000001490116…, just above 0.1
        let toward_zero = |f: f32| f32::from_bits(f.to_bits() - 1);
        assert_eq!(single_at_least(0.1), tenth);
        assert_eq!(single_at_least(f64::from(tenth)), tenth, "exact values stay");
        let just_above = f64::from(tenth) + 1e-12;
        assert_eq!(single_at_least(just_above), f32::from_bits(tenth.to_bits() + 1));
        assert_eq!(single_at_least(-0.1), -toward_zero(tenth));
        assert_eq!(single_at_least(1e-50), f32::from_bits(1), "rounds up past zero");
        assert_eq!(single_at_least(-1e-50), -0.0);
        assert_eq!(single_at_least(1e300), f32::INFINITY);
        assert_eq!(single_at_least(-1e300), f32::MIN);
        for v in [0.3, -0.7, 1.0 / 3.0, 2.5e-39, 123_456.789] {
            assert!(f64::from(single_at_least(v)) >= v, "{v}");
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_avx2_pass_and_the_portable_pass_pick_the_same_winner() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for n in [1, 7, 8, 9, 30, 200] {
            let weights: Vec<f64> = (0..n * PAPER_INPUTS).map(|_| rng.random_range(-1.0..1.0)).collect();
            let mut fast = Screen::new(&weights, PAPER_INPUTS);
            if fast.avx2.is_none() {
                return; // this CPU has no AVX2: only the portable pass exists
            }
            let mut portable = fast.clone();
            portable.avx2 = None;
            for _ in 0..500 {
                let mut x: Vec<f64> = (0..PAPER_INPUTS).map(|_| rng.random_range(-1.0..1.0)).collect();
                // Every few inputs, a copy of a weight row: a tie the screen must resolve exactly.
                if rng.random_range(0..4) == 0 {
                    let j = rng.random_range(0..n);
                    x.copy_from_slice(&weights[j * PAPER_INPUTS..(j + 1) * PAPER_INPUTS]);
                }
                let distance = |j: usize| -> f64 {
                    let w = &weights[j * PAPER_INPUTS..(j + 1) * PAPER_INPUTS];
                    x.iter().zip(w).map(|(a, b)| (a - b).powi(2)).sum()
                };
                let plain = (0..n).fold(0, |best, j| if distance(j) < distance(best) { j } else { best });
                assert_eq!(fast.nearest(&x, distance), Some(plain), "n = {n}");
                assert_eq!(portable.nearest(&x, distance), Some(plain), "n = {n}");
            }
        }
    }
}
