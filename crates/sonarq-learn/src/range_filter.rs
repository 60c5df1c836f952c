//! The minimum of each sonar's last few readings: a short memory that keeps a wall seen a step
//! ago from vanishing behind one dropout (a lost echo reads max range).

use crate::coding::MAX_MIN_OF_LAST;
use crate::error::{LearnError, Result};

/// Keeps each sonar's last `k` readings and gives their minimum, per sonar.
///
/// `k = 1` passes the readings through unchanged (the paper's input). After a jump in pose (a
/// failure's recovery, an external reset, a restart) call [`RangeFilter::clear`]: the next
/// readings then stand alone, as the old ones describe another place.
///
/// # Example
/// ```
/// let mut f = sonarq_learn::RangeFilter::new(2, 2).unwrap();
/// assert_eq!(f.apply(&[1.0, 5.0]).unwrap(), &[1.0, 5.0]);
/// assert_eq!(f.apply(&[5.0, 2.0]).unwrap(), &[1.0, 2.0]);
/// f.clear();
/// assert_eq!(f.apply(&[5.0, 3.0]).unwrap(), &[5.0, 3.0]);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct RangeFilter {
    k: usize,
    /// The last `k` readings of every sonar, oldest overwritten first (`history[step % k]`).
    history: Vec<Vec<f64>>,
    /// Readings stored since the last clear (at most `k` count).
    stored: usize,
    out: Vec<f64>,
}

impl RangeFilter {
    /// A filter over the last `k` readings of `sonars` sonars; `k` within `[1, MAX_MIN_OF_LAST]`.
    pub fn new(k: usize, sonars: usize) -> Result<Self> {
        if !(1..=MAX_MIN_OF_LAST).contains(&k) {
            return Err(LearnError::InvalidConfig {
                field: "min_of_last",
                value: k.to_string(),
                reason: "must be within [1, 64]",
            });
        }
        Ok(Self { k, history: vec![vec![0.0; sonars]; k], stored: 0, out: vec![0.0; sonars] })
    }

    /// Adds `readings` (one per sonar) and returns, per sonar, the minimum of its last `k`
    /// readings since the last clear (`readings` itself when `k = 1`: nothing is kept).
    pub fn apply<'a>(&'a mut self, readings: &'a [f64]) -> Result<&'a [f64]> {
        if readings.len() != self.out.len() {
            return Err(LearnError::InputLength { expected: self.out.len(), got: readings.len() });
        }
        if self.k == 1 {
            return Ok(readings);
        }
        self.history[self.stored % self.k].copy_from_slice(readings);
        self.stored += 1;
        let filled = self.stored.min(self.k);
        self.out.copy_from_slice(readings);
        for past in &self.history[..filled] {
            for (o, &r) in self.out.iter_mut().zip(past) {
                *o = o.min(r);
            }
        }
        if self.stored >= 2 * self.k {
            // Keep the counter small; only `stored % k` and `stored >= k` matter.
            self.stored -= self.k;
        }
        Ok(&self.out)
    }

    /// Forgets the stored readings: the next [`RangeFilter::apply`] returns its input.
    pub fn clear(&mut self) {
        self.stored = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn k_one_is_the_identity() {
        let mut f = RangeFilter::new(1, 3).unwrap();
        for r in [[1.0, 2.0, 3.0], [0.5, 4.0, 0.2], [5.0, 5.0, 5.0]] {
            assert_eq!(f.apply(&r).unwrap(), &r);
        }
    }

    #[test]
    fn the_minimum_covers_exactly_the_last_k_readings() {
        let mut f = RangeFilter::new(3, 1).unwrap();
        let seq = [4.0, 1.0, 5.0, 5.0, 5.0, 2.0, 3.0, 3.0, 3.0];
        for (t, _) in seq.iter().enumerate() {
            let got = f.apply(&seq[t..=t]).unwrap()[0];
            let want = seq[t.saturating_sub(2)..=t].iter().copied().fold(f64::INFINITY, f64::min);
            assert_eq!(got, want, "step {t}");
        }
    }

    #[test]
    fn clear_forgets_and_bad_sizes_are_errors() {
        let mut f = RangeFilter::new(2, 1).unwrap();
        f.apply(&[0.3]).unwrap();
        f.clear();
        assert_eq!(f.apply(&[2.0]).unwrap(), &[2.0]);
        assert!(f.apply(&[1.0, 2.0]).is_err());
        for k in [0, MAX_MIN_OF_LAST + 1] {
            assert!(RangeFilter::new(k, 8).unwrap_err().to_string().contains("min_of_last"));
        }
    }
}
