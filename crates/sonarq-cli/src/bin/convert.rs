//! `convert`: see [`sonarq_cli`] and `convert --help`.

use std::process::ExitCode;

fn main() -> ExitCode {
    ExitCode::from(sonarq_cli::convert::convert(std::env::args_os()))
}
