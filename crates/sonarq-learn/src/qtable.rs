//! The Q-table over (cluster, action) and its replacing eligibility traces (eqs. 9–11).

use nalgebra::DMatrix;
use rand::{Rng, RngExt};

use crate::error::{LearnError, Result};
use crate::limits::{PAIR_BYTES, product, within_budget};
use crate::matrix::flat_rows;

/// Traces below this are flushed to exact zero.
///
/// With λ = 0.05 a trace falls under it after 10 decays. Left alone it would sink into subnormal
/// floats, where every multiply is ~15× slower. The largest change to Q the flush can cause is
/// `α·|δ|·TRACE_FLOOR/(1 − λ)` per flushed trace, far below 1e-6 over any run.
pub const TRACE_FLOOR: f64 = 1e-12;

/// Q values and traces for N clusters × M actions.
///
/// Both are stored cluster-major (one contiguous row of M per cluster). The traces keep a list of
/// their non-zero entries, so decay and the Q update touch only those (about 10 with λ = 0.05).
#[derive(Debug, Clone)]
pub struct QTable {
    /// M × N: column `k` is cluster `k`'s row of action values.
    q: DMatrix<f64>,
    /// Dense traces in the same layout as `q`.
    traces: DMatrix<f64>,
    /// Flat indices (into `traces.as_slice()`) of the non-zero traces.
    active: Vec<usize>,
}

/// Equal when Q and traces are equal; the order of the active list is bookkeeping, not state.
impl PartialEq for QTable {
    fn eq(&self, other: &Self) -> bool {
        self.q == other.q && self.traces == other.traces
    }
}

/// Checks that every trace is in [0, 1].
fn check_trace_range(traces: &[f64]) -> Result<()> {
    match traces.iter().find(|v| !(0.0..=1.0).contains(*v)) {
        Some(bad) => Err(LearnError::OutOfRange {
            what: "traces",
            value: bad.to_string(),
            reason: "must be in [0, 1]",
        }),
        None => Ok(()),
    }
}

/// The flat indices of the non-zero entries.
fn nonzero(traces: &DMatrix<f64>) -> Vec<usize> {
    (0..traces.len()).filter(|&i| traces.as_slice()[i] != 0.0).collect()
}

impl QTable {
    /// Q and traces all zero; an error, before anything is allocated, if the two tables would
    /// exceed [`MAX_TABLE_BYTES`](crate::limits::MAX_TABLE_BYTES).
    pub fn zeros(n_clusters: usize, n_actions: usize) -> Result<Self> {
        within_budget("a Q-table", product(n_clusters, n_actions, PAIR_BYTES), || {
            format!("{n_clusters} states × {n_actions} actions")
        })?;
        let zeros = DMatrix::zeros(n_actions, n_clusters);
        Ok(Self { q: zeros.clone(), traces: zeros, active: Vec::new() })
    }

    /// Q uniform in [−0.1, 0.1] (row by row), traces zero; errors as [`zeros`](Self::zeros).
    pub fn random(n_clusters: usize, n_actions: usize, rng: &mut impl Rng) -> Result<Self> {
        let mut table = Self::zeros(n_clusters, n_actions)?;
        table.q.iter_mut().for_each(|v| *v = rng.random_range(-0.1..=0.1));
        Ok(table)
    }

    /// A table from flat, row-major Q and traces of `n_clusters × n_actions` entries each, already
    /// checked for shape and finiteness (checkpoint loading); the traces must be in [0, 1].
    pub(crate) fn from_flat(
        n_clusters: usize,
        n_actions: usize,
        q: Vec<f64>,
        traces: Vec<f64>,
    ) -> Result<Self> {
        let entries = n_clusters.checked_mul(n_actions);
        for (what, v) in [("q", &q), ("traces", &traces)] {
            if Some(v.len()) != entries {
                let got = (v.len() / n_actions.max(1), n_actions);
                return Err(LearnError::Shape { what, expected: (n_clusters, n_actions), got });
            }
        }
        check_trace_range(&traces)?;
        // Row-major N × M is column-major M × N: the storage as it is.
        let q = DMatrix::from_vec(n_actions, n_clusters, q);
        let traces = DMatrix::from_vec(n_actions, n_clusters, traces);
        let active = nonzero(&traces);
        Ok(Self { q, traces, active })
    }

    /// Q, flat and row-major (N rows of M).
    pub(crate) fn q_flat(&self) -> &[f64] {
        self.q.as_slice()
    }

    /// The traces, flat and row-major (N rows of M).
    pub(crate) fn traces_flat(&self) -> &[f64] {
        self.traces.as_slice()
    }

    /// Number of clusters N.
    pub fn n_clusters(&self) -> usize {
        self.q.ncols()
    }

    /// Number of actions M.
    pub fn n_actions(&self) -> usize {
        self.q.nrows()
    }

    /// The M action values of cluster `k`.
    ///
    /// # Panics
    /// If `k >= n_clusters()`.
    pub fn row(&self, k: usize) -> &[f64] {
        let m = self.n_actions();
        &self.q.as_slice()[k * m..(k + 1) * m]
    }

    /// `Q[k, a]`.
    pub fn get(&self, k: usize, a: usize) -> f64 {
        self.q[(a, k)]
    }

    /// `max_i Q[k, i]` (Q is always finite, so no NaN handling is needed).
    pub fn max(&self, k: usize) -> f64 {
        self.row(k).iter().fold(f64::NEG_INFINITY, |m, &v| if v > m { v } else { m })
    }

    /// `argmax_i Q[k, i]`, ties to the lowest index.
    pub fn greedy(&self, k: usize) -> usize {
        argmax(self.row(k))
    }

    /// Eq. 11: `Q += α·δ·e`, over the non-zero traces only.
    pub fn apply_td(&mut self, alpha_delta: f64) {
        let q = self.q.as_mut_slice();
        let e = self.traces.as_slice();
        for &i in &self.active {
            q[i] += alpha_delta * e[i];
        }
    }

    /// Eq. 10 decay: `e ← λ·e`, flushing traces under [`TRACE_FLOOR`] to exact zero.
    pub fn decay_traces(&mut self, lam: f64) {
        self.apply_td_and_decay(0.0, lam);
    }

    /// Eq. 11 then eq. 10's decay in one pass over the non-zero traces: `Q += α·δ·e`, then
    /// `e ← λ·e` with the flush. The same arithmetic as [`apply_td`](Self::apply_td) followed by
    /// [`decay_traces`](Self::decay_traces); `alpha_delta = 0` leaves Q as it is.
    pub fn apply_td_and_decay(&mut self, alpha_delta: f64, lam: f64) {
        let q = self.q.as_mut_slice();
        let e = self.traces.as_mut_slice();
        let mut kept = 0;
        for r in 0..self.active.len() {
            let i = self.active[r];
            let trace = e[i];
            q[i] += alpha_delta * trace;
            let decayed = trace * lam;
            // Branch-free: which traces fall under the floor is hard to predict.
            let keep = decayed >= TRACE_FLOOR;
            e[i] = if keep { decayed } else { 0.0 };
            self.active[kept] = i;
            kept += usize::from(keep);
        }
        self.active.truncate(kept);
    }

    /// Eq. 10 replacement: `e[k, a] ← 1`.
    pub fn mark(&mut self, k: usize, a: usize) {
        let i = k * self.n_actions() + a;
        let e = self.traces.as_mut_slice();
        // Listed once: pushed, and dropped again if it was already listed (no branch on it:
        // whether the pair is still traced is hard to predict).
        let listed = e[i] != 0.0;
        e[i] = 1.0;
        self.active.push(i);
        self.active.truncate(self.active.len() - usize::from(listed));
    }

    /// `e ← 0`.
    pub fn clear_traces(&mut self) {
        let e = self.traces.as_mut_slice();
        for &i in &self.active {
            e[i] = 0.0;
        }
        self.active.clear();
    }

    /// Number of non-zero traces.
    pub fn active_traces(&self) -> usize {
        self.active.len()
    }

    /// Q as N rows of M.
    pub fn q_rows(&self) -> Vec<Vec<f64>> {
        to_rows(&self.q)
    }

    /// Traces as N rows of M.
    pub fn trace_rows(&self) -> Vec<Vec<f64>> {
        to_rows(&self.traces)
    }

    /// Replaces Q (N rows of M, finite); traces are kept. On error nothing changes.
    pub fn set_q_rows(&mut self, rows: &[Vec<f64>]) -> Result<()> {
        let (n, m) = (self.n_clusters(), self.n_actions());
        self.q = DMatrix::from_vec(m, n, flat_rows("q", rows, (n, m))?);
        Ok(())
    }

    /// Replaces the traces (N rows of M, each in [0, 1]). On error nothing changes.
    pub fn set_trace_rows(&mut self, rows: &[Vec<f64>]) -> Result<()> {
        let (n, m) = (self.n_clusters(), self.n_actions());
        let traces = flat_rows("traces", rows, (n, m))?;
        check_trace_range(&traces)?;
        self.traces = DMatrix::from_vec(m, n, traces);
        self.active = nonzero(&self.traces);
        Ok(())
    }
}

/// Index of the largest value, ties to the lowest index.
pub fn argmax(values: &[f64]) -> usize {
    let Some((&first, rest)) = values.split_first() else { return 0 };
    let (mut best, mut best_value) = (0, first);
    for (i, &v) in rest.iter().enumerate() {
        // Selects, not branches: Q values compare unpredictably.
        let better = v > best_value;
        best = if better { i + 1 } else { best };
        best_value = if better { v } else { best_value };
    }
    best
}

fn to_rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.column_iter().map(|c| c.iter().copied().collect()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(q: &[[f64; 2]]) -> QTable {
        let mut t = QTable::zeros(q.len(), 2).unwrap();
        t.set_q_rows(&q.iter().map(|r| r.to_vec()).collect::<Vec<_>>()).unwrap();
        t
    }

    #[test]
    fn argmax_ties_to_lowest_index() {
        assert_eq!(argmax(&[0.1, 0.3, 0.3]), 1);
        assert_eq!(argmax(&[0.0, 0.0]), 0);
        assert_eq!(argmax(&[-1.0, -2.0]), 0);
    }

    #[test]
    fn eq10_replacing_traces_decay_and_reset_to_one() {
        let mut t = table(&[[0.0, 0.0], [0.0, 0.0]]);
        t.mark(0, 1);
        t.decay_traces(0.5);
        t.mark(1, 0);
        assert_eq!(t.trace_rows(), vec![vec![0.0, 0.5], vec![1.0, 0.0]]);
        t.decay_traces(0.5);
        t.mark(0, 1); // replacing, not accumulating: back to exactly 1
        assert_eq!(t.trace_rows(), vec![vec![0.0, 1.0], vec![0.5, 0.0]]);
    }

    #[test]
    fn eq11_updates_every_traced_entry() {
        let mut t = table(&[[0.1, 0.2], [0.3, 0.4]]);
        t.mark(0, 1);
        t.decay_traces(0.5);
        t.mark(1, 0);
        t.apply_td(0.2); // α·δ = 0.2
        let q = t.q_rows();
        assert!((q[0][1] - (0.2 + 0.2 * 0.5)).abs() < 1e-12);
        assert!((q[1][0] - (0.3 + 0.2)).abs() < 1e-12);
        assert_eq!((q[0][0], q[1][1]), (0.1, 0.4));
    }

    #[test]
    fn traces_flush_to_exact_zero_instead_of_going_subnormal() {
        let mut t = table(&[[0.0, 0.0]]);
        t.mark(0, 0);
        for _ in 0..400 {
            t.decay_traces(0.05);
        }
        assert_eq!(t.trace_rows()[0][0], 0.0);
        assert_eq!(t.active_traces(), 0);
        assert!(t.trace_rows().iter().flatten().all(|v| *v == 0.0 || v.is_normal()));
    }

    #[test]
    fn clear_and_max_and_greedy() {
        let mut t = table(&[[0.1, 0.2], [0.5, -0.4]]);
        assert_eq!(t.greedy(0), 1);
        assert_eq!(t.max(1), 0.5);
        t.mark(1, 1);
        t.clear_traces();
        assert_eq!(t.active_traces(), 0);
        assert_eq!(t.trace_rows(), vec![vec![0.0; 2]; 2]);
    }

    #[test]
    fn setters_validate_shape_finiteness_and_range() {
        let mut t = table(&[[0.0, 0.0]]);
        assert!(matches!(t.set_q_rows(&[vec![0.0]]), Err(LearnError::Shape { what: "q", .. })));
        assert!(matches!(t.set_q_rows(&[vec![0.0, 0.0], vec![0.0, 0.0]]), Err(LearnError::Shape { .. })));
        assert!(matches!(t.set_q_rows(&[vec![0.0, f64::INFINITY]]), Err(LearnError::NonFiniteEntry { .. })));
        assert!(matches!(t.set_trace_rows(&[vec![0.0, 1.5]]), Err(LearnError::OutOfRange { .. })));
        t.set_trace_rows(&[vec![0.25, 0.0]]).unwrap();
        assert_eq!(t.active_traces(), 1);
    }
}
