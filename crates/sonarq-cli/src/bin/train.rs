//! `train`: see [`sonarq_cli`] and `train --help`.

use std::process::ExitCode;

fn main() -> ExitCode {
    sonarq_cli::commands::train_main(std::env::args_os())
}
