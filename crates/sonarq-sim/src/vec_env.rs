//! `VecEnv`: B environments stepped in parallel with rayon, bit-identical to stepping them one
//! by one at any thread count.

use std::sync::Arc;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::env::{Env, EnvConfig, EnvState, StepOutcome};
use crate::error::{Result, SimError};
use crate::recovery::RecoveryOutcome;
use crate::world::World;

/// The RNG of environment `index` of a batch seeded with `seed`:
/// `ChaCha8Rng::seed_from_u64(seed)` on stream `index` (so environment 0 matches
/// `Env::new(.., seed)`).
pub fn env_rng(seed: u64, index: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index as u64);
    rng
}

/// Most environments one [`VecEnv`] may hold (each has its own robot, sonar buffers and RNG).
pub const MAX_ENVS: usize = 65_536;

/// Below this many environments `VecEnv::step` runs on the calling thread: handing one or two
/// env steps (a few µs each) to rayon's pool and waiting for them costs about as much as the
/// steps themselves. The results are the same either way.
const PARALLEL_MIN_ENVS: usize = 4;

/// One environment's share of [`VecEnv::step`] and [`VecEnv::step_or_reset`]: recover if it
/// failed, step with `action` (a reset step, `None`, only recovers), copy its readings.
fn step_one(
    env: &mut Env,
    outcome: &mut StepOutcome,
    recovery: &mut Option<RecoveryOutcome>,
    row: &mut [f64],
    action: Option<usize>,
) -> Result<()> {
    *recovery = if env.is_failed() { Some(env.recover()?) } else { None };
    *outcome = match action {
        Some(action) => env.step(action)?,
        None => StepOutcome::default(),
    };
    row.copy_from_slice(env.readings());
    Ok(())
}

/// A batch of independent environments on one shared world.
///
/// Each environment has its own RNG stream ([`env_rng`]); a failed environment recovers
/// automatically before its next step. Readings are kept in one row-major buffer
/// (`len() × num_sonars()`).
///
/// # Example
/// ```
/// use std::sync::Arc;
/// use sonarq_sim::{EnvConfig, Obstacle, Pose, VecEnv, World};
/// let world = Arc::new(World::new(
///     "room",
///     vec![Obstacle::Wall {
///         points: vec![[0.0, 0.0], [6.0, 0.0], [6.0, 4.0], [0.0, 4.0]],
///         closed: true,
///     }],
///     Some(Pose::new(1.5, 2.0, 0.0)),
/// )?);
/// let mut envs = VecEnv::new(&world, &EnvConfig::default(), 4, 42)?;
/// let outcomes = envs.step(&[0, 1, 2, 0])?;
/// assert_eq!(outcomes.len(), 4);
/// assert_eq!(envs.readings().len(), 4 * 8);
/// # Ok::<(), sonarq_sim::SimError>(())
/// ```
#[derive(Debug, Clone)]
pub struct VecEnv {
    envs: Vec<Env>,
    outcomes: Vec<StepOutcome>,
    recoveries: Vec<Option<RecoveryOutcome>>,
    readings: Vec<f64>,
    num_sonars: usize,
    num_actions: usize,
}

impl VecEnv {
    /// `count` environments on `world` (1 to [`MAX_ENVS`]), environment `i` seeded with
    /// [`env_rng`]`(seed, i)`.
    pub fn new(world: &Arc<World>, config: &EnvConfig, count: usize, seed: u64) -> Result<Self> {
        if count == 0 {
            return Err(SimError::config("count", 0, "a VecEnv needs at least one environment"));
        }
        if count > MAX_ENVS {
            return Err(SimError::config(
                "count",
                count,
                format!("a VecEnv holds at most {MAX_ENVS} environments"),
            ));
        }
        let envs = (0..count)
            .map(|i| Env::with_rng(Arc::clone(world), config.clone(), env_rng(seed, i)))
            .collect::<Result<Vec<_>>>()?;
        let num_sonars = envs.first().map_or(0, Env::num_sonars);
        let num_actions = envs.first().map_or(0, Env::num_actions);
        let mut v = Self {
            envs,
            outcomes: vec![StepOutcome::default(); count],
            recoveries: vec![None; count],
            readings: vec![0.0; count * num_sonars],
            num_sonars,
            num_actions,
        };
        v.gather_readings();
        Ok(v)
    }

    fn gather_readings(&mut self) {
        let n = self.num_sonars;
        for (env, row) in self.envs.iter().zip(self.readings.chunks_exact_mut(n)) {
            row.copy_from_slice(env.readings());
        }
    }

    /// Resets every environment ([`Env::reset`]) and returns all readings.
    pub fn reset(&mut self) -> Result<&[f64]> {
        let n = self.num_sonars;
        self.envs.par_iter_mut().zip(self.readings.par_chunks_exact_mut(n)).try_for_each(|(env, row)| {
            row.copy_from_slice(env.reset()?);
            Ok::<(), SimError>(())
        })?;
        self.recoveries.fill(None);
        Ok(&self.readings)
    }

    /// Steps environment `i` with `actions[i]`, in parallel; an environment that failed on its
    /// previous step first recovers (reported by [`VecEnv::recoveries`]). Returns the outcomes.
    pub fn step(&mut self, actions: &[usize]) -> Result<&[StepOutcome]> {
        self.step_each(actions)
    }

    /// [`VecEnv::step`] where `None` makes environment `i` take a *reset step* instead of an
    /// action: it recovers if it failed (reported by [`VecEnv::recoveries`]) and otherwise stays
    /// where it is; its outcome is the default one (reward 0, no failure, nothing driven). This
    /// is Gymnasium's next-step autoreset for the continuing task.
    pub fn step_or_reset(&mut self, actions: &[Option<usize>]) -> Result<&[StepOutcome]> {
        self.step_each(actions)
    }

    fn step_each<A: Copy + Into<Option<usize>> + Sync>(&mut self, actions: &[A]) -> Result<&[StepOutcome]> {
        if actions.len() != self.envs.len() {
            return Err(SimError::BatchSize {
                what: "actions",
                expected: self.envs.len(),
                got: actions.len(),
            });
        }
        if let Some(action) = actions.iter().filter_map(|&a| a.into()).find(|&a| a >= self.num_actions) {
            return Err(SimError::InvalidAction { action, count: self.num_actions });
        }
        let n = self.num_sonars;
        if self.envs.len() < PARALLEL_MIN_ENVS {
            self.envs
                .iter_mut()
                .zip(self.outcomes.iter_mut())
                .zip(self.recoveries.iter_mut())
                .zip(self.readings.chunks_exact_mut(n))
                .zip(actions)
                .try_for_each(|((((env, outcome), recovery), row), &action)| {
                    step_one(env, outcome, recovery, row, action.into())
                })?;
        } else {
            self.envs
                .par_iter_mut()
                .zip(self.outcomes.par_iter_mut())
                .zip(self.recoveries.par_iter_mut())
                .zip(self.readings.par_chunks_exact_mut(n))
                .zip(actions.par_iter())
                .try_for_each(|((((env, outcome), recovery), row), &action)| {
                    step_one(env, outcome, recovery, row, action.into())
                })?;
        }
        Ok(&self.outcomes)
    }

    /// Re-seeds environment `i` with `ChaCha8Rng::seed_from_u64(seeds[i])` ([`Env::reseed`]; the
    /// poses are left alone), so that it draws as a lone `Env` seeded with `seeds[i]` would.
    pub fn reseed(&mut self, seeds: &[u64]) -> Result<()> {
        if seeds.len() != self.envs.len() {
            return Err(SimError::BatchSize { what: "seeds", expected: self.envs.len(), got: seeds.len() });
        }
        for (env, &seed) in self.envs.iter_mut().zip(seeds) {
            env.reseed(seed);
        }
        Ok(())
    }

    /// Puts every environment at a seeded random free pose ([`Env::reset_random`]) and returns
    /// all readings.
    pub fn reset_random(&mut self) -> Result<&[f64]> {
        let n = self.num_sonars;
        self.envs.par_iter_mut().zip(self.readings.par_chunks_exact_mut(n)).try_for_each(|(env, row)| {
            row.copy_from_slice(env.reset_random()?);
            Ok::<(), SimError>(())
        })?;
        self.recoveries.fill(None);
        Ok(&self.readings)
    }

    /// Every environment's running state ([`Env::state`]).
    pub fn states(&self) -> Vec<EnvState> {
        self.envs.iter().map(Env::state).collect()
    }

    /// Puts back one state per environment ([`Env::set_state`]), taken from a batch on the same
    /// world and configuration; the last step's outcomes and recoveries are cleared.
    pub fn set_states(&mut self, states: Vec<EnvState>) -> Result<()> {
        if states.len() != self.envs.len() {
            return Err(SimError::BatchSize { what: "states", expected: self.envs.len(), got: states.len() });
        }
        for (env, state) in self.envs.iter_mut().zip(states) {
            env.set_state(state)?;
        }
        self.outcomes.fill(StepOutcome::default());
        self.recoveries.fill(None);
        self.gather_readings();
        Ok(())
    }

    /// All readings, row-major: environment `i` is `readings()[i * num_sonars()..][..num_sonars()]`.
    pub fn readings(&self) -> &[f64] {
        &self.readings
    }

    /// The outcomes of the last step.
    pub fn outcomes(&self) -> &[StepOutcome] {
        &self.outcomes
    }

    /// The automatic recoveries run before the last step (`None` for environments that had not
    /// failed).
    pub fn recoveries(&self) -> &[Option<RecoveryOutcome>] {
        &self.recoveries
    }

    /// The environments.
    pub fn envs(&self) -> &[Env] {
        &self.envs
    }

    /// Moves environment `index` to `pose` ([`Env::set_pose`]) and updates its readings row.
    pub fn set_pose(&mut self, index: usize, pose: crate::Pose) -> Result<()> {
        let count = self.envs.len();
        let n = self.num_sonars;
        let Some(env) = self.envs.get_mut(index) else {
            return Err(SimError::config("index", index, format!("out of range for {count} environments")));
        };
        let readings = env.set_pose(pose)?;
        self.readings[index * n..(index + 1) * n].copy_from_slice(readings);
        Ok(())
    }

    /// Number of environments.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Whether there are no environments (never, by construction).
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// Readings per environment.
    pub fn num_sonars(&self) -> usize {
        self.num_sonars
    }

    /// Actions per environment.
    pub fn num_actions(&self) -> usize {
        self.num_actions
    }
}
