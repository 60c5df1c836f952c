//! Checkpoints: round trip, exact continuation, every version-1 file still loading, and clear
//! errors (of the right variant) on bad files and paths.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly on any error")]

use std::path::{Path, PathBuf};

use sonarq_learn::{
    Agent, AgentConfig, AnyLearner, GridConfig, GridQ, GrowConfig, GrowQ, LearnError, Learner, LearnerKind,
    LinearConfig, LinearQ, PolicyKind, TraceKind,
};

fn input(t: u32) -> Vec<f64> {
    (0..8).map(|i| (f64::from(t) * 0.021 * f64::from(i + 1)).cos()).collect()
}

fn advance(agent: &mut Agent, from: u32, to: u32) {
    for t in from..to {
        if t % 53 == 52 {
            agent.fail(&input(t), -1.0).unwrap();
        } else {
            agent.step(&input(t), 0.0).unwrap();
        }
    }
}

fn explorer() -> Agent {
    let config = AgentConfig { policy: PolicyKind::EpsilonGreedy, epsilon: 0.3, ..AgentConfig::default() };
    Agent::new(config, 8).unwrap()
}

#[test]
fn save_load_continue_equals_the_uninterrupted_run() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("agent.json");
    let mut uninterrupted = explorer();
    advance(&mut uninterrupted, 0, 2_000);

    let mut first = explorer();
    advance(&mut first, 0, 1_000);
    first.save(&path).unwrap();
    let mut resumed = Agent::load(&path).unwrap();
    assert_eq!(resumed, first, "the loaded agent equals the saved one, RNG and traces included");
    advance(&mut resumed, 1_000, 2_000);
    assert_eq!(resumed, uninterrupted);
}

#[test]
fn checkpoint_holds_every_documented_field() {
    let mut agent = explorer();
    advance(&mut agent, 0, 10);
    let v: serde_json::Value = serde_json::from_str(&agent.to_checkpoint_json()).unwrap();
    for key in ["format", "version", "config", "weights", "q", "traces", "previous", "rng"] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["version"], 1);
    assert_eq!(v["weights"].as_array().unwrap().len(), 30);
    assert_eq!(v["q"][0].as_array().unwrap().len(), 3);
}

fn load_text(text: &str) -> LearnError {
    Agent::from_checkpoint_json(text, Path::new("bad.json")).unwrap_err()
}

#[test]
fn truncated_and_garbage_files_are_clear_errors() {
    let text = explorer().to_checkpoint_json();
    let msg = load_text(&text[..text.len() / 2]).to_string();
    assert!(msg.contains("bad.json") && msg.contains("not valid JSON"), "{msg}");
    let msg = load_text("\u{1}\u{2}garbage").to_string();
    assert!(msg.contains("not valid JSON"), "{msg}");
    assert!(load_text("").to_string().contains("bad.json"));
    let msg = load_text(r#"{"format": "something-else", "version": 1}"#).to_string();
    assert!(msg.contains("format"), "{msg}");
}

#[test]
fn wrong_version_names_found_and_supported() {
    let text = explorer().to_checkpoint_json().replace("\"version\": 1", "\"version\": 7");
    let err = load_text(&text);
    assert!(matches!(err, LearnError::CheckpointVersion { found: 7, supported: 1, .. }), "{err}");
}

fn edited(edit: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut v: serde_json::Value = serde_json::from_str(&explorer().to_checkpoint_json()).unwrap();
    edit(&mut v);
    v.to_string()
}

#[test]
fn shape_range_and_key_errors_name_the_field() {
    type Edit = fn(&mut serde_json::Value);
    let cases: [(Edit, &str); 6] = [
        (|v| drop(v["weights"].as_array_mut().unwrap().pop()), "weights"),
        (|v| drop(v["q"][3].as_array_mut().unwrap().pop()), "`q`"),
        (|v| v["traces"][0][0] = 2.0.into(), "traces"),
        (|v| v["previous"] = serde_json::json!([30, 0]), "previous"),
        (|v| v["config"]["alpha"] = 0.0.into(), "alpha"),
        (|v| v["extra"] = 1.into(), "extra"),
    ];
    for (edit, needle) in cases {
        let msg = load_text(&edited(edit)).to_string();
        assert!(msg.contains(needle), "expected {needle}: {msg}");
    }
}

#[test]
fn loading_a_missing_file_names_it() {
    let msg = Agent::load(Path::new("/nonexistent/agent.json")).unwrap_err().to_string();
    assert!(msg.contains("/nonexistent/agent.json"), "{msg}");
}

/// The coded inputs the version-1 test data were trained on.
fn data_input(t: u32) -> Vec<f64> {
    (0..8).map(|i| (f64::from(t) * 0.037 * f64::from(i + 1)).cos() * 0.9 + 0.05 * f64::from(i % 3)).collect()
}

/// 300 steps, a failure every 41st, ending mid-trial (previous step and traces set).
fn drive(learner: &mut impl Learner) {
    for t in 0..300 {
        if t % 41 == 40 {
            learner.fail(&data_input(t), -1.0).unwrap();
        } else {
            learner.step(&data_input(t), 0.0).unwrap();
        }
    }
}

/// The learner each file in `tests/data` holds, rebuilt: the files were written by the code
/// before the checkpoint envelope was unified, from exactly these runs.
fn data_learner(kind: LearnerKind) -> AnyLearner {
    let config = AgentConfig {
        n_clusters: 5,
        policy: PolicyKind::EpsilonGreedy,
        epsilon: 0.2,
        lam: 0.5,
        ..AgentConfig::default()
    };
    let mut learner: AnyLearner = match kind {
        LearnerKind::Kohonen => Agent::new(config, 11).unwrap().into(),
        LearnerKind::Grid => GridQ::new(config, GridConfig { bins: 2 }, 12).unwrap().into(),
        LearnerKind::Linear => {
            let linear = LinearConfig { tilings: 2, tiles: 2, pairs: true, traces: TraceKind::Accumulating };
            LinearQ::new(config, linear, 13).unwrap().into()
        }
        LearnerKind::Grow => {
            GrowQ::new(config, GrowConfig { max_clusters: 6, threshold: 0.4 }, 14).unwrap().into()
        }
    };
    drive(&mut learner);
    learner
}

fn data_file(kind: LearnerKind) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/data/v1-{}.json", kind.name()))
}

#[test]
fn every_version_1_checkpoint_loads_and_writes_back_byte_for_byte() {
    for kind in LearnerKind::ALL {
        let path = data_file(kind);
        let text = std::fs::read_to_string(&path).unwrap();
        let loaded = AnyLearner::load(&path).unwrap();
        assert_eq!(loaded.kind(), kind);
        assert_eq!(loaded.checkpoint_json(), text, "{kind:?}: the same bytes back");
        assert_eq!(loaded, data_learner(kind), "{kind:?}: the same run gives the same learner");
        assert_eq!(data_learner(kind).checkpoint_json(), text, "{kind:?}: and the same file");
    }
}

#[test]
fn an_applications_context_rides_along_and_leaves_the_learner_as_it_was() {
    let dir = tempfile::tempdir().unwrap();
    let context = serde_json::json!({"task": "goal", "env": {"actions": [{"turn_deg": 0.0}]}});
    for kind in LearnerKind::ALL {
        let learner = data_learner(kind);
        let path = dir.path().join(format!("{}.json", kind.name()));
        learner.save_checkpoint_with(&path, Some(&context)).unwrap();
        assert_eq!(AnyLearner::load(&path).unwrap(), learner, "{kind:?}: the context is not the body");
        assert_eq!(sonarq_learn::checkpoint::read_context(&path).unwrap(), Some(context.clone()));
        let bare = std::fs::read_to_string(data_file(kind)).unwrap();
        assert_eq!(sonarq_learn::checkpoint::context_of(&bare, &path).unwrap(), None, "{kind:?}");
    }
    let msg = sonarq_learn::checkpoint::context_of("{", Path::new("a.json")).unwrap_err().to_string();
    assert!(msg.contains("a.json") && msg.contains("not valid JSON"), "{msg}");
}

#[test]
fn typed_loaders_read_their_own_version_1_files_and_name_the_others() {
    let text = |kind| std::fs::read_to_string(data_file(kind)).unwrap();
    let p = Path::new("v1.json");
    Agent::load(&data_file(LearnerKind::Kohonen)).unwrap();
    GridQ::from_checkpoint_json(&text(LearnerKind::Grid), p).unwrap();
    LinearQ::from_checkpoint_json(&text(LearnerKind::Linear), p).unwrap();
    GrowQ::from_checkpoint_json(&text(LearnerKind::Grow), p).unwrap();
    let err = Agent::from_checkpoint_json(&text(LearnerKind::Grow), p).unwrap_err();
    assert!(matches!(err, LearnError::InvalidCheckpoint { .. }), "{err}");
    assert!(err.to_string().contains("grow learner's checkpoint, not a kohonen one"), "{err}");
    let err = GridQ::from_checkpoint_json(&text(LearnerKind::Kohonen), p).unwrap_err().to_string();
    assert!(err.contains("kohonen learner's checkpoint, not a grid one"), "{err}");
}

#[test]
fn header_errors_name_the_key() {
    let cases = [
        (r#"{"version": 1}"#, "`format`"),
        (r#"{"format": 3, "version": 1}"#, "`format`"),
        (r#"{"format": "sonarq-agent"}"#, "`version`"),
        (r#"{"format": "sonarq-agent", "version": "1"}"#, "`version`"),
        (r#"{"format": "sonarq-agent", "version": 1, "learner": "grid"}"#, "no `learner` tag"),
        (r#"{"format": "sonarq-learner", "version": 1}"#, "`learner`"),
        (r#"{"format": "sonarq-learner", "version": 1, "learner": "kohonen"}"#, "\"kohonen\""),
        (r#"{"format": "sonarq-agent", "format": "sonarq-agent", "version": 1}"#, "duplicate field `format`"),
        ("[1, 2]", "checkpoint object"),
    ];
    for (text, needle) in cases {
        let err = AnyLearner::from_checkpoint_json(text, Path::new("h.json")).unwrap_err();
        assert!(matches!(err, LearnError::InvalidCheckpoint { .. }), "{text}: {err}");
        assert!(err.to_string().contains(needle), "{text}: expected {needle}: {err}");
    }
    let err =
        AnyLearner::from_checkpoint_json(r#"{"format": "sonarq-learner", "version": 2}"#, Path::new("h"))
            .unwrap_err();
    assert!(matches!(err, LearnError::CheckpointVersion { found: 2, supported: 1, .. }), "{err}");
}

#[test]
fn a_non_utf8_or_non_json_file_is_invalid_checkpoint_data_not_an_io_error() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = dir.path().join("latin1.json");
    std::fs::write(&bytes, b"{\"format\": \"sonarq-agent\xe9\"}").unwrap();
    for err in [Agent::load(&bytes).unwrap_err(), AnyLearner::load(&bytes).unwrap_err()] {
        assert!(matches!(err, LearnError::InvalidCheckpoint { .. }), "{err}");
        let msg = err.to_string();
        assert!(msg.contains("latin1.json") && msg.contains("UTF-8") && msg.contains("offset 24"), "{msg}");
    }
    let text = dir.path().join("text.json");
    std::fs::write(&text, "agent: yes\n").unwrap();
    let err = AnyLearner::load(&text).unwrap_err();
    assert!(
        matches!(err, LearnError::InvalidCheckpoint { .. }) && err.to_string().contains("not valid JSON"),
        "{err}"
    );
}

#[test]
fn a_directory_or_a_missing_file_is_an_io_error_naming_the_path() {
    let dir = tempfile::tempdir().unwrap();
    match Agent::load(dir.path()).unwrap_err() {
        LearnError::Io { path, source } => {
            assert_eq!(path, dir.path());
            assert_eq!(source.kind(), std::io::ErrorKind::InvalidInput);
            assert!(source.to_string().contains("a directory"), "{source}");
        }
        other => panic!("expected an I/O error, got {other}"),
    }
    let missing = dir.path().join("none.json");
    let err = AnyLearner::load(&missing).unwrap_err();
    assert!(
        matches!(&err, LearnError::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound),
        "{err}"
    );
}

#[cfg(unix)]
#[test]
fn a_fifo_or_a_device_is_refused_without_blocking_or_reading_forever() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("agent.json");
    assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    for path in [fifo.as_path(), Path::new("/dev/zero")] {
        let err = AnyLearner::load(path).unwrap_err();
        assert!(
            matches!(&err, LearnError::Io { source, .. } if source.kind() == std::io::ErrorKind::InvalidInput),
            "{err}"
        );
        assert!(err.to_string().contains("not a regular file"), "{err}");
    }
}
