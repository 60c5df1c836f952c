//! `convert`: write any world sonarq reads (`.toml`, Saphira `.wld`, ARIA `.map`, ROS
//! `map_server` `.yaml`) as a native TOML world, so it can be read, edited and versioned.
//!
//! `cargo run --release --bin convert -- maps/office.map office.toml`

use std::ffi::OsString;
use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::Parser;
use sonarq::io::write_atomic;
use sonarq::sim::{ImportOptions, World};

use crate::{parse, report};

/// Convert a world file (.toml, .wld, .map, ROS .yaml) to sonarq's native TOML format.
#[derive(Debug, Parser)]
#[command(name = "convert", version)]
pub struct ConvertCli {
    /// The world to read: .toml, Saphira .wld, ARIA .map, or ROS `map_server` .yaml/.yml.
    #[arg(value_name = "IN")]
    input: PathBuf,
    /// Where to write the TOML world (a .toml file; replaced atomically).
    #[arg(value_name = "OUT")]
    output: PathBuf,
    /// Occupancy grids: treat unknown cells as free space instead of obstacles (no frame
    /// around the image either).
    #[arg(long)]
    unknown_free: bool,
    /// Print nothing on success.
    #[arg(long, short)]
    quiet: bool,
}

/// The `convert` command; `args` starts with the program name; the exit code.
pub fn convert(args: impl IntoIterator<Item = OsString>) -> u8 {
    match parse::<ConvertCli>(args) {
        Ok(cli) => report(run_convert(&cli)),
        Err(code) => code,
    }
}

fn run_convert(cli: &ConvertCli) -> anyhow::Result<()> {
    if !cli.output.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml")) {
        bail!("{}: the output must be a .toml file", cli.output.display());
    }
    let options = ImportOptions { unknown_is_obstacle: !cli.unknown_free };
    let world = World::load_with(&cli.input, options)?;
    let text = world.to_toml();
    // The written text must read back as the same world: check before replacing anything.
    let label = cli.output.display().to_string();
    let again = World::from_toml_str(&text, &label).context("the converted world does not read back")?;
    if again.obstacles() != world.obstacles() {
        bail!("{}: the converted world reads back with different obstacles", cli.input.display());
    }
    write_atomic(&cli.output, text.as_bytes())
        .with_context(|| format!("{}: cannot write", cli.output.display()))?;
    if !cli.quiet {
        let b = world.bounds();
        let start = world.start().map_or_else(
            || "none (a seeded random free pose is drawn)".to_owned(),
            |s| format!("({:.3}, {:.3}) m, {:.1}°", s.x, s.y, s.theta.to_degrees()),
        );
        println!(
            "{} -> {}: {} obstacles, {} segments, {} named points, bounds [{:.3}, {:.3}] x [{:.3}, {:.3}] m, \
             start {start}",
            cli.input.display(),
            cli.output.display(),
            world.obstacles().len(),
            world.segments().len(),
            world.points().len(),
            b.min_x,
            b.max_x,
            b.min_y,
            b.max_y,
        );
    }
    Ok(())
}
