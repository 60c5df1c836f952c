//! The `foxglove.SceneUpdate`s in the world frame: the static scene and the recent path.
//!
//! Walls are filled extrusions (one `CubePrimitive` per segment, 5 cm thick and 30 cm tall) in a
//! mid-tone slate grey that stands out on Foxglove's light and dark themes alike; the robot's
//! footprint is an orange outline that follows the `robot` frame; the path is a blue line.

use std::collections::VecDeque;

use foxglove::messages::line_primitive::Type as LineType;
use foxglove::messages::{Color, CubePrimitive, LinePrimitive, Point3, SceneEntity, SceneUpdate};

use crate::input::SceneInfo;
use crate::topics::geometry::{
    DRAWING_STEPS_PER_M, identity_pose, planar_pose, point, quantize, rgba, timestamp, vector,
};

/// The fixed frame.
pub const FRAME_WORLD: &str = "world";
/// The robot's body frame.
pub const FRAME_ROBOT: &str = "robot";

/// Wall colour: a mid-tone slate grey, visible on light and dark backgrounds.
const WALL_COLOR: Color = rgba(0.55, 0.6, 0.66, 1.0);
/// Wall thickness, metres.
const WALL_THICKNESS_M: f64 = 0.05;
/// Wall height, metres (the extrusion seen in a 3D view).
const WALL_HEIGHT_M: f64 = 0.3;
const ROBOT_COLOR: Color = rgba(0.95, 0.55, 0.05, 1.0);
const ROBOT_THICKNESS_M: f64 = 0.03;
const PATH_COLOR: Color = rgba(0.15, 0.45, 0.95, 1.0);
const PATH_THICKNESS_M: f64 = 0.03;

/// The static scene at log time `t`: walls (frame `world`) and the robot's outline (frame
/// `robot`, frame-locked so that it follows the robot).
pub(crate) fn world_update(scene: &SceneInfo, t: u64) -> SceneUpdate {
    let mut entities = Vec::new();
    if !scene.segments.is_empty() {
        let cubes = scene.segments.iter().map(|&[x1, y1, x2, y2]| wall(x1, y1, x2, y2)).collect();
        entities.push(SceneEntity {
            timestamp: Some(timestamp(t)),
            frame_id: FRAME_WORLD.to_owned(),
            id: "walls".to_owned(),
            cubes,
            ..SceneEntity::default()
        });
    }
    if scene.footprint.len() >= 2 {
        let points = scene.footprint.iter().map(|&[x, y]| point(x, y)).collect();
        entities.push(SceneEntity {
            timestamp: Some(timestamp(t)),
            frame_id: FRAME_ROBOT.to_owned(),
            id: "robot".to_owned(),
            frame_locked: true,
            lines: vec![line(LineType::LineLoop, points, ROBOT_THICKNESS_M, ROBOT_COLOR)],
            ..SceneEntity::default()
        });
    }
    SceneUpdate { deletions: Vec::new(), entities }
}

/// One wall segment as a box centred on it, long enough to close the corners it meets.
fn wall(x1: f64, y1: f64, x2: f64, y2: f64) -> CubePrimitive {
    let (dx, dy) = (x2 - x1, y2 - y1);
    CubePrimitive {
        pose: Some(planar_pose(0.5 * (x1 + x2), 0.5 * (y1 + y2), 0.5 * WALL_HEIGHT_M, dy.atan2(dx))),
        size: Some(vector(dx.hypot(dy) + WALL_THICKNESS_M, WALL_THICKNESS_M, WALL_HEIGHT_M)),
        color: Some(WALL_COLOR),
    }
}

/// The recent path at log time `t`: the positions as one `LINE_STRIP`, stored to 2⁻¹⁰ m.
pub(crate) fn path_update(positions: &VecDeque<[f64; 2]>, t: u64) -> SceneUpdate {
    let points = positions
        .iter()
        .map(|&[x, y]| point(quantize(x, DRAWING_STEPS_PER_M), quantize(y, DRAWING_STEPS_PER_M)))
        .collect();
    let entity = SceneEntity {
        timestamp: Some(timestamp(t)),
        frame_id: FRAME_WORLD.to_owned(),
        id: "path".to_owned(),
        lines: vec![line(LineType::LineStrip, points, PATH_THICKNESS_M, PATH_COLOR)],
        ..SceneEntity::default()
    };
    SceneUpdate { deletions: Vec::new(), entities: vec![entity] }
}

/// A line primitive of `kind` through `points`, `thickness` metres wide, in `color`.
pub(crate) fn line(kind: LineType, points: Vec<Point3>, thickness: f64, color: Color) -> LinePrimitive {
    LinePrimitive {
        r#type: kind as i32,
        pose: Some(identity_pose()),
        thickness,
        scale_invariant: false,
        points,
        color: Some(color),
        colors: Vec::new(),
        indices: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wall_is_a_box_along_its_segment() {
        let c = wall(1.0, 1.0, 1.0, 3.0);
        let pose = c.pose.expect("pose");
        let p = pose.position.expect("position");
        assert_eq!((p.x, p.y, p.z), (1.0, 2.0, 0.15), "centred, standing on the floor");
        let q = pose.orientation.expect("orientation");
        assert!((2.0 * q.z.atan2(q.w) - std::f64::consts::FRAC_PI_2).abs() < 1e-12, "turned along +y");
        let s = c.size.expect("size");
        assert_eq!((s.x, s.y, s.z), (2.05, 0.05, 0.3), "length + thickness, thickness, height");
    }
}
