//! Plain-data views of the simulator for the recorder and the plots.

use sonarq_record::{SceneInfo, SonarInfo};
use sonarq_sim::Env;

/// The world, footprint and sonar ring of `env` as the recorder's `SceneInfo`.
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
    }
}

/// Every ray of every sonar from the robot's current pose, noiseless, sonar-major, into `out`.
///
/// Within a cone, ray `j` of `n` points at `−beam/2 + j·beam/(n − 1)` from the sonar's heading
/// (right edge to left), the order `foxglove.LaserScan` expects; a lone ray points along it. A
/// ray with no echo within the maximum range is `f64::INFINITY`, the recorder's no-echo value.
pub fn ray_ranges(env: &Env, out: &mut Vec<f64>) {
    out.clear();
    let pose = env.pose();
    let rays = env.sonar().rays_per_sonar();
    let max = env.sonar().max_range_m();
    let beam = env.sonar().config().beam_width_deg.to_radians();
    for mount in env.robot().sonars() {
        let (ox, oy) = pose.transform_point(mount.x_m, mount.y_m);
        let heading = pose.theta + mount.heading_deg.to_radians();
        for j in 0..rays {
            let offset = if rays > 1 { -beam / 2.0 + beam * j as f64 / (rays - 1) as f64 } else { 0.0 };
            let (s, c) = (heading + offset).sin_cos();
            out.push(env.world().cast_ray([ox, oy], [c, s], max).unwrap_or(f64::INFINITY));
        }
    }
}
