//! Plain-data views of the simulator for the recorder and the plots.

use sonarq_record::{MoverOutline, SceneInfo, SonarInfo};
use sonarq_sim::{Env, MoverShape};

/// The world, footprint, sonar ring and movers of `env` as the recorder's `SceneInfo`.
pub fn scene_info(env: &Env) -> SceneInfo {
    let sonar = env.sonar().config();
    let rays = env.sonar().rays_per_sonar();
    SceneInfo {
        world_name: env.world().name().to_owned(),
        segments: env.world().segments().to_vec(),
        footprint: env.robot().outline().to_vec(),
        sonars: env
            .robot()
            .sonars()
            .iter()
            .map(|m| SonarInfo {
                x: m.x_m,
                y: m.y_m,
                heading_rad: m.heading_deg.to_radians(),
                beam_width_rad: if rays > 1 { sonar.beam_width_deg.to_radians() } else { 0.0 },
                rays,
                max_range_m: sonar.max_range_m,
            })
            .collect(),
        movers: env
            .world()
            .movers()
            .iter()
            .map(|m| match m.shape {
                MoverShape::Circle { radius } => MoverOutline::Circle { radius_m: radius },
                MoverShape::Box { size } => MoverOutline::Box { size_m: size },
            })
            .collect(),
    }
}
