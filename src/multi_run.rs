//! The training and evaluation loop of several robots in one world (`robots.count` > 1): each
//! robot has its own learner, input filter and reward, and the robots step together in a
//! [`MultiEnv`] (robot 0 first, each seeing the others' new poses; see [`sonarq_sim::multi`]).
//!
//! Per loop step: every robot's learner decides on the readings it ended the last step with,
//! the robots step, each robot's figures and reward are counted, each failed robot's learner
//! gets its failure update and the robot recovers (its input filter cleared). The run's figures
//! (`summary.json`'s top level, `metrics.csv`) count every robot's steps together; `robots`
//! holds each robot's own. Robot 0's simulator stream is the one-robot run's (`sim_rng(seed, 0)`)
//! and its learner the one-robot run's; robot `i`'s simulator stream follows it, and its learner
//! is seeded with [`robot_learner_seed`]. `run.mcap` logs robot 0 as a one-robot run does (its
//! `robot` frame, sonars, agent, failures) and every other robot `i` as frame `robot_<i>` on
//! `/tf` each recorded step, drawn on `/robots`.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use sonarq_learn::{CoarseCoder, Decision, Learner, RangeFilter};
use sonarq_record::RecordStats;
use sonarq_sim::{MultiEnv, RunMetrics, StepOutcome, World};

use crate::config::ValidConfig;
use crate::error::{Error, Result};
use crate::mapping::RunMap;
use crate::outcome::{Progress, RobotFigures, RunOutcome};
use crate::run::Mode;
use crate::step_log::StepLog;
use crate::tally::Tally;

/// The simulator stream of robot 0 (`sim_rng(seed, 0)`, the one-robot run's); robot `i` has
/// the stream `i` after it.
const FIRST_SIM_STREAM: usize = 1;

/// The seed of robot `i`'s fresh learner in a run seeded with `seed`: the run's seed for robot
/// 0 (so it starts as a one-robot run's learner would), for the others `SplitMix64`'s mix of the
/// seed and the index (distinct for every robot, and unlike the nearby seeds of other runs).
pub fn robot_learner_seed(seed: u64, i: usize) -> u64 {
    if i == 0 {
        return seed;
    }
    let mut z = seed ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Checks that a run of `count` robots has `worlds` that it can run in: one world for several
/// robots (any number for one). A caller checks it before making a run folder.
pub fn check_worlds(count: usize, worlds: usize) -> Result<()> {
    if count > 1 && worlds != 1 {
        return Err(Error::invalid(
            "robots.count",
            count,
            format!("several robots run in one world, not {worlds}"),
        ));
    }
    Ok(())
}

/// Runs `config.steps` loop steps of `config.robots.count` robots in `world` (exactly one),
/// robot `i` learning with `agents[i]` (one per robot); `mcap_path` turns recording on (with
/// `config.record`); `stop` is polled every step, `progress` called after every window.
pub fn run_multi<L: Learner>(
    worlds: &[Arc<World>],
    config: &ValidConfig,
    agents: Vec<L>,
    mode: Mode,
    mcap_path: Option<&Path>,
    stop: &AtomicBool,
    progress: &mut dyn FnMut(&Progress),
) -> Result<RunOutcome<L>> {
    let count = config.robots.count;
    let world = the_world(worlds, count, agents.len())?;
    let mut multi = MultiEnv::with_streams(world, &config.env, count, (config.seed, FIRST_SIM_STREAM))?;
    let mut agents = agents;
    let coder = config.coding;
    let n = multi.num_sonars();
    let mut filters = (0..count)
        .map(|_| RangeFilter::new(coder.min_of_last, n))
        .collect::<std::result::Result<Vec<_>, _>>()?;
    let mut xs = vec![vec![0.0; config.n_inputs()]; count];
    for (i, (filter, x)) in filters.iter_mut().zip(&mut xs).enumerate() {
        code(&coder, filter, multi.robots()[i].readings(), x)?;
    }
    let mut log = StepLog::open(mcap_path, &config.record, &config.live, &multi.robots()[0])?;
    let mut others = Vec::with_capacity(count - 1);
    let mut tally = Tally::new(worlds, config);
    let map = RunMap::open(config, &multi.robots()[0])?;
    let mut own: Vec<RunMetrics> = (0..count).map(|_| RunMetrics::new(Arc::clone(world))).collect();
    let mut robot_collisions = vec![0_u64; count];
    let mut rewards = vec![0.0; count];
    let mut decisions = vec![Decision { action: 0, cluster: 0, td_error: None }; count];
    let mut actions = vec![0; count];
    let decay = mode == Mode::Train && config.agent.epsilon_decay_steps > 0;
    let started = Instant::now();
    for step in (0..config.steps).take_while(|_| !stop.load(Ordering::Relaxed)) {
        for (i, agent) in agents.iter_mut().enumerate() {
            if decay {
                agent.set_epsilon(config.agent.epsilon_at(step));
            }
            decisions[i] = match mode {
                Mode::Train => agent.step(&xs[i], rewards[i])?,
                Mode::Eval => agent.act(&xs[i])?,
            };
            actions[i] = decisions[i].action;
        }
        let logged = log.before_step(step, 0, &multi.robots()[0], stop);
        let steps = multi.step(&actions)?.to_vec();
        if logged {
            let q_row = agents[0].q_row(decisions[0].cluster);
            log_step(&mut log, step, &multi, (&decisions[0], q_row, &steps[0].outcome, &xs[0]), &mut others)?;
        }
        for (i, s) in steps.iter().enumerate() {
            let robot = &multi.robots()[i];
            let outcome = &s.outcome;
            tally.record_step(step, outcome, robot.pose());
            own[i].record_step(outcome, robot.pose());
            robot_collisions[i] += u64::from(s.robot_collision);
            rewards[i] = if outcome.failure {
                outcome.reward
            } else {
                config.reward.of_step(actions[i], robot.readings(), config.env.danger_zone_m)
            };
            code(&coder, &mut filters[i], robot.readings(), &mut xs[i])?;
        }
        for (i, s) in steps.iter().enumerate().filter(|(_, s)| s.outcome.failure) {
            if mode == Mode::Train {
                agents[i].fail(&xs[i], s.outcome.reward)?;
            }
            rewards[i] = 0.0;
            let recovery = multi.recover(i)?;
            if logged && i == 0 {
                log.after_recovery(step, &multi.robots()[0], &s.outcome, &recovery)?;
            }
            let pose = multi.robots()[i].pose();
            tally.record_recovery(&recovery, pose);
            own[i].record_recovery(&recovery, pose);
            filters[i].clear();
            code(&coder, &mut filters[i], multi.robots()[i].readings(), &mut xs[i])?;
        }
        if let Some(row) = tally.end_of_step(step, &map)? {
            log.window(&row)?;
            progress(&tally.progress(step + 1, &row));
        }
    }
    if decay {
        for agent in &mut agents {
            agent.set_epsilon(config.agent.epsilon);
        }
    }
    if let Some(row) = tally.flush_partial_window(&map)? {
        log.window(&row)?;
        progress(&tally.progress(tally.steps(), &row));
    }
    let record_stats = log.finish()?;
    let own: Vec<RobotFigures> = own
        .iter()
        .zip(robot_collisions)
        .enumerate()
        .map(|(robot, (m, robot_collisions))| RobotFigures { robot, figures: m.summary(), robot_collisions })
        .collect();
    let interrupted = tally.steps() < config.steps.saturating_mul(count as u64);
    finish(tally, agents, own, (started.elapsed().as_secs_f64(), interrupted), record_stats)
}

/// The one world a run of `count` robots with `learners` learners runs in; an error naming the
/// key unless there is exactly one world and one learner per robot.
fn the_world(worlds: &[Arc<World>], count: usize, learners: usize) -> Result<&Arc<World>> {
    check_worlds(count, worlds.len())?;
    let [world] = worlds else {
        return Err(Error::invalid("worlds", worlds.len(), "a run needs at least one world"));
    };
    if learners != count {
        return Err(Error::invalid(
            "robots.count",
            count,
            format!("needs one learner per robot, got {learners}"),
        ));
    }
    Ok(world)
}

/// Logs logged step `step`: robot 0 as a one-robot run logs its step (its decision, Q row,
/// outcome and coded input), the other robots' poses as their frames (`others` is scratch).
fn log_step(
    log: &mut StepLog,
    step: u64,
    multi: &MultiEnv,
    (decision, q_row, outcome, x): (&Decision, &[f64], &StepOutcome, &[f64]),
    others: &mut Vec<[f64; 3]>,
) -> Result<()> {
    log.after_step(step, &multi.robots()[0], decision, q_row, outcome, x)?;
    others.clear();
    others.extend(multi.robots()[1..].iter().map(|r| {
        let p = r.pose();
        [p.x, p.y, p.theta]
    }));
    log.robots(step, others)
}

/// The run's outcome: robot 0's learner as the agent, the others' beside it, each robot's
/// figures, and the robots' paths one after another.
fn finish<L>(
    tally: Tally,
    agents: Vec<L>,
    robots: Vec<RobotFigures>,
    (wall_time_s, interrupted): (f64, bool),
    record_stats: Option<RecordStats>,
) -> Result<RunOutcome<L>> {
    let count = robots.len();
    let mut agents = agents.into_iter();
    let Some(first) = agents.next() else {
        return Err(Error::invalid("robots.count", count, "needs one learner per robot, got none"));
    };
    let mut outcome = tally.finish(first, wall_time_s, interrupted, record_stats);
    outcome.robot_agents = agents.collect();
    outcome.robots = Some(robots);
    let pushed = usize::try_from(outcome.total.steps).unwrap_or(usize::MAX);
    outcome.trajectory = by_robot(&outcome.trajectory, count.max(1), pushed);
    Ok(outcome)
}

/// The tail `points` of the robots' positions, pushed robot 0 to `count - 1` each step
/// (`pushed` in all), as each robot's path in turn, one from the next parted by a non-finite
/// point (which `trajectory.png` does not join).
fn by_robot(points: &[[f64; 2]], count: usize, pushed: usize) -> Vec<[f64; 2]> {
    let first = pushed.saturating_sub(points.len()) % count;
    let mut paths = Vec::with_capacity(points.len() + count);
    for robot in 0..count {
        if robot > 0 {
            paths.push([f64::NAN; 2]);
        }
        let own = points.iter().enumerate().filter(|(j, _)| (first + j) % count == robot);
        paths.extend(own.map(|(_, p)| *p));
    }
    paths
}

/// Codes one robot's filtered `readings` into its learner input `x`.
fn code(coder: &CoarseCoder, filter: &mut RangeFilter, readings: &[f64], x: &mut [f64]) -> Result<()> {
    coder.code_into(filter.apply(readings)?, x)?;
    Ok(())
}
