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
//! the paper's future directions, [`GrowQ`] (a Kohonen layer that grows its clusters);
//! [`AnyLearner`] loads any checkpoint.
//!
//! Modules, each importing only those below it:
//!
//! - [`learners`]: the registry ([`AnyLearner`]) over one file per learner — [`learners::kohonen`]
//!   ([`Agent`]), [`learners::grid`], [`learners::linear`], [`learners::grow`];
//! - [`checkpoint`]: the one checkpoint envelope (header, body, capped reads);
//! - [`learner`]: the [`Learner`] trait, [`Decision`], [`FailureUpdate`], [`LearnerKind`];
//! - [`td`] (the Q(λ) update every tabular learner shares), [`policy`] (greedy, ε-greedy,
//!   softmax), [`qtable`], [`kohonen`] (the layer) and [`screen`] (the f32 pre-filter of its
//!   winner search), [`coding`], [`polar`] (the coarse code of a target's bearing and distance),
//!   [`range_filter`] (the min-of-last-k input filter), [`input`]
//!   (the input and reward checks);
//! - [`config`] (parameters and validation), [`limits`] (the bound on every size that
//!   allocates), `matrix` (private: matrices as rows, checked, stored flat), [`error`].

pub mod checkpoint;
pub mod coding;
pub mod config;
pub mod error;
pub mod input;
pub mod kohonen;
pub mod learner;
pub mod learners;
pub mod limits;
mod matrix;
pub mod polar;
pub mod policy;
pub mod qtable;
pub mod range_filter;
pub mod screen;
pub mod td;

pub use checkpoint::{
    CHECKPOINT_FORMAT, CHECKPOINT_VERSION, LEARNER_FORMAT, LEARNER_VERSION, MAX_CHECKPOINT_BYTES,
};
pub use coding::{CoarseCoder, CodingScale, MAX_MIN_OF_LAST, RANGE_MAX_M, RANGE_MIN_M};
pub use config::{AgentConfig, PolicyKind};
pub use error::{LearnError, Result};
pub use kohonen::KohonenLayer;
pub use learner::{Decision, FailureUpdate, Learner, LearnerKind};
pub use learners::{
    Agent, AnyLearner, GridConfig, GridQ, GrowConfig, GrowQ, LinearConfig, LinearQ, TraceKind,
};
pub use limits::{
    MAX_ACTIONS, MAX_CLUSTERS, MAX_FEATURES, MAX_GRID_CELLS, MAX_INPUTS, MAX_TABLE_BYTES, MAX_TILES,
    MAX_TILINGS,
};
pub use polar::{MAX_BEARING_UNITS, PolarCoder};
pub use qtable::{QTable, TRACE_FLOOR};
pub use range_filter::RangeFilter;
