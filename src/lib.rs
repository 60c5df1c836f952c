//! sonarq: reinforcement-learning obstacle avoidance for mobile robots, after Maček, Petrović &
//! Perić, *A reinforcement learning approach to obstacle avoidance of mobile robots*.
//!
//! This facade wires the member crates together and holds what the binaries and the Python
//! package share:
//! - [`learn`] (`sonarq-learn`): coarse coding, the Kohonen layer, the Q-table with replacing
//!   traces, [`Agent`](learn::Agent) and its checkpoints;
//! - [`sim`] (`sonarq-sim`): worlds, the robot, sonars, motion, failure, recovery, `Env`, `VecEnv`;
//! - [`record`] (`sonarq-record`): MCAP logs and the PNG figures;
//! - [`map`] (`sonarq-map`): the sonar occupancy-grid mapper, its files and metrics;
//! - [`config`] (the one configuration schema and its layers), [`behaviour`] (wander, circle,
//!   stuck or unreliable), [`goal`] (goal seeking in a run: the arbitration and the
//!   loop's goal hook), [`run`] (the training/evaluation
//!   loop), [`multi_run`] (the loop of several robots in one world) and [`outcome`] (what they
//!   produce), [`reward`] (reward terms beyond the paper's),
//!   [`outputs`] (the run folder's files), [`run_dir`] (preparing and locking it), [`job`] (one
//!   whole run), [`worlds`] (shipped worlds and loading a world argument), [`mapping`] (map
//!   building in a run: the mapper fed from the simulator, scored against its world), [`scene`]
//!   (plain-data views for the recorder), [`trained`] (what an agent was trained with, kept in its
//!   checkpoint and adopted by an evaluation), [`error`].
//!
//! The command line lives in the `sonarq-cli` crate, not here: this library has no clap,
//! progress bar or signal handler.

pub mod behaviour;
pub mod config;
pub mod error;
pub mod goal;
pub mod job;
pub mod mapping;
pub mod multi_run;
pub mod outcome;
pub mod outputs;
pub mod reward;
pub mod run;
pub mod run_dir;
pub mod scene;
mod step_log;
mod tally;
pub mod trained;
pub mod worlds;

pub use sonarq_io as io;
pub use sonarq_learn as learn;
pub use sonarq_map as map;
pub use sonarq_record as record;
pub use sonarq_sim as sim;

pub use config::{ConfigLayers, RunConfig, ValidConfig};
pub use error::{Error, Result};
pub use job::{AnyJob, Job, JobResult};
pub use run::Mode;
pub use run_dir::RunDir;
pub use worlds::LoadedWorld;

/// The crate version, as written into run summaries.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The README's examples, compiled and run as doctests.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
