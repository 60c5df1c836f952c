//! `/movers`: the moving obstacles where they are after each recorded step, as one
//! `foxglove.SceneUpdate` entity in the world frame — a violet cylinder per circle and a violet
//! box per (axis-aligned) box, as tall as the walls are.

use foxglove::messages::{Color, CubePrimitive, CylinderPrimitive, SceneEntity, SceneUpdate};

use crate::input::MoverOutline;
use crate::topics::geometry::{DRAWING_STEPS_PER_M, planar_pose, quantize, rgba, timestamp, vector};
use crate::topics::world::FRAME_WORLD;

/// Mover colour: a violet that differs from the walls, the robot and its path.
const MOVER_COLOR: Color = rgba(0.6, 0.3, 0.85, 0.9);
/// Mover height, metres (the walls' extrusion height).
const MOVER_HEIGHT_M: f64 = 0.3;

/// The movers of `outlines` centred at `centres` (the same order; centres stored to 2⁻¹⁰ m) at
/// log time `t`.
pub(crate) fn movers_update(outlines: &[MoverOutline], centres: &[[f64; 2]], t: u64) -> SceneUpdate {
    let mut entity = SceneEntity {
        timestamp: Some(timestamp(t)),
        frame_id: FRAME_WORLD.to_owned(),
        id: "movers".to_owned(),
        ..SceneEntity::default()
    };
    for (outline, c) in outlines.iter().zip(centres) {
        let (x, y) = (quantize(c[0], DRAWING_STEPS_PER_M), quantize(c[1], DRAWING_STEPS_PER_M));
        let pose = Some(planar_pose(x, y, 0.5 * MOVER_HEIGHT_M, 0.0));
        match *outline {
            MoverOutline::Circle { radius_m } => entity.cylinders.push(CylinderPrimitive {
                pose,
                size: Some(vector(2.0 * radius_m, 2.0 * radius_m, MOVER_HEIGHT_M)),
                bottom_scale: 1.0,
                top_scale: 1.0,
                color: Some(MOVER_COLOR),
            }),
            MoverOutline::Box { size_m } => entity.cubes.push(CubePrimitive {
                pose,
                size: Some(vector(size_m[0], size_m[1], MOVER_HEIGHT_M)),
                color: Some(MOVER_COLOR),
            }),
        }
    }
    SceneUpdate { deletions: Vec::new(), entities: vec![entity] }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circles_become_cylinders_and_boxes_cubes_at_their_centres() {
        let outlines = [MoverOutline::Circle { radius_m: 0.3 }, MoverOutline::Box { size_m: [0.6, 0.4] }];
        let u = movers_update(&outlines, &[[1.0, 2.0], [3.5, -1.0]], 7);
        let e = &u.entities[0];
        assert_eq!((e.id.as_str(), e.frame_id.as_str()), ("movers", "world"));
        let cyl = e.cylinders[0];
        let p = cyl.pose.and_then(|p| p.position).expect("position");
        assert_eq!((p.x, p.y), (1.0, 2.0));
        assert_eq!(cyl.size.map(|s| (s.x, s.y)), Some((0.6, 0.6)), "the diameter");
        let cube = e.cubes[0];
        assert_eq!(cube.size.map(|s| (s.x, s.y)), Some((0.6, 0.4)));
        assert_eq!(cube.pose.and_then(|p| p.position).map(|p| (p.x, p.y)), Some((3.5, -1.0)));
    }
}
