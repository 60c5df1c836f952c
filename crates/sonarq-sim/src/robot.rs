//! Robot geometry: the footprint (a convex polygon or a disc) and where the sonars sit.
//!
//! Robot frame: x forward, y left, metres; sonar headings in degrees counter-clockwise from x.

use parry2d::shape::{Ball, ConvexPolygon, Shape};
use rapier2d::math::Vector;
use serde::{Deserialize, Serialize};

use crate::error::{Lower, Result, SimError, check_within};
use crate::geom;
use crate::pose::Pose;

/// Most vertices a polygon footprint may have.
pub const MAX_FOOTPRINT_POINTS: usize = 32;

/// Most sonars a robot may carry.
pub const MAX_SONARS: usize = 256;

/// Largest accepted footprint coordinate, disc radius or sonar mount offset, in metres.
pub const MAX_ROBOT_EXTENT_M: f64 = 10.0;

/// Names accepted by [`RobotConfig::preset`].
pub const ROBOT_PRESETS: &[&str] = &["p2dx", "disc"];

/// Headings of the paper's 8 front sonars, leftmost first (index 0 = +90°).
pub const PIONEER_SONAR_HEADINGS_DEG: [f64; 8] = [90.0, 50.0, 30.0, 10.0, -10.0, -30.0, -50.0, -90.0];

/// The robot's footprint in the robot frame. The footprint itself is never an obstacle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Footprint {
    /// A convex polygon (either orientation), vertices `[x, y]` in metres.
    Polygon {
        /// The polygon's vertices.
        points: Vec<[f64; 2]>,
    },
    /// A disc.
    Disc {
        /// Radius in metres.
        radius_m: f64,
        /// Centre `[x, y]` in metres (default: the robot origin).
        #[serde(default)]
        center: [f64; 2],
    },
}

/// One sonar transducer: position in the robot frame and beam heading.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SonarMount {
    /// Forward offset in metres.
    pub x_m: f64,
    /// Leftward offset in metres.
    pub y_m: f64,
    /// Beam heading in degrees, counter-clockwise from the robot's x axis.
    pub heading_deg: f64,
}

impl SonarMount {
    /// A mount at (`x_m`, `y_m`) with heading `heading_deg`.
    pub const fn new(x_m: f64, y_m: f64, heading_deg: f64) -> Self {
        Self { x_m, y_m, heading_deg }
    }
}

/// A robot: footprint plus sonar mounts. Sonar order is reading order (index 0 is the
/// leftmost, +90°, for the presets).
///
/// In TOML a robot is either a preset, a preset with overrides, or fully custom:
/// ```toml
/// preset = "p2dx"                       # or "disc"; default "p2dx"
/// footprint = { kind = "disc", radius_m = 0.2 }
/// sonars = [{ x_m = 0.2, y_m = 0.0, heading_deg = 0.0 }]
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RobotSpec", into = "RobotSpec")]
pub struct RobotConfig {
    /// The footprint.
    pub footprint: Footprint,
    /// The sonars, in reading order.
    pub sonars: Vec<SonarMount>,
}

/// The serde form of [`RobotConfig`]: a preset name and optional overrides.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    preset: Option<String>,
    #[serde(default)]
    footprint: Option<Footprint>,
    #[serde(default)]
    sonars: Option<Vec<SonarMount>>,
}

impl TryFrom<RobotSpec> for RobotConfig {
    type Error = SimError;

    fn try_from(spec: RobotSpec) -> Result<Self> {
        let mut config = Self::preset(spec.preset.as_deref().unwrap_or("p2dx"))?;
        if let Some(footprint) = spec.footprint {
            config.footprint = footprint;
        }
        if let Some(sonars) = spec.sonars {
            config.sonars = sonars;
        }
        Ok(config)
    }
}

impl From<RobotConfig> for RobotSpec {
    fn from(config: RobotConfig) -> Self {
        Self { preset: None, footprint: Some(config.footprint), sonars: Some(config.sonars) }
    }
}

impl Default for RobotConfig {
    fn default() -> Self {
        Self::p2dx()
    }
}

impl RobotConfig {
    /// A named preset: `p2dx` (default) or `disc`.
    pub fn preset(name: &str) -> Result<Self> {
        match name {
            "p2dx" => Ok(Self::p2dx()),
            "disc" => Ok(Self::disc()),
            _ => Err(SimError::UnknownPreset { name: name.to_owned(), known: ROBOT_PRESETS.join(", ") }),
        }
    }

    /// The Pioneer 2-DX of the paper (Stage `pioneer.inc`): the 8-point body block scaled to
    /// 0.44 × 0.38 m with its centre 0.04 m behind the robot origin, and the front sonar ring
    /// at (0.075, ±0.130, ±90°), (0.115, ±0.115, ±50°), (0.150, ±0.080, ±30°),
    /// (0.170, ±0.025, ±10°).
    pub fn p2dx() -> Self {
        // Stage's block spans x ±0.2, y ±0.2555 and is scaled to the 0.44 × 0.38 size:
        // x ±0.22 / ±0.132, y ±0.19 / ±0.12·0.38/0.511; then shifted by the −0.04 origin.
        let (xf, xc, xr, xb) = (0.18, 0.092, -0.172, -0.26);
        let (yw, yc) = (0.19, 0.12 * 0.38 / 0.511);
        let points = vec![[xf, -yc], [xf, yc], [xc, yw], [xr, yw], [xb, yc], [xb, -yc], [xr, -yw], [xc, -yw]];
        let ring = [
            (0.075, 0.130),
            (0.115, 0.115),
            (0.150, 0.080),
            (0.170, 0.025),
            (0.170, -0.025),
            (0.150, -0.080),
            (0.115, -0.115),
            (0.075, -0.130),
        ];
        Self {
            footprint: Footprint::Polygon { points },
            sonars: ring
                .iter()
                .zip(PIONEER_SONAR_HEADINGS_DEG)
                .map(|(&(x, y), h)| SonarMount::new(x, y, h))
                .collect(),
        }
    }

    /// A disc robot of radius 0.25 m with the 8 sonars on its edge at the Pioneer headings.
    pub fn disc() -> Self {
        let r = 0.25;
        Self {
            footprint: Footprint::Disc { radius_m: r, center: [0.0, 0.0] },
            sonars: PIONEER_SONAR_HEADINGS_DEG
                .iter()
                .map(|&h: &f64| {
                    let (s, c) = h.to_radians().sin_cos();
                    SonarMount::new(r * c, r * s, h)
                })
                .collect(),
        }
    }

    /// Checks the geometry: finite numbers within ±[`MAX_ROBOT_EXTENT_M`], a positive radius, a
    /// convex simple polygon with at least 3 points and non-zero area, 1 to [`MAX_SONARS`]
    /// sonars.
    pub fn validate(&self) -> Result<()> {
        self.footprint_points().map(|_| ())?;
        if self.sonars.is_empty() {
            return Err(SimError::config("robot.sonars", "[]", "at least one sonar is needed"));
        }
        if self.sonars.len() > MAX_SONARS {
            return Err(SimError::config(
                "robot.sonars",
                format!("[{} sonars]", self.sonars.len()),
                format!("at most {MAX_SONARS} sonars"),
            ));
        }
        for (i, s) in self.sonars.iter().enumerate() {
            let field = |name: &str| format!("robot.sonars[{i}].{name}");
            for (name, value) in [("x_m", s.x_m), ("y_m", s.y_m)] {
                check_within(&field(name), value, (-MAX_ROBOT_EXTENT_M, Lower::Closed), MAX_ROBOT_EXTENT_M)?;
            }
            if !s.heading_deg.is_finite() {
                return Err(SimError::config(field("heading_deg"), s.heading_deg, "must be finite"));
            }
        }
        Ok(())
    }

    /// For a polygon footprint, its vertices counter-clockwise; for a disc, an empty list.
    fn footprint_points(&self) -> Result<Vec<[f64; 2]>> {
        match &self.footprint {
            Footprint::Disc { radius_m, center } => {
                check_within("robot.footprint.radius_m", *radius_m, (0.0, Lower::Open), MAX_ROBOT_EXTENT_M)?;
                if !center.iter().all(|v| v.is_finite() && v.abs() <= MAX_ROBOT_EXTENT_M) {
                    return Err(SimError::config(
                        "robot.footprint.center",
                        format!("{center:?}"),
                        format!("must be finite and within ±{MAX_ROBOT_EXTENT_M} m"),
                    ));
                }
                Ok(Vec::new())
            }
            Footprint::Polygon { points } => {
                let field = "robot.footprint.points";
                let shown = || format!("{points:?}");
                if points.len() < 3 || points.len() > MAX_FOOTPRINT_POINTS {
                    return Err(SimError::config(
                        field,
                        shown(),
                        format!("a polygon footprint needs 3 to {MAX_FOOTPRINT_POINTS} points"),
                    ));
                }
                if points.iter().flatten().any(|v| !(v.is_finite() && v.abs() <= MAX_ROBOT_EXTENT_M)) {
                    return Err(SimError::config(
                        field,
                        shown(),
                        format!("all coordinates must be finite and within ±{MAX_ROBOT_EXTENT_M} m"),
                    ));
                }
                let area2 = geom::signed_area2(points);
                if area2.abs() < 1e-9 {
                    return Err(SimError::config(field, shown(), "the polygon has zero area"));
                }
                let mut pts = points.clone();
                if area2 < 0.0 {
                    pts.reverse();
                }
                if !geom::is_simple(&pts) || !geom::is_convex_ccw(&pts) {
                    return Err(SimError::config(field, shown(), "the footprint must be a convex polygon"));
                }
                Ok(pts)
            }
        }
    }
}

/// A validated robot, ready for collision queries: the footprint as a parry shape and the
/// sonar mounts in radians.
#[derive(Clone)]
pub struct Robot {
    config: RobotConfig,
    shape: RobotShape,
    swept_radius_m: f64,
    rotation_is_free: bool,
    outline: Vec<[f64; 2]>,
}

#[derive(Clone)]
enum RobotShape {
    Polygon(ConvexPolygon),
    Disc(Ball, [f64; 2], f64),
}

impl std::fmt::Debug for Robot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Robot")
            .field("config", &self.config)
            .field("swept_radius_m", &self.swept_radius_m)
            .finish_non_exhaustive()
    }
}

impl Robot {
    /// Validates `config` and builds the robot.
    pub fn new(config: &RobotConfig) -> Result<Self> {
        config.validate()?;
        let pts = config.footprint_points()?;
        let (shape, swept_radius_m, rotation_is_free, outline) = match &config.footprint {
            Footprint::Disc { radius_m, center } => {
                let outline = (0..32)
                    .map(|i| {
                        let a = std::f64::consts::TAU * f64::from(i) / 32.0;
                        [center[0] + radius_m * a.cos(), center[1] + radius_m * a.sin()]
                    })
                    .collect();
                (
                    RobotShape::Disc(Ball::new(*radius_m as f32), *center, *radius_m),
                    center[0].hypot(center[1]) + radius_m,
                    center[0] == 0.0 && center[1] == 0.0,
                    outline,
                )
            }
            Footprint::Polygon { .. } => {
                let poly = ConvexPolygon::from_convex_polyline(
                    pts.iter().map(|p| Vector::new(p[0] as f32, p[1] as f32)).collect(),
                )
                .ok_or_else(|| {
                    SimError::config("robot.footprint.points", format!("{pts:?}"), "degenerate polygon")
                })?;
                let r = pts.iter().map(|p| p[0].hypot(p[1])).fold(0.0, f64::max);
                (RobotShape::Polygon(poly), r, false, pts)
            }
        };
        Ok(Self { config: config.clone(), shape, swept_radius_m, rotation_is_free, outline })
    }

    /// The configuration this robot was built from.
    pub fn config(&self) -> &RobotConfig {
        &self.config
    }

    /// The sonar mounts, in reading order.
    pub fn sonars(&self) -> &[SonarMount] {
        &self.config.sonars
    }

    /// Number of sonars (the length of a reading vector).
    pub fn num_sonars(&self) -> usize {
        self.config.sonars.len()
    }

    /// The largest distance of any footprint point from the robot origin, in metres: the
    /// radius of the disc a rotation in place sweeps.
    pub fn swept_radius_m(&self) -> f64 {
        self.swept_radius_m
    }

    /// Whether rotating in place can never touch anything (a disc centred on the origin).
    pub fn rotation_is_free(&self) -> bool {
        self.rotation_is_free
    }

    /// The footprint outline (a polygon's vertices, or a 32-gon for a disc) at `pose`, in
    /// world coordinates: for plotting.
    pub fn outline_at(&self, pose: Pose) -> Vec<[f64; 2]> {
        self.outline
            .iter()
            .map(|p| {
                let (x, y) = pose.transform_point(p[0], p[1]);
                [x, y]
            })
            .collect()
    }

    /// Whether the robot-frame point (`x`, `y`) lies inside or on the footprint.
    pub fn contains_local(&self, x: f64, y: f64) -> bool {
        match &self.shape {
            RobotShape::Polygon(_) => {
                let n = self.outline.len();
                (0..n)
                    .all(|i| crate::geom::cross(self.outline[i], self.outline[(i + 1) % n], [x, y]) >= -1e-12)
            }
            RobotShape::Disc(_, c, r) => (x - c[0]).hypot(y - c[1]) <= r + 1e-9,
        }
    }

    /// The footprint's outline in the robot frame (counter-clockwise).
    pub fn outline(&self) -> &[[f64; 2]] {
        &self.outline
    }

    /// The footprint as a parry shape in the robot frame, offset by [`Self::shape_offset`].
    pub(crate) fn shape(&self) -> &dyn Shape {
        match &self.shape {
            RobotShape::Polygon(p) => p,
            RobotShape::Disc(b, ..) => b,
        }
    }

    /// The footprint at `pose` as a rounded convex core in world coordinates, written into
    /// `out` (room for [`MAX_FOOTPRINT_POINTS`] points suffices): (number of points, radius) —
    /// the polygon's vertices with radius 0, or the disc's centre with its radius.
    pub(crate) fn core_at(&self, pose: Pose, out: &mut [[f64; 2]]) -> (usize, f64) {
        self.core_at_heading(pose, pose.theta.sin_cos(), out)
    }

    /// [`Self::core_at`] with the heading's `(sin, cos)` already known.
    pub(crate) fn core_at_heading(
        &self,
        pose: Pose,
        (s, c): (f64, f64),
        out: &mut [[f64; 2]],
    ) -> (usize, f64) {
        // The same expressions as `Pose::transform_point`.
        let place = |p: &[f64; 2]| [pose.x + c * p[0] - s * p[1], pose.y + s * p[0] + c * p[1]];
        match &self.shape {
            RobotShape::Polygon(_) => {
                for (o, p) in out.iter_mut().zip(&self.outline) {
                    *o = place(p);
                }
                (self.outline.len().min(out.len()), 0.0)
            }
            RobotShape::Disc(_, center, radius) => {
                out[0] = place(center);
                (1, *radius)
            }
        }
    }

    /// The lateral (y) offset of the parry shape's frame from the robot origin, metres.
    pub(crate) fn shape_offset_y(&self) -> f64 {
        match &self.shape {
            RobotShape::Polygon(_) => 0.0,
            RobotShape::Disc(_, c, _) => c[1],
        }
    }

    /// Where the parry shape sits in the world when the robot is at `pose`.
    pub(crate) fn shape_iso(&self, pose: Pose) -> rapier2d::math::Pose {
        match &self.shape {
            RobotShape::Polygon(_) => pose.to_iso(),
            RobotShape::Disc(_, c, _) => {
                let (x, y) = pose.transform_point(c[0], c[1]);
                Pose::new(x, y, pose.theta).to_iso()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn p2dx_footprint_is_044_by_038_centred_4cm_behind_the_origin() {
        let r = RobotConfig::p2dx();
        let Footprint::Polygon { points } = &r.footprint else {
            panic!("p2dx has a polygon footprint");
        };
        assert_eq!(points.len(), 8);
        let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
        for p in points {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        assert!((hi[0] - lo[0] - 0.44).abs() < 1e-12, "length");
        assert!((hi[1] - lo[1] - 0.38).abs() < 1e-12, "width");
        assert!((f64::midpoint(hi[0], lo[0]) + 0.04).abs() < 1e-12, "centre at x = -0.04");
        assert!(Robot::new(&r).is_ok());
    }

    #[test]
    fn presets_have_eight_sonars_leftmost_first() {
        for name in ROBOT_PRESETS {
            let r = RobotConfig::preset(name).expect("known preset");
            let h: Vec<f64> = r.sonars.iter().map(|s| s.heading_deg).collect();
            assert_eq!(h, PIONEER_SONAR_HEADINGS_DEG, "{name}");
        }
        let disc = RobotConfig::disc();
        for s in &disc.sonars {
            assert!((s.x_m.hypot(s.y_m) - 0.25).abs() < 1e-12, "on the edge");
        }
    }

    #[test]
    fn unknown_preset_names_the_known_ones() {
        let err = RobotConfig::preset("roomba").expect_err("unknown");
        let msg = err.to_string();
        assert!(msg.contains("roomba") && msg.contains("p2dx") && msg.contains("disc"), "{msg}");
    }

    #[test]
    fn non_convex_or_degenerate_footprints_are_rejected() {
        let mut r = RobotConfig::p2dx();
        r.footprint = Footprint::Polygon { points: vec![[0.0, 0.0], [1.0, 0.0], [0.2, 0.2], [0.0, 1.0]] };
        assert!(r.validate().is_err(), "non-convex");
        r.footprint = Footprint::Polygon { points: vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]] };
        assert!(r.validate().is_err(), "zero area");
        r.footprint = Footprint::Disc { radius_m: 0.0, center: [0.0, 0.0] };
        assert!(r.validate().is_err(), "zero radius");
        r.footprint = Footprint::Disc { radius_m: 0.2, center: [0.0, 0.0] };
        r.sonars.clear();
        assert!(r.validate().is_err(), "no sonars");
    }

    #[test]
    fn toml_presets_and_overrides() {
        let r: RobotConfig = toml::from_str("preset = \"disc\"").expect("preset");
        assert_eq!(r, RobotConfig::disc());
        let r: RobotConfig = toml::from_str(
            "footprint = { kind = \"disc\", radius_m = 0.2 }\nsonars = [{ x_m = 0.2, y_m = 0.0, heading_deg = 0.0 }]",
        )
        .expect("custom");
        assert_eq!(r.sonars.len(), 1);
        assert!(toml::from_str::<RobotConfig>("preset = \"nope\"").is_err());
        assert!(toml::from_str::<RobotConfig>("colour = \"red\"").is_err());
        assert!(
            toml::from_str::<RobotConfig>("footprint = { kind = \"disc\", radius_m = 0.2, z = 1 }").is_err(),
            "unknown footprint key"
        );
        let back = toml::to_string(&RobotConfig::p2dx()).expect("serialises");
        let again: RobotConfig = toml::from_str(&back).expect("round trip");
        assert_eq!(again, RobotConfig::p2dx());
    }
}
