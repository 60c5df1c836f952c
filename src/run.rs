//! The training and evaluation loop of DESIGN.md: policy steps, and after each failure the
//! agent's failure update followed by the simulator's recovery (no external restart).

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use serde::Serialize;
use sonarq_learn::{CoarseCoder, Decision, Learner, RangeFilter};
use sonarq_sim::goal::FinishedGoal;
use sonarq_sim::{ChaCha8Rng, Env, World, env_rng};

use crate::config::ValidConfig;
use crate::error::{Error, Result};
use crate::goal::{GoalHook, GoalStep};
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
#[expect(
    clippy::too_many_lines,
    reason = "DESIGN.md's update order (act, learn, fail, recover, move on) reads best in one loop"
)]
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
    let mut goal = GoalHook::open(config, &envs)?;
    log_goal(&mut log, 0, 0, goal.as_ref(), None)?;
    let mut x = vec![0.0; config.n_inputs()];
    code_input(&coder, &mut filter, goal.as_mut(), (0, &envs[0]), &mut x)?;
    // Whether the goal-seeking rule acted last (arbitrated goal seeking).
    let mut ruled = false;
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
        let d = decide(&mut agent, mode, goal.as_mut(), (current, &envs[current]), &x, reward, &mut ruled)?;
        let env = &mut envs[current];
        let logged = log.before_step(step, current, env, stop);
        let outcome = env.step(d.action)?;
        tally.record_step(step, &outcome, env.pose());
        map.observe(current, env)?;
        if logged {
            log.after_step(step, env, &d, agent.q_row(d.cluster), &outcome, &x)?;
        }
        let sought = match goal.as_mut() {
            Some(g) => g.after_step(current, env, &outcome)?,
            None => GoalStep::default(),
        };
        log_goal(&mut log, step, current, goal.as_ref(), sought.ended.as_ref())?;
        reward = if outcome.failure {
            outcome.reward
        } else {
            config.reward.of_step(d.action, env.readings(), config.env.danger_zone_m) + sought.reward
        };
        code_input(&coder, &mut filter, goal.as_mut(), (current, env), &mut x)?;
        let mut reset = false;
        if sought.terminal && !outcome.failure {
            if mode == Mode::Train {
                agent.fail(&x, reward)?;
            }
            reward = 0.0;
        }
        if outcome.failure {
            let failed_at = env.pose();
            if mode == Mode::Train {
                agent.fail(&x, outcome.reward)?;
            }
            reward = 0.0;
            let recovery = env.recover()?;
            tally.record_recovery(&recovery, env.pose());
            map.observe(current, env)?;
            if let Some(g) = goal.as_mut() {
                let ended = g.after_recovery(current, failed_at, env)?;
                log_goal(&mut log, step, current, Some(g), ended.as_ref())?;
            }
            filter.clear();
            code_input(&coder, &mut filter, goal.as_mut(), (current, env), &mut x)?;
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
            if let Some(g) = goal.as_mut() {
                let ended = g.placed(current, &envs[current])?;
                log_goal(&mut log, step, current, Some(g), ended.as_ref())?;
            }
            filter.clear();
            code_input(&coder, &mut filter, goal.as_mut(), (current, &envs[current]), &mut x)?;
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
    outcome.goal = goal.map(|g| g.summary());
    Ok(outcome)
}

/// Logs the goal task's news of world `current` at `step` ([`StepLog::goal`]); nothing without
/// the goal task.
fn log_goal(
    log: &mut StepLog,
    step: u64,
    current: usize,
    goal: Option<&GoalHook>,
    ended: Option<&FinishedGoal>,
) -> Result<()> {
    match goal.and_then(|g| g.marker(current)) {
        Some(marker) => log.goal(step, current, ended, &marker),
        None => Ok(()),
    }
}

/// The decision of a step: the goal-seeking rule's action when it acts (arbitrated goal seeking;
/// the avoider's trial ends where the rule takes over), else the learner's (`step` with the
/// previous action's `reward` when training, `act` when evaluating). `ruled` says whether the
/// rule acted last, and is updated.
fn decide<L: Learner>(
    agent: &mut L,
    mode: Mode,
    goal: Option<&mut GoalHook>,
    (current, env): (usize, &Env),
    x: &[f64],
    reward: f64,
    ruled: &mut bool,
) -> Result<Decision> {
    let rule = goal.and_then(|g| g.rule_action(current, env));
    let was_ruled = std::mem::replace(ruled, rule.is_some());
    Ok(match (rule, mode) {
        (Some(action), _) => {
            if !was_ruled && mode == Mode::Train {
                agent.reset_traces();
            }
            Decision { action, ..agent.act(x)? }
        }
        (None, Mode::Train) => agent.step(x, if was_ruled { 0.0 } else { reward })?,
        (None, Mode::Eval) => agent.act(x)?,
    })
}

/// Codes the learner's input `x` for the robot of `env` in world `current`: its filtered
/// readings, then the goal's code when the task codes it (after a move of the robot — a
/// recovery, a restart, another world — the caller clears the filter first).
fn code_input(
    coder: &CoarseCoder,
    filter: &mut RangeFilter,
    goal: Option<&mut GoalHook>,
    (current, env): (usize, &Env),
    x: &mut [f64],
) -> Result<()> {
    let (ranges, rest) = x.split_at_mut(env.num_sonars().min(x.len()));
    coder.code_into(filter.apply(env.readings())?, ranges)?;
    if let Some(g) = goal {
        g.code_into(current, env, rest)?;
    }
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
