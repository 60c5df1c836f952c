//! `eval`: see [`sonarq_cli`] and `eval --help`.

use std::process::ExitCode;

fn main() -> ExitCode {
    sonarq_cli::commands::eval_main(std::env::args_os())
}
