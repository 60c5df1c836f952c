//! Checkpoints: round trip, exact continuation, and clear errors on bad files.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly on any error")]

use std::path::Path;

use sonarq_learn::{Agent, AgentConfig, LearnError, PolicyKind};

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
