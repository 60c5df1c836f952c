//! `eval`: see [`sonarq_cli`] and `eval --help`.

use std::process::ExitCode;

fn main() -> ExitCode {
    ExitCode::from(sonarq_cli::commands::eval(std::env::args_os()))
}
