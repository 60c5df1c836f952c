//! The default sonar caster (the beam-parallel scan) against parry's own ray casts in double
//! precision, built here from the world's obstacle list: every reading within 1e-4 m (issue 8).
//!
//! The f32 `query_pipeline` caster is compared in `sonar_readings.rs`; f32 alone cannot meet
//! 1e-4 m at grazing incidence, so this test uses `parry2d-f64`, the same library in f64.

mod common;

use parry2d_f64::math::{Pose as Iso, Vector};
use parry2d_f64::query::{Ray, RayCast};
use parry2d_f64::shape::{Ball, Cuboid, Segment};
use rand::SeedableRng;
use sonarq_sim::{ChaCha8Rng, Obstacle, Pose, Robot, RobotConfig, SonarArray, SonarConfig, World};

/// One obstacle as parry f64 shapes: solid pieces (a ray starting inside reads 0) and boundary
/// segments, plus the polygon rings whose inside is solid.
#[derive(Default)]
struct Reference {
    solids: Vec<(Iso, Box<dyn RayCast>)>,
    segments: Vec<Segment>,
    solid_rings: Vec<Vec<[f64; 2]>>,
}

fn v(p: [f64; 2]) -> Vector {
    Vector::new(p[0], p[1])
}

impl Reference {
    fn new(world: &World) -> Self {
        let mut r = Self::default();
        for obstacle in world.obstacles() {
            match obstacle {
                Obstacle::Wall { points, closed } => {
                    r.segments.extend(points.windows(2).map(|w| Segment::new(v(w[0]), v(w[1]))));
                    if *closed && points.len() > 2 {
                        r.segments.push(Segment::new(v(points[points.len() - 1]), v(points[0])));
                    }
                }
                Obstacle::Box { center, size, angle_deg } => r.solids.push((
                    Iso::new(v(*center), angle_deg.to_radians()),
                    Box::new(Cuboid::new(Vector::new(size[0] / 2.0, size[1] / 2.0))),
                )),
                Obstacle::Circle { center, radius } => {
                    r.solids.push((Iso::new(v(*center), 0.0), Box::new(Ball::new(*radius))));
                }
                Obstacle::Polygon { points } => {
                    let n = points.len();
                    r.segments.extend((0..n).map(|i| Segment::new(v(points[i]), v(points[(i + 1) % n]))));
                    r.solid_rings.push(points.clone());
                }
            }
        }
        r
    }

    /// Even-odd test: is `p` inside one of the solid polygons?
    fn inside_polygon(&self, p: [f64; 2]) -> bool {
        self.solid_rings.iter().any(|ring| {
            let mut inside = false;
            for i in 0..ring.len() {
                let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
                if (a[1] > p[1]) != (b[1] > p[1])
                    && p[0] < a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
                {
                    inside = !inside;
                }
            }
            inside
        })
    }

    /// Distance along the unit direction `dir` from `origin` to the first obstacle, up to `max`.
    fn cast(&self, origin: [f64; 2], dir: [f64; 2], max: f64) -> f64 {
        if self.inside_polygon(origin) {
            return 0.0;
        }
        let ray = Ray::new(v(origin), v(dir));
        let solids = self.solids.iter().filter_map(|(iso, s)| s.cast_ray(iso, &ray, max, true));
        let segments = self.segments.iter().filter_map(|s| s.cast_ray(&Iso::IDENTITY, &ray, max, true));
        solids.chain(segments).fold(max, f64::min)
    }

    /// The nearest-echo reading of a cone of `rays` rays `width` radians wide.
    fn reading(&self, origin: [f64; 2], heading: f64, width: f64, rays: usize, max: f64) -> f64 {
        (0..rays)
            .map(|k| {
                let a = if rays == 1 {
                    heading
                } else {
                    heading - width / 2.0 + width * k as f64 / (rays - 1) as f64
                };
                self.cast(origin, [a.cos(), a.sin()], max)
            })
            .fold(max, f64::min)
            .clamp(0.0, max)
    }
}

/// A room with a solid concave polygon and a rotated box, so that every obstacle kind is met.
fn polygon_room() -> World {
    let room = [[0.0, 0.0], [8.0, 0.0], [8.0, 6.0], [0.0, 6.0]];
    World::new(
        "polygons",
        vec![
            Obstacle::Wall { points: room.to_vec(), closed: true },
            Obstacle::Polygon {
                points: vec![[5.0, 1.0], [7.0, 1.0], [7.0, 3.0], [6.2, 3.0], [6.2, 1.8], [5.0, 1.8]],
            },
            Obstacle::Polygon { points: vec![[1.0, 4.0], [2.5, 4.2], [1.6, 5.3]] },
            Obstacle::Box { center: [3.0, 2.0], size: [0.8, 0.3], angle_deg: 33.0 },
            Obstacle::Circle { center: [5.5, 4.5], radius: 0.35 },
        ],
        None,
    )
    .expect("valid world")
}

fn check(world: &World, label: &str) -> (f64, usize) {
    let reference = Reference::new(world);
    let config = SonarConfig::default();
    let (width, rays, max) = (config.beam_width_deg.to_radians(), config.rays, config.max_range_m);
    let (mut worst, mut readings) = (0.0_f64, 0);
    for preset in ["p2dx", "disc"] {
        let robot = Robot::new(&RobotConfig::preset(preset).expect("preset")).expect("robot");
        let mut sonars = SonarArray::new(&robot, &config).expect("sonars");
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        let mut got = vec![0.0; robot.num_sonars()];
        for _ in 0..300 {
            let pose: Pose = world.random_free_pose(&mut rng, &robot, 0.0).expect("free pose");
            sonars.sense_exact(world, pose, &mut got);
            let (s, c) = pose.theta.sin_cos();
            for (mount, &reading) in robot.sonars().iter().zip(&got) {
                let o = [pose.x + c * mount.x_m - s * mount.y_m, pose.y + s * mount.x_m + c * mount.y_m];
                let heading = pose.theta + mount.heading_deg.to_radians();
                let expected = reference.reading(o, heading, width, rays, max);
                let error = (reading - expected).abs();
                assert!(
                    error < 1e-4,
                    "{label} {preset} at {pose:?}: sonar at {o:?} heading {heading} reads {reading}, parry f64 {expected}"
                );
                worst = worst.max(error);
                readings += 1;
            }
        }
    }
    (worst, readings)
}

#[test]
fn the_scan_agrees_with_parry_in_f64_on_every_shipped_world_to_1e_4() {
    for path in common::shipped_worlds() {
        let world = World::load(&path).expect("loads");
        let (worst, n) = check(&world, &path.display().to_string());
        eprintln!("{}: worst difference {worst:.2e} m over {n} readings", path.display());
    }
}

#[test]
fn the_scan_agrees_with_parry_in_f64_around_polygons_boxes_and_circles() {
    let (worst, n) = check(&polygon_room(), "polygon room");
    eprintln!("polygon room: worst difference {worst:.2e} m over {n} readings");
}
