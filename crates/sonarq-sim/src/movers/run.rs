//! [`Movers`]: the running state of a world's movers inside one env — where each one is, the
//! wanderers' random stream, and the dynamic-obstacle layer the robot's motion and sonars query
//! (the movers, then any other parts a caller sets: the other robots of a `MultiEnv`).

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::Mover;
use super::path::{self, Cursor};
use super::validate::leg_clearance;
use crate::dynamic::{Dynamic, last_clear, sweep_clearance};
use crate::geom::{P2, points_box};
use crate::narrow::{self, CONTACT_SKIN_M, MIN_CLEARANCE_M, Part, cannot_be_nearer};
use crate::pose::Pose;
use crate::robot::{MAX_FOOTPRINT_POINTS, Robot};

/// The movers' part of an `EnvState`: every mover's place on its path and the wanderers' random
/// stream. Serde makes it travel; only an env makes one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MoversState {
    rng: ChaCha8Rng,
    cursors: Vec<Cursor>,
}

impl Default for MoversState {
    fn default() -> Self {
        Self { rng: rand::SeedableRng::seed_from_u64(0), cursors: Vec::new() }
    }
}

/// A world's movers running in one env.
#[derive(Debug, Clone)]
pub(crate) struct Movers {
    state: MoversState,
    /// Parts a caller moves (other robots, or a `MultiEnv`'s movers), after the movers' own.
    others: Vec<Part>,
    layer: Dynamic,
}

/// A robot the movers must stop short of: its footprint's rounded core where it stands, and
/// the core's bounding box `[min_x, min_y, max_x, max_y]`.
pub(crate) struct Obstruction {
    core: [P2; MAX_FOOTPRINT_POINTS],
    n: usize,
    radius: f64,
    part_box: [f64; 4],
}

impl Obstruction {
    /// `robot`'s footprint at `pose`.
    pub(crate) fn new(robot: &Robot, pose: Pose) -> Self {
        let mut core = [[0.0; 2]; MAX_FOOTPRINT_POINTS];
        let (n, radius) = robot.core_at(pose, &mut core);
        let b = points_box(&core[..n]);
        Self { core, n, radius, part_box: [b[0][0], b[0][1], b[1][0], b[1][1]] }
    }

    /// The distance from a rounded core to the footprint; beyond twice the skin a lower bound
    /// decides as well as the distance (see `allowed_fraction`), so the boxes' gap, when it is
    /// that large, spares the exact test.
    fn gap(&self, core: &[P2], radius: f64) -> f64 {
        let far = 2.0 * CONTACT_SKIN_M;
        if cannot_be_nearer(&self.part_box, points_box(core), radius + self.radius, far) {
            return far;
        }
        (narrow::core_distance(core, &self.core[..self.n]) - radius - self.radius).max(0.0)
    }
}

/// The wanderers' stream of an env whose own stream is `env_rng`: the same seed, the stream
/// with its top bit flipped, from its beginning — so that drawing from it never moves the env's.
fn wander_rng(env_rng: &ChaCha8Rng) -> ChaCha8Rng {
    let mut rng: ChaCha8Rng = rand::SeedableRng::from_seed(env_rng.get_seed());
    rng.set_stream(env_rng.get_stream() ^ (1 << 63));
    rng
}

impl Movers {
    /// `movers` at their starts, wanderers drawing from a stream derived from `env_rng`.
    pub(crate) fn new(movers: &[Mover], env_rng: &ChaCha8Rng) -> Self {
        let state = MoversState { rng: wander_rng(env_rng), cursors: Vec::new() };
        let mut m = Self { state, others: Vec::new(), layer: Dynamic::default() };
        m.reset(movers);
        m
    }

    /// Restarts the wanderers' stream from the one derived from `env_rng` (an env re-seeded).
    pub(crate) fn reseed(&mut self, env_rng: &ChaCha8Rng) {
        self.state.rng = wander_rng(env_rng);
    }

    /// Every mover back at its start (the random stream goes on, as the env's does).
    pub(crate) fn reset(&mut self, movers: &[Mover]) {
        self.state.cursors = movers.iter().map(Cursor::start).collect();
        self.refresh(movers);
    }

    /// The dynamic-obstacle layer of the movers where they are, `None` when there are none
    /// (the static fast path).
    pub(crate) fn layer(&self) -> Option<&Dynamic> {
        (!self.layer.is_empty()).then_some(&self.layer)
    }

    /// Whether the world has no mover.
    pub(crate) fn is_empty(&self) -> bool {
        self.state.cursors.is_empty()
    }

    /// Every mover's centre, metres, in the world's order.
    pub(crate) fn positions(&self) -> impl ExactSizeIterator<Item = P2> + '_ {
        self.state.cursors.iter().map(|c| c.pos)
    }

    /// The running state (see [`MoversState`]).
    pub(crate) fn state(&self) -> &MoversState {
        &self.state
    }

    /// Puts back a state taken from an env on the same world; `Err(got)` (and nothing changes)
    /// when it holds a different number of movers.
    pub(crate) fn set_state(&mut self, movers: &[Mover], state: MoversState) -> Result<(), usize> {
        if state.cursors.len() != movers.len() {
            return Err(state.cursors.len());
        }
        self.state = state;
        self.refresh(movers);
        Ok(())
    }

    /// Replaces the parts a caller moves (kept after the movers' own in the layer).
    pub(crate) fn set_others(&mut self, movers: &[Mover], others: impl IntoIterator<Item = Part>) {
        self.others.clear();
        self.others.extend(others);
        self.refresh(movers);
    }

    /// Every mover where it is now, as a solid part, in the world's order.
    pub(crate) fn parts<'a>(&'a self, movers: &'a [Mover]) -> impl Iterator<Item = Part> + 'a {
        movers.iter().zip(&self.state.cursors).map(|(m, c)| m.part_at(c.pos))
    }

    fn refresh(&mut self, movers: &[Mover]) {
        let (cursors, others) = (&self.state.cursors, &self.others);
        if self.layer.len() == movers.len() + others.len() {
            // The same parts moved: rewrite them in place (a box mover's corners keep their
            // allocation).
            self.layer.update(|i, part| {
                if let (Some(m), Some(c)) = (movers.get(i), cursors.get(i)) {
                    m.place_part(c.pos, part);
                } else if let Some(other) = i.checked_sub(movers.len()).and_then(|j| others.get(j)) {
                    part.clone_from(other);
                }
            });
        } else {
            let parts = movers.iter().zip(cursors).map(|(m, c)| m.part_at(c.pos));
            self.layer.set(parts.chain(others.iter().cloned()));
        }
    }

    /// Moves every mover `dt_s` seconds along its path, stopping short of every robot in
    /// `robots` (see the module docs); `walls(core, radius)` is a rounded core's clearance from
    /// the static obstacles (a wanderer's check). Adds to `stopped[i]` how many movers robot
    /// `i` stopped: a mover cut short is put down to the robot nearest it where it stopped
    /// (the lowest index on a tie).
    pub(crate) fn advance(
        &mut self,
        movers: &[Mover],
        robots: &[Obstruction],
        dt_s: f64,
        walls: impl Fn(&[P2], f64) -> f64,
        stopped: &mut [usize],
    ) {
        let gap = |core: &[P2], radius: f64| {
            robots.iter().map(|r| r.gap(core, radius)).fold(f64::INFINITY, f64::min)
        };
        let MoversState { rng, cursors } = &mut self.state;
        for (m, c) in movers.iter().zip(cursors.iter_mut()) {
            let allow = |from: P2, to: P2| allowed_fraction(m, (from, to), &gap);
            let distance = m.speed_mps * dt_s;
            let cut = match m.mode {
                super::MoverMode::Wander => {
                    let walls_clear =
                        |from: P2, to: P2| leg_clearance(m, (from, to), &walls) > MIN_CLEARANCE_M;
                    path::wander(c, distance, rng, walls_clear, allow)
                }
                _ => path::follow(m, c, distance, allow),
            };
            if cut && let Some(slot) = stopped.get_mut(nearest(m, c.pos, robots)) {
                *slot += 1;
            }
        }
        self.refresh(movers);
    }
}

/// The index of the robot nearest mover `m` centred at `at` (0 for a lone robot; the lowest
/// index on a tie).
fn nearest(m: &Mover, at: P2, robots: &[Obstruction]) -> usize {
    if robots.len() < 2 {
        return 0;
    }
    let mut core = [[0.0; 2]; 4];
    let (n, radius) = m.core_at(at, &mut core);
    let gaps = robots.iter().map(|r| r.gap(&core[..n], radius));
    gaps.enumerate().fold((0, f64::INFINITY), |best, (i, g)| if g < best.1 { (i, g) } else { best }).0
}

/// The fraction of the straight move `from → to` mover `m` may make before it comes within
/// [`CONTACT_SKIN_M`] of the robot (or nearer than it already is), as `gap(core, radius)`
/// measures a rounded core's distance to the robot; 1 when the whole move is clear.
fn allowed_fraction(m: &Mover, (from, to): (P2, P2), gap: &impl Fn(&[P2], f64) -> f64) -> f64 {
    let mut cf = [[0.0; 2]; 4];
    let (nf, radius) = m.core_at(from, &mut cf);
    // The box around both ends holds the sweep: clear of the robot, so is the whole move (the
    // common case, tested first).
    let mut ct = [[0.0; 2]; 4];
    let (nt, _) = m.core_at(to, &mut ct);
    let [lo, hi] = points_box(cf[..nf].iter().chain(&ct[..nt]));
    if gap(&[lo, [hi[0], lo[1]], hi, [lo[0], hi[1]]], radius) >= CONTACT_SKIN_M {
        return 1.0;
    }
    let bound = CONTACT_SKIN_M.min(gap(&cf[..nf], radius));
    let swept = |f: f64| {
        let at = [from[0] + f * (to[0] - from[0]), from[1] + f * (to[1] - from[1])];
        let mut ct = [[0.0; 2]; 4];
        let (nt, _) = m.core_at(if f >= 1.0 { to } else { at }, &mut ct);
        sweep_clearance(&cf[..nf], &ct[..nt], radius, gap)
    };
    last_clear(1.0, |f| swept(f) >= bound)
}
