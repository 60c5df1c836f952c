#![doc = include_str!("../README.md")]

mod cell_merge;
mod geom;
mod narrow;

pub mod aria_map;
pub mod env;
pub mod error;
pub mod grid;
pub mod metrics;
pub mod motion;
pub mod pose;
pub mod recovery;
pub mod robot;
pub mod ros_map;
pub mod sonar;
pub mod toml_format;
pub mod vec_env;
pub mod wld_format;
pub mod world;

pub use env::{Env, EnvConfig, StepOutcome};
pub use error::{Result, SimError};
pub use grid::FreeGrid;
pub use metrics::{Coverage, MetricsSummary, RunMetrics};
pub use motion::{Action, Motion, default_actions};
pub use pose::{Pose, wrap_angle};
pub use recovery::RecoveryOutcome;
pub use robot::{Footprint, ROBOT_PRESETS, Robot, RobotConfig, SonarMount};
pub use sonar::{Caster, Reduction, SonarArray, SonarConfig};
pub use vec_env::{VecEnv, env_rng};
pub use world::{Bounds, ImportOptions, NamedPoint, Obstacle, World, supported_extensions};

/// The RNG every seeded part of the simulator uses (re-exported for callers that want to
/// build one, e.g. for [`Env::with_rng`]).
pub use rand_chacha::ChaCha8Rng;
