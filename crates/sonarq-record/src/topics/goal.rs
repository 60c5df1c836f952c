//! `/goal`: the goal task's current goal as one `foxglove.SceneUpdate` entity in the world
//! frame — a flat green disc of the reach radius on the floor at the goal.

use foxglove::messages::{Color, CylinderPrimitive, SceneEntity, SceneUpdate};

use crate::error::{RecordError, Result};
use crate::input::GoalMarker;
use crate::topics::geometry::{planar_pose, rgba, timestamp, vector};
use crate::topics::world::FRAME_WORLD;

/// Goal colour: a green that differs from the walls, the robot, its path and the movers.
const GOAL_COLOR: Color = rgba(0.0, 0.65, 0.25, 0.6);
/// Height of the goal's disc, metres.
const GOAL_HEIGHT_M: f64 = 0.02;

/// Checks that `goal` is finite with a positive radius.
pub(crate) fn validate(goal: &GoalMarker) -> Result<()> {
    let [x, y] = goal.position_m;
    if !(x.is_finite() && y.is_finite()) {
        return Err(RecordError::input("GoalMarker::position_m", format!("[{x}, {y}] is not finite")));
    }
    if !(goal.radius_m.is_finite() && goal.radius_m > 0.0) {
        return Err(RecordError::input(
            "GoalMarker::radius_m",
            format!("{} must be finite and positive", goal.radius_m),
        ));
    }
    Ok(())
}

/// The goal at log time `t`.
pub(crate) fn goal_update(goal: &GoalMarker, t: u64) -> SceneUpdate {
    let [x, y] = goal.position_m;
    let d = 2.0 * goal.radius_m;
    let entity = SceneEntity {
        timestamp: Some(timestamp(t)),
        frame_id: FRAME_WORLD.to_owned(),
        id: "goal".to_owned(),
        cylinders: vec![CylinderPrimitive {
            pose: Some(planar_pose(x, y, 0.5 * GOAL_HEIGHT_M, 0.0)),
            size: Some(vector(d, d, GOAL_HEIGHT_M)),
            bottom_scale: 1.0,
            top_scale: 1.0,
            color: Some(GOAL_COLOR),
        }],
        ..SceneEntity::default()
    };
    SceneUpdate { deletions: Vec::new(), entities: vec![entity] }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_goal_is_a_disc_of_its_radius_at_its_position() {
        let u = goal_update(&GoalMarker { position_m: [2.5, -1.0], radius_m: 0.3 }, 9);
        let e = &u.entities[0];
        assert_eq!((e.id.as_str(), e.frame_id.as_str()), ("goal", "world"));
        let c = e.cylinders[0];
        assert_eq!(c.pose.and_then(|p| p.position).map(|p| (p.x, p.y)), Some((2.5, -1.0)));
        assert_eq!(c.size.map(|s| (s.x, s.y)), Some((0.6, 0.6)), "the diameter");
    }

    #[test]
    fn a_bad_marker_is_named() {
        let nan = GoalMarker { position_m: [f64::NAN, 0.0], radius_m: 0.3 };
        assert!(validate(&nan).unwrap_err().to_string().contains("position_m"));
        let flat = GoalMarker { position_m: [0.0, 0.0], radius_m: 0.0 };
        assert!(validate(&flat).unwrap_err().to_string().contains("radius_m"));
    }
}
