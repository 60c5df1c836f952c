//! Small constructors for the SDK's geometry types, and the stored precision.
//!
//! Protobuf stores an `f64` in 8 bytes whatever its value, so precision is shed in binary: a
//! length rounded to a multiple of 2⁻¹⁴ m (61 µm) has its 36 low mantissa bits zero, which zstd
//! squeezes out. Sonar ranges and the robot's position are stored to 2⁻¹⁴ m, the heading
//! quaternion's components to 2⁻²⁰ (about 1e-6), drawn shapes (the path, the cones) to 2⁻¹⁰ m
//! (about 1 mm); the static scene is stored exactly.

use foxglove::messages::{Color, Point3, Pose, Quaternion, Timestamp, Vector3};

/// Steps per metre of stored ranges and positions: 2¹⁴ (61 µm).
pub(crate) const LENGTH_STEPS_PER_M: f64 = 16_384.0;
/// Steps per unit of stored quaternion components: 2²⁰.
pub(crate) const UNIT_STEPS: f64 = 1_048_576.0;
/// Steps per metre of drawn shapes (the path, the cones): 2¹⁰ (about 1 mm).
pub(crate) const DRAWING_STEPS_PER_M: f64 = 1024.0;

/// `v` rounded to a multiple of `1 / steps`. With `steps` a power of two the result is exact and
/// short in binary (protobuf); with a power of ten, it is the double nearest the short decimal,
/// which JSON prints as that decimal.
pub(crate) fn quantize(v: f64, steps: f64) -> f64 {
    let q = (v * steps).round() / steps;
    // Only a magnitude near f64::MAX overflows here; keep such a value as it is.
    if q.is_finite() { q } else { v }
}

/// The SDK's timestamp of `ns` simulated nanoseconds (saturating past 2³² s).
pub(crate) fn timestamp(ns: u64) -> Timestamp {
    let Ok(sec) = u32::try_from(ns / 1_000_000_000) else { return Timestamp::MAX };
    let nsec = (ns % 1_000_000_000) as u32;
    Timestamp::new_checked(sec, nsec).unwrap_or(Timestamp::MAX)
}

/// `(x, y, 0)` as a point.
pub(crate) fn point(x: f64, y: f64) -> Point3 {
    Point3 { x, y, z: 0.0 }
}

/// `(x, y, z)` as a vector.
pub(crate) fn vector(x: f64, y: f64, z: f64) -> Vector3 {
    Vector3 { x, y, z }
}

/// A rotation by `theta` radians about +z (counter-clockwise seen from above).
pub(crate) fn yaw(theta: f64) -> Quaternion {
    let half = 0.5 * theta;
    Quaternion { x: 0.0, y: 0.0, z: half.sin(), w: half.cos() }
}

/// [`yaw`] with its components stored to 2⁻²⁰.
pub(crate) fn quantized_yaw(theta: f64) -> Quaternion {
    let q = yaw(theta);
    Quaternion { x: 0.0, y: 0.0, z: quantize(q.z, UNIT_STEPS), w: quantize(q.w, UNIT_STEPS) }
}

/// A pose at `(x, y, z)` turned by `theta` about +z.
pub(crate) fn planar_pose(x: f64, y: f64, z: f64, theta: f64) -> Pose {
    Pose { position: Some(vector(x, y, z)), orientation: Some(yaw(theta)) }
}

/// The identity pose, spelled out (an absent orientation would decode as the zero quaternion).
pub(crate) fn identity_pose() -> Pose {
    planar_pose(0.0, 0.0, 0.0, 0.0)
}

/// An RGBA colour, components in [0, 1].
pub(crate) const fn rgba(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantize_keeps_exact_and_huge_values_sane() {
        assert_eq!(quantize(1.234_567_89, 1e4), 1.2346);
        assert_eq!(quantize(1.234_567_89, 1e4).to_string(), "1.2346", "prints short");
        assert_eq!(quantize(-0.000_04, 1e4), 0.0);
        assert_eq!(quantize(1e300, 1e4), 1e300, "no overflow to infinity");
    }

    #[test]
    fn binary_quantization_clears_the_low_mantissa_bits() {
        let q = quantize(std::f64::consts::PI, LENGTH_STEPS_PER_M);
        assert!((q - std::f64::consts::PI).abs() <= 0.5 / LENGTH_STEPS_PER_M, "within half a step");
        assert_eq!(q.to_bits() & ((1 << 36) - 1), 0, "36 low mantissa bits are zero");
    }

    #[test]
    fn timestamps_split_seconds_and_saturate() {
        let t = timestamp(1_500_000_000);
        assert_eq!((t.sec(), t.nsec()), (1, 500_000_000));
        assert_eq!(timestamp(u64::MAX), Timestamp::MAX, "beyond 2³² s saturates");
    }

    #[test]
    fn yaw_quaternion_is_a_unit_rotation_about_z() {
        let q = yaw(std::f64::consts::FRAC_PI_2);
        assert!((q.z - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12, "z = sin(θ/2)");
        assert!((q.w - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12, "w = cos(θ/2)");
        assert_eq!((q.x, q.y), (0.0, 0.0), "no roll or pitch");
    }
}
