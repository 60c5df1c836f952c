//! Named bundles of keys that sit under the config file and the flags: `--preset wander`,
//! `sonarq.train(preset="wander")`. A preset is TOML text in the one schema, so
//! `--print-config` shows what it set and any explicit key overrides it.

use crate::error::{Error, Result};

/// `wander`: the beyond-the-paper variant the wandering suite (`experiments/wander_suite.py`)
/// measured best — a turn-in-place action with a cost, a small reward for driving straight, a
/// cost near walls, log coding of the min of the last two readings, γ = 0.95, ε decaying to 0
/// over 80 % of the default run, restarts every 5 000 steps and the failure-loop escape.
pub const WANDER: &str = include_str!("presets/wander.toml");

/// `goal`: the goal seeker the goal-seeking experiment (`experiments/goal_seeking.py`) measured
/// best — `wander`'s avoider without its restarts, arbitrated with a turn-toward-the-goal rule
/// that follows a planner's guidance (`goal.task.guidance = "planned"`).
pub const GOAL: &str = include_str!("presets/goal.toml");

/// Every preset, by name, as the TOML layers it applies in order (later ones override).
pub const PRESETS: [(&str, &[&str]); 2] = [("wander", &[WANDER]), ("goal", &[WANDER, GOAL])];

/// The TOML layers of preset `name`; an unknown name is an error listing the known ones.
pub fn preset_layers(name: &str) -> Result<&'static [&'static str]> {
    PRESETS.iter().find(|(n, _)| *n == name).map(|(_, layers)| *layers).ok_or_else(|| {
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
        let msg = preset_layers("fast").unwrap_err().to_string();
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

    #[test]
    fn the_goal_preset_is_the_wander_avoider_without_restarts_beside_planned_guidance() {
        let mut layers = ConfigLayers::new();
        layers.add_preset("goal").unwrap();
        let c = layers.build().unwrap();
        assert_eq!(c.task, crate::config::TaskKind::Goal);
        assert_eq!(c.goal.coordination, crate::config::Coordination::Arbitrated);
        assert_eq!(c.goal.task.guidance, sonarq_sim::goal::Guidance::Planned);
        assert_eq!(c.agent.n_actions, 4, "wander's actions stay");
        assert!(c.env.escape.enabled, "wander's escape stays");
        assert_eq!(c.worlds.restart_every, 0, "goal overrides wander's restarts");
        assert_eq!(layers.origin("worlds.restart_every"), Some("preset goal"));
    }
}
