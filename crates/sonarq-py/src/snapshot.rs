//! Pickles of `Env`, `VecEnv` and `World`: a serde snapshot of the world by value, the
//! environment configuration and every running state, encoded as CBOR (f64 bit for bit,
//! infinities included). Restoring rebuilds the world and the environments, then puts the
//! states back, so the copy steps exactly as the original would.

use std::sync::Arc;

use pyo3::prelude::*;
use pyo3::types::PyBytes;
use serde::{Deserialize, Serialize};
use sonarq::sim::{EnvConfig, EnvState, RecoveryOutcome, World, WorldDef};

use crate::error::{BindError, BindResult};

/// The counters a binding keeps beside an environment (`Env.escapes`, ...).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Counters {
    /// Recoveries that ended in an external reset.
    pub external_resets: u64,
    /// Failure-loop escape manoeuvres run.
    pub escapes: u64,
    /// Failure-loop escapes that placed the robot at a random free pose.
    pub escape_resets: u64,
    /// Failures of escape moves.
    pub escape_failures: u64,
}

impl Counters {
    /// Adds what one recovery did.
    pub fn add(&mut self, outcome: &RecoveryOutcome) {
        self.external_resets += u64::from(outcome.external_reset);
        self.escapes += u64::from(outcome.escaped);
        self.escape_resets += u64::from(outcome.escape_reset);
        self.escape_failures += outcome.escape_failures as u64;
    }
}

/// What one environment carries beside the world and the configuration.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct EnvSlot {
    /// The simulator's running state.
    pub state: EnvState,
    /// The seed of the current RNG stream (as `Env.seed` reports it).
    pub seed: u64,
    /// The binding's counters.
    pub counters: Counters,
    /// The latest recovery (`Env.last_recovery`).
    pub last_recovery: RecoveryOutcome,
}

/// A pickled `Env` (one slot) or `VecEnv` (one slot per environment).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Snapshot {
    /// Format version, bumped when the layout changes.
    pub version: u32,
    /// The world by value.
    pub world: WorldDef,
    /// Where the world came from (`World.source`).
    pub world_source: String,
    /// The environments' configuration.
    pub config: EnvConfig,
    /// The environments.
    pub slots: Vec<EnvSlot>,
}

/// The [`Snapshot::version`] this build writes and reads.
pub const SNAPSHOT_VERSION: u32 = 1;

impl Snapshot {
    /// CBOR bytes of the snapshot.
    pub fn to_bytes(&self) -> BindResult<Vec<u8>> {
        encode(self, "snapshot")
    }

    /// Parses CBOR bytes written by [`Snapshot::to_bytes`] of this version.
    pub fn from_bytes(bytes: &[u8]) -> BindResult<Self> {
        let snapshot: Self = decode(bytes, "snapshot")?;
        if snapshot.version != SNAPSHOT_VERSION {
            return Err(BindError::Value(format!(
                "snapshot version {} cannot be read by this sonarq (it reads version {SNAPSHOT_VERSION})",
                snapshot.version
            )));
        }
        Ok(snapshot)
    }

    /// The world, rebuilt.
    pub fn world(&self) -> BindResult<Arc<World>> {
        Ok(Arc::new(World::from_definition(self.world.clone())?))
    }
}

/// A pickled `World`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct WorldSnapshot {
    /// The world by value.
    pub world: WorldDef,
    /// Where the world came from (`World.source`).
    pub source: String,
}

impl WorldSnapshot {
    /// CBOR bytes.
    pub fn to_bytes(&self) -> BindResult<Vec<u8>> {
        encode(self, "world")
    }

    /// Parses CBOR bytes written by [`WorldSnapshot::to_bytes`].
    pub fn from_bytes(bytes: &[u8]) -> BindResult<Self> {
        decode(bytes, "world")
    }
}

/// CBOR bytes of `value`; `what` names it in the error.
fn encode<T: Serialize>(value: &T, what: &str) -> BindResult<Vec<u8>> {
    let mut out = Vec::new();
    ciborium::into_writer(value, &mut out)
        .map_err(|e| BindError::Value(format!("cannot encode the {what}: {e}")))?;
    Ok(out)
}

/// Parses CBOR bytes of a pickled `what`.
fn decode<T: serde::de::DeserializeOwned>(bytes: &[u8], what: &str) -> BindResult<T> {
    ciborium::from_reader(bytes).map_err(|e| BindError::Value(format!("not a pickled sonarq {what}: {e}")))
}

/// What `__reduce__` returns: the class's `_from_snapshot` and the snapshot's bytes.
pub type Reduced<'py> = (Bound<'py, PyAny>, (Bound<'py, PyBytes>,));

/// `__reduce__` of an object of class `slf` whose state is `bytes`: `pickle` calls
/// `type(slf)._from_snapshot(bytes)` to rebuild it.
pub fn reduce<'py, T>(slf: &Bound<'py, T>, bytes: &[u8]) -> BindResult<Reduced<'py>> {
    let rebuild = slf
        .as_any()
        .get_type()
        .getattr(pyo3::intern!(slf.py(), "_from_snapshot"))
        .map_err(BindError::Python)?;
    Ok((rebuild, (PyBytes::new(slf.py(), bytes),)))
}
