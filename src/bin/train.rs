//! `train`: learn obstacle avoidance in a world and write the run folder.
//!
//! `cargo run --release --bin train` learns on the shipped corridor with the paper's parameters.

use std::process::ExitCode;

use clap::Parser;
use sonarq::cli::{CommonArgs, Reporter, install_stop_flag, parse_policy, print_summary, report};
use sonarq::{Job, Mode};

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
    if cli.common.print_config {
        print!("{}", config.to_toml_string()?);
        return Ok(());
    }
    let out = cli.common.out_dir(config.seed);
    let stop = install_stop_flag()?;
    let mut reporter = Reporter::new(cli.common.quiet, config.steps);
    let job = Job {
        world: cli.common.world.clone(),
        config,
        mode: Mode::Train,
        agent: None,
        out: Some(out.clone()),
    };
    let result = job.execute(&stop, &mut |p| reporter.update(p));
    reporter.finish();
    print_summary(&result?.summary, &out, cli.common.quiet);
    Ok(())
}
