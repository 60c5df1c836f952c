//! Coarse coding of sonar ranges (eq. 12, or its logarithmic variant) and input normalisation.

use serde::{Deserialize, Serialize};

use crate::config::PAPER_INPUTS;
use crate::error::{LearnError, Result};
use crate::input::check_finite;

/// The paper's `RANGE_MIN`, metres.
pub const RANGE_MIN_M: f64 = 0.15;
/// The paper's `RANGE_MAX`, metres.
pub const RANGE_MAX_M: f64 = 2.5;

/// Largest `min_of_last`: the number of policy steps a [`RangeFilter`](crate::RangeFilter) keeps.
pub const MAX_MIN_OF_LAST: usize = 64;

/// How a clipped range maps onto `[-1, 1]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CodingScale {
    /// The paper's eq. 12: `x = 1 − 2 (d − r_min) / (r_max − r_min)`.
    #[default]
    Linear,
    /// `x = 1 − 2 ln(d / r_min) / ln(r_max / r_min)`: finer near obstacles, where 0.16 m and
    /// 0.30 m must code apart (needs `r_min > 0`).
    Log,
}

/// Maps ranges in metres to `[-1, 1]`: with the paper's linear scale,
/// `x = 1 − 2 (clip(d, r_min, r_max) − r_min) / (r_max − r_min)`; see [`CodingScale`].
///
/// Near obstacles code as `+1`, far (or no) echoes as `−1`. `min_of_last` is not used by the
/// coder itself: sonarq's loops pass the readings through a [`RangeFilter`](crate::RangeFilter)
/// of that length before coding them.
///
/// # Example
/// ```
/// let coder = sonarq_learn::CoarseCoder::default();
/// let x = coder.code(&[0.15, 2.5, 1.325, 10.0]).unwrap();
/// assert_eq!(x, vec![1.0, -1.0, 0.0, -1.0]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CoarseCoder {
    /// Lower end of the active range, metres.
    pub range_min_m: f64,
    /// Upper end of the active range, metres.
    pub range_max_m: f64,
    /// Linear (the paper's, default) or logarithmic.
    pub scale: CodingScale,
    /// Each sonar's input is the minimum of its last this many readings (1, the default, is the
    /// paper's: the current reading alone; at most [`MAX_MIN_OF_LAST`]).
    pub min_of_last: usize,
}

impl Default for CoarseCoder {
    fn default() -> Self {
        Self {
            range_min_m: RANGE_MIN_M,
            range_max_m: RANGE_MAX_M,
            scale: CodingScale::Linear,
            min_of_last: 1,
        }
    }
}

impl CoarseCoder {
    /// A coder over `[range_min_m, range_max_m]`; both finite and `range_min_m < range_max_m`.
    pub fn new(range_min_m: f64, range_max_m: f64) -> Result<Self> {
        if !range_min_m.is_finite() {
            return Err(LearnError::InvalidConfig {
                field: "range_min_m",
                value: range_min_m.to_string(),
                reason: "must be finite",
            });
        }
        if !(range_max_m.is_finite() && range_max_m > range_min_m) {
            return Err(LearnError::InvalidConfig {
                field: "range_max_m",
                value: range_max_m.to_string(),
                reason: "must be finite and greater than range_min_m",
            });
        }
        Ok(Self { range_min_m, range_max_m, ..Self::default() })
    }

    /// The same coder with `scale`.
    #[must_use]
    pub fn with_scale(self, scale: CodingScale) -> Self {
        Self { scale, ..self }
    }

    /// Checks every field (the error names it): finite ranges, `range_min_m < range_max_m`,
    /// `range_min_m > 0` on the log scale, `min_of_last` within `[1, MAX_MIN_OF_LAST]`.
    pub fn validate(&self) -> Result<()> {
        Self::new(self.range_min_m, self.range_max_m)?;
        if self.scale == CodingScale::Log && self.range_min_m <= 0.0 {
            return Err(LearnError::InvalidConfig {
                field: "range_min_m",
                value: self.range_min_m.to_string(),
                reason: "must be > 0 on the log scale",
            });
        }
        if !(1..=MAX_MIN_OF_LAST).contains(&self.min_of_last) {
            return Err(LearnError::InvalidConfig {
                field: "min_of_last",
                value: self.min_of_last.to_string(),
                reason: "must be within [1, 64]",
            });
        }
        Ok(())
    }

    /// Codes one range. NaN and infinities are errors (`index` names the element).
    pub fn code_one(&self, index: usize, range_m: f64) -> Result<f64> {
        if !range_m.is_finite() {
            return Err(LearnError::NonFiniteInput { index, value: range_m });
        }
        let clipped = range_m.clamp(self.range_min_m, self.range_max_m);
        let fraction = match self.scale {
            CodingScale::Linear => (clipped - self.range_min_m) / (self.range_max_m - self.range_min_m),
            CodingScale::Log => {
                (clipped / self.range_min_m).ln() / (self.range_max_m / self.range_min_m).ln()
            }
        };
        Ok(1.0 - 2.0 * fraction)
    }

    /// Codes every range into `out` (which must have the same length).
    pub fn code_into(&self, ranges_m: &[f64], out: &mut [f64]) -> Result<()> {
        if out.len() != ranges_m.len() {
            return Err(LearnError::InputLength { expected: out.len(), got: ranges_m.len() });
        }
        for (i, (o, &d)) in out.iter_mut().zip(ranges_m).enumerate() {
            *o = self.code_one(i, d)?;
        }
        Ok(())
    }

    /// Codes every range into a new vector.
    pub fn code(&self, ranges_m: &[f64]) -> Result<Vec<f64>> {
        let mut out = vec![0.0; ranges_m.len()];
        self.code_into(ranges_m, &mut out)?;
        Ok(out)
    }
}

/// Scales `x` to unit Euclidean length in place; a zero vector stays zero.
pub fn normalize_in_place(x: &mut [f64]) {
    let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
    if norm > 0.0 {
        for v in x.iter_mut() {
            *v /= norm;
        }
    }
}

/// Writes `x / ‖x‖₂` into `out` (same length); a zero vector stays zero. A NaN or infinite
/// element is an error (found from the norm, so finite inputs cost no separate check).
#[inline]
pub fn normalize_into(x: &[f64], out: &mut [f64]) -> Result<()> {
    /// The whole normalisation; inlined twice below so the paper's L = 8 gets unrolled code.
    #[inline]
    fn scale(x: &[f64], out: &mut [f64]) -> Result<()> {
        let norm2: f64 = x.iter().map(|v| v * v).sum();
        if !norm2.is_finite() {
            // A non-finite element, or finite ones whose squares overflow (those code to zero).
            check_finite(x)?;
        }
        let norm = norm2.sqrt();
        if norm > 0.0 {
            out.iter_mut().zip(x).for_each(|(o, &v)| *o = v / norm);
        } else {
            out.copy_from_slice(x);
        }
        Ok(())
    }
    match (<&[f64; PAPER_INPUTS]>::try_from(x), <&mut [f64; PAPER_INPUTS]>::try_from(&mut *out)) {
        (Ok(x), Ok(out)) => scale(x, out),
        _ => scale(x, out),
    }
}

/// The bin of one coded input among `bins` equal bins of `[−1, 1]`:
/// `floor((clip(x, −1, 1) + 1) / 2 · bins)`, the top edge in the last bin (bin 0 when `bins` is 0).
pub fn uniform_bin(x: f64, bins: usize) -> usize {
    let u = f64::midpoint(x.clamp(-1.0, 1.0), 1.0);
    ((u * bins as f64) as usize).min(bins.saturating_sub(1))
}

/// The cell of a coded input vector on a grid of `bins` bins per input: the mixed-radix number
/// `Σ_i uniform_bin(x_i) · bins^i` (input 0 the least significant digit). Wraps modulo 2⁶⁴
/// where `bins^L` does not fit a `usize`; [`GridQ`](crate::GridQ) keeps `bins^L` far below.
pub fn uniform_cell(x: &[f64], bins: usize) -> usize {
    x.iter().rev().fold(0_usize, |acc, &v| acc.wrapping_mul(bins).wrapping_add(uniform_bin(v, bins)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq12_on_hand_computed_points() {
        let c = CoarseCoder::default();
        // span = 2.35; d = 0.62 → 1 − 2·0.47/2.35 = 0.6
        let x = c.code(&[0.0, 0.15, 0.62, 1.325, 2.5, 4.0]).unwrap();
        let want = [1.0, 1.0, 0.6, 0.0, -1.0, -1.0];
        for (g, w) in x.iter().zip(want) {
            assert!((g - w).abs() < 1e-12, "{x:?}");
        }
    }

    #[test]
    fn custom_range_codes_linearly() {
        let c = CoarseCoder::new(1.0, 3.0).unwrap();
        assert!((c.code_one(0, 1.5).unwrap() - 0.5).abs() < 1e-12);
    }

    #[test]
    fn nan_and_infinite_ranges_are_errors_naming_the_index() {
        let c = CoarseCoder::default();
        let msg = c.code(&[1.0, f64::NAN]).unwrap_err().to_string();
        assert!(msg.contains("element 1") && msg.contains("NaN"), "{msg}");
        assert!(c.code(&[f64::INFINITY]).is_err());
        assert!(c.code(&[f64::NEG_INFINITY]).is_err());
    }

    #[test]
    fn log_scale_codes_the_ends_and_the_geometric_mean() {
        let c = CoarseCoder::default().with_scale(CodingScale::Log);
        let mid = (RANGE_MIN_M * RANGE_MAX_M).sqrt();
        let x = c.code(&[0.1, RANGE_MIN_M, mid, RANGE_MAX_M, 9.0]).unwrap();
        let want = [1.0, 1.0, 0.0, -1.0, -1.0];
        for (g, w) in x.iter().zip(want) {
            assert!((g - w).abs() < 1e-12, "{x:?}");
        }
        // Finer than linear near obstacles: 0.16 m and 0.30 m code further apart.
        let lin = CoarseCoder::default();
        let gap = |c: &CoarseCoder| c.code_one(0, 0.16).unwrap() - c.code_one(0, 0.30).unwrap();
        assert!(gap(&c) > 2.0 * gap(&lin), "{} vs {}", gap(&c), gap(&lin));
    }

    #[test]
    fn validate_names_the_bad_field() {
        let log0 = CoarseCoder { range_min_m: 0.0, scale: CodingScale::Log, ..CoarseCoder::default() };
        assert!(log0.validate().unwrap_err().to_string().contains("range_min_m"));
        for k in [0, MAX_MIN_OF_LAST + 1] {
            let c = CoarseCoder { min_of_last: k, ..CoarseCoder::default() };
            let msg = c.validate().unwrap_err().to_string();
            assert!(msg.contains("min_of_last") && msg.contains(&k.to_string()), "{msg}");
        }
        CoarseCoder::default().validate().unwrap();
    }

    #[test]
    fn invalid_ranges_are_rejected() {
        assert!(CoarseCoder::new(2.0, 1.0).is_err());
        assert!(CoarseCoder::new(1.0, 1.0).is_err());
        assert!(CoarseCoder::new(f64::NAN, 1.0).is_err());
    }

    #[test]
    fn normalisation_gives_unit_length_and_keeps_zero() {
        let mut out = [0.0; 2];
        normalize_into(&[3.0, 4.0], &mut out).unwrap();
        assert_eq!(out, [0.6, 0.8]);
        let mut z = [1.0; 4];
        normalize_into(&[0.0; 4], &mut z).unwrap();
        assert_eq!(z, [0.0; 4]);
    }

    #[test]
    fn normalisation_rejects_non_finite_and_zeroes_overflow() {
        let mut out = [0.0; 3];
        let err = normalize_into(&[0.0, f64::NAN, 1.0], &mut out).unwrap_err();
        assert!(matches!(err, LearnError::NonFiniteInput { index: 1, .. }), "{err}");
        let err = normalize_into(&[f64::NEG_INFINITY, 0.0, 1.0], &mut out).unwrap_err();
        assert!(matches!(err, LearnError::NonFiniteInput { index: 0, .. }), "{err}");
        normalize_into(&[1e300, 1e300, 0.0], &mut out).unwrap();
        assert_eq!(out, [0.0; 3], "finite inputs whose squares overflow code to zero, as before");
    }
}
