//! sonarq: reinforcement-learning obstacle avoidance for mobile robots, after Maček, Petrović &
//! Perić, *A reinforcement learning approach to obstacle avoidance of mobile robots*.
//!
//! This facade re-exports the member crates under one name:
//! - [`learn`] (`sonarq-learn`): coarse coding, the Kohonen layer, the Q-table with replacing
//!   traces, [`Agent`](learn::Agent) and its checkpoints.

pub use sonarq_learn as learn;

/// The crate version, as written into run summaries.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The README's examples, compiled and run as doctests.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
