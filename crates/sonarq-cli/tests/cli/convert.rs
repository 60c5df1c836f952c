//! The `convert` binary, and imported worlds everywhere a world is accepted: every importer's
//! fixture converts to TOML that loads as the same world, bad input gets one clear error line,
//! and `train --world` runs on `.wld`, `.map` and ROS `.yaml` files.

use std::path::PathBuf;
use std::process::{Command, Output};

use sonarq::sim::World;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../sonarq-sim/tests/data").join(name)
}

fn convert(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_convert")).args(args).output().expect("convert starts")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn every_fixture_converts_to_toml_with_the_same_geometry() {
    let dir = tempfile::tempdir().expect("tempdir");
    for name in ["room.wld", "room.map", "room.yaml", "room_ascii.yaml", "room_rotated.yaml"] {
        let input = fixture(name);
        let out = dir.path().join(format!("{name}.toml"));
        let o = convert(&[&input.display().to_string(), &out.display().to_string()]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let report = String::from_utf8_lossy(&o.stdout);
        assert!(report.contains("segments") && report.contains("obstacles"), "{name}: {report}");
        let original = World::load(&input).expect("the fixture loads");
        let converted = World::load(&out).expect("the TOML loads");
        assert_eq!(converted.segments(), original.segments(), "{name}: same segments");
        assert_eq!(converted.obstacles(), original.obstacles(), "{name}: same obstacles");
        assert_eq!(converted.start().is_some(), original.start().is_some(), "{name}: start kept");
        if let (Some(a), Some(b)) = (converted.start(), original.start()) {
            assert!(
                (a.x - b.x).abs() < 1e-12 && (a.y - b.y).abs() < 1e-12 && (a.theta - b.theta).abs() < 1e-12
            );
        }
    }
}

#[test]
fn unknown_free_drops_the_unknown_block_and_the_frame() {
    let dir = tempfile::tempdir().expect("tempdir");
    let strict = dir.path().join("strict.toml");
    let lax = dir.path().join("lax.toml");
    let input = fixture("room.yaml").display().to_string();
    assert!(convert(&["--quiet", &input, &strict.display().to_string()]).status.success());
    let o = convert(&["--unknown-free", "-q", &input, &lax.display().to_string()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stdout.is_empty(), "--quiet prints nothing");
    let (strict, lax) = (World::load(&strict).expect("loads"), World::load(&lax).expect("loads"));
    assert!(lax.obstacles().len() < strict.obstacles().len());
}

#[test]
fn bad_input_gets_one_error_line_and_writes_nothing() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("out.toml");
    let out_arg = out.display().to_string();
    let o = convert(&["/no/such/map.wld", &out_arg]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.starts_with("error: ") && err.contains("/no/such/map.wld"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    let bad = dir.path().join("bad.map");
    std::fs::write(&bad, "2D-Map\nLINES\n0 0 1000 zero\n").expect("write");
    let err = stderr(&convert(&[&bad.display().to_string(), &out_arg]));
    assert!(err.contains("bad.map:3:") && err.contains("zero"), "{err}");
    assert!(!out.exists(), "nothing written on error");
    let err = stderr(&convert(&[&fixture("room.wld").display().to_string(), "out.json"]));
    assert!(err.contains(".toml"), "{err}");
    assert_eq!(convert(&[]).status.code(), Some(2), "usage errors exit with 2");
}

#[test]
fn train_runs_on_imported_worlds() {
    let dir = tempfile::tempdir().expect("tempdir");
    for name in ["room.wld", "room.map", "room.yaml"] {
        let out = dir.path().join(name);
        let o = Command::new(env!("CARGO_BIN_EXE_train"))
            .args(["--world", &fixture(name).display().to_string(), "--steps", "300", "--quiet"])
            .args(["--out", &out.display().to_string()])
            .output()
            .expect("train starts");
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let summary = std::fs::read_to_string(out.join("summary.json")).expect("summary.json");
        assert!(summary.contains("\"steps\": 300"), "{name}: {summary}");
    }
}
