//! `train`: learn obstacle avoidance in a world and write the run folder.
//!
//! `cargo run --release --bin train` learns on the shipped corridor with the paper's parameters.

use std::process::ExitCode;

use clap::Parser;
use sonarq::Mode;
use sonarq::cli::{CommonArgs, parse_learner, parse_policy, report, run_job};

/// Learn reactive obstacle avoidance (Kohonen states + Q-learning with replacing traces).
///
/// Writes agent.json, metrics.csv, summary.json, trajectory.png, learning.png, run.mcap and
/// config.toml into the output folder. Ctrl-C stops early and still writes everything.
#[derive(Debug, Parser)]
#[command(name = "train", version)]
struct Cli {
    #[command(flatten)]
    common: CommonArgs,
    /// The learning policy.
    #[arg(
        long,
        value_name = "NAME",
        help = "Learning policy: greedy (the paper's), epsilon_greedy or softmax [default: greedy]"
    )]
    policy: Option<String>,
    /// The learner.
    #[arg(
        long,
        value_name = "NAME",
        help = "Learner: kohonen (the paper's), grid (tabular Q(lambda) over [grid] bins per sonar) or \
                linear (linear Q(lambda) over [linear] tile coding) or grow (Kohonen clusters grown on \
                demand, [grow] max_clusters, threshold) [default: kohonen]"
    )]
    learner: Option<String>,
}

fn main() -> ExitCode {
    report(train(&Cli::parse()))
}

fn train(cli: &Cli) -> anyhow::Result<()> {
    let mut config = cli.common.run_config()?;
    if let Some(policy) = &cli.policy {
        config.agent.policy = parse_policy(policy)?;
        config.validate()?;
    }
    if let Some(learner) = &cli.learner {
        config.learner = parse_learner(learner)?;
        config.validate()?;
    }
    run_job(&cli.common, config, Mode::Train, None)
}
