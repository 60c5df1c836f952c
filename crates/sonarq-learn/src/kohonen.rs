//! The Kohonen winner-take-all layer (eqs. 7–8).

use nalgebra::DMatrix;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::error::{LearnError, Result};

/// Clusters whose distances [`KohonenLayer::winner`] accumulates side by side in registers.
pub const WINNER_LANES: usize = 8;

/// N weight vectors of length L on the unit sphere; the nearest one to an input wins.
///
/// Stored as an N × L column-major matrix: each input dimension is one contiguous column across
/// all clusters, so the winner search is a run of element-wise, vectorisable column passes.
#[derive(Debug, Clone, PartialEq)]
pub struct KohonenLayer {
    weights: DMatrix<f64>,
}

impl KohonenLayer {
    /// `n_clusters` rows drawn uniformly on the unit sphere S^(L−1) (normalised Gaussian draws,
    /// row by row).
    pub fn random(n_clusters: usize, n_inputs: usize, rng: &mut impl Rng) -> Self {
        let mut weights = DMatrix::zeros(n_clusters, n_inputs);
        for mut row in weights.row_iter_mut() {
            loop {
                row.iter_mut().for_each(|w| *w = StandardNormal.sample(rng));
                let norm = row.norm();
                // A zero (or denormal) draw has no direction: draw again.
                if norm > 1e-12 {
                    row /= norm;
                    break;
                }
            }
        }
        Self { weights }
    }

    /// A layer from N rows of length L (checked for shape and finiteness, used as given).
    pub fn from_rows(rows: &[Vec<f64>], n_inputs: usize) -> Result<Self> {
        let mut weights = DMatrix::zeros(rows.len(), n_inputs);
        for (j, row) in rows.iter().enumerate() {
            if row.len() != n_inputs {
                return Err(LearnError::Shape {
                    what: "weights",
                    expected: (rows.len(), n_inputs),
                    got: (rows.len(), row.len()),
                });
            }
            for (i, &w) in row.iter().enumerate() {
                if !w.is_finite() {
                    return Err(LearnError::NonFiniteEntry { what: "weights", row: j, col: i, value: w });
                }
                weights[(j, i)] = w;
            }
        }
        Ok(Self { weights })
    }

    /// Number of clusters N.
    pub fn n_clusters(&self) -> usize {
        self.weights.nrows()
    }

    /// Length L of each weight vector.
    pub fn n_inputs(&self) -> usize {
        self.weights.ncols()
    }

    /// The N × L weight matrix.
    pub fn matrix(&self) -> &DMatrix<f64> {
        &self.weights
    }

    /// The weights as N rows of length L.
    pub fn rows(&self) -> Vec<Vec<f64>> {
        self.weights.row_iter().map(|r| r.iter().copied().collect()).collect()
    }

    /// Eq. 7: the cluster nearest to `x_hat` in Euclidean distance, ties to the lowest index.
    ///
    /// `x_hat` must have length L (the agent checks it). Squared distances are accumulated
    /// dimension by dimension, [`WINNER_LANES`] clusters at a time in registers; the square root
    /// is monotone and skipped.
    pub fn winner(&self, x_hat: &[f64]) -> usize {
        let n = self.n_clusters();
        let columns = self.weights.as_slice();
        let mut best = (0, f64::INFINITY);
        let mut consider = |j: usize, d: f64| {
            if d < best.1 {
                best = (j, d);
            }
        };
        let full_blocks = n / WINNER_LANES;
        for block in 0..full_blocks {
            let start = block * WINNER_LANES;
            let mut acc = [0.0_f64; WINNER_LANES];
            for (i, &x) in x_hat.iter().enumerate() {
                let Some(lanes) = columns[i * n + start..].first_chunk::<WINNER_LANES>() else {
                    unreachable!("block {block} lies inside an N = {n} column")
                };
                for (a, &w) in acc.iter_mut().zip(lanes) {
                    let diff = x - w;
                    *a += diff * diff;
                }
            }
            for (lane, &d) in acc.iter().enumerate() {
                consider(start + lane, d);
            }
        }
        for j in full_blocks * WINNER_LANES..n {
            let d = x_hat.iter().enumerate().map(|(i, &x)| (x - columns[i * n + j]).powi(2)).sum();
            consider(j, d);
        }
        best.0
    }

    /// Eq. 8 then renormalisation: `w_k ← w_k + η(x̂ − w_k)`, `w_k ← w_k / ‖w_k‖`.
    ///
    /// If the moved vector has zero length (only possible with η = 1 and x̂ = 0), `w_k` keeps its
    /// previous value rather than dividing by zero.
    pub fn update(&mut self, k: usize, x_hat: &[f64], eta: f64) {
        let mut row = self.weights.row_mut(k);
        let moved = |w: f64, x: f64| w + eta * (x - w);
        let norm = row.iter().zip(x_hat).map(|(&w, &x)| moved(w, x).powi(2)).sum::<f64>().sqrt();
        if norm > 0.0 {
            let inv = norm.recip();
            row.iter_mut().zip(x_hat).for_each(|(w, &x)| *w = moved(*w, x) * inv);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn layer(rows: &[[f64; 2]]) -> KohonenLayer {
        let rows: Vec<Vec<f64>> = rows.iter().map(|r| r.to_vec()).collect();
        KohonenLayer::from_rows(&rows, 2).unwrap()
    }

    #[test]
    fn random_rows_are_unit_length_and_seeded() {
        let a = KohonenLayer::random(30, 8, &mut ChaCha8Rng::seed_from_u64(7));
        let b = KohonenLayer::random(30, 8, &mut ChaCha8Rng::seed_from_u64(7));
        assert_eq!(a, b);
        for row in a.rows() {
            let n: f64 = row.iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!((n - 1.0).abs() < 1e-12, "{n}");
        }
    }

    #[test]
    fn eq7_picks_the_nearest_row() {
        let l = layer(&[[1.0, 0.0], [0.0, 1.0]]);
        assert_eq!(l.winner(&[0.6, 0.8]), 1);
        assert_eq!(l.winner(&[0.8, 0.6]), 0);
    }

    #[test]
    fn eq7_ties_go_to_the_lowest_index() {
        let l = layer(&[[1.0, 0.0], [0.0, 1.0]]);
        let s = std::f64::consts::FRAC_1_SQRT_2;
        assert_eq!(l.winner(&[s, s]), 0);
        let same = layer(&[[0.0, 1.0], [0.0, 1.0]]);
        assert_eq!(same.winner(&[1.0, 0.0]), 0);
    }

    #[test]
    fn blocked_search_matches_a_plain_scan_across_block_edges() {
        for n in [1, 7, 8, 9, 30, 200] {
            let layer = KohonenLayer::random(n, 8, &mut ChaCha8Rng::seed_from_u64(2));
            let rows = layer.rows();
            for t in 0..100 {
                let x: Vec<f64> = (0..8).map(|i| f64::from(t * 8 + i).sin()).collect();
                let d = |w: &Vec<f64>| w.iter().zip(&x).map(|(a, b)| (a - b).powi(2)).sum::<f64>();
                let plain = (0..n).fold(0, |best, j| if d(&rows[j]) < d(&rows[best]) { j } else { best });
                assert_eq!(layer.winner(&x), plain, "n = {n}");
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
        assert!(matches!(err, LearnError::Shape { what: "weights", .. }), "{err}");
        let err = KohonenLayer::from_rows(&[vec![1.0, f64::NAN]], 2).unwrap_err();
        assert!(err.to_string().contains("weights`[0][1]"), "{err}");
    }
}
