//! What the `train` and `eval` binaries share: common flags, config assembly, progress display,
//! Ctrl-C handling and error reporting.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::Context;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use sonarq_learn::{AnyLearner, LearnerKind, PolicyKind};
use sonarq_sim::RobotConfig;

use crate::config::RunConfig;
use crate::job::AnyJob;
use crate::outputs::Summary;
use crate::run::Mode;
use crate::run::Progress;
use crate::worlds::DEFAULT_WORLD;

/// Flags common to `train` and `eval`. Flags override the config file.
#[derive(Debug, Clone, Args)]
pub struct CommonArgs {
    /// The world to run in.
    #[arg(
        long,
        default_value = DEFAULT_WORLD,
        value_name = "PATH|NAME",
        help = "World: a file (.toml, .wld, .map, ROS .yaml) or a shipped world's name \
                (corridor, l_corridor, t_junction, ring, office, pillar_hall, zigzag)"
    )]
    pub world: String,
    /// TOML file with any agent, robot, sonar and run parameters (see `--print-config`).
    #[arg(long, value_name = "FILE.toml")]
    pub config: Option<PathBuf>,
    /// Policy steps to run [default: 100000, i.e. about 10 km at 0.10 m per step].
    #[arg(long, value_name = "N")]
    pub steps: Option<u64>,
    /// Seed of every random stream; the same seed gives the same run, bit for bit [default: 0].
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Kohonen clusters N (discrete states) [default: 30].
    #[arg(long, value_name = "N")]
    pub clusters: Option<usize>,
    /// Robot preset: p2dx (Pioneer 2-DX, 8 front sonars) or disc (0.25 m radius) [default: p2dx].
    #[arg(long, value_name = "NAME")]
    pub robot: Option<String>,
    /// Steps per learning-curve window (one metrics.csv row) [default: 1000].
    #[arg(long, value_name = "N")]
    pub window: Option<u64>,
    /// Final steps drawn in trajectory.png, 0 for the whole run [default: 3000].
    #[arg(long, value_name = "N")]
    pub trajectory_steps: Option<u64>,
    /// MCAP recording of run.mcap: off, every (each step) or K (every K-th step) [default: every 10].
    #[arg(long, value_name = "off|every|K")]
    pub record: Option<String>,
    /// Output folder [default: runs/<world>-<seed>-<UTC time>/].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
    /// Print the effective configuration as TOML and exit.
    #[arg(long)]
    pub print_config: bool,
}

/// Parses `--record`: `off` → 0, `every` → 1, `K` → K.
pub fn parse_record(value: &str) -> anyhow::Result<u64> {
    match value {
        "off" | "0" => Ok(0),
        "every" => Ok(1),
        k => {
            k.parse::<u64>().with_context(|| format!("--record: expected off, every or a number, got {k:?}"))
        }
    }
}

impl CommonArgs {
    /// The config file (or the defaults) with every given flag applied, validated.
    pub fn run_config(&self) -> anyhow::Result<RunConfig> {
        let mut config = match &self.config {
            Some(path) => RunConfig::from_file(path)?,
            None => RunConfig::default(),
        };
        if let Some(steps) = self.steps {
            config.steps = steps;
        }
        if let Some(seed) = self.seed {
            config.seed = seed;
        }
        if let Some(n) = self.clusters {
            config.agent.n_clusters = n;
        }
        if let Some(name) = &self.robot {
            config.env.robot = RobotConfig::preset(name)?;
        }
        if let Some(window) = self.window {
            config.window = window;
        }
        if let Some(n) = self.trajectory_steps {
            config.trajectory_steps = n;
        }
        if let Some(record) = &self.record {
            config.record.every = parse_record(record)?;
        }
        config.validate()?;
        Ok(config)
    }

    /// `--out`, or `runs/<world>-<seed>-<UTC time>/`.
    pub fn out_dir(&self, seed: u64) -> PathBuf {
        self.out.clone().unwrap_or_else(|| default_out_dir(&self.world, seed))
    }
}

/// `runs/<world stem>-<seed>-<YYYYMMDDTHHMMSSZ>`.
pub fn default_out_dir(world: &str, seed: u64) -> PathBuf {
    let stem = Path::new(world).file_stem().map_or_else(|| "world".into(), |s| s.to_string_lossy());
    let time: String = humantime::format_rfc3339_seconds(std::time::SystemTime::now())
        .to_string()
        .chars()
        .filter(char::is_ascii_alphanumeric)
        .collect();
    PathBuf::from("runs").join(format!("{stem}-{seed}-{time}"))
}

/// Parses a learner name for `--learner`.
pub fn parse_learner(name: &str) -> anyhow::Result<LearnerKind> {
    Ok(LearnerKind::from_name(name)?)
}

/// Parses a policy name for `--policy`.
pub fn parse_policy(name: &str) -> anyhow::Result<PolicyKind> {
    Ok(PolicyKind::from_name(name)?)
}

/// A stop flag set by Ctrl-C (SIGINT/SIGTERM); the loop then ends and writes everything.
pub fn install_stop_flag() -> anyhow::Result<Arc<AtomicBool>> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed))
        .context("installing the Ctrl-C handler")?;
    Ok(stop)
}

/// How progress is shown: a bar on a terminal, plain lines otherwise, nothing when quiet.
pub enum Reporter {
    /// An indicatif bar on stderr.
    Bar(ProgressBar),
    /// A line on stderr every 10 % (or every 10 s).
    Lines {
        /// When the last line was printed.
        last: Instant,
        /// The last tenth printed.
        tenth: u64,
    },
    /// Nothing.
    Quiet,
}

impl Reporter {
    /// The right reporter for `quiet` and whether stderr is a terminal.
    pub fn new(quiet: bool, total: u64) -> Self {
        if quiet {
            Self::Quiet
        } else if std::io::stderr().is_terminal() {
            let bar = ProgressBar::new(total);
            bar.set_style(
                ProgressStyle::with_template(
                    "{bar:32.cyan/blue} {pos}/{len} steps  {per_sec}  {msg}  ETA {eta}",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            Self::Bar(bar)
        } else {
            Self::Lines { last: Instant::now(), tenth: 0 }
        }
    }

    /// Shows one progress update.
    pub fn update(&mut self, p: &Progress) {
        let msg = format!("{} failures, {:.1} m/failure (last window)", p.failures, p.window_m_per_failure);
        match self {
            Self::Bar(bar) => {
                bar.set_position(p.step);
                bar.set_message(msg);
            }
            Self::Lines { last, tenth } => {
                let now_tenth = p.step * 10 / p.total.max(1);
                if now_tenth > *tenth || last.elapsed() > Duration::from_secs(10) {
                    eprintln!("step {}/{}: {msg}", p.step, p.total);
                    *tenth = now_tenth;
                    *last = Instant::now();
                }
            }
            Self::Quiet => {}
        }
    }

    /// Ends the display.
    pub fn finish(&self) {
        if let Self::Bar(bar) = self {
            bar.finish_and_clear();
        }
    }
}

/// Prints the closing lines of a run (unless quiet).
pub fn print_summary(summary: &Summary, out: &Path, quiet: bool) {
    if quiet {
        return;
    }
    let t = &summary.total.figures;
    let stopped = if summary.interrupted { " (interrupted)" } else { "" };
    eprintln!(
        "{} steps{stopped} in {:.2} s ({:.0} steps/s): {:.1} m driven, {} failures ({} collisions), {:.2} failures/100 m, coverage {:.0} %",
        t.steps,
        summary.wall_time_s,
        summary.steps_per_s,
        t.distance_m,
        t.failures,
        t.collisions,
        summary.total.failures_per_100m,
        100.0 * t.coverage
    );
    if let Some(last) = &summary.last_window {
        eprintln!(
            "last 10 %: {:.2} failures/100 m, {:.1} m/failure",
            last.failures_per_100m, last.figures.mean_distance_between_failures_m
        );
    }
    eprintln!("outputs in {}", out.display());
}

/// The rest of `train` and `eval` once the config is known: `--print-config`, or the job with
/// Ctrl-C handling, progress display and the closing summary.
pub fn run_job(
    common: &CommonArgs,
    config: RunConfig,
    mode: Mode,
    agent: Option<AnyLearner>,
) -> anyhow::Result<()> {
    if common.print_config {
        print!("{}", config.to_toml_string()?);
        return Ok(());
    }
    let out = common.out_dir(config.seed);
    let stop = install_stop_flag()?;
    let mut reporter = Reporter::new(common.quiet, config.steps);
    let job = AnyJob { world: common.world.clone(), config, mode, agent, out: Some(out.clone()) };
    let result = job.execute(&stop, &mut |p| reporter.update(p));
    reporter.finish();
    print_summary(&result?.summary, &out, common.quiet);
    Ok(())
}

/// Runs `main`, printing an error as one line (with its causes) and exiting 1.
pub fn report(result: anyhow::Result<()>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::FAILURE
        }
    }
}
