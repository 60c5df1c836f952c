//! Each sonar's layout, its `foxglove.LaserScan` and its cone.
//!
//! A ray with no echo comes in as `f64::INFINITY` and goes out as NaN: Foxglove draws no point
//! for it (logging the maximum range instead drew phantom walls at 5 m). The cone is a translucent
//! fan of triangles in the sonar's frame reaching to the nearest echo of its rays, sky blue; a
//! sonar none of whose rays has an echo is drawn as a fainter grey cone to its maximum range.
//! Its vertices are stored to 2⁻¹⁰ m.

use foxglove::messages::{Color, LaserScan, Point3, SceneEntity, TriangleListPrimitive};

use crate::input::SceneInfo;
use crate::topics::geometry::{
    DRAWING_STEPS_PER_M, LENGTH_STEPS_PER_M, identity_pose, point, quantize, rgba, timestamp,
};

/// Cone colour of a sonar with an echo: translucent sky blue.
const ECHO_COLOR: Color = rgba(0.2, 0.7, 1.0, 0.3);
/// Cone colour of a sonar with no echo: faint grey, to the maximum range.
const NO_ECHO_COLOR: Color = rgba(0.6, 0.6, 0.6, 0.12);
/// The cone's arc gets one triangle per this many radians of beam (15°: the paper's cone is one
/// triangle, whose flat end lies within 0.9 % of the range of the arc).
const ARC_STEP_RAD: f64 = 15.0 * std::f64::consts::PI / 180.0;
/// A narrower beam (a one-ray sonar) is drawn this wide (2°), so that it shows.
const MIN_DRAWN_BEAM_RAD: f64 = 2.0 * std::f64::consts::PI / 180.0;

/// Sonar `i`'s frame: `sonar_<i>`.
pub fn sonar_frame(i: usize) -> String {
    format!("sonar_{i}")
}

/// One sonar as the builders need it.
#[derive(Debug, Clone)]
pub(crate) struct SonarLayout {
    /// `sonar_<i>`.
    pub frame: String,
    /// Cone entity id, `cone_<i>`.
    pub cone_id: String,
    /// First ray in `StepRecord::ray_ranges`.
    pub offset: usize,
    /// Rays of the sonar.
    pub rays: usize,
    /// Half the beam width, radians.
    pub half_beam: f64,
    /// Mount in the robot frame: x, y (metres) and heading (radians).
    pub mount: [f64; 3],
    /// Maximum range, metres.
    pub max_range_m: f64,
    /// Unit directions of the cone's arc, sonar frame, right edge to left.
    arc: Vec<[f64; 2]>,
}

/// Every sonar's layout, and the total ray count.
pub(crate) fn layouts(scene: &SceneInfo) -> (Vec<SonarLayout>, usize) {
    let mut offset = 0;
    let sonars = scene
        .sonars
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let half = 0.5 * s.beam_width_rad.max(MIN_DRAWN_BEAM_RAD);
            let segments = ((2.0 * half / ARC_STEP_RAD).ceil() as usize).clamp(1, 24);
            let arc = (0..=segments)
                .map(|k| {
                    let (sin, cos) = (-half + 2.0 * half * k as f64 / segments as f64).sin_cos();
                    [cos, sin]
                })
                .collect();
            let layout = SonarLayout {
                frame: sonar_frame(i),
                cone_id: format!("cone_{i}"),
                offset,
                rays: s.rays,
                half_beam: 0.5 * s.beam_width_rad,
                mount: [s.x, s.y, s.heading_rad],
                max_range_m: s.max_range_m,
                arc,
            };
            offset += s.rays;
            layout
        })
        .collect();
    (sonars, offset)
}

impl SonarLayout {
    /// This sonar's rays out of a step's `ray_ranges` (already checked for length).
    pub(crate) fn rays_of<'a>(&self, ray_ranges: &'a [f64]) -> &'a [f64] {
        ray_ranges.get(self.offset..self.offset + self.rays).unwrap_or(&[])
    }

    /// The scan of `rays` at log time `t`: no-echo rays as NaN, ranges stored to 2⁻¹⁴ m.
    ///
    /// Foxglove spaces the points by (end − start) / (n − 1), which one ray would divide by
    /// zero: a lone ray is sent twice, at both edges of the cone.
    pub(crate) fn scan(&self, rays: &[f64], t: u64) -> LaserScan {
        let mut ranges: Vec<f64> = rays.iter().map(|&r| stored_range(r)).collect();
        if let [only] = ranges[..] {
            ranges.push(only);
        }
        LaserScan {
            timestamp: Some(timestamp(t)),
            frame_id: self.frame.clone(),
            pose: Some(identity_pose()),
            start_angle: -self.half_beam,
            end_angle: self.half_beam,
            ranges,
            intensities: Vec::new(),
        }
    }

    /// The cone of `rays` at log time `t`: to the nearest echo, or grey to the maximum range.
    pub(crate) fn cone(&self, rays: &[f64], t: u64) -> SceneEntity {
        let nearest = rays.iter().copied().filter(|r| r.is_finite()).min_by(f64::total_cmp);
        let (reach, color) = match nearest {
            Some(r) => (r, ECHO_COLOR),
            None => (self.max_range_m, NO_ECHO_COLOR),
        };
        let edge: Vec<Point3> = self
            .arc
            .iter()
            .map(|&[c, s]| {
                point(quantize(reach * c, DRAWING_STEPS_PER_M), quantize(reach * s, DRAWING_STEPS_PER_M))
            })
            .collect();
        // A fan as a triangle list: (apex, arc k, arc k + 1) for each segment.
        let points = edge.windows(2).flat_map(|w| [point(0.0, 0.0), w[0], w[1]]).collect();
        SceneEntity {
            timestamp: Some(timestamp(t)),
            frame_id: self.frame.clone(),
            id: self.cone_id.clone(),
            triangles: vec![TriangleListPrimitive {
                pose: Some(identity_pose()),
                points,
                color: Some(color),
                ..TriangleListPrimitive::default()
            }],
            ..SceneEntity::default()
        }
    }
}

/// A ray's range as logged: NaN for no echo (`+∞`), else stored to 2⁻¹⁴ m.
fn stored_range(r: f64) -> f64 {
    if r == f64::INFINITY { f64::NAN } else { quantize(r, LENGTH_STEPS_PER_M) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::SonarInfo;

    fn one(rays: usize, beam_deg: f64) -> SonarLayout {
        let scene = SceneInfo {
            sonars: vec![SonarInfo {
                x: 0.1,
                y: 0.0,
                heading_rad: 0.0,
                beam_width_rad: beam_deg.to_radians(),
                rays,
                max_range_m: 5.0,
            }],
            ..SceneInfo::default()
        };
        layouts(&scene).0.remove(0)
    }

    #[test]
    fn no_echo_is_nan_and_echoes_are_kept_to_61_micrometres() {
        let scan = one(3, 15.0).scan(&[1.0, f64::INFINITY, 2.345_678], 7);
        assert_eq!(scan.ranges[0], 1.0);
        assert!(scan.ranges[1].is_nan(), "no echo is NaN");
        assert!((scan.ranges[2] - 2.345_678).abs() <= 0.5 / LENGTH_STEPS_PER_M, "within half a step");
    }

    #[test]
    fn a_cone_reaches_the_nearest_echo_and_spans_the_beam() {
        let sonar = one(5, 15.0);
        let cone = sonar.cone(&[3.0, 2.0, f64::INFINITY, 4.0, 2.5], 9);
        let tri = &cone.triangles[0];
        assert_eq!(tri.points.len(), 3, "a 15° beam is one triangle");
        assert_eq!(tri.color, Some(ECHO_COLOR), "an echo: blue");
        let far = tri.points.iter().map(|p| p.x.hypot(p.y)).fold(0.0, f64::max);
        assert!((far - 2.0).abs() < 1e-3, "to the nearest echo: {far}");
        let left = tri.points.iter().map(|p| p.y.atan2(p.x)).fold(f64::MIN, f64::max);
        assert!((left - 7.5f64.to_radians()).abs() < 1e-3, "to the beam's edge: {left}");

        let blind = sonar.cone(&[f64::INFINITY; 5], 9);
        let tri = &blind.triangles[0];
        assert_eq!(tri.color, Some(NO_ECHO_COLOR), "no echo: grey");
        let far = tri.points.iter().map(|p| p.x.hypot(p.y)).fold(0.0, f64::max);
        assert!((far - 5.0).abs() < 1e-3, "to the maximum range: {far}");
    }

    #[test]
    fn a_one_ray_sonar_gets_a_two_point_scan_and_a_visible_cone() {
        let sonar = one(1, 0.0);
        let scan = sonar.scan(&[1.5], 1);
        assert_eq!(scan.ranges, vec![1.5, 1.5], "sent twice");
        let cone = sonar.cone(&[1.5], 1);
        let spread = cone.triangles[0].points.iter().map(|p| p.y).fold(0.0, f64::max);
        assert!(spread > 0.02, "drawn 2° wide: {spread}");
    }
}
