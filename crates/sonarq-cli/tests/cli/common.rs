//! Shared helpers for the facade's integration tests: running the binaries and reading outputs.

use std::path::Path;
use std::process::{Command, Output};

/// Runs the `train` binary with `args`.
pub fn train(args: &[&str]) -> Output {
    run(env!("CARGO_BIN_EXE_train"), args)
}

/// Runs the `eval` binary with `args`.
pub fn eval(args: &[&str]) -> Output {
    run(env!("CARGO_BIN_EXE_eval"), args)
}

fn run(exe: &str, args: &[&str]) -> Output {
    Command::new(exe).args(args).output().expect("the binary starts")
}

/// Parses `dir/summary.json`.
pub fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json exists");
    serde_json::from_str(&text).expect("summary.json is JSON")
}

/// `dir/metrics.csv` as (header, rows of numbers).
pub fn metrics(dir: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(dir.join("metrics.csv")).expect("metrics.csv exists");
    let mut lines = text.lines();
    let header = lines.next().expect("a header").split(',').map(str::to_owned).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse::<f64>().expect("a number")).collect()).collect();
    (header, rows)
}

/// The value of column `name` in every row.
pub fn column(header: &[String], rows: &[Vec<f64>], name: &str) -> Vec<f64> {
    let i = header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"));
    rows.iter().map(|r| r[i]).collect()
}
