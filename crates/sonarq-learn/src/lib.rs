//! sonarq's learning core, after Maček, Petrović & Perić, *A reinforcement learning approach to
//! obstacle avoidance of mobile robots*.
//!
//! Sonar ranges are coarse-coded ([`CoarseCoder`], eq. 12) and normalised; a Kohonen
//! winner-take-all layer ([`KohonenLayer`], eqs. 7–8) turns them into one discrete state; a
//! Q-table with replacing eligibility traces ([`QTable`], eqs. 9–11) learns which action to take.
//! [`Agent`] wires them together in DESIGN.md's exact update order and saves versioned
//! checkpoints. This crate knows nothing of the simulator.
//!
//! Baselines for comparison sit behind the same [`Learner`] trait: [`GridQ`] (tabular Q(λ) over a
//! uniform grid of the coded inputs) and [`LinearQ`] (linear Q(λ) over tile coding), and one of
//! the paper's future directions, [`GrowQ`] (a Kohonen layer that grows its clusters, module
//! [`grow_q`]); [`AnyLearner`] loads any checkpoint.
//!
//! Modules: [`config`] (parameters and validation), [`coding`], [`kohonen`], [`screen`] (the
//! f32 pre-filter of the winner search), [`qtable`], [`policy`] (greedy, ε-greedy, softmax), [`td`] (the Q(λ) update every
//! tabular learner shares),
//! [`agent`], [`checkpoint`], [`learner`] (the trait,
//! [`AnyLearner`]), [`grid_q`], [`linear_q`], [`error`].

pub mod agent;
pub mod checkpoint;
pub mod coding;
pub mod config;
pub mod error;
pub mod grid_q;
pub mod grow_q;
pub mod kohonen;
pub mod learner;
pub mod linear_q;
pub mod policy;
pub mod qtable;
pub mod screen;
pub mod td;

pub use agent::{Agent, Decision, FailureUpdate};
pub use checkpoint::{CHECKPOINT_FORMAT, CHECKPOINT_VERSION};
pub use coding::{CoarseCoder, RANGE_MAX_M, RANGE_MIN_M};
pub use config::{AgentConfig, PolicyKind};
pub use error::{LearnError, Result};
pub use grid_q::{GridConfig, GridQ};
pub use grow_q::{GrowConfig, GrowQ};
pub use kohonen::KohonenLayer;
pub use learner::{AnyLearner, Learner, LearnerKind};
pub use linear_q::{LinearConfig, LinearQ, TraceKind};
pub use qtable::{QTable, TRACE_FLOOR};
