//! `train`: see [`sonarq_cli`] and `train --help`.

use std::process::ExitCode;

fn main() -> ExitCode {
    ExitCode::from(sonarq_cli::commands::train(std::env::args_os()))
}
