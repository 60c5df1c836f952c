//! The Kohonen winner-take-all layer (eqs. 7–8).

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::config::PAPER_INPUTS;
use crate::error::Result;
use crate::limits::{WEIGHT_BYTES, product, within_budget};
use crate::matrix::flat_rows;
use crate::screen::Screen;

/// N weight vectors of length L on the unit sphere; the nearest one to an input wins.
///
/// The weights are stored row-major in f64 (the learning state). A [`Screen`], an f32 copy kept
/// in step with them, rules out the clusters that cannot win, so that the exact distance of
/// eq. 7 is computed for only the one or two clusters left: the winner is exactly the one a
/// plain f64 scan finds, several times faster.
#[derive(Debug, Clone)]
pub struct KohonenLayer {
    n_inputs: usize,
    /// N × L, row-major.
    weights: Vec<f64>,
    screen: Screen,
}

/// Equal when the weights are equal (the screen is derived from them).
impl PartialEq for KohonenLayer {
    fn eq(&self, other: &Self) -> bool {
        self.n_inputs == other.n_inputs && self.weights == other.weights
    }
}

/// `Σ (x_i − w_i)²`, summed in index order: eq. 7's squared distance.
fn squared_distance(x: &[f64], w: &[f64]) -> f64 {
    #[inline]
    fn sum(x: &[f64], w: &[f64]) -> f64 {
        x.iter().zip(w).map(|(&x, &w)| (x - w).powi(2)).sum()
    }
    match (<&[f64; PAPER_INPUTS]>::try_from(x), <&[f64; PAPER_INPUTS]>::try_from(w)) {
        (Ok(x), Ok(w)) => sum(x, w),
        _ => sum(x, w),
    }
}

/// Eq. 8 on one weight: `w + η(x − w)`.
#[inline]
fn moved(w: f64, x: f64, eta: f64) -> f64 {
    w + eta * (x - w)
}

/// Eq. 8 on one row, then renormalisation; returns whether the row moved (it keeps its value
/// when the moved vector has zero length).
fn move_and_renormalise(row: &mut [f64], x: &[f64], eta: f64) -> bool {
    if let (Ok(row), Ok(x)) =
        (<&mut [f64; PAPER_INPUTS]>::try_from(&mut *row), <&[f64; PAPER_INPUTS]>::try_from(x))
    {
        // The paper's L: each moved weight computed once, in registers.
        let moved: [f64; PAPER_INPUTS] = std::array::from_fn(|i| moved(row[i], x[i], eta));
        let norm = moved.iter().map(|m| m.powi(2)).sum::<f64>().sqrt();
        if norm > 0.0 {
            let inv = norm.recip();
            *row = moved.map(|m| m * inv);
        }
        return norm > 0.0;
    }
    // Any L: the moved weights are computed twice rather than stored.
    let norm = row.iter().zip(x).map(|(&w, &x)| moved(w, x, eta).powi(2)).sum::<f64>().sqrt();
    if norm > 0.0 {
        let inv = norm.recip();
        row.iter_mut().zip(x).for_each(|(w, &x)| *w = moved(*w, x, eta) * inv);
    }
    norm > 0.0
}

impl KohonenLayer {
    /// A layer of flat, row-major weights whose shape and finiteness are already checked.
    pub(crate) fn from_flat(weights: Vec<f64>, n_inputs: usize) -> Self {
        let screen = Screen::new(&weights, n_inputs);
        Self { n_inputs, weights, screen }
    }

    /// `n_clusters` rows drawn uniformly on the unit sphere S^(L−1) (normalised Gaussian draws,
    /// row by row); an error, before anything is allocated, if the weights would exceed
    /// [`MAX_TABLE_BYTES`](crate::limits::MAX_TABLE_BYTES).
    pub fn random(n_clusters: usize, n_inputs: usize, rng: &mut impl Rng) -> Result<Self> {
        within_budget("a Kohonen layer", product(n_clusters, n_inputs, WEIGHT_BYTES), || {
            format!("{n_clusters} clusters × {n_inputs} inputs")
        })?;
        let mut weights = vec![0.0; n_clusters * n_inputs];
        for row in weights.chunks_exact_mut(n_inputs.max(1)) {
            loop {
                for w in row.iter_mut() {
                    *w = StandardNormal.sample(rng);
                }
                let norm = row.iter().map(|w| w * w).sum::<f64>().sqrt();
                // A zero (or denormal) draw has no direction: draw again.
                if norm > 1e-12 {
                    for w in row.iter_mut() {
                        *w /= norm;
                    }
                    break;
                }
            }
        }
        Ok(Self::from_flat(weights, n_inputs))
    }

    /// A layer from N rows of length L (checked for shape and finiteness, used as given).
    pub fn from_rows(rows: &[Vec<f64>], n_inputs: usize) -> Result<Self> {
        Ok(Self::from_flat(flat_rows("weights", rows, (rows.len(), n_inputs))?, n_inputs))
    }

    /// The weights, flat and row-major (N rows of L).
    pub(crate) fn flat(&self) -> &[f64] {
        &self.weights
    }

    /// Appends a cluster at `row` (of length L, finite); the screen grows with it.
    pub(crate) fn push(&mut self, row: &[f64]) {
        debug_assert_eq!(row.len(), self.n_inputs, "a new cluster has L weights");
        self.weights.extend_from_slice(row);
        self.screen.push_row(row, row.iter().map(|w| w * w).sum());
    }

    /// Number of clusters N.
    pub fn n_clusters(&self) -> usize {
        self.weights.len().checked_div(self.n_inputs).unwrap_or(0)
    }

    /// Length L of each weight vector.
    pub fn n_inputs(&self) -> usize {
        self.n_inputs
    }

    /// Weight row `j` (length L).
    ///
    /// # Panics
    /// If `j >= n_clusters()`.
    pub fn row(&self, j: usize) -> &[f64] {
        &self.weights[j * self.n_inputs..(j + 1) * self.n_inputs]
    }

    /// The weights as N rows of length L.
    pub fn rows(&self) -> Vec<Vec<f64>> {
        self.weights.chunks_exact(self.n_inputs.max(1)).map(<[f64]>::to_vec).collect()
    }

    /// Eq. 7's squared distance `Σ (x̂_i − w_ji)²` from `x_hat` to cluster `j`.
    ///
    /// # Panics
    /// If `j >= n_clusters()`.
    pub fn squared_distance(&self, j: usize, x_hat: &[f64]) -> f64 {
        squared_distance(x_hat, self.row(j))
    }

    /// Eq. 7: the cluster nearest to `x_hat` in Euclidean distance, ties to the lowest index.
    ///
    /// `x_hat` must have length L (the agent checks it). The screen picks the candidates; their
    /// squared distances are then compared exactly (the square root is monotone and skipped).
    #[inline]
    pub fn winner(&mut self, x_hat: &[f64]) -> usize {
        let (n_inputs, n_clusters) = (self.n_inputs, self.n_clusters());
        let weights = &self.weights;
        let distance = |j: usize| squared_distance(x_hat, &weights[j * n_inputs..(j + 1) * n_inputs]);
        self.screen.nearest(x_hat, distance).unwrap_or_else(|| {
            let mut best = (0, f64::INFINITY);
            for j in 0..n_clusters {
                let d = distance(j);
                if d < best.1 {
                    best = (j, d);
                }
            }
            best.0
        })
    }

    /// Eq. 8 then renormalisation: `w_k ← w_k + η(x̂ − w_k)`, `w_k ← w_k / ‖w_k‖`.
    ///
    /// If the moved vector has zero length (only possible with η = 1 and x̂ = 0), `w_k` keeps its
    /// previous value rather than dividing by zero.
    #[inline]
    pub fn update(&mut self, k: usize, x_hat: &[f64], eta: f64) {
        let row = &mut self.weights[k * self.n_inputs..(k + 1) * self.n_inputs];
        if move_and_renormalise(row, x_hat, eta) {
            // ‖w_k‖² is now 1 up to rounding, which the screen's margin covers.
            self.screen.set_row(k, row, 1.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn layer(rows: &[[f64; 2]]) -> KohonenLayer {
        let rows: Vec<Vec<f64>> = rows.iter().map(|r| r.to_vec()).collect();
        KohonenLayer::from_rows(&rows, 2).unwrap()
    }

    #[test]
    fn random_rows_are_unit_length_and_seeded() {
        let a = KohonenLayer::random(30, 8, &mut ChaCha8Rng::seed_from_u64(7)).unwrap();
        let b = KohonenLayer::random(30, 8, &mut ChaCha8Rng::seed_from_u64(7)).unwrap();
        assert_eq!(a, b);
        for row in a.rows() {
            let n: f64 = row.iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!((n - 1.0).abs() < 1e-12, "{n}");
        }
    }

    #[test]
    fn eq7_picks_the_nearest_row() {
        let mut l = layer(&[[1.0, 0.0], [0.0, 1.0]]);
        assert_eq!(l.winner(&[0.6, 0.8]), 1);
        assert_eq!(l.winner(&[0.8, 0.6]), 0);
    }

    #[test]
    fn eq7_ties_go_to_the_lowest_index() {
        let mut l = layer(&[[1.0, 0.0], [0.0, 1.0]]);
        let s = std::f64::consts::FRAC_1_SQRT_2;
        assert_eq!(l.winner(&[s, s]), 0);
        let mut same = layer(&[[0.0, 1.0], [0.0, 1.0]]);
        assert_eq!(same.winner(&[1.0, 0.0]), 0);
    }

    #[test]
    fn blocked_search_matches_a_plain_scan_across_block_edges() {
        for n in [1, 7, 8, 9, 30, 200] {
            let mut layer = KohonenLayer::random(n, 8, &mut ChaCha8Rng::seed_from_u64(2)).unwrap();
            let rows = layer.rows();
            for t in 0..100 {
                let x: Vec<f64> = (0..8).map(|i| f64::from(t * 8 + i).sin()).collect();
                let d = |w: &Vec<f64>| w.iter().zip(&x).map(|(a, b)| (a - b).powi(2)).sum::<f64>();
                let plain = (0..n).fold(0, |best, j| if d(&rows[j]) < d(&rows[best]) { j } else { best });
                assert_eq!(layer.winner(&x), plain, "n = {n}");
            }
        }
    }

    /// The winner by a plain f64 scan of the rows: eq. 7 with nothing clever.
    fn plain_winner(layer: &KohonenLayer, x: &[f64]) -> usize {
        let d = |w: &Vec<f64>| w.iter().zip(x).map(|(a, b)| (b - a).powi(2)).sum::<f64>();
        let rows = layer.rows();
        (0..rows.len()).fold(0, |best, j| if d(&rows[j]) < d(&rows[best]) { j } else { best })
    }

    #[test]
    fn the_screen_never_loses_a_near_tie() {
        // Rows 1e-12 apart: f32 cannot tell them apart, the exact comparison must.
        let base = [0.6, 0.8, 0.0];
        for eps in [1e-9, 1e-12, 1e-15] {
            let far = vec![base[0] + eps, base[1] - eps, 0.0];
            let near = base.to_vec();
            for rows in [vec![far.clone(), near.clone()], vec![near.clone(), far.clone()]] {
                let mut l = KohonenLayer::from_rows(&rows, 3).unwrap();
                let x = [0.6, 0.8, 0.0];
                assert_eq!(l.winner(&x), plain_winner(&l, &x), "eps = {eps}");
            }
        }
    }

    #[test]
    fn the_screen_keeps_winners_that_f32_alone_would_misorder() {
        // Pairs of unit rows 1e-8 apart, below f32 resolution: f32 scores order many of them
        // wrongly, so only the margin keeps the exact winner among the survivors. L = 8 takes
        // the AVX2 pass where the CPU has it, L = 7 the portable one.
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        for l in [8, 7] {
            for trial in 0..3000 {
                let x = KohonenLayer::random(1, l, &mut rng).unwrap().rows().remove(0);
                let mut w0: Vec<f64> = x.iter().map(|v| v + rng.random_range(-0.3..0.3)).collect();
                let mut w1: Vec<f64> = w0.iter().map(|v| v + rng.random_range(-1e-8..1e-8)).collect();
                for w in [&mut w0, &mut w1] {
                    let n = w.iter().map(|v| v * v).sum::<f64>().sqrt();
                    for v in w.iter_mut() {
                        *v /= n;
                    }
                }
                let mut layer = KohonenLayer::from_rows(&[w0, w1], l).unwrap();
                assert_eq!(layer.winner(&x), plain_winner(&layer, &x), "L = {l}, trial {trial}");
            }
        }
    }

    #[test]
    fn huge_and_tiny_weights_fall_back_or_still_agree() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for scale in [1e-30, 1e-3, 1.0, 1e10, 1e20, 1e200] {
            let rows: Vec<Vec<f64>> =
                (0..11).map(|_| (0..8).map(|_| scale * rng.random_range(-1.0..1.0)).collect()).collect();
            let mut l = KohonenLayer::from_rows(&rows, 8).unwrap();
            for _ in 0..50 {
                let x: Vec<f64> = (0..8).map(|_| scale * rng.random_range(-1.0..1.0)).collect();
                assert_eq!(l.winner(&x), plain_winner(&l, &x), "scale = {scale}");
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        /// Through any sequence of updates (which refresh the screen), the winner is the one a
        /// plain scan finds, for the paper's L = 8 and for other lengths.
        #[test]
        fn screened_winner_equals_the_plain_scan(
            n in 1_usize..40,
            l in 1_usize..12,
            seed in 0_u64..1000,
            eta in 0.001_f64..1.0,
        ) {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut layer = KohonenLayer::random(n, l, &mut rng).unwrap();
            for _ in 0..200 {
                let mut x: Vec<f64> = (0..l).map(|_| rng.random_range(-1.0..1.0)).collect();
                crate::coding::normalize_into(&x.clone(), &mut x).unwrap();
                let k = layer.winner(&x);
                proptest::prop_assert_eq!(k, plain_winner(&layer, &x));
                layer.update(k, &x, eta);
            }
        }
    }

    #[test]
    fn eq8_moves_toward_input_then_renormalises() {
        let mut l = layer(&[[1.0, 0.0], [0.0, 1.0]]);
        // w0 = (1,0) + 0.5((0.6,0.8) − (1,0)) = (0.8, 0.4); ‖·‖ = √0.8
        l.update(0, &[0.6, 0.8], 0.5);
        let n = 0.8_f64.sqrt();
        assert!((l.rows()[0][0] - 0.8 / n).abs() < 1e-12);
        assert!((l.rows()[0][1] - 0.4 / n).abs() < 1e-12);
        assert_eq!(l.rows()[1], vec![0.0, 1.0], "only the winner moves");
    }

    #[test]
    fn eq8_with_zero_result_keeps_the_old_row() {
        let mut l = layer(&[[1.0, 0.0]]);
        l.update(0, &[0.0, 0.0], 1.0);
        assert_eq!(l.rows()[0], vec![1.0, 0.0]);
    }

    #[test]
    fn from_rows_checks_shape_and_finiteness() {
        let err = KohonenLayer::from_rows(&[vec![1.0, 0.0], vec![1.0]], 2).unwrap_err();
        assert!(matches!(err, crate::LearnError::Shape { what: "weights", .. }), "{err}");
        let err = KohonenLayer::from_rows(&[vec![1.0, f64::NAN]], 2).unwrap_err();
        assert!(err.to_string().contains("weights`[0][1]"), "{err}");
    }
}
