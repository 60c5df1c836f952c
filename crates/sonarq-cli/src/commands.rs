//! `train` and `eval`: flags → one validated configuration → one job in a locked run folder.

use std::ffi::OsString;
use std::path::PathBuf;

use anyhow::bail;
use clap::Parser;
use sonarq::job::config_for_learner;
use sonarq::learn::AnyLearner;
use sonarq::run_dir::default_out_base;
use sonarq::{AnyJob, LoadedWorld, Mode, RunDir, ValidConfig};

use crate::args::RunArgs;
use crate::progress::{Reporter, install_stop_flag, print_summary};
use crate::{parse, report};

/// Learn reactive obstacle avoidance (Kohonen states + Q-learning with replacing traces).
///
/// Writes agent.json, metrics.csv, summary.json, trajectory.png, learning.png, run.mcap and
/// config.toml into the output folder. Ctrl-C stops early and still writes everything.
#[derive(Debug, Parser)]
#[command(name = "train", version)]
pub struct TrainCli {
    #[command(flatten)]
    run: RunArgs,
}

/// Evaluate an agent greedily (no learning) and write summary.json, metrics.csv and the figures.
#[derive(Debug, Parser)]
#[command(name = "eval", version)]
pub struct EvalCli {
    #[command(flatten)]
    run: RunArgs,
    /// The agent checkpoint to evaluate (an agent.json written by `train`, any learner); its
    /// learner and [agent] parameters are used, and flags may not change them.
    #[arg(long, value_name = "PATH", required_unless_present_any = ["untrained", "print_config"])]
    agent: Option<PathBuf>,
    /// Evaluate a fresh, untrained agent (seeded by --seed) as the baseline.
    #[arg(long, conflicts_with = "agent")]
    untrained: bool,
}

/// The `train` command; `args` starts with the program name; the exit code.
pub fn train(args: impl IntoIterator<Item = OsString>) -> u8 {
    match parse::<TrainCli>(args) {
        Ok(cli) => report(run_train(&cli)),
        Err(code) => code,
    }
}

/// The `eval` command; `args` starts with the program name; the exit code.
pub fn eval(args: impl IntoIterator<Item = OsString>) -> u8 {
    match parse::<EvalCli>(args) {
        Ok(cli) => report(run_eval(&cli)),
        Err(code) => code,
    }
}

fn run_train(cli: &TrainCli) -> anyhow::Result<()> {
    let config = cli.run.layers()?.build()?.validate()?;
    run_job(&cli.run, config, Mode::Train, None)
}

fn run_eval(cli: &EvalCli) -> anyhow::Result<()> {
    let mut layers = cli.run.layers()?;
    let (config, agent) = match (&cli.agent, cli.untrained) {
        (Some(path), _) => {
            let agent = AnyLearner::load(path)?;
            sonarq::trained::adopt_training_run(&mut layers, path)?;
            (config_for_learner(&layers, &agent)?, Some(agent))
        }
        (None, true) => (layers.build()?, None),
        (None, false) if cli.run.print_config => (layers.build()?, None),
        (None, false) => bail!("give --agent PATH or --untrained"),
    };
    run_job(&cli.run, config.validate()?, Mode::Eval, agent)
}

/// `--print-config`, or the job in its run folder with Ctrl-C handling, progress display and the
/// closing summary.
fn run_job(args: &RunArgs, config: ValidConfig, mode: Mode, agent: Option<AnyLearner>) -> anyhow::Result<()> {
    if args.print_config {
        print!("{}", config.to_toml_string()?);
        return Ok(());
    }
    let mut worlds = Vec::new();
    for spec in &args.world {
        worlds.extend(LoadedWorld::resolve_all(spec)?);
    }
    sonarq::multi_run::check_worlds(config.robots.count, worlds.len())?;
    let stem = match worlds.as_slice() {
        [one] => one.stem(),
        many => format!(
            "{}-and-{}-more",
            many.first().map_or_else(String::new, LoadedWorld::stem),
            many.len() - 1
        ),
    };
    let out = match &args.out {
        Some(dir) => RunDir::prepare(dir, args.overwrite)?,
        None => RunDir::fresh(&default_out_base(&stem, config.seed))?,
    };
    let out_path = out.path().to_owned();
    let stop = install_stop_flag()?;
    let mut reporter = Reporter::new(args.quiet, config.steps);
    let job = AnyJob { worlds, config, mode, agent, out: Some(out) };
    let result = job.execute(&stop, &mut |p| reporter.update(p));
    reporter.finish();
    print_summary(&result?.summary, &out_path, args.quiet);
    Ok(())
}
