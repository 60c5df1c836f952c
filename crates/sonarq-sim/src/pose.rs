//! The robot pose in the world frame (x right, y up, heading counter-clockwise from +x).

use serde::{Deserialize, Serialize};

/// A planar pose: position in metres, heading in radians (counter-clockwise from +x).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// x position in metres.
    pub x: f64,
    /// y position in metres.
    pub y: f64,
    /// Heading in radians, counter-clockwise from +x.
    pub theta: f64,
}

impl Pose {
    /// A pose at (`x`, `y`) metres with heading `theta` radians.
    pub const fn new(x: f64, y: f64, theta: f64) -> Self {
        Self { x, y, theta }
    }

    /// A pose at (`x`, `y`) metres with heading `theta_deg` degrees.
    pub fn from_degrees(x: f64, y: f64, theta_deg: f64) -> Self {
        Self::new(x, y, theta_deg.to_radians())
    }

    /// Whether all three components are finite.
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.theta.is_finite()
    }

    /// The heading wrapped into (−π, π].
    #[must_use]
    pub fn wrapped(self) -> Self {
        Self { theta: wrap_angle(self.theta), ..self }
    }

    /// The point at robot-frame coordinates (`local_x`, `local_y`) metres, in the world frame.
    pub fn transform_point(&self, local_x: f64, local_y: f64) -> (f64, f64) {
        let (s, c) = self.theta.sin_cos();
        (self.x + c * local_x - s * local_y, self.y + s * local_x + c * local_y)
    }

    /// The parry/rapier (f32) pose of the robot frame.
    pub(crate) fn to_iso(self) -> rapier2d::math::Pose {
        rapier2d::math::Pose::new(
            rapier2d::math::Vector::new(self.x as f32, self.y as f32),
            self.theta as f32,
        )
    }
}

/// `angle` radians wrapped into (−π, π].
pub fn wrap_angle(angle: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if !angle.is_finite() {
        return angle;
    }
    let mut a = angle.rem_euclid(TAU);
    if a > PI {
        a -= TAU;
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn wrap_angle_maps_into_half_open_interval() {
        for (a, want) in [
            (0.0, 0.0),
            (PI, PI),
            (-PI, PI),
            (3.0 * PI, PI),
            (PI / 2.0 + 4.0 * PI, PI / 2.0),
            (-PI / 2.0, -PI / 2.0),
        ] {
            assert!((wrap_angle(a) - want).abs() < 1e-12, "wrap({a}) = {}", wrap_angle(a));
        }
    }

    #[test]
    fn transform_point_rotates_then_translates() {
        let p = Pose::from_degrees(1.0, 2.0, 90.0);
        let (x, y) = p.transform_point(1.0, 0.0);
        assert!((x - 1.0).abs() < 1e-12 && (y - 3.0).abs() < 1e-12, "({x}, {y})");
    }
}
