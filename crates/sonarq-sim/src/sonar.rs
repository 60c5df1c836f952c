//! Sonar: each transducer is a cone sampled by a few rays cast through rapier's query
//! pipeline, reduced to one reading, with optional Stage-style noise and dropouts.

use rand::{Rng, RngExt};
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError};
use crate::narrow::RaySet;
use crate::pose::Pose;
use crate::robot::Robot;
use crate::world::World;

/// How a cone's ray distances become one reading.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reduction {
    /// The nearest echo over the cone's rays (default).
    #[default]
    Nearest,
    /// The centre ray only (the cone's other rays are not cast).
    Single,
    /// The mean of the rays' distances (a ray with no echo counts as max range).
    Mean,
}

/// How sonar rays are cast.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Caster {
    /// Default: the beam-parallel scan — rapier's BVH gathers the obstacle parts within reach
    /// once per reading, then every ray is tested against their exact (f64) boundaries in one
    /// vectorisable loop.
    #[default]
    Scan,
    /// One `QueryPipeline::cast_ray` per ray (f32). Same readings to ~1e-6 m, several times
    /// slower.
    QueryPipeline,
}

/// Sonar parameters. Noise follows Stage's ranger model: a reading `r` becomes
/// `r + N(0, range_noise_const_m) + r·N(0, range_noise_proportional)`, and each ray's heading
/// gets `N(0, angle_noise_deg)`; with probability `dropout_prob` a sonar hears no echo and
/// reads max range. Readings are clamped to `[0, max_range_m]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SonarConfig {
    /// Rays per cone, spread evenly across it edge to edge (1 = the centre ray). Default 5.
    pub rays: usize,
    /// Full cone width in degrees. Default 15.
    pub beam_width_deg: f64,
    /// Maximum range in metres; no echo reads this. Default 5.
    pub max_range_m: f64,
    /// How the rays of one cone are reduced. Default `nearest`.
    pub reduction: Reduction,
    /// Constant range-noise standard deviation in metres. Default 0.
    pub range_noise_const_m: f64,
    /// Range-noise standard deviation proportional to the range (dimensionless). Default 0.
    pub range_noise_proportional: f64,
    /// Standard deviation of each ray's heading, in degrees. Default 0.
    pub angle_noise_deg: f64,
    /// Probability that a sonar hears no echo on a reading (reads max range). Default 0.
    pub dropout_prob: f64,
    /// How rays are cast. Default `scan`.
    pub caster: Caster,
}

impl Default for SonarConfig {
    fn default() -> Self {
        Self {
            rays: 5,
            beam_width_deg: 15.0,
            max_range_m: 5.0,
            reduction: Reduction::Nearest,
            range_noise_const_m: 0.0,
            range_noise_proportional: 0.0,
            angle_noise_deg: 0.0,
            dropout_prob: 0.0,
            caster: Caster::Scan,
        }
    }
}

/// Most rays one cone may have.
pub const MAX_RAYS_PER_SONAR: usize = 64;

impl SonarConfig {
    /// One ray per sonar along its heading, otherwise the defaults.
    pub fn single_ray() -> Self {
        Self { rays: 1, reduction: Reduction::Single, ..Self::default() }
    }

    /// Checks every field, naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        if !(1..=MAX_RAYS_PER_SONAR).contains(&self.rays) {
            return Err(SimError::config(
                "sonar.rays",
                self.rays,
                format!("must be between 1 and {MAX_RAYS_PER_SONAR}"),
            ));
        }
        let checks: [(&str, f64, bool, &str); 6] = [
            (
                "sonar.beam_width_deg",
                self.beam_width_deg,
                (0.0..=180.0).contains(&self.beam_width_deg),
                "must be within [0, 180]",
            ),
            (
                "sonar.max_range_m",
                self.max_range_m,
                self.max_range_m > 0.0 && self.max_range_m <= 1.0e4,
                "must be positive (at most 10 km)",
            ),
            (
                "sonar.range_noise_const_m",
                self.range_noise_const_m,
                self.range_noise_const_m >= 0.0,
                "must be non-negative",
            ),
            (
                "sonar.range_noise_proportional",
                self.range_noise_proportional,
                self.range_noise_proportional >= 0.0,
                "must be non-negative",
            ),
            (
                "sonar.angle_noise_deg",
                self.angle_noise_deg,
                self.angle_noise_deg >= 0.0,
                "must be non-negative",
            ),
            (
                "sonar.dropout_prob",
                self.dropout_prob,
                (0.0..=1.0).contains(&self.dropout_prob),
                "must be a probability in [0, 1]",
            ),
        ];
        for (field, value, ok, reason) in checks {
            if !(value.is_finite() && ok) {
                return Err(SimError::config(field, value, reason));
            }
        }
        Ok(())
    }
}

/// A robot's sonar ring, precomputed for casting: transducer positions and ray directions in
/// the robot frame. Sensing allocates nothing.
#[derive(Debug, Clone)]
pub struct SonarArray {
    origins: Vec<[f64; 2]>,
    /// Whether each transducer lies outside the footprint (it may then sit inside an obstacle).
    exposed: Vec<bool>,
    /// The largest distance of a transducer from the robot origin.
    mount_reach_m: f64,
    dirs: Vec<[f64; 2]>,
    scratch: RaySet,
    /// Every ray's world-frame direction in the current reading (sonar by sonar, as `dirs`),
    /// and one cone's distances: reused across readings.
    fan: Vec<[f64; 2]>,
    dist: Vec<f64>,
    rays_per_sonar: usize,
    config: SonarConfig,
    angle_noise_rad: f64,
    noisy: bool,
}

impl SonarArray {
    /// Builds the ring of `robot`'s sonars with `config` (validated here).
    pub fn new(robot: &Robot, config: &SonarConfig) -> Result<Self> {
        config.validate()?;
        let rays = if config.reduction == Reduction::Single { 1 } else { config.rays };
        let width = config.beam_width_deg.to_radians();
        let offsets: Vec<f64> = if rays == 1 {
            vec![0.0]
        } else {
            (0..rays).map(|k| -width / 2.0 + width * k as f64 / (rays - 1) as f64).collect()
        };
        let mut origins = Vec::with_capacity(robot.num_sonars());
        let exposed = robot.sonars().iter().map(|m| !robot.contains_local(m.x_m, m.y_m)).collect();
        let mount_reach_m = robot.sonars().iter().map(|m| m.x_m.hypot(m.y_m)).fold(0.0, f64::max);
        let mut dirs = Vec::with_capacity(robot.num_sonars() * rays);
        for m in robot.sonars() {
            origins.push([m.x_m, m.y_m]);
            let h = m.heading_deg.to_radians();
            for o in &offsets {
                let (s, c) = (h + o).sin_cos();
                dirs.push([c, s]);
            }
        }
        Ok(Self {
            origins,
            exposed,
            mount_reach_m,
            dirs,
            scratch: RaySet::default(),
            fan: vec![[0.0; 2]; robot.num_sonars() * rays],
            dist: vec![0.0; rays],
            rays_per_sonar: rays,
            config: config.clone(),
            angle_noise_rad: config.angle_noise_deg.to_radians(),
            noisy: config.range_noise_const_m > 0.0
                || config.range_noise_proportional > 0.0
                || config.angle_noise_deg > 0.0
                || config.dropout_prob > 0.0,
        })
    }

    /// Number of sonars (readings per sense).
    pub fn len(&self) -> usize {
        self.origins.len()
    }

    /// Whether the ring has no sonar (never true for a validated robot).
    pub fn is_empty(&self) -> bool {
        self.origins.is_empty()
    }

    /// Rays cast per sonar.
    pub fn rays_per_sonar(&self) -> usize {
        self.rays_per_sonar
    }

    /// The configuration.
    pub fn config(&self) -> &SonarConfig {
        &self.config
    }

    /// Maximum range in metres.
    pub fn max_range_m(&self) -> f64 {
        self.config.max_range_m
    }

    /// Senses from `pose`, with the configured noise drawn from `rng`, into `out` (one reading
    /// per sonar, in metres; `out` shorter than the ring gets only its first readings).
    pub fn sense<R: Rng + ?Sized>(&mut self, world: &World, pose: Pose, rng: &mut R, out: &mut [f64]) {
        if self.noisy {
            self.sense_inner(world, pose, Some(rng), out);
        } else {
            self.sense_inner::<R>(world, pose, None, out);
        }
    }

    /// Senses from `pose` with no noise and no dropouts.
    pub fn sense_exact(&mut self, world: &World, pose: Pose, out: &mut [f64]) {
        self.sense_inner::<rand_chacha::ChaCha8Rng>(world, pose, None, out);
    }

    fn sense_inner<R: Rng + ?Sized>(
        &mut self,
        world: &World,
        pose: Pose,
        mut rng: Option<&mut R>,
        out: &mut [f64],
    ) {
        let max = self.config.max_range_m;
        let (s, c) = pose.theta.sin_cos();
        let k = self.rays_per_sonar;
        let set = match self.config.caster {
            Caster::Scan => {
                Some(world.ray_set([pose.x, pose.y], max + self.mount_reach_m, &mut self.scratch))
            }
            Caster::QueryPipeline => None,
        };
        // Every ray into the world frame at once (one tight loop), noise added per cone below.
        for (f, d) in self.fan.iter_mut().zip(&self.dirs) {
            *f = [c * d[0] - s * d[1], s * d[0] + c * d[1]];
        }
        for (((origin, &exposed), fan), reading) in
            self.origins.iter().zip(&self.exposed).zip(self.fan.chunks_exact_mut(k)).zip(out.iter_mut())
        {
            let o = [pose.x + c * origin[0] - s * origin[1], pose.y + s * origin[0] + c * origin[1]];
            // A transducer mounted outside the footprint may sit inside an obstacle: echo at 0.
            let buried = exposed && set.is_some() && world.point_in_solid(o);
            if let Some(rng) = rng.as_deref_mut()
                && self.angle_noise_rad > 0.0
            {
                for f in fan.iter_mut() {
                    let z: f64 = rng.sample(StandardNormal);
                    let (ns, nc) = (z * self.angle_noise_rad).sin_cos();
                    *f = [nc * f[0] - ns * f[1], ns * f[0] + nc * f[1]];
                }
            }
            let (fan, dist) = (&*fan, &mut self.dist[..k]);
            match set {
                _ if buried => dist.fill(0.0),
                Some(set) => set.cast_fan(o, fan, max, dist),
                None => {
                    for (slot, d) in dist.iter_mut().zip(fan) {
                        *slot = world.cast_unit_ray(o, *d, max).unwrap_or(max);
                    }
                }
            }
            let mut r = match self.config.reduction {
                Reduction::Nearest | Reduction::Single => dist.iter().copied().fold(max, f64::min),
                Reduction::Mean => dist.iter().sum::<f64>() / k as f64,
            };
            if let Some(rng) = rng.as_deref_mut() {
                if self.config.dropout_prob > 0.0 && rng.random_bool(self.config.dropout_prob) {
                    r = max;
                } else {
                    let r0 = r;
                    if self.config.range_noise_const_m > 0.0 {
                        let z: f64 = rng.sample(StandardNormal);
                        r += z * self.config.range_noise_const_m;
                    }
                    if self.config.range_noise_proportional > 0.0 {
                        let z: f64 = rng.sample(StandardNormal);
                        r += r0 * z * self.config.range_noise_proportional;
                    }
                }
            }
            *reading = r.clamp(0.0, max);
        }
    }
}
