//! The `train` and `eval` binaries end to end: outputs, agreement between files, determinism,
//! and one clear line for every kind of bad input.

use std::path::Path;

use crate::common::{column, eval, metrics, summary, train};

fn out_arg(dir: &Path) -> String {
    dir.display().to_string()
}

#[test]
fn a_short_run_writes_every_output_and_they_agree() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = train(&["--steps", "3000", "--window", "500", "--seed", "3", "--quiet", "--out", &out_arg(&out)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(o.stderr.is_empty(), "--quiet prints nothing: {}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "agent.json",
        "metrics.csv",
        "summary.json",
        "trajectory.png",
        "learning.png",
        "run.mcap",
        "config.toml",
    ] {
        let len = std::fs::metadata(out.join(f)).map_or(0, |m| m.len());
        assert!(len > 0, "{f} missing or empty");
    }
    let s = summary(&out);
    for key in [
        "steps",
        "distance_m",
        "failures",
        "collisions",
        "danger_zone",
        "external_resets",
        "escapes",
        "escape_resets",
        "escape_failures",
        "escape_moves",
        "mean_distance_between_failures_m",
        "coverage",
        "last_window",
        "world",
        "seed",
        "clusters",
        "steps_per_s",
        "wall_time_s",
        "sonarq_version",
    ] {
        assert!(s.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(s["steps"], 3000);
    assert_eq!(s["seed"], 3);
    assert_eq!(s["world"], "corridor loop");
    assert_eq!(s["world_source"], "shipped:corridor");
    let (header, rows) = metrics(&out);
    assert_eq!(rows.len(), 6, "3000 steps in windows of 500");
    let sum = |name: &str| column(&header, &rows, name).iter().sum::<f64>();
    assert_eq!(sum("steps"), 3000.0);
    assert_eq!(sum("failures"), s["failures"].as_f64().unwrap());
    assert_eq!(sum("collisions"), s["collisions"].as_f64().unwrap());
    for key in ["external_resets", "escapes", "escape_resets", "escape_failures", "escape_moves"] {
        assert_eq!(sum(key), s[key].as_f64().unwrap(), "{key}: the windows add up to the run");
    }
    assert!((sum("distance_m") - s["distance_m"].as_f64().unwrap()).abs() < 1e-6);
    let f = s["failures"].as_f64().unwrap();
    assert_eq!(f, s["collisions"].as_f64().unwrap() + s["danger_zone"].as_f64().unwrap());
    let mdbf = s["distance_m"].as_f64().unwrap() / f.max(1.0);
    assert!((s["mean_distance_between_failures_m"].as_f64().unwrap() - mdbf).abs() < 1e-9);
    assert_eq!(s["last_window"]["steps"], 300, "the final 10 % of the steps");
}

#[test]
fn an_enabled_failure_loop_escape_is_counted_in_the_summary_and_every_window() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = train(&[
        "--steps",
        "3000",
        "--window",
        "500",
        "--seed",
        "3",
        "--quiet",
        "--set",
        "env.escape.enabled=true",
        "--out",
        &out_arg(&out),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&out);
    let n = |key: &str| s[key].as_f64().unwrap();
    assert!(n("escapes") >= 1.0 && n("escape_moves") >= 1.0, "early training gets pinned: {s}");
    assert!(n("escape_failures") >= 1.0, "seed 3 has a failing escape move: {s}");
    assert_eq!(n("failures"), n("collisions") + n("danger_zone"), "escape failures are failures: {s}");
    let (header, rows) = metrics(&out);
    for key in ["failures", "escapes", "escape_resets", "escape_failures", "escape_moves"] {
        let sum: f64 = column(&header, &rows, key).iter().sum();
        assert_eq!(sum, n(key), "{key}: the windows add up to the run");
    }
}

#[test]
fn the_same_seed_gives_an_identical_agent() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, seed: &str| {
        let out = dir.path().join(name);
        let o = train(&[
            "--steps",
            "2000",
            "--seed",
            seed,
            "--record",
            "off",
            "--quiet",
            "--overwrite",
            "--out",
            &out_arg(&out),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read(out.join("agent.json")).unwrap()
    };
    assert_eq!(run("a", "11"), run("b", "11"));
    assert_ne!(run("a", "11"), run("c", "12"));
}

#[test]
fn print_config_writes_toml_that_loads_back() {
    let dir = tempfile::tempdir().unwrap();
    let o = train(&["--print-config", "--clusters", "20", "--steps", "77"]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("steps = 77") && text.contains("n_clusters = 20"), "{text}");
    let file = dir.path().join("c.toml");
    std::fs::write(&file, &text).unwrap();
    let o = train(&["--print-config", "--config", &out_arg(&file)]);
    assert_eq!(String::from_utf8(o.stdout).unwrap(), text);
}

fn one_error_line(o: &std::process::Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).trim().to_owned();
    assert!(!o.status.success());
    assert_eq!(err.lines().count(), 1, "one line, no backtrace: {err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

#[test]
fn bad_input_gives_one_clear_line_and_a_failing_exit_code() {
    let dir = tempfile::tempdir().unwrap();
    let o = train(&["--world", "/no/such/world.toml", "--steps", "10"]);
    assert!(one_error_line(&o).contains("/no/such/world.toml"));
    assert_eq!(o.status.code(), Some(1));

    let bad_world = dir.path().join("bad.toml");
    std::fs::write(&bad_world, "name = \"x\"\n[[wall]]\npoints = [[0, 0], [1, 0]]\nclosed = maybe\n")
        .unwrap();
    let err = one_error_line(&train(&["--world", &out_arg(&bad_world), "--steps", "10"]));
    assert!(err.contains("bad.toml:4"), "{err}");

    let bad_config = dir.path().join("c.toml");
    std::fs::write(&bad_config, "steps = 10\n[agent]\nclusterz = 3\n").unwrap();
    let err = one_error_line(&train(&["--config", &out_arg(&bad_config)]));
    assert!(err.contains("c.toml:3") && err.contains("clusterz"), "{err}");

    // An invalid value of a well-formed flag or key: exit 1, naming the key and the value.
    for (args, key) in [
        (vec!["--steps", "0"], "`steps` = 0"),
        (vec!["--clusters", "0", "--steps", "5"], "`agent.n_clusters` = 0"),
        (vec!["--set", "agent.eta=5", "--steps", "5"], "`agent.eta` = 5"),
    ] {
        let o = train(&args);
        let err = one_error_line(&o);
        assert!(err.contains(key), "{args:?}: {err}");
        assert_eq!(o.status.code(), Some(1), "{args:?}");
    }
    // A malformed flag value, an unknown flag or key: a usage error, exit 2, naming it.
    for (args, needle) in [
        (vec!["--robot", "tank"], "tank"),
        (vec!["--policy", "random"], "random"),
        (vec!["--learner", "dqn"], "dqn"),
        (vec!["--record", "sometimes"], "sometimes"),
        (vec!["--steps", "many"], "many"),
        (vec!["--clusters", "99999999999999999999999"], "99999999999999999999999"),
        (vec!["--set", "agent.etaa=0.1"], "agent.etaa"),
        (vec!["--set", "agent.n_clusters=lots"], "agent.n_clusters"),
        (vec!["--set", "agent.eta"], "KEY=VALUE"),
    ] {
        let o = train(&args);
        let err = one_error_line(&o);
        assert!(err.contains(needle), "{args:?}: {err}");
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    }

    let file = dir.path().join("a_file");
    std::fs::write(&file, "").unwrap();
    let err = one_error_line(&train(&["--steps", "5", "--out", &out_arg(&file.join("sub"))]));
    assert!(err.contains("a_file"), "{err}");

    let o = eval(&["--world", "corridor"]);
    assert_eq!(o.status.code(), Some(2), "eval needs --agent or --untrained");
}

#[test]
fn os_errors_are_said_once() {
    let dir = tempfile::tempdir().unwrap();
    let err = one_error_line(&eval(&["--agent", &out_arg(dir.path()), "--steps", "5"]));
    assert_eq!(err.matches("directory").count(), 1, "{err}");
}

#[test]
fn eval_of_a_missing_or_broken_agent_is_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let err = one_error_line(&eval(&["--agent", "/no/agent.json", "--steps", "5"]));
    assert!(err.contains("/no/agent.json"), "{err}");
    let broken = dir.path().join("agent.json");
    std::fs::write(&broken, "{\"format\": \"sonarq-agent\", \"version\": 99}").unwrap();
    let err = one_error_line(&eval(&["--agent", &out_arg(&broken), "--steps", "5"]));
    assert!(err.contains("version 99"), "{err}");
}

#[test]
fn help_lists_every_option_with_units_and_defaults() {
    let o = train(&["--help"]);
    let help = String::from_utf8(o.stdout).unwrap();
    for flag in [
        "--world",
        "--config",
        "--steps",
        "--seed",
        "--clusters",
        "--policy",
        "--robot",
        "--out",
        "--record",
        "--quiet",
        "--print-config",
        "--window",
    ] {
        assert!(help.contains(flag), "--help lacks {flag}");
    }
    assert!(help.contains("default: 100000") && help.contains("corridor"), "{help}");
}

#[test]
fn ctrl_c_ends_the_run_with_every_output_valid() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_train"))
        .args(["--steps", "100000000", "--map", "--quiet", "--out", &out_arg(&out)])
        .spawn()
        .unwrap();
    // Wait until the run is under way (run.mcap is created at the start), then interrupt it.
    let started = std::time::Instant::now();
    while !out.join("run.mcap").exists() && started.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    std::thread::sleep(std::time::Duration::from_millis(500));
    let killed = std::process::Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(killed.success());
    let status = child.wait().unwrap();
    assert!(status.success(), "an interrupted run exits cleanly: {status:?}");
    let s = summary(&out);
    assert_eq!(s["interrupted"], true);
    let steps = s["steps"].as_u64().unwrap();
    assert!(steps > 0 && steps < 100_000_000, "{steps}");
    let (header, rows) = metrics(&out);
    assert_eq!(
        column(&header, &rows, "steps").iter().sum::<f64>(),
        steps as f64,
        "the partial window is kept"
    );
    sonarq::learn::Agent::load(&out.join("agent.json")).expect("a valid checkpoint");
    let mcap = std::fs::read(out.join("run.mcap")).unwrap();
    assert!(mcap.ends_with(b"\x89MCAP0\r\n"), "the MCAP footer was written");
    assert!(s["map"]["occupied_recall"].as_f64().is_some(), "the map's figures: {}", s["map"]);
    sonarq::LoadedWorld::resolve(&out.join("map.yaml").display().to_string()).expect("the map is whole");
}

#[test]
fn set_reaches_any_key_with_the_meaning_of_the_config_file() {
    let dir = tempfile::tempdir().unwrap();
    let o =
        train(&["--print-config", "--set", "env.sonar.dropout_prob=0.05", "--set", "agent.policy=softmax"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let printed = String::from_utf8(o.stdout).unwrap();
    let file = dir.path().join("c.toml");
    std::fs::write(&file, "[env.sonar]\ndropout_prob = 0.05\n[agent]\npolicy = \"softmax\"\n").unwrap();
    let o = train(&["--print-config", "--config", &out_arg(&file)]);
    assert_eq!(String::from_utf8(o.stdout).unwrap(), printed, "--set and the file agree");
    let o = train(&["--print-config", "--config", &out_arg(&file), "--set", "agent.policy=greedy"]);
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(
        text.contains("policy = \"greedy\"") && text.contains("dropout_prob = 0.05"),
        "flags win key by key"
    );
}

#[test]
fn a_used_out_folder_is_refused_unless_overwrite_and_overwrite_clears_the_old_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let out_s = out_arg(&out);
    let args = |extra: &[&'static str]| {
        let mut a: Vec<String> = ["--steps", "300", "--quiet", "--out", &out_s].map(String::from).to_vec();
        a.extend(extra.iter().map(|s| (*s).to_owned()));
        a
    };
    let train = |a: Vec<String>| train(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(train(args(&[])).status.success());
    let o = train(args(&[]));
    let err = one_error_line(&o);
    assert!(err.contains("not empty") && err.contains("--overwrite"), "{err}");
    assert_eq!(o.status.code(), Some(1));
    let o = train(args(&["--overwrite", "--record", "off"]));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!out.join("run.mcap").exists(), "the old run's run.mcap is gone with --record off");
    assert_eq!(summary(&out)["steps"], 300);
}

#[test]
fn two_runs_on_one_folder_do_not_mix_the_second_fails_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let mut first = std::process::Command::new(env!("CARGO_BIN_EXE_train"))
        .args(["--steps", "100000000", "--map", "--quiet", "--out", &out_arg(&out)])
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while !out.join("run.mcap").exists() && started.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let second = train(&["--steps", "10", "--overwrite", "--out", &out_arg(&out)]);
    let err = one_error_line(&second);
    assert!(err.contains("another sonarq run"), "{err}");
    std::process::Command::new("kill").args(["-INT", &first.id().to_string()]).status().unwrap();
    assert!(first.wait().unwrap().success());
    assert_eq!(summary(&out)["interrupted"], true, "the first run's files, whole");
}

#[test]
fn eval_of_an_agent_refuses_flags_that_would_change_it_and_reports_its_greedy_policy() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let o = train(&[
        "--steps",
        "500",
        "--policy",
        "epsilon_greedy",
        "--quiet",
        "--record",
        "off",
        "--out",
        &out_arg(&run),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let agent = out_arg(&run.join("agent.json"));
    let err = one_error_line(&eval(&["--agent", &agent, "--clusters", "5", "--steps", "10"]));
    assert!(err.contains("agent.n_clusters") && err.contains('5') && err.contains("30"), "{err}");
    let err = one_error_line(&eval(&["--agent", &agent, "--learner", "grid", "--steps", "10"]));
    assert!(err.contains("learner"), "{err}");
    let config = out_arg(&run.join("config.toml"));
    let out = dir.path().join("eval");
    let o =
        eval(&["--agent", &agent, "--config", &config, "--steps", "200", "--quiet", "--out", &out_arg(&out)]);
    assert!(
        o.status.success(),
        "the run's own config.toml agrees with its agent: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(summary(&out)["policy"], "greedy", "eval acts greedily");
    assert_eq!(summary(&out)["trained_policy"], "epsilon_greedy");
}

#[test]
fn several_worlds_are_trained_in_turn_and_reported_each() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = train(&[
        "--world",
        "corridor",
        "--world",
        "ring",
        "--steps",
        "3000",
        "--set",
        "worlds.switch_every=500",
        "--record",
        "off",
        "--quiet",
        "--out",
        &out_arg(&out),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&out);
    let worlds = s["worlds"].as_array().unwrap();
    assert_eq!(worlds.len(), 2);
    assert_eq!(
        (worlds[0]["source"].as_str(), worlds[1]["source"].as_str()),
        (Some("shipped:corridor"), Some("shipped:ring"))
    );
    assert_eq!(
        (worlds[0]["steps"].as_u64(), worlds[1]["steps"].as_u64()),
        (Some(1500), Some(1500)),
        "500 steps in turn"
    );
    let sum = |key: &str| worlds.iter().map(|w| w[key].as_f64().unwrap()).sum::<f64>();
    assert_eq!(sum("failures"), s["failures"].as_f64().unwrap());
    assert_eq!(sum("free_cells"), s["free_cells"].as_f64().unwrap(), "cells of both worlds");
    assert_eq!(s["world"], "corridor loop + ring");
}

#[test]
fn the_wander_preset_is_a_layer_under_the_flags_and_its_agent_evaluates() {
    let shown = |args: &[&str]| {
        let o = train(&[&["--print-config"], args].concat());
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        toml::from_str::<toml::Table>(&String::from_utf8(o.stdout).unwrap()).unwrap()
    };
    let c = shown(&["--preset", "wander"]);
    assert_eq!(c["agent"]["n_actions"].as_integer(), Some(4));
    assert_eq!(c["coding"]["scale"].as_str(), Some("log"));
    assert_eq!(c["worlds"]["restart_every"].as_integer(), Some(5000));
    assert_eq!(c["env"]["actions"].as_array().map(Vec::len), Some(4));
    let c = shown(&["--preset", "wander", "--set", "agent.gamma=0.9", "--policy", "greedy"]);
    assert_eq!(c["agent"]["gamma"].as_float(), Some(0.9), "flags override the preset");
    assert_eq!(c["agent"]["policy"].as_str(), Some("greedy"));
    let err = one_error_line(&train(&["--preset", "fast", "--print-config"]));
    assert!(err.contains("fast") && err.contains("wander"), "{err}");

    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let o = train(&[
        "--preset",
        "wander",
        "--steps",
        "3000",
        "--set",
        "agent.epsilon_decay_steps=2000",
        "--set",
        "worlds.restart_every=1000",
        "--record",
        "off",
        "--quiet",
        "--out",
        &out_arg(&run),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let agent = out_arg(&run.join("agent.json"));
    let text = std::fs::read_to_string(run.join("agent.json")).unwrap();
    let checkpoint: serde_json::Value = serde_json::from_str(&text).unwrap();
    let epsilon = |v: &serde_json::Value| v.pointer("/config/epsilon").and_then(serde_json::Value::as_f64);
    assert_eq!(epsilon(&checkpoint), Some(0.1), "the checkpoint keeps the configured ε: {text:.300}");
    for extra in [&["--preset", "wander"][..], &["--config", &out_arg(&run.join("config.toml"))][..]] {
        let out = dir.path().join(format!("eval{}", extra[0]));
        let out_text = out_arg(&out);
        let args =
            [&["--agent", &agent, "--steps", "300", "--quiet", "--record", "off", "--out", &out_text], extra]
                .concat();
        let o = eval(&args);
        assert!(o.status.success(), "{extra:?}: {}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(summary(&out)["policy"], "greedy");
    }
}
