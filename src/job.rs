//! One whole training or evaluation job: world, agent, run folder, loop, outputs. The `train`
//! and `eval` binaries and `sonarq.train` in Python all go through here.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use sonarq_learn::Agent;

use crate::config::RunConfig;
use crate::error::{Error, Result};
use crate::outputs::{Summary, files, write_outputs};
use crate::run::{Mode, Progress, RunOutcome, run};
use crate::worlds::resolve_world;

/// What a job is asked to do.
#[derive(Debug, Clone)]
pub struct Job {
    /// A world file or a shipped world's name.
    pub world: String,
    /// Every run parameter.
    pub config: RunConfig,
    /// Train a fresh agent, or evaluate one.
    pub mode: Mode,
    /// The agent to evaluate (`None`: a fresh agent from `config.agent` and `config.seed`).
    pub agent: Option<Agent>,
    /// The run folder; `None` runs without writing anything.
    pub out: Option<PathBuf>,
}

/// A finished job: its summary and everything the loop produced.
#[derive(Debug, Clone)]
pub struct JobResult {
    /// `summary.json`'s content.
    pub summary: Summary,
    /// The loop's outcome (agent, windows, trajectory).
    pub outcome: RunOutcome,
}

/// Creates `dir` (and its parents) and checks that files can be written in it.
pub fn prepare_out_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Io { path: dir.to_owned(), source })?;
    let probe = dir.join(".sonarq-write-test");
    std::fs::write(&probe, b"").map_err(|source| Error::Io { path: dir.to_owned(), source })?;
    std::fs::remove_file(&probe).map_err(|source| Error::Io { path: probe, source })?;
    Ok(())
}

impl Job {
    /// Runs the job; `stop` ends it early (Ctrl-C) with every output still written.
    pub fn execute(self, stop: &AtomicBool, progress: &mut dyn FnMut(&Progress)) -> Result<JobResult> {
        let (world, source) = resolve_world(&self.world)?;
        let world = Arc::new(world);
        self.config.validate()?;
        let agent = match self.agent {
            Some(agent) => {
                check_agent_fits(&agent, &self.config)?;
                agent
            }
            None => Agent::new(self.config.agent.clone(), self.config.seed)?,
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

/// A loaded agent must match the robot's sonars and the action set.
fn check_agent_fits(agent: &Agent, config: &RunConfig) -> Result<()> {
    let c = agent.config();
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
