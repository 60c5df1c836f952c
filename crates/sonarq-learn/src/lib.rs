//! sonarq's learning core, after Maček, Petrović & Perić, *A reinforcement learning approach to
//! obstacle avoidance of mobile robots*.
//!
//! Sonar ranges are coarse-coded ([`CoarseCoder`], eq. 12) and normalised; a Kohonen
//! winner-take-all layer ([`KohonenLayer`], eqs. 7–8) turns them into one discrete state; a
//! Q-table with replacing eligibility traces ([`QTable`], eqs. 9–11) learns which action to take.
//! [`Agent`] wires them together in DESIGN.md's exact update order and saves versioned
//! checkpoints. This crate knows nothing of the simulator.
//!
//! Modules: [`config`] (parameters and validation), [`coding`], [`kohonen`], [`qtable`],
//! [`policy`] (greedy, ε-greedy, softmax), [`agent`], [`checkpoint`], [`fsutil`] (atomic writes),
//! [`error`].

pub mod agent;
pub mod checkpoint;
pub mod coding;
pub mod config;
pub mod error;
pub mod fsutil;
pub mod kohonen;
pub mod policy;
pub mod qtable;

pub use agent::{Agent, Decision, FailureUpdate};
pub use checkpoint::{CHECKPOINT_FORMAT, CHECKPOINT_VERSION};
pub use coding::{CoarseCoder, RANGE_MAX_M, RANGE_MIN_M};
pub use config::{AgentConfig, PolicyKind};
pub use error::{LearnError, Result};
pub use kohonen::KohonenLayer;
pub use qtable::{QTable, TRACE_FLOOR};
