//! `/robots`: the other robots of a run of several (`train --robots K`). Robot 0 is the log's
//! `robot` frame with its sonars and agent; robot `i` ≥ 1 is frame `robot_<i>`, moved on `/tf`
//! every recorded step, and drawn by one frame-locked outline entity each on `/robots`.

use foxglove::messages::line_primitive::Type as LineType;
use foxglove::messages::{Color, SceneEntity, SceneUpdate};

use crate::topics::geometry::{point, rgba, timestamp};
use crate::topics::world::line;

/// The other robots' outline colour: a teal that differs from robot 0's orange.
const OTHER_ROBOT_COLOR: Color = rgba(0.1, 0.65, 0.6, 1.0);
const OTHER_ROBOT_THICKNESS_M: f64 = 0.03;

/// The body frame of robot `i` ≥ 1 of a run of several robots (`robot_1`, `robot_2`, ...).
pub fn robot_frame(i: usize) -> String {
    format!("robot_{i}")
}

/// The outlines of robots `1..=others` at log time `t`, each in its own frame (frame-locked, so
/// each follows its robot's `/tf`); `footprint` is the robot's outline in its body frame.
pub(crate) fn robots_update(footprint: &[[f64; 2]], others: usize, t: u64) -> SceneUpdate {
    let entities = (1..=others)
        .map(|i| SceneEntity {
            timestamp: Some(timestamp(t)),
            frame_id: robot_frame(i),
            id: robot_frame(i),
            frame_locked: true,
            lines: vec![line(
                LineType::LineLoop,
                footprint.iter().map(|&[x, y]| point(x, y)).collect(),
                OTHER_ROBOT_THICKNESS_M,
                OTHER_ROBOT_COLOR,
            )],
            ..SceneEntity::default()
        })
        .collect();
    SceneUpdate { deletions: Vec::new(), entities }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_other_robot_is_an_outline_locked_to_its_own_frame() {
        let square = [[0.2, 0.2], [-0.2, 0.2], [-0.2, -0.2], [0.2, -0.2]];
        let u = robots_update(&square, 2, 5);
        let ids: Vec<(&str, &str, bool)> =
            u.entities.iter().map(|e| (e.id.as_str(), e.frame_id.as_str(), e.frame_locked)).collect();
        assert_eq!(ids, [("robot_1", "robot_1", true), ("robot_2", "robot_2", true)]);
        assert_eq!(u.entities[0].lines[0].points.len(), 4, "the footprint's corners");
    }
}
