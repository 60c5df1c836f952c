//! The `[robots]` table of the run configuration: how many robots share the world.

use serde::{Deserialize, Serialize};
use sonarq_sim::multi::MAX_ROBOTS;

use crate::error::{Error, Result};

/// The `[robots]` table (`train --robots K`): K robots in one world, each with its own learner
/// (the `multi_run` loop).
///
/// ```toml
/// [robots]
/// count = 1      # 1: the one-robot run; K > 1: summary.json gains `robots`, one entry each
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotsConfig {
    /// Robots in the world, 1 to [`MAX_ROBOTS`]. Default 1.
    pub count: usize,
}

impl Default for RobotsConfig {
    fn default() -> Self {
        Self { count: 1 }
    }
}

impl RobotsConfig {
    /// Checks the count, and that a run of several robots asks for nothing it cannot do yet:
    /// `task` must be `wander`, and `map.enabled`, `live.enabled` and `worlds.restart_every`
    /// off (each error names the key).
    pub fn validate(&self, config: &super::RunConfig) -> Result<()> {
        if !(1..=MAX_ROBOTS).contains(&self.count) {
            return Err(Error::invalid(
                "robots.count",
                self.count,
                format!("must be within [1, {MAX_ROBOTS}]"),
            ));
        }
        if self.count == 1 {
            return Ok(());
        }
        let refuse = |key: &str, value: &dyn std::fmt::Display| {
            Err(Error::invalid(
                key,
                value,
                format!(
                    "a run of several robots (robots.count = {}) needs task = \"wander\", and map.enabled, \
                     live.enabled and worlds.restart_every off",
                    self.count
                ),
            ))
        };
        if config.task != super::TaskKind::Wander {
            return refuse("task", &config.task.name());
        }
        if config.map.enabled {
            return refuse("map.enabled", &true);
        }
        if config.live.enabled {
            return refuse("live.enabled", &true);
        }
        if config.worlds.restart_every > 0 {
            return refuse("worlds.restart_every", &config.worlds.restart_every);
        }
        Ok(())
    }
}
