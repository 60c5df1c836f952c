//! sonarq's command line: `train`, `eval` and `convert`.
//!
//! Each command is a function from arguments to an exit code ([`train`](commands::train),
//! [`eval`](commands::eval), [`convert`](convert::convert), or [`sonarq()`] for all three), so the
//! same code runs as the binaries (`cargo run --release --bin train`) and as the Python wheel's
//! console scripts (`sonarq train ...`). Exit codes: 0 success (an interrupted run too), 1 a failed run or bad
//! input (a file, a config value), 2 a usage error (an unknown flag or key, a malformed value).
//!
//! Modules: [`args`] (the shared flags and the config keys they set), [`commands`] (train and
//! eval), [`convert`], [`progress`] (progress display, Ctrl-C, the closing summary).

pub mod args;
pub mod commands;
pub mod convert;
pub mod progress;

use std::ffi::OsString;

use clap::Parser;

/// The usage-error exit code (clap's own).
pub const EXIT_USAGE: u8 = 2;

/// The failure exit code.
pub const EXIT_FAILURE: u8 = 1;

/// Parses `args` (the first is the program name) as `C`, or prints clap's message and returns
/// its exit code (0 for `--help` and `--version`, 2 for usage errors).
pub(crate) fn parse<C: Parser>(args: impl IntoIterator<Item = OsString>) -> Result<C, u8> {
    C::try_parse_from(args).map_err(|e| {
        if e.use_stderr() {
            // One line, as for every other error: clap's first line names the flag and the value.
            let text = e.render().to_string();
            eprintln!("{} (see --help)", text.lines().find(|l| !l.trim().is_empty()).unwrap_or("error"));
        } else {
            let _ = e.print();
        }
        u8::try_from(e.exit_code()).unwrap_or(EXIT_USAGE)
    })
}

/// Prints an error as one line (with its causes) and returns its exit code: 2 when a flag or a
/// `--set` key is unknown or malformed, 1 otherwise.
pub(crate) fn report(result: anyhow::Result<()>) -> u8 {
    match result {
        Ok(()) => 0,
        Err(err) => {
            eprintln!("error: {}", one_line(&err));
            let usage = err.chain().any(|cause| {
                matches!(cause.downcast_ref::<sonarq::Error>(), Some(sonarq::Error::Key { origin, .. }) if origin.starts_with("--"))
            });
            if usage { EXIT_USAGE } else { EXIT_FAILURE }
        }
    }
}

/// An error and its causes on one line, each said once: a cause whose text the message already
/// holds (an I/O error a `path: source` variant prints itself) is not repeated.
pub fn one_line(err: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in err.chain() {
        let text = cause.to_string();
        if !line.contains(&text) {
            if !line.is_empty() {
                line.push_str(": ");
            }
            line.push_str(&text);
        }
    }
    line
}

/// `sonarq <command> ...` (the Python wheel's `sonarq` console script): `args[1]` picks the
/// command, which then reads `args[2..]` and is named `sonarq <command>` in its messages.
pub fn sonarq(args: impl IntoIterator<Item = OsString>) -> u8 {
    let mut args: Vec<OsString> = args.into_iter().collect();
    let usage = "usage: sonarq <train|eval|convert> [OPTIONS] (sonarq <command> --help for each)";
    if args.len() < 2 {
        eprintln!("{usage}");
        return EXIT_USAGE;
    }
    let command = args.remove(1);
    let name = |c: &str| OsString::from(format!("sonarq {c}"));
    match command.to_str() {
        Some(c @ ("train" | "eval" | "convert")) => {
            args[0] = name(c);
            match c {
                "train" => commands::train(args),
                "eval" => commands::eval(args),
                _ => convert::convert(args),
            }
        }
        Some("-h" | "--help") => {
            println!("{usage}");
            0
        }
        Some("-V" | "--version") => {
            println!("sonarq {}", sonarq::VERSION);
            0
        }
        _ => {
            eprintln!("error: unknown command `{}`\n{usage}", command.display());
            EXIT_USAGE
        }
    }
}
