//! Sonar: each transducer is a cone sampled by a few rays cast through rapier's query
//! pipeline, reduced to one reading, with optional Stage-style noise and dropouts.

use rand::{Rng, RngExt};
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use crate::dynamic::Dynamic;
use crate::error::{Lower, Result, SimError, check_within};
use crate::narrow::{self, RaySet};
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
    /// vectorisable loop. A scene of more than 512 edges (a grid map) casts each ray through a
    /// uniform grid of its edges instead, cell by cell in ray order, with the same arithmetic.
    #[default]
    Scan,
    /// One `QueryPipeline::cast_ray` per ray (f32). Same readings to ~1e-6 m, several times
    /// slower.
    QueryPipeline,
}

/// Sonar parameters. Noise follows Stage's ranger model: each ray's heading gets
/// `N(0, angle_noise_deg)`; a cone's reading `r` (the reduction of its rays) is shifted by
/// `N(0, range_noise_const_m) + r·N(0, range_noise_proportional)`, and so is every echo of the
/// cone (a ray with no echo stays without one, so a sonar that hears nothing reads max range);
/// with probability `dropout_prob` a sonar hears no echo at all and reads max range. Readings are
/// clamped to `[0, max_range_m]`. See [`SonarArray::sensed_rays`] for the exact rule.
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

/// Largest accepted `max_range_m`, in metres.
pub const MAX_RANGE_M: f64 = 1.0e4;

/// Largest accepted `angle_noise_deg` (the standard deviation of a ray's heading), in degrees.
pub const MAX_ANGLE_NOISE_DEG: f64 = 45.0;

/// Largest accepted `range_noise_const_m`, in metres.
pub const MAX_RANGE_NOISE_CONST_M: f64 = 10.0;

/// Largest accepted `range_noise_proportional` (dimensionless).
pub const MAX_RANGE_NOISE_PROPORTIONAL: f64 = 10.0;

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
        let c = Lower::Closed;
        check_within("sonar.beam_width_deg", self.beam_width_deg, (0.0, c), 180.0)?;
        check_within("sonar.max_range_m", self.max_range_m, (0.0, Lower::Open), MAX_RANGE_M)?;
        check_within(
            "sonar.range_noise_const_m",
            self.range_noise_const_m,
            (0.0, c),
            MAX_RANGE_NOISE_CONST_M,
        )?;
        check_within(
            "sonar.range_noise_proportional",
            self.range_noise_proportional,
            (0.0, c),
            MAX_RANGE_NOISE_PROPORTIONAL,
        )?;
        check_within("sonar.angle_noise_deg", self.angle_noise_deg, (0.0, c), MAX_ANGLE_NOISE_DEG)?;
        check_within("sonar.dropout_prob", self.dropout_prob, (0.0, c), 1.0)
    }
}

/// A robot's sonar ring, precomputed for casting: transducer positions and ray directions in
/// the robot frame. Sensing allocates nothing; the rays of the latest reading are kept
/// ([`SonarArray::sensed_rays`]).
#[derive(Debug, Clone)]
pub struct SonarArray {
    /// Every transducer's position in the robot frame, and whether it lies outside the footprint
    /// (it may then sit inside an obstacle).
    origins: Vec<([f64; 2], bool)>,
    /// The largest distance of a transducer from the robot origin.
    mount_reach_m: f64,
    dirs: Vec<[f64; 2]>,
    scratch: RaySet,
    /// The dynamic parts within the ring's reach in the current reading (indices): reused.
    near: Vec<usize>,
    /// Every ray's world-frame direction in the current reading (sonar by sonar, as `dirs`):
    /// reused across readings.
    fan: Vec<[f64; 2]>,
    /// Every ray's distance as sensed in the latest reading, sonar by sonar, as `dirs`.
    rays: Vec<f64>,
    rays_per_sonar: usize,
    config: SonarConfig,
    angle_noise_rad: f64,
    noisy: bool,
    /// The SIMD instruction set detected at run time.
    arch: pulp::Arch,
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
        let mount_reach_m = robot.sonars().iter().map(|m| m.x_m.hypot(m.y_m)).fold(0.0, f64::max);
        let mut dirs = Vec::with_capacity(robot.num_sonars() * rays);
        for m in robot.sonars() {
            origins.push(([m.x_m, m.y_m], !robot.contains_local(m.x_m, m.y_m)));
            let h = m.heading_deg.to_radians();
            for o in &offsets {
                let (s, c) = (h + o).sin_cos();
                dirs.push([c, s]);
            }
        }
        Ok(Self {
            origins,
            mount_reach_m,
            dirs,
            scratch: RaySet::default(),
            near: Vec::new(),
            fan: vec![[0.0; 2]; robot.num_sonars() * rays],
            rays: vec![f64::INFINITY; robot.num_sonars() * rays],
            rays_per_sonar: rays,
            config: config.clone(),
            angle_noise_rad: config.angle_noise_deg.to_radians(),
            noisy: config.range_noise_const_m > 0.0
                || config.range_noise_proportional > 0.0
                || config.angle_noise_deg > 0.0
                || config.dropout_prob > 0.0,
            arch: pulp::Arch::new(),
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

    /// Rays cast per sonar (1 for `reduction = "single"`, else `rays`).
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

    /// Every ray's distance in metres as sensed by the latest [`Self::sense`] (or
    /// [`Self::sense_exact`]), sonar-major: sonar `i`'s rays are
    /// `sensed_rays()[i * rays_per_sonar()..][..rays_per_sonar()]`. Within a cone of `n` rays,
    /// ray `j` points at `−beam/2 + j·beam/(n − 1)` from the sonar's axis (right edge to left);
    /// a lone ray (`n = 1`, always for `single`) along the axis.
    ///
    /// These are the rays the reading was made from, as the sonar sensed them:
    /// - cast along the heading the angle noise gave each of them;
    /// - `f64::INFINITY` for a ray with no echo within max range, and for every ray of a sonar
    ///   that dropped out; 0 for every ray of a transducer buried in an obstacle;
    /// - shifted by the cone's range-noise offset: the noiseless reading `r` (the reduction of
    ///   the unshifted rays) becomes `r' = r + N(0, range_noise_const_m) + r·N(0,
    ///   range_noise_proportional)`, and every finite ray is shifted by `r' − r`.
    ///
    /// The rule that turns them into the reading the agent got, exactly (bit for bit): read each
    /// infinite ray as max range, reduce the cone (`nearest` / `single`: the least ray, or max
    /// range if that is less; `mean`: the mean, summing in ray order), then clamp to
    /// `[0, max_range_m]`.
    pub fn sensed_rays(&self) -> &[f64] {
        &self.rays
    }

    /// Overwrites the rays of the latest reading (a restored `EnvState`); the
    /// caller checked that `rays` has one value per ray.
    pub(crate) fn set_sensed_rays(&mut self, rays: &[f64]) {
        self.rays.copy_from_slice(rays);
    }

    /// Senses from `pose`, with the configured noise drawn from `rng`, into `out` (one reading
    /// per sonar, in metres; `out` shorter than the ring gets only its first readings).
    pub fn sense<R: Rng + ?Sized>(&mut self, world: &World, pose: Pose, rng: &mut R, out: &mut [f64]) {
        self.sense_among((world, None), pose, rng, out);
    }

    /// [`Self::sense`] among the static world and, when there are any, the moving parts of
    /// `dynamic` (each ray stops at the nearer of the two; a transducer inside a moving part
    /// reads 0).
    pub(crate) fn sense_among<R: Rng + ?Sized>(
        &mut self,
        around: (&World, Option<&Dynamic>),
        pose: Pose,
        rng: &mut R,
        out: &mut [f64],
    ) {
        if self.noisy {
            self.sense_inner(around, pose, Some(rng), out);
        } else {
            self.sense_inner::<R>(around, pose, None, out);
        }
    }

    /// Senses from `pose` with no noise and no dropouts.
    pub fn sense_exact(&mut self, world: &World, pose: Pose, out: &mut [f64]) {
        self.sense_exact_among((world, None), pose, out);
    }

    /// [`Self::sense_exact`] among static and moving obstacles (as [`Self::sense_among`]).
    pub(crate) fn sense_exact_among(
        &mut self,
        around: (&World, Option<&Dynamic>),
        pose: Pose,
        out: &mut [f64],
    ) {
        self.sense_inner::<rand_chacha::ChaCha8Rng>(around, pose, None, out);
    }

    fn sense_inner<R: Rng + ?Sized>(
        &mut self,
        (world, dynamic): (&World, Option<&Dynamic>),
        pose: Pose,
        mut rng: Option<&mut R>,
        out: &mut [f64],
    ) {
        let max = self.config.max_range_m;
        let reduction = self.config.reduction;
        let (s, c) = pose.theta.sin_cos();
        let k = self.rays_per_sonar;
        let scene = world.scene();
        let set = match self.config.caster {
            Caster::Scan => {
                Some(scene.ray_set([pose.x, pose.y], max + self.mount_reach_m, &mut self.scratch))
            }
            Caster::QueryPipeline => None,
        };
        // Only the moving parts that meet the box of every transducer's reach can stop a ray
        // (every hit is at most `max` away) or hold a transducer (slack far above rounding).
        if let Some(d) = dynamic {
            let reach = max + self.mount_reach_m + NEAR_SLACK_M;
            d.near([[pose.x - reach, pose.y - reach], [pose.x + reach, pose.y + reach]], &mut self.near);
        }
        let near = &self.near;
        // Every ray into the world frame at once (one tight loop), noise added per cone below.
        for (f, d) in self.fan.iter_mut().zip(&self.dirs) {
            *f = [c * d[0] - s * d[1], s * d[0] + c * d[1]];
        }
        for (((&(origin, exposed), fan), rays), reading) in self
            .origins
            .iter()
            .zip(self.fan.chunks_exact_mut(k))
            .zip(self.rays.chunks_exact_mut(k))
            .zip(out.iter_mut())
        {
            let o = [pose.x + c * origin[0] - s * origin[1], pose.y + s * origin[0] + c * origin[1]];
            // A transducer mounted outside the footprint may sit inside an obstacle: echo at 0.
            let buried = (exposed && set.is_some() && scene.point_in_solid(o))
                || dynamic.is_some_and(|d| d.contains_among(near.iter().copied(), o));
            if let Some(rng) = rng.as_deref_mut()
                && self.angle_noise_rad > 0.0
            {
                for f in fan.iter_mut() {
                    let z: f64 = rng.sample(StandardNormal);
                    let (ns, nc) = (z * self.angle_noise_rad).sin_cos();
                    *f = [nc * f[0] - ns * f[1], ns * f[0] + nc * f[1]];
                }
            }
            // Cast: `max` for no echo (every hit is nearer), turned into infinity below.
            let fan = &*fan;
            match set {
                _ if buried => rays.fill(0.0),
                Some(set) => set.cast_fan(o, fan, max, rays),
                None => {
                    for (slot, d) in rays.iter_mut().zip(fan) {
                        *slot = scene.cast_unit_ray(o, *d, max).unwrap_or(max);
                    }
                }
            }
            if let Some(d) = dynamic
                && !buried
            {
                d.lower_fan_among(near.iter().copied(), o, fan, max, rays);
            }
            if let Some(rng) = rng.as_deref_mut() {
                narrow::no_echo_to_infinity(self.arch, rays, max);
                if self.config.dropout_prob > 0.0 && rng.random_bool(self.config.dropout_prob) {
                    rays.fill(f64::INFINITY);
                } else {
                    shift_by_range_noise(&self.config, rng, rays);
                }
            }
            // (`max` and infinity reduce alike.)
            *reading = reduce(rays, reduction, max).clamp(0.0, max);
        }
        if rng.is_none() {
            // Noiseless, every ray at `max` has no echo: all of them at once, in one vectorised
            // pass (a select per ray in the scan cost 2 % of an env step's instructions).
            narrow::no_echo_to_infinity(self.arch, &mut self.rays, max);
        }
    }
}

/// Slack of the box of moving parts a reading considers, metres (see `sense_inner`).
const NEAR_SLACK_M: f64 = 1e-6;

/// Shifts every finite ray of a cone by its range-noise offset under `config`, drawn from `rng`
/// (see [`SonarArray::sensed_rays`]).
fn shift_by_range_noise<R: Rng + ?Sized>(config: &SonarConfig, rng: &mut R, rays: &mut [f64]) {
    let (sigma, proportional) = (config.range_noise_const_m, config.range_noise_proportional);
    if sigma == 0.0 && proportional == 0.0 {
        return;
    }
    let r0 = reduce(rays, config.reduction, config.max_range_m);
    let mut r = r0;
    if sigma > 0.0 {
        let z: f64 = rng.sample(StandardNormal);
        r += z * sigma;
    }
    if proportional > 0.0 {
        let z: f64 = rng.sample(StandardNormal);
        r += r0 * z * proportional;
    }
    let offset = r - r0;
    for ray in rays.iter_mut() {
        *ray += offset;
    }
}

/// A cone's rays reduced to one (unclamped) reading: each infinite ray read as `max`, then the
/// least of them and `max` (`nearest`, `single`: an infinite ray cannot be the least, so it
/// needs no reading) or their mean in ray order (`mean`).
fn reduce(rays: &[f64], reduction: Reduction, max: f64) -> f64 {
    match reduction {
        Reduction::Nearest | Reduction::Single => rays.iter().copied().fold(max, f64::min),
        Reduction::Mean => {
            rays.iter().map(|&d| if d == f64::INFINITY { max } else { d }).sum::<f64>() / rays.len() as f64
        }
    }
}
