//! What the robot senses of its goal: distance and bearing in its own frame, optionally noisy.

use rand::Rng;
use rand_distr::{Distribution, Normal};
use serde::Serialize;

use crate::pose::{Pose, wrap_angle};

/// The goal as the robot senses it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GoalReading {
    /// Straight-line distance from the robot's origin to the goal, metres (never negative).
    pub distance_m: f64,
    /// Direction of the goal in the robot's frame, radians in `(−π, π]`: 0 straight ahead,
    /// positive to the left (counter-clockwise).
    pub bearing_rad: f64,
}

impl GoalReading {
    /// The exact reading of `goal` from `pose`.
    pub fn exact(pose: Pose, goal: [f64; 2]) -> Self {
        let (dx, dy) = (goal[0] - pose.x, goal[1] - pose.y);
        Self { distance_m: dx.hypot(dy), bearing_rad: wrap_angle(dy.atan2(dx) - pose.theta) }
    }

    /// The reading of `goal` from `pose` with zero-mean Gaussian noise of standard deviations
    /// `distance_sd_m` and `bearing_sd_rad` ([`GoalReading::with_noise`]).
    pub fn noisy<R: Rng + ?Sized>(pose: Pose, goal: [f64; 2], sd: (f64, f64), rng: &mut R) -> Self {
        Self::exact(pose, goal).with_noise(sd, rng)
    }

    /// This reading with zero-mean Gaussian noise of standard deviations `distance_sd_m` and
    /// `bearing_sd_rad` (a zero deviation draws nothing), the distance kept non-negative and the
    /// bearing wrapped.
    #[must_use]
    pub fn with_noise<R: Rng + ?Sized>(
        mut self,
        (distance_sd_m, bearing_sd_rad): (f64, f64),
        rng: &mut R,
    ) -> Self {
        if distance_sd_m > 0.0 {
            self.distance_m = (self.distance_m + gaussian(distance_sd_m, rng)).max(0.0);
        }
        if bearing_sd_rad > 0.0 {
            self.bearing_rad = wrap_angle(self.bearing_rad + gaussian(bearing_sd_rad, rng));
        }
        self
    }
}

/// One draw of `N(0, sd²)` (`sd` finite and positive; anything else draws 0).
fn gaussian<R: Rng + ?Sized>(sd: f64, rng: &mut R) -> f64 {
    Normal::new(0.0, sd).map_or(0.0, |n| n.sample(rng))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn bearing_is_in_the_robot_frame_positive_to_the_left() {
        let r = GoalReading::exact(Pose::new(1.0, 1.0, std::f64::consts::FRAC_PI_2), [0.0, 1.0]);
        assert!((r.distance_m - 1.0).abs() < 1e-12, "{r:?}");
        assert!((r.bearing_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-12, "west is left of north: {r:?}");
        let r = GoalReading::exact(Pose::new(0.0, 0.0, 0.0), [1.0, -1.0]);
        assert!((r.bearing_rad + std::f64::consts::FRAC_PI_4).abs() < 1e-12, "{r:?}");
    }

    #[test]
    fn noise_is_seeded_and_zero_noise_is_exact() {
        let pose = Pose::new(0.0, 0.0, 0.3);
        let mut a = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut b = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let (x, y) = (
            GoalReading::noisy(pose, [2.0, 1.0], (0.1, 0.05), &mut a),
            GoalReading::noisy(pose, [2.0, 1.0], (0.1, 0.05), &mut b),
        );
        assert_eq!(x, y, "one seed, one reading");
        assert_ne!(x, GoalReading::exact(pose, [2.0, 1.0]), "noise moved it");
        assert_eq!(
            GoalReading::noisy(pose, [2.0, 1.0], (0.0, 0.0), &mut a),
            GoalReading::exact(pose, [2.0, 1.0])
        );
    }
}
