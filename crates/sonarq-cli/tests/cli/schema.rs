//! The CLI side of the one-schema walk: every key `--print-config` shows is reachable with
//! `--set KEY=VALUE` and means what it means in a TOML file; every parameter flag is the short
//! form of its key. (The Python side is `python/tests/test_config_schema.py`.)

use serde_json::Value;
use sonarq_cli::args::FLAG_KEYS;

use crate::common::train;

/// Every (dotted key, value) whose value is not a table (a tagged table such as a footprint is
/// one value).
fn leaves(tree: &Value, prefix: &str, out: &mut Vec<(String, Value)>) {
    let Value::Object(map) = tree else { return };
    for (key, value) in map {
        let path = format!("{prefix}{key}");
        match value {
            Value::Object(inner) if !inner.contains_key("kind") => leaves(value, &format!("{path}."), out),
            _ => out.push((path, value.clone())),
        }
    }
}

/// Keys that must equal another part of the config (the robot's sonars, the action set): the
/// walk changes them alone, so it checks that the error names them.
const TIED: [&str; 2] = ["agent.n_inputs", "agent.n_actions"];

/// A different valid value of the same type (positive floats shrink by a tenth, so ranges such
/// as γ < 1 hold).
fn other(key: &str, value: &Value) -> Value {
    let alternatives = [
        ("learner", "grid"),
        ("agent.policy", "softmax"),
        ("linear.traces", "accumulating"),
        ("env.sonar.reduction", "mean"),
        ("env.sonar.caster", "query_pipeline"),
        ("record.compression", "lz4"),
        ("coding.scale", "log"),
        ("live.address", "localhost"),
        ("live.rate", "max"),
        ("task", "goal"),
        ("goal.coordination", "arbitrated"),
        ("goal.task.source", "drawn"),
        ("goal.task.guidance", "planned"),
    ];
    match value {
        Value::Bool(b) => Value::Bool(!b),
        Value::Number(n) if n.is_u64() => Value::from(n.as_u64().unwrap_or(0) + 1),
        Value::Number(n) => match n.as_f64().unwrap_or(0.0) {
            0.0 => Value::from(0.01),
            v => Value::from(v * 0.9),
        },
        Value::String(_) => {
            let alt = alternatives.iter().find(|(k, _)| *k == key);
            Value::String(alt.unwrap_or_else(|| panic!("no alternative listed for {key}")).1.to_owned())
        }
        // An empty list (no reward terms) gets one value per default action.
        Value::Array(items) if items.is_empty() => Value::from(vec![0.01, 0.0, 0.0]),
        Value::Array(items) => {
            let mut items = items.clone();
            items[0] = other(key, &items[0]);
            Value::Array(items)
        }
        Value::Object(map) => {
            let mut map = map.clone();
            let name = map.keys().find(|k| *k != "kind").cloned().unwrap_or_default();
            let changed = other(&format!("{key}.{name}"), &map[&name]);
            map.insert(name, changed);
            Value::Object(map)
        }
        Value::Null => panic!("{key}: null"),
    }
}

fn toml_literal(value: &Value) -> String {
    let value: toml::Value = serde_json::from_value(value.clone()).expect("a TOML value");
    value.to_string()
}

fn print_config(args: &[&str]) -> String {
    let o = train(&[&["--print-config"], args].concat());
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).expect("UTF-8")
}

#[test]
fn every_key_is_reachable_with_set_and_means_what_the_file_says() {
    let dir = tempfile::tempdir().expect("tempdir");
    let defaults_text = print_config(&[]);
    let defaults: toml::Table = toml::from_str(&defaults_text).expect("TOML");
    let mut keys = Vec::new();
    leaves(&serde_json::to_value(defaults).expect("JSON"), "", &mut keys);
    assert!(keys.len() > 40, "the walk sees the whole schema: {}", keys.len());
    for (key, value) in keys {
        let changed = other(&key, &value);
        let literal = toml_literal(&changed);
        let (table, leaf) = key.rsplit_once('.').map_or(("", key.as_str()), |(t, l)| (t, l));
        let header = if table.is_empty() { String::new() } else { format!("[{table}]\n") };
        let file = dir.path().join("c.toml");
        std::fs::write(&file, format!("{header}{leaf} = {literal}\n")).expect("write");
        if TIED.contains(&key.as_str()) {
            let o = train(&["--print-config", "--set", &format!("{key}={literal}")]);
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(!o.status.success() && err.contains(&format!("`{key}`")), "{key}: {err}");
            continue;
        }
        let by_file = print_config(&["--config", &file.display().to_string()]);
        let by_set = print_config(&["--set", &format!("{key}={literal}")]);
        assert_eq!(by_set, by_file, "{key}");
        assert_ne!(by_set, defaults_text, "{key}: the change landed");
    }
}

#[test]
fn every_parameter_flag_is_its_key() {
    let values = [
        ("--steps", "77"),
        ("--seed", "5"),
        ("--window", "250"),
        ("--trajectory-steps", "12"),
        ("--clusters", "21"),
        ("--policy", "softmax"),
        ("--learner", "grow"),
        ("--robot", "disc"),
        ("--record", "3"),
        // A switch: no value, it sets its key to true.
        ("--map", ""),
        ("--live", ""),
        ("--live-rate", "max"),
        ("--task", "goal"),
        ("--coordination", "arbitrated"),
        ("--guidance", "planned"),
        ("--robots", "3"),
    ];
    assert_eq!(values.len(), FLAG_KEYS.len(), "a value for every flag");
    for (flag, value) in values {
        let key = FLAG_KEYS.iter().find(|(f, _)| *f == flag).map(|(_, k)| *k).expect("listed");
        let (by_flag, literal) = if value.is_empty() {
            (print_config(&[flag]), "true".to_owned())
        } else {
            let literal =
                if value.parse::<f64>().is_ok() { value.to_owned() } else { format!("\"{value}\"") };
            (print_config(&[flag, value]), literal)
        };
        assert_eq!(by_flag, print_config(&["--set", &format!("{key}={literal}")]), "{flag} = {key}");
    }
}

#[test]
fn live_with_an_address_sets_the_address_and_port_too() {
    let by_flag = print_config(&["--live", "0.0.0.0:9000"]);
    let by_set = print_config(&[
        "--set",
        "live.enabled=true",
        "--set",
        "live.address=\"0.0.0.0\"",
        "--set",
        "live.port=9000",
    ]);
    assert_eq!(by_flag, by_set, "--live HOST:PORT");
    let v6 = print_config(&["--live", "[::1]:0"]);
    let v6_set = print_config(&[
        "--set",
        "live.enabled=true",
        "--set",
        "live.address=\"::1\"",
        "--set",
        "live.port=0",
    ]);
    assert_eq!(v6, v6_set, "--live [IPv6]:PORT");
    assert_eq!(
        print_config(&["--live", "9001"]),
        print_config(&["--set", "live.enabled=true", "--set", "live.port=9001"])
    );
    let o = train(&["--live", "localhost:99999", "--print-config"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("99999"), "a bad port is named: {err}");
}
