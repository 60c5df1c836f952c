//! One whole training or evaluation job: world, agent, run folder, loop, outputs. The `train`
//! and `eval` binaries and `sonarq.train` in Python all go through here.
//!
//! [`Job`] is generic over the learner (the Kohonen [`Agent`] by default), so each learner's loop
//! is compiled on its own; [`AnyJob`] picks the learner at run time (from the config, or from a
//! loaded checkpoint) and dispatches to the right [`Job`].

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use sonarq_learn::{Agent, AnyLearner, GridQ, GrowQ, Learner, LearnerKind, LinearQ};

use crate::config::RunConfig;
use crate::error::{Error, Result};
use crate::outputs::{Summary, files, write_outputs};
use crate::run::{Mode, Progress, RunOutcome, run};
use crate::worlds::resolve_world;

/// What a job is asked to do, with learner type `L` (the paper's Kohonen [`Agent`] by default).
#[derive(Debug, Clone)]
pub struct Job<L = Agent> {
    /// A world file or a shipped world's name.
    pub world: String,
    /// Every run parameter.
    pub config: RunConfig,
    /// Train a fresh agent, or evaluate one.
    pub mode: Mode,
    /// The agent to evaluate or continue (`None`: a fresh one from `config` and `config.seed`).
    pub agent: Option<L>,
    /// The run folder; `None` runs without writing anything.
    pub out: Option<PathBuf>,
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
pub trait RunLearner: Learner + Sized {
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

/// Creates `dir` (and its parents) and checks that files can be written in it.
pub fn prepare_out_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Io { path: dir.to_owned(), source })?;
    let probe = dir.join(".sonarq-write-test");
    std::fs::write(&probe, b"").map_err(|source| Error::Io { path: dir.to_owned(), source })?;
    std::fs::remove_file(&probe).map_err(|source| Error::Io { path: probe, source })?;
    Ok(())
}

impl<L: RunLearner> Job<L> {
    /// Runs the job; `stop` ends it early (Ctrl-C) with every output still written.
    ///
    /// A fresh learner needs `config.learner` to be `L`'s kind; a given one sets it.
    pub fn execute(mut self, stop: &AtomicBool, progress: &mut dyn FnMut(&Progress)) -> Result<JobResult<L>> {
        let (world, source) = resolve_world(&self.world)?;
        let world = Arc::new(world);
        self.config.validate()?;
        let agent = match self.agent {
            Some(agent) => {
                check_agent_fits(&agent, &self.config)?;
                self.config.learner = agent.kind();
                agent
            }
            None if self.config.learner == L::KIND => L::fresh(&self.config)?,
            None => {
                return Err(Error::Invalid {
                    field: "learner",
                    message: format!(
                        "is {} but this job runs a {} learner (use AnyJob)",
                        self.config.learner.name(),
                        L::KIND.name()
                    ),
                });
            }
        };
        if let Some(dir) = &self.out {
            prepare_out_dir(dir)?;
        }
        let mcap = self.out.as_ref().map(|d| d.join(files::MCAP));
        let outcome = run(&world, &self.config, agent, self.mode, mcap.as_deref(), stop, progress)?;
        let summary = match &self.out {
            Some(dir) => write_outputs(dir, &outcome, &self.config, &world, &source, self.mode)?,
            None => Summary::new(&outcome, &self.config, &world, &source, self.mode),
        };
        Ok(JobResult { summary, outcome })
    }
}

/// A job whose learner is picked at run time: from `agent` if given (a loaded checkpoint of any
/// kind), else from `config.learner`.
#[derive(Debug, Clone)]
pub struct AnyJob {
    /// A world file or a shipped world's name.
    pub world: String,
    /// Every run parameter.
    pub config: RunConfig,
    /// Train, or evaluate.
    pub mode: Mode,
    /// The learner to evaluate or continue (`None`: a fresh one of `config.learner`).
    pub agent: Option<AnyLearner>,
    /// The run folder; `None` runs without writing anything.
    pub out: Option<PathBuf>,
}

impl AnyJob {
    /// Runs the job through the statically typed [`Job`] of its learner.
    pub fn execute(
        self,
        stop: &AtomicBool,
        progress: &mut dyn FnMut(&Progress),
    ) -> Result<JobResult<AnyLearner>> {
        let AnyJob { world, config, mode, agent, out } = self;
        match (agent, config.learner) {
            (Some(AnyLearner::Kohonen(a)), _) => {
                typed(Job { world, config, mode, agent: Some(a), out }, stop, progress)
            }
            (Some(AnyLearner::Grid(g)), _) => {
                typed(Job { world, config, mode, agent: Some(g), out }, stop, progress)
            }
            (Some(AnyLearner::Grow(g)), _) => {
                typed(Job { world, config, mode, agent: Some(g), out }, stop, progress)
            }
            (Some(AnyLearner::Linear(l)), _) => {
                typed(Job { world, config, mode, agent: Some(l), out }, stop, progress)
            }
            (None, LearnerKind::Kohonen) => {
                typed(Job::<Agent> { world, config, mode, agent: None, out }, stop, progress)
            }
            (None, LearnerKind::Grid) => {
                typed(Job::<GridQ> { world, config, mode, agent: None, out }, stop, progress)
            }
            (None, LearnerKind::Grow) => {
                typed(Job::<GrowQ> { world, config, mode, agent: None, out }, stop, progress)
            }
            (None, LearnerKind::Linear) => {
                typed(Job::<LinearQ> { world, config, mode, agent: None, out }, stop, progress)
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

/// A loaded agent must match the robot's sonars and the action set.
fn check_agent_fits(agent: &impl Learner, config: &RunConfig) -> Result<()> {
    let c = agent.agent_config();
    let (sonars, actions) = (config.env.robot.sonars.len(), config.env.actions.len());
    if c.n_inputs != sonars || c.n_actions != actions {
        return Err(Error::Invalid {
            field: "agent",
            message: format!(
                "has {} inputs and {} actions but the robot has {sonars} sonars and {actions} actions",
                c.n_inputs, c.n_actions
            ),
        });
    }
    Ok(())
}
