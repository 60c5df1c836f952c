//! `convert`: see [`sonarq_cli`] and `convert --help`.

use std::process::ExitCode;

fn main() -> ExitCode {
    sonarq_cli::convert::convert_main(std::env::args_os())
}
