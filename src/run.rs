//! The training and evaluation loop of DESIGN.md: policy steps, and after each failure the
//! agent's failure update followed by the simulator's recovery (no external restart).

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use serde::Serialize;
use sonarq_learn::{CoarseCoder, Learner, RangeFilter};
use sonarq_sim::{ChaCha8Rng, Env, World, env_rng};

use crate::config::ValidConfig;
use crate::error::{Error, Result};
use crate::mapping::RunMap;
pub use crate::outcome::{Progress, RunOutcome, WindowRow};
use crate::step_log::StepLog;
use crate::tally::Tally;

/// Whether the agent learns (`train`) or acts greedily without learning (`eval`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// `Learner::step` / `Learner::fail`: act, then learn.
    Train,
    /// `Learner::act`: greedy, no learning, no random draws.
    Eval,
}

/// The simulator's RNG for world `index` of a run with `seed`: stream `1 + index` of the seed,
/// so that it never shares numbers with the agent's stream 0 (nor with another world's).
pub fn sim_rng(seed: u64, index: usize) -> ChaCha8Rng {
    env_rng(seed, index.saturating_add(1))
}

/// Runs `config.steps` policy steps of `agent` (any [`Learner`]) in `worlds` (at least one).
///
/// With several worlds the robot starts in the first and moves on to the next, at its start
/// pose, every `worlds.switch_every` steps and after every external reset (the trial ends:
/// traces cleared, no terminal update); `run.mcap` then follows the first world only. Training
/// also restarts at a random free pose every `worlds.restart_every` steps, lowers ε by
/// `agent.epsilon_decay_steps`, and learns from the `[reward]` terms; the readings pass through
/// the `coding.min_of_last` filter (cleared after every recovery and jump) before coding.
/// Generic, so each learner gets its own compiled loop (no dynamic dispatch per step).
/// `mcap_path` turns recording on (with `config.record`); `live.enabled` serves the first world's
/// topics live and paces its steps to `live.rate` ([`sonarq_record::live`]); `map.enabled` maps the
/// first world ([`crate::mapping`]); `stop` is polled every step (Ctrl-C); `progress` is called
/// after every window, and first with the live view's URL ([`Progress::live_url`]).
pub fn run<L: Learner>(
    worlds: &[Arc<World>],
    config: &ValidConfig,
    mut agent: L,
    mode: Mode,
    mcap_path: Option<&Path>,
    stop: &AtomicBool,
    progress: &mut dyn FnMut(&Progress),
) -> Result<RunOutcome<L>> {
    if worlds.is_empty() {
        return Err(Error::invalid("worlds", 0, "a run needs at least one world"));
    }
    let mut envs = worlds
        .iter()
        .enumerate()
        .map(|(i, w)| Env::with_rng(Arc::clone(w), config.env.clone(), sim_rng(config.seed, i)))
        .collect::<std::result::Result<Vec<_>, _>>()?;
    let mut current = 0;
    let switch_every = config.worlds.switch_every;
    let restart_every = if mode == Mode::Train { config.worlds.restart_every } else { 0 };
    let decay = mode == Mode::Train && config.agent.epsilon_decay_steps > 0;
    let coder = config.coding;
    let mut filter = RangeFilter::new(coder.min_of_last, envs[0].num_sonars())?;
    let mut log = StepLog::open(mcap_path, &config.record, &config.live, &envs[0])?;
    if let Some(url) = log.live_url() {
        progress(&Progress::live(url, config.steps));
    }
    let mut tally = Tally::new(worlds, config);
    let mut map = RunMap::open(config, &envs[0])?;
    let mut x = coder.code(filter.apply(envs[0].readings())?)?;
    // The reward of the previous action, which `step` learns from (0 after a failure's update).
    let mut reward = 0.0;
    let started = Instant::now();
    let mut interrupted = false;
    for step in 0..config.steps {
        if stop.load(Ordering::Relaxed) {
            interrupted = true;
            break;
        }
        if decay {
            agent.set_epsilon(config.agent.epsilon_at(step));
        }
        let d = match mode {
            Mode::Train => agent.step(&x, reward)?,
            Mode::Eval => agent.act(&x)?,
        };
        let env = &mut envs[current];
        let logged = log.before_step(step, current, env, stop);
        let outcome = env.step(d.action)?;
        tally.record_step(step, &outcome, env.pose());
        map.observe(current, env)?;
        if logged {
            log.after_step(step, env, &d, agent.q_row(d.cluster), &outcome, &x)?;
        }
        reward = if outcome.failure {
            outcome.reward
        } else {
            config.reward.of_step(d.action, env.readings(), config.env.danger_zone_m)
        };
        coder.code_into(filter.apply(env.readings())?, &mut x)?;
        let mut reset = false;
        if outcome.failure {
            if mode == Mode::Train {
                agent.fail(&x, outcome.reward)?;
            }
            reward = 0.0;
            let recovery = env.recover()?;
            tally.record_recovery(&recovery, env.pose());
            map.observe(current, env)?;
            code_afresh(&coder, &mut filter, env.readings(), &mut x)?;
            if logged {
                log.after_recovery(step, env, &outcome, &recovery)?;
            }
            reset = recovery.external_reset || recovery.escape_reset;
        }
        let due = switch_every > 0 && (step + 1).is_multiple_of(switch_every);
        let jumped = if worlds.len() > 1 && (reset || due) {
            current = next_world(&mut envs, current, &mut agent, &mut tally)?;
            true
        } else if restart_every > 0 && (step + 1).is_multiple_of(restart_every) {
            envs[current].reset_random()?;
            agent.reset_traces();
            true
        } else {
            false
        };
        if jumped {
            // A new trial elsewhere: no reward carries over, and the filter's readings are of
            // another place.
            reward = 0.0;
            code_afresh(&coder, &mut filter, envs[current].readings(), &mut x)?;
            map.placed(current, &envs[current])?;
        }
        if let Some(row) = tally.end_of_step(step, &map)? {
            log.window(&row)?;
            log.map(step, &map)?;
            progress(&tally.progress(step + 1, &row));
        }
    }
    if decay {
        // The schedule belongs to the run: the agent keeps the configured ε, as config.toml says.
        agent.set_epsilon(config.agent.epsilon);
    }
    if let Some(row) = tally.flush_partial_window(&map)? {
        log.window(&row)?;
        log.map(row.end_step.saturating_sub(1), &map)?;
        progress(&tally.progress(tally.steps(), &row));
    }
    let record_stats = log.finish()?;
    let mut outcome = tally.finish(agent, started.elapsed().as_secs_f64(), interrupted, record_stats);
    outcome.map = map.finish()?;
    Ok(outcome)
}

/// Codes `readings` into `x` as the first of a new place: the robot was moved (a recovery, a
/// restart, another world), so the filter forgets the readings it kept.
fn code_afresh(coder: &CoarseCoder, filter: &mut RangeFilter, readings: &[f64], x: &mut [f64]) -> Result<()> {
    filter.clear();
    coder.code_into(filter.apply(readings)?, x)?;
    Ok(())
}

/// Moves the robot on to the world after `current`, at its start pose (or a seeded random free
/// pose when it has none), and ends the learner's trial there; the new world's index.
fn next_world(
    envs: &mut [Env],
    current: usize,
    agent: &mut impl Learner,
    tally: &mut Tally,
) -> Result<usize> {
    let next = (current + 1) % envs.len();
    envs[next].reset()?;
    agent.reset_traces();
    tally.select(next);
    Ok(next)
}
