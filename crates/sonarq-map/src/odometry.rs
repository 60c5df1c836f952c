//! Dead reckoning with noisy odometry, for mapping at the pose a real robot would believe it
//! is at: [`OdometryNoise`] and [`Odometry`].
//!
//! The model is the odometry motion model of Thrun, Burgard and Fox, *Probabilistic Robotics*
//! (2005), §5.4: the true motion between two poses is split into a turn `δrot1` towards the
//! direction of travel, a translation `δtrans` and a final turn `δrot2`; each is perturbed by
//! zero-mean Gaussian noise whose standard deviation grows with the motion,
//!
//! ```text
//! σrot1  = rot_per_rad · |δrot1| + rot_per_m · |δtrans|
//! σtrans = trans_per_m · |δtrans| + trans_per_rad · (|δrot1| + |δrot2|)
//! σrot2  = rot_per_rad · |δrot2| + rot_per_m · |δtrans|
//! ```
//!
//! and the perturbed motion is applied to the estimate. A motion backwards (the recovery's
//! back-off) is a negative translation, not a half-turn each way; a turn in place has
//! `δrot1 = 0`.

use std::f64::consts::{PI, TAU};

use rand::{Rng, RngExt};
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use crate::error::{Result, check};

/// Largest accepted noise coefficient.
pub const MAX_ODOMETRY_NOISE: f64 = 10.0;

/// Odometry noise coefficients (standard deviations), the `[map.odometry]` table; all zero
/// (the default) is no noise.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OdometryNoise {
    /// Turn error per radian turned (rad/rad; Thrun's α₁). Default 0.
    pub rot_per_rad: f64,
    /// Turn error per metre travelled (rad/m; α₂). Default 0.
    pub rot_per_m: f64,
    /// Translation error per metre travelled (m/m; α₃). Default 0.
    pub trans_per_m: f64,
    /// Translation error per radian turned (m/rad; α₄). Default 0.
    pub trans_per_rad: f64,
}

impl OdometryNoise {
    /// Checks every coefficient: finite, within [0, [`MAX_ODOMETRY_NOISE`]].
    pub fn validate(&self) -> Result<()> {
        let reason = format!("must be within [0, {MAX_ODOMETRY_NOISE}]");
        let ok = |v: f64| (0.0..=MAX_ODOMETRY_NOISE).contains(&v);
        check("map.odometry.rot_per_rad", self.rot_per_rad, ok(self.rot_per_rad), &reason)?;
        check("map.odometry.rot_per_m", self.rot_per_m, ok(self.rot_per_m), &reason)?;
        check("map.odometry.trans_per_m", self.trans_per_m, ok(self.trans_per_m), &reason)?;
        check("map.odometry.trans_per_rad", self.trans_per_rad, ok(self.trans_per_rad), &reason)
    }

    /// Whether every coefficient is zero.
    pub fn is_zero(&self) -> bool {
        self.rot_per_rad == 0.0
            && self.rot_per_m == 0.0
            && self.trans_per_m == 0.0
            && self.trans_per_rad == 0.0
    }
}

/// A dead-reckoned pose estimate `[x_m, y_m, θ_rad]` that follows the true pose through noisy
/// odometry.
///
/// Deterministic: the same noise, start, true poses and random stream give the same
/// estimates bit for bit. Each [`Odometry::step`] draws exactly three standard normals when
/// the noise is not zero, and none (the estimate is then the true pose itself) when it is.
///
/// # Example
/// ```
/// use rand::SeedableRng;
/// use sonarq_map::{Odometry, OdometryNoise};
///
/// let noise = OdometryNoise { trans_per_m: 0.05, rot_per_m: 0.02, ..OdometryNoise::default() };
/// let mut odometry = Odometry::new(noise, [0.0, 0.0, 0.0]);
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
/// let estimate = odometry.step([0.1, 0.0, 0.0], &mut rng);
/// assert!((estimate[0] - 0.1).abs() < 0.05 && estimate != [0.1, 0.0, 0.0]);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Odometry {
    noise: OdometryNoise,
    last_true: [f64; 3],
    estimate: [f64; 3],
}

impl Odometry {
    /// An estimate that starts at the true pose `start`.
    pub fn new(noise: OdometryNoise, start: [f64; 3]) -> Self {
        Self { noise, last_true: start, estimate: start }
    }

    /// The current estimate.
    pub fn estimate(&self) -> [f64; 3] {
        self.estimate
    }

    /// Puts estimate and truth at `pose` (after the robot is placed somewhere new).
    pub fn reset(&mut self, pose: [f64; 3]) {
        self.last_true = pose;
        self.estimate = pose;
    }

    /// Moves the estimate by the motion from the previous true pose to `true_pose`, with
    /// noise drawn from `rng`, and returns it. A non-finite `true_pose` changes nothing.
    pub fn step<R: Rng + ?Sized>(&mut self, true_pose: [f64; 3], rng: &mut R) -> [f64; 3] {
        if !true_pose.iter().all(|v| v.is_finite()) {
            return self.estimate;
        }
        let last = std::mem::replace(&mut self.last_true, true_pose);
        if self.noise.is_zero() {
            self.estimate = true_pose;
            return self.estimate;
        }
        let [rot1, trans, rot2] = motion(last, true_pose);
        let n = &self.noise;
        let sd_rot1 = n.rot_per_rad * rot1.abs() + n.rot_per_m * trans.abs();
        let sd_trans = n.trans_per_m * trans.abs() + n.trans_per_rad * (rot1.abs() + rot2.abs());
        let sd_rot2 = n.rot_per_rad * rot2.abs() + n.rot_per_m * trans.abs();
        let mut normal = || -> f64 { rng.sample(StandardNormal) };
        let rot1 = rot1 + sd_rot1 * normal();
        let trans = trans + sd_trans * normal();
        let rot2 = rot2 + sd_rot2 * normal();
        let [x, y, theta] = self.estimate;
        let (s, c) = (theta + rot1).sin_cos();
        self.estimate = [x + trans * c, y + trans * s, wrap(theta + rot1 + rot2)];
        self.estimate
    }
}

/// The motion from `a` to `b` as `[δrot1, δtrans, δrot2]`; backwards motion is a negative
/// `δtrans`, so that `|δrot1| ≤ π/2`.
fn motion(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let mut trans = dx.hypot(dy);
    let mut rot1 = if trans > 0.0 { wrap(dy.atan2(dx) - a[2]) } else { 0.0 };
    if rot1.abs() > 0.5 * PI {
        rot1 = wrap(rot1 + PI);
        trans = -trans;
    }
    [rot1, trans, wrap(b[2] - a[2] - rot1)]
}

/// `angle` wrapped into [−π, π).
fn wrap(angle: f64) -> f64 {
    angle - TAU * ((angle + PI) / TAU).floor()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn motion_splits_forward_backward_and_turns() {
        let close = |a: [f64; 3], b: [f64; 3]| a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-12);
        assert!(close(motion([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]), "straight ahead");
        assert!(close(motion([0.0, 0.0, 0.0], [-1.0, 0.0, 0.0]), [0.0, -1.0, 0.0]), "backing off");
        assert!(close(motion([0.0, 0.0, 0.0], [0.0, 0.0, 0.5]), [0.0, 0.0, 0.5]), "turn in place");
        let m = motion([0.0, 0.0, 0.0], [1.0, 1.0, PI / 2.0]);
        assert!(close(m, [PI / 4.0, 2.0_f64.sqrt(), PI / 4.0]), "{m:?}");
    }

    #[test]
    fn wrap_lands_in_half_open_range() {
        for a in [-7.0, -PI, 0.0, PI, 3.0 * PI, 100.0] {
            let w = wrap(a);
            assert!((-PI..PI).contains(&w), "{a} -> {w}");
            assert!(
                ((a - w) / TAU - ((a - w) / TAU).round()).abs() < 1e-9,
                "{a} -> {w} is not a whole turn away"
            );
        }
    }
}
