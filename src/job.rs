//! One whole training or evaluation job: world, agent, run folder, loop, outputs. The `train`
//! and `eval` binaries and `sonarq.train` in Python all go through here.
//!
//! [`Job`] is generic over the learner (the Kohonen [`Agent`] by default), so each learner's loop
//! is compiled on its own; [`AnyJob`] picks the learner at run time (from the config, or from a
//! loaded checkpoint) and dispatches to the right [`Job`].

use std::sync::atomic::AtomicBool;

use sonarq_learn::{Agent, AnyLearner, GridQ, GrowQ, Learner, LearnerKind, LinearQ};

use crate::config::{ConfigLayers, RunConfig, ValidConfig, presets, value_at};
use crate::error::{Error, Result};
use crate::multi_run::{robot_learner_seed, run_multi};
use crate::outputs::{Summary, files, write_outputs};
use crate::run::{Mode, Progress, RunOutcome, run};
use crate::run_dir::RunDir;
use crate::worlds::LoadedWorld;

/// What a job is asked to do, with learner type `L` (the paper's Kohonen [`Agent`] by default).
#[derive(Debug)]
pub struct Job<L = Agent> {
    /// The worlds (at least one), loaded, and where each came from.
    pub worlds: Vec<LoadedWorld>,
    /// Every run parameter, validated.
    pub config: ValidConfig,
    /// Train a fresh agent, or evaluate one.
    pub mode: Mode,
    /// The agent to evaluate or continue (`None`: a fresh one from `config` and `config.seed`).
    pub agent: Option<L>,
    /// The run folder, prepared and locked; `None` runs without writing anything.
    pub out: Option<RunDir>,
}

/// A finished job: its summary and everything the loop produced.
#[derive(Debug, Clone)]
pub struct JobResult<L = Agent> {
    /// `summary.json`'s content.
    pub summary: Summary,
    /// The loop's outcome (agent, windows, trajectory).
    pub outcome: RunOutcome<L>,
}

/// A learner type a [`Job`] can create fresh from its run config.
pub trait RunLearner: Learner + Clone + Sized {
    /// The `learner` config value that selects this type.
    const KIND: LearnerKind;

    /// A fresh learner from `config` (its `[agent]` and own table) seeded by `config.seed`.
    fn fresh(config: &RunConfig) -> Result<Self>;
}

impl RunLearner for Agent {
    const KIND: LearnerKind = LearnerKind::Kohonen;

    fn fresh(config: &RunConfig) -> Result<Self> {
        Ok(Agent::new(config.agent.clone(), config.seed)?)
    }
}

impl RunLearner for GridQ {
    const KIND: LearnerKind = LearnerKind::Grid;

    fn fresh(config: &RunConfig) -> Result<Self> {
        Ok(GridQ::new(config.agent.clone(), config.grid, config.seed)?)
    }
}

impl RunLearner for GrowQ {
    const KIND: LearnerKind = LearnerKind::Grow;

    fn fresh(config: &RunConfig) -> Result<Self> {
        Ok(GrowQ::new(config.agent.clone(), config.grow, config.seed)?)
    }
}

impl RunLearner for LinearQ {
    const KIND: LearnerKind = LearnerKind::Linear;

    fn fresh(config: &RunConfig) -> Result<Self> {
        Ok(LinearQ::new(config.agent.clone(), config.linear, config.seed)?)
    }
}

impl<L: RunLearner> Job<L> {
    /// Runs the job; `stop` ends it early (Ctrl-C) with every output still written.
    ///
    /// A fresh learner needs `config.learner` to be `L`'s kind; a given one sets it.
    pub fn execute(self, stop: &AtomicBool, progress: &mut dyn FnMut(&Progress)) -> Result<JobResult<L>> {
        let worlds: Vec<_> = self.worlds.iter().map(|w| std::sync::Arc::clone(&w.world)).collect();
        let fresh = self.agent.is_none();
        let agent = match self.agent {
            Some(agent) => {
                check_agent_fits(&agent, &self.config)?;
                agent
            }
            None if self.config.learner == L::KIND => L::fresh(&self.config)?,
            None => {
                return Err(Error::invalid(
                    "learner",
                    self.config.learner.name(),
                    format!("this job runs a {} learner (use AnyJob)", L::KIND.name()),
                ));
            }
        };
        let mcap = self.out.as_ref().map(|d| d.path().join(files::MCAP));
        let outcome = if self.config.robots.count > 1 {
            let agents = robot_learners(agent, fresh, &self.config)?;
            run_multi(&worlds, &self.config, agents, self.mode, mcap.as_deref(), stop, progress)?
        } else {
            run(&worlds, &self.config, agent, self.mode, mcap.as_deref(), stop, progress)?
        };
        let summary = match &self.out {
            Some(dir) => write_outputs(dir.path(), &outcome, &self.config, &self.worlds, self.mode)?,
            None => Summary::new(&outcome, &self.config, &self.worlds, self.mode),
        };
        Ok(JobResult { summary, outcome })
    }
}

/// A job whose learner is picked at run time: from `agent` if given (a loaded checkpoint of any
/// kind), else from `config.learner`.
#[derive(Debug)]
pub struct AnyJob {
    /// The worlds (at least one), loaded, and where each came from.
    pub worlds: Vec<LoadedWorld>,
    /// Every run parameter, validated.
    pub config: ValidConfig,
    /// Train, or evaluate.
    pub mode: Mode,
    /// The learner to evaluate or continue (`None`: a fresh one of `config.learner`).
    pub agent: Option<AnyLearner>,
    /// The run folder, prepared and locked; `None` runs without writing anything.
    pub out: Option<RunDir>,
}

impl AnyJob {
    /// Runs the job through the statically typed [`Job`] of its learner.
    pub fn execute(
        self,
        stop: &AtomicBool,
        progress: &mut dyn FnMut(&Progress),
    ) -> Result<JobResult<AnyLearner>> {
        let AnyJob { worlds, config, mode, agent, out } = self;
        match (agent, config.learner) {
            (Some(AnyLearner::Kohonen(a)), _) => {
                typed(Job { worlds, config, mode, agent: Some(a), out }, stop, progress)
            }
            (Some(AnyLearner::Grid(g)), _) => {
                typed(Job { worlds, config, mode, agent: Some(g), out }, stop, progress)
            }
            (Some(AnyLearner::Grow(g)), _) => {
                typed(Job { worlds, config, mode, agent: Some(g), out }, stop, progress)
            }
            (Some(AnyLearner::Linear(l)), _) => {
                typed(Job { worlds, config, mode, agent: Some(l), out }, stop, progress)
            }
            (None, LearnerKind::Kohonen) => {
                typed(Job::<Agent> { worlds, config, mode, agent: None, out }, stop, progress)
            }
            (None, LearnerKind::Grid) => {
                typed(Job::<GridQ> { worlds, config, mode, agent: None, out }, stop, progress)
            }
            (None, LearnerKind::Grow) => {
                typed(Job::<GrowQ> { worlds, config, mode, agent: None, out }, stop, progress)
            }
            (None, LearnerKind::Linear) => {
                typed(Job::<LinearQ> { worlds, config, mode, agent: None, out }, stop, progress)
            }
        }
    }
}

fn typed<L: RunLearner + Into<AnyLearner>>(
    job: Job<L>,
    stop: &AtomicBool,
    progress: &mut dyn FnMut(&Progress),
) -> Result<JobResult<AnyLearner>> {
    let result = job.execute(stop, progress)?;
    Ok(JobResult { summary: result.summary, outcome: result.outcome.map_agent(Into::into) })
}

/// A fresh learner of `config.learner`, from its `[agent]` and own table, seeded by
/// `config.seed` (see [`RunConfig::validate_learner`]).
pub fn fresh_learner(config: &RunConfig) -> Result<AnyLearner> {
    Ok(match config.learner {
        LearnerKind::Kohonen => Agent::fresh(config)?.into(),
        LearnerKind::Grid => GridQ::fresh(config)?.into(),
        LearnerKind::Linear => LinearQ::fresh(config)?.into(),
        LearnerKind::Grow => GrowQ::fresh(config)?.into(),
    })
}

/// Makes `config` describe `learner` (kind, shared parameters, its own table): what `eval`
/// does with a loaded checkpoint.
pub fn adopt_learner(config: &mut RunConfig, learner: &AnyLearner) {
    config.agent = learner.agent_config().clone();
    config.learner = learner.kind();
    match learner {
        AnyLearner::Kohonen(_) => {}
        AnyLearner::Grid(g) => config.grid = *g.grid(),
        AnyLearner::Linear(l) => config.linear = *l.linear(),
        AnyLearner::Grow(g) => config.grow = *g.grow(),
    }
}

/// Config keys that describe a trained agent: an evaluation takes them from the checkpoint.
const AGENT_KEYS: [&str; 5] = ["learner", "agent", "grid", "linear", "grow"];

/// The configuration `layers` build, describing `learner` ([`adopt_learner`]); an error if a
/// layer other than a preset set an agent key to something else than the checkpoint holds
/// (`eval --agent A --clusters 5`: a trained agent is evaluated as it is). A preset's agent keys
/// give way silently, so `--preset wander` brings its coding, actions and reward to the eval.
pub fn config_for_learner(layers: &ConfigLayers, learner: &AnyLearner) -> Result<RunConfig> {
    let asked = layers.build()?;
    let mut adopted = asked.clone();
    adopt_learner(&mut adopted, learner);
    let as_value =
        |c: &RunConfig| serde_json::to_value(c).map_err(|e| Error::invalid("config", "", e.to_string()));
    let (want, have) = (as_value(&asked)?, as_value(&adopted)?);
    for key in layers.keys() {
        let from_preset = layers.origin(key).is_some_and(presets::is_preset_origin);
        let agent_key = AGENT_KEYS.iter().any(|k| key == *k || key.starts_with(&format!("{k}.")));
        if from_preset || !agent_key {
            continue;
        }
        let (asked, held) = (value_at(&want, key).cloned(), value_at(&have, key).cloned());
        if asked != held {
            let show =
                |v: Option<serde_json::Value>| v.map_or_else(|| "nothing".to_owned(), |v| v.to_string());
            return Err(Error::invalid(
                key,
                show(asked),
                format!(
                    "cannot change the evaluated agent, which has {}: a trained agent is evaluated as it is",
                    show(held)
                ),
            ));
        }
    }
    Ok(adopted)
}

/// A given agent must be the one the config describes (see [`adopt_learner`]), which validation
/// matched to the robot's sonars and the action set.
/// One learner per robot of a run of several robots: `first` for robot 0; for the others, fresh
/// learners seeded with [`robot_learner_seed`] when `first` is fresh, copies of it when it was
/// given (a trained agent evaluated, or trained on, by every robot).
fn robot_learners<L: RunLearner>(first: L, fresh: bool, config: &RunConfig) -> Result<Vec<L>> {
    let mut agents = Vec::with_capacity(config.robots.count);
    for i in 1..config.robots.count {
        agents.push(if fresh {
            L::fresh(&RunConfig { seed: robot_learner_seed(config.seed, i), ..config.clone() })?
        } else {
            first.clone()
        });
    }
    agents.insert(0, first);
    Ok(agents)
}

fn check_agent_fits(agent: &impl Learner, config: &RunConfig) -> Result<()> {
    if agent.kind() != config.learner || agent.agent_config() != &config.agent {
        return Err(Error::invalid(
            "agent",
            agent.kind().name(),
            "the given agent differs from the config's `learner` and `[agent]` (call adopt_learner first)",
        ));
    }
    Ok(())
}
