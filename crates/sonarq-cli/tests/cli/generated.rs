//! Generated worlds on the command line: `--world gen:<kind>:<seed>[:key=value...]` trains in
//! the world the spec names (and labels it so), a family `gen:<kind>:<a>..<b>` trains over one
//! world per seed, and a bad spec is one clear line.

use crate::common::{summary, train};

fn run(worlds: &[&str], steps: &str, out: &std::path::Path) -> std::process::Output {
    let out = out.display().to_string();
    let mut args: Vec<&str> = Vec::new();
    for w in worlds {
        args.extend(["--world", w]);
    }
    args.extend(["--steps", steps, "--record", "off", "--quiet", "--out", &out]);
    train(&args)
}

#[test]
fn a_generated_world_trains_and_is_named_by_its_spec() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = run(&["gen:maze:3"], "2000", &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&out);
    assert_eq!(s["world"], "gen:maze:3");
    assert_eq!(s["world_source"], "gen:maze:3");
    assert_eq!(s["steps"], 2000);
    assert!(s["free_cells"].as_u64().unwrap() > 100, "{}", s["free_cells"]);
}

#[test]
fn a_family_trains_over_one_world_per_seed_and_params_reach_each() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = run(&["gen:rooms:0..3:door=1", "corridor"], "2000", &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&out);
    let sources: Vec<&str> =
        s["worlds"].as_array().unwrap().iter().map(|w| w["source"].as_str().unwrap()).collect();
    assert_eq!(
        sources,
        ["gen:rooms:0:door=1", "gen:rooms:1:door=1", "gen:rooms:2:door=1", "shipped:corridor"]
    );
}

#[test]
fn a_bad_spec_is_one_line_naming_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    for (spec, needles) in [
        ("gen:tunnel:1", &["\"tunnel\"", "maze, rooms, hall, network"][..]),
        ("gen:maze:1:width=0.3", &["maze.width", "0.3", "[1, 5]"][..]),
        ("gen:maze:1:depth=2", &["\"depth\"", "width, wall, cols, rows, loops"][..]),
        ("gen:hall:9..2", &["empty"][..]),
    ] {
        let o = run(&[spec], "10", &dir.path().join("run"));
        let err = String::from_utf8_lossy(&o.stderr).trim().to_owned();
        assert_eq!(o.status.code(), Some(1), "{spec}: {err}");
        assert_eq!(err.lines().count(), 1, "{spec}: one line: {err}");
        for needle in needles {
            assert!(err.contains(needle), "{spec}: {err} names {needle}");
        }
    }
}
