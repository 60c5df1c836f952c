//! Named bundles of keys that sit under the config file and the flags: `--preset wander`,
//! `sonarq.train(preset="wander")`. A preset is TOML text in the one schema, so
//! `--print-config` shows what it set and any explicit key overrides it.

use crate::error::{Error, Result};

/// `wander`: the beyond-the-paper variant the wandering suite (`experiments/wander_suite.py`)
/// measured best — a turn-in-place action with a cost, a small reward for driving straight, a
/// cost near walls, log coding of the min of the last two readings, γ = 0.95, ε decaying to 0
/// over 80 % of the default run, restarts every 5 000 steps and the failure-loop escape.
pub const WANDER: &str = include_str!("presets/wander.toml");

/// Every preset, by name.
pub const PRESETS: [(&str, &str); 1] = [("wander", WANDER)];

/// The TOML text of preset `name`; an unknown name is an error listing the known ones.
pub fn preset_toml(name: &str) -> Result<&'static str> {
    PRESETS.iter().find(|(n, _)| *n == name).map(|(_, text)| *text).ok_or_else(|| {
        let known: Vec<&str> = PRESETS.iter().map(|(n, _)| *n).collect();
        Error::invalid("preset", name, format!("unknown preset; known: {}", known.join(", ")))
    })
}

/// What the origin of a preset's keys starts with.
const ORIGIN_PREFIX: &str = "preset ";

/// The origin a preset's keys are reported under (`preset wander`).
pub fn preset_origin(name: &str) -> String {
    format!("{ORIGIN_PREFIX}{name}")
}

/// Whether a key's origin ([`super::ConfigLayers::origin`]) is a preset.
pub fn is_preset_origin(origin: &str) -> bool {
    origin.starts_with(ORIGIN_PREFIX)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ConfigLayers;

    #[test]
    fn every_preset_is_a_valid_config() {
        for (name, _) in PRESETS {
            let mut layers = ConfigLayers::new();
            layers.add_preset(name).unwrap();
            layers.build().unwrap().validate().unwrap_or_else(|e| panic!("preset {name}: {e}"));
        }
    }

    #[test]
    fn unknown_presets_are_named_with_the_known_ones() {
        let msg = preset_toml("fast").unwrap_err().to_string();
        assert!(msg.contains("fast") && msg.contains("wander"), "{msg}");
    }

    #[test]
    fn explicit_keys_override_the_preset() {
        let mut layers = ConfigLayers::new();
        layers.add_preset("wander").unwrap();
        layers.set_assignment("agent.gamma=0.9", "--set").unwrap();
        let c = layers.build().unwrap();
        assert_eq!(c.agent.gamma, 0.9);
        assert_eq!(c.agent.n_actions, 4, "the rest of the preset stays");
        assert_eq!(layers.origin("agent.n_actions"), Some("preset wander"));
        assert_eq!(layers.origin("agent.gamma"), Some("--set agent.gamma"));
    }
}
