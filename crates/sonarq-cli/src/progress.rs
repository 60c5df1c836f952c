//! What a long run shows: a progress bar on a terminal (plain lines otherwise), Ctrl-C as a
//! clean stop, and the closing summary.

use std::io::IsTerminal;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::Context;
use indicatif::{ProgressBar, ProgressState, ProgressStyle};
use sonarq::outputs::Summary;
use sonarq::run::Progress;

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
            let style = ProgressStyle::with_template(
                "{bar:32.cyan/blue} {pos}/{len} steps  {rate}  {msg}  ETA {eta}",
            )
            .map_or_else(|_| ProgressStyle::default_bar(), |s| s.with_key("rate", rate));
            bar.set_style(style);
            Self::Bar(bar)
        } else {
            Self::Lines { last: Instant::now(), tenth: 0 }
        }
    }

    /// Shows one progress update (the start report of a live view: its URL, unless quiet).
    pub fn update(&mut self, p: &Progress) {
        if let Some(notice) = p.live_notice() {
            match self {
                Self::Bar(bar) => bar.println(notice),
                Self::Lines { .. } => eprintln!("{notice}"),
                Self::Quiet => {}
            }
            return;
        }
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

/// The bar's rate: whole steps per second with thousands separators (`179,533 steps/s`).
fn rate(state: &ProgressState, w: &mut dyn std::fmt::Write) {
    let _ = write!(w, "{} steps/s", thousands(state.per_sec().round() as u64));
}

/// `1234567` → `1,234,567`.
pub fn thousands(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::with_capacity(digits.len() + digits.len() / 3);
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// Prints the closing lines of a run (unless quiet).
pub fn print_summary(summary: &Summary, out: &Path, quiet: bool) {
    if quiet {
        return;
    }
    let t = &summary.total;
    let stopped = if summary.interrupted { " (interrupted)" } else { "" };
    eprintln!(
        "{} steps{stopped} in {:.2} s ({} steps/s): {:.1} m driven, {} failures ({} collisions), {:.2} failures/100 m, coverage {:.0} %",
        t.steps,
        summary.wall_time_s,
        thousands(summary.steps_per_s.round() as u64),
        t.distance_m,
        t.failures,
        t.collisions,
        t.failures_per_100m,
        100.0 * t.coverage
    );
    if let Some(last) = &summary.last_window {
        eprintln!(
            "last 10 %: {:.2} failures/100 m, {:.1} m/failure",
            last.failures_per_100m, last.mean_distance_between_failures_m
        );
    }
    eprintln!("behaviour: {}", summary.behaviour.name());
    if let Some(map) = &summary.map {
        let pct = |v: Option<f64>| v.map_or_else(|| "-".to_owned(), |v| format!("{:.0} %", 100.0 * v));
        let m = &map.metrics;
        eprintln!(
            "map of {}: occupied precision {}, recall {}, {} of the free space explored",
            map.world,
            pct(m.occupied_precision),
            pct(m.occupied_recall),
            pct(m.explored_free_fraction)
        );
    }
    eprintln!("outputs in {}", out.display());
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thousands_separators() {
        assert_eq!(thousands(0), "0");
        assert_eq!(thousands(999), "999");
        assert_eq!(thousands(1000), "1,000");
        assert_eq!(thousands(179_533), "179,533");
        assert_eq!(thousands(1_234_567), "1,234,567");
    }
}
