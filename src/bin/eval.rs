//! `eval`: run a saved (or an untrained) agent greedily, without learning, and write the same
//! summary and figures as `train`.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::bail;
use clap::Parser;
use sonarq::Mode;
use sonarq::cli::{CommonArgs, report, run_job};
use sonarq::job::adopt_learner;
use sonarq::learn::AnyLearner;

/// Evaluate an agent greedily (no learning) and write summary.json, metrics.csv and the figures.
#[derive(Debug, Parser)]
#[command(name = "eval", version)]
struct Cli {
    #[command(flatten)]
    common: CommonArgs,
    /// The agent checkpoint to evaluate (an agent.json written by `train`, any learner).
    #[arg(long, value_name = "PATH", required_unless_present_any = ["untrained", "print_config"])]
    agent: Option<PathBuf>,
    /// Evaluate a fresh, untrained agent (seeded by --seed) as the baseline.
    #[arg(long, conflicts_with = "agent")]
    untrained: bool,
}

fn main() -> ExitCode {
    report(eval(&Cli::parse()))
}

fn eval(cli: &Cli) -> anyhow::Result<()> {
    let mut config = cli.common.run_config()?;
    let agent = match (&cli.agent, cli.untrained) {
        (Some(path), _) => {
            let agent = AnyLearner::load(path)?;
            adopt_learner(&mut config, &agent);
            Some(agent)
        }
        (None, true) => None,
        (None, false) if cli.common.print_config => None,
        (None, false) => bail!("give --agent PATH or --untrained"),
    };
    run_job(&cli.common, config, Mode::Eval, agent)
}
