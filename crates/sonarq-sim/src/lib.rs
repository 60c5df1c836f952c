#![doc = include_str!("../README.md")]

mod dynamic;
mod geom;
mod narrow;

pub mod env;
pub mod error;
pub mod escape;
pub mod formats;
pub mod generate;
pub mod goal;
pub mod metrics;
pub mod motion;
pub mod movers;
pub mod multi;
pub mod pose;
pub mod recovery;
pub mod robot;
pub mod sonar;
pub mod vec_env;
pub mod world;

pub use env::{Env, EnvConfig, EnvState, StepOutcome};
pub use error::{Result, SimError};
pub use escape::EscapeConfig;
pub use formats::{ImportOptions, supported_extensions};
pub use generate::{GenKind, GenParams, GenSpec};
pub use metrics::{Coverage, MetricsSummary, RunMetrics};
pub use motion::{Action, Motion, default_actions};
pub use movers::{Mover, MoverMode, MoverShape, MoversState};
pub use multi::{MultiEnv, RobotStep};
pub use pose::{Pose, wrap_angle};
pub use recovery::RecoveryOutcome;
pub use robot::{Footprint, ROBOT_PRESETS, Robot, RobotConfig, SonarMount};
pub use sonar::{Caster, Reduction, SonarArray, SonarConfig};
pub use vec_env::{VecEnv, env_rng};
pub use world::{Bounds, FreeGrid, NamedPoint, Obstacle, World, WorldDef};

/// The RNG every seeded part of the simulator uses (re-exported for callers that want to
/// build one, e.g. for [`Env::with_rng`]).
pub use rand_chacha::ChaCha8Rng;
