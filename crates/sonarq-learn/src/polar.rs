//! Coarse coding of a direction and a distance (a target's polar coordinates in the agent's
//! frame) into extra inputs in `[−1, 1]`, to sit beside the coded ranges: `bearing_units`
//! overlapping triangular receptive fields around the circle, and one linear distance input.
//! Nothing here knows what the target is.

use serde::{Deserialize, Serialize};

use crate::error::{LearnError, Result};

/// Most bearing units a [`PolarCoder`] may have.
pub const MAX_BEARING_UNITS: usize = 64;

/// Codes `(distance_m, bearing_rad)` into `bearing_units + 1` inputs.
///
/// Unit `k` has its centre at `c_k = 2πk / bearing_units` (unit 0 straight ahead, counting
/// counter-clockwise) and responds `m_k = max(0, 1 − |wrap(b − c_k)| / (2π / bearing_units))`,
/// coded as `2 m_k − 1` (so two neighbouring units share every bearing, and their responses sum
/// to 1 before coding). The distance input is `1 − 2 min(d, distance_max_m) / distance_max_m`:
/// `+1` at the target, `−1` from `distance_max_m` on — near codes high, as eq. 12 codes ranges.
/// Every coded value is multiplied by `weight`, which sets how much the target counts against the
/// ranges once a Kohonen layer normalises the whole input.
///
/// # Example
/// ```
/// let coder = sonarq_learn::PolarCoder::default();
/// let x = coder.code(0.0, 0.0).unwrap();
/// assert_eq!(x.len(), 5);
/// assert_eq!(x, vec![1.0, -1.0, -1.0, -1.0, 1.0]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PolarCoder {
    /// Receptive fields around the circle (at least 3). Default 4.
    pub bearing_units: usize,
    /// Distances from this many metres on code as `−1`. Default 5.
    pub distance_max_m: f64,
    /// Factor on every coded value, within `(0, 4]`. Default 1.
    pub weight: f64,
}

impl Default for PolarCoder {
    fn default() -> Self {
        Self { bearing_units: 4, distance_max_m: 5.0, weight: 1.0 }
    }
}

impl PolarCoder {
    /// Number of inputs the coder writes: `bearing_units + 1`.
    pub fn len(&self) -> usize {
        self.bearing_units + 1
    }

    /// Whether the coder writes no input (never: there is always the distance).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Checks every field, naming the bad one, its value and its limit.
    pub fn validate(&self) -> Result<()> {
        let bad = |field, value: String, reason| Err(LearnError::InvalidConfig { field, value, reason });
        if !(3..=MAX_BEARING_UNITS).contains(&self.bearing_units) {
            return bad("bearing_units", self.bearing_units.to_string(), "must be within [3, 64]");
        }
        if !(self.distance_max_m.is_finite() && self.distance_max_m > 0.0 && self.distance_max_m <= 1000.0) {
            return bad("distance_max_m", self.distance_max_m.to_string(), "must be within (0, 1000]");
        }
        if !(self.weight.is_finite() && self.weight > 0.0 && self.weight <= 4.0) {
            return bad("weight", self.weight.to_string(), "must be within (0, 4]");
        }
        Ok(())
    }

    /// Codes `distance_m` (metres, not negative) and `bearing_rad` (radians, any turn) into `out`
    /// (of length [`PolarCoder::len`]). Non-finite values are errors naming the element.
    pub fn code_into(&self, distance_m: f64, bearing_rad: f64, out: &mut [f64]) -> Result<()> {
        if out.len() != self.len() {
            return Err(LearnError::InputLength { expected: self.len(), got: out.len() });
        }
        if !bearing_rad.is_finite() {
            return Err(LearnError::NonFiniteInput { index: 0, value: bearing_rad });
        }
        if !distance_m.is_finite() {
            return Err(LearnError::NonFiniteInput { index: self.bearing_units, value: distance_m });
        }
        let tau = std::f64::consts::TAU;
        let width = tau / self.bearing_units as f64;
        let (units, dist) = out.split_at_mut(self.bearing_units);
        for (k, o) in units.iter_mut().enumerate() {
            let off = (bearing_rad - k as f64 * width).rem_euclid(tau);
            let gap = off.min(tau - off);
            *o = self.weight * (2.0 * (1.0 - gap / width).max(0.0) - 1.0);
        }
        let fraction = distance_m.clamp(0.0, self.distance_max_m) / self.distance_max_m;
        dist[0] = self.weight * (1.0 - 2.0 * fraction);
        Ok(())
    }

    /// Codes into a new vector.
    pub fn code(&self, distance_m: f64, bearing_rad: f64) -> Result<Vec<f64>> {
        let mut out = vec![0.0; self.len()];
        self.code_into(distance_m, bearing_rad, &mut out)?;
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    #[test]
    fn neighbouring_units_share_a_bearing_and_the_distance_codes_near_high() {
        let c = PolarCoder::default();
        let x = c.code(2.5, FRAC_PI_4).unwrap();
        let want = [0.0, 0.0, -1.0, -1.0, 0.0];
        for (g, w) in x.iter().zip(want) {
            assert!((g - w).abs() < 1e-12, "half-way between units 0 and 1, 2.5 of 5 m: {x:?}");
        }
        let behind = c.code(9.0, -PI).unwrap();
        assert!((behind[2] - 1.0).abs() < 1e-12 && behind[4] == -1.0, "{behind:?}");
        let right = c.code(0.0, -FRAC_PI_2).unwrap();
        assert!((right[3] - 1.0).abs() < 1e-12, "−90° is unit 3: {right:?}");
        assert_eq!(c.code(0.0, 0.0).unwrap(), c.code(0.0, std::f64::consts::TAU).unwrap(), "bearings wrap");
    }

    #[test]
    fn validation_and_bad_inputs_name_the_culprit() {
        let msg =
            PolarCoder { bearing_units: 2, ..PolarCoder::default() }.validate().unwrap_err().to_string();
        assert!(msg.contains("bearing_units") && msg.contains('2'), "{msg}");
        let msg = PolarCoder { weight: 0.0, ..PolarCoder::default() }.validate().unwrap_err().to_string();
        assert!(msg.contains("weight"), "{msg}");
        let c = PolarCoder::default();
        assert!(matches!(c.code(f64::NAN, 0.0), Err(LearnError::NonFiniteInput { index: 4, .. })));
        assert!(matches!(c.code_into(1.0, 0.0, &mut [0.0; 3]), Err(LearnError::InputLength { .. })));
        c.validate().unwrap();
    }
}
