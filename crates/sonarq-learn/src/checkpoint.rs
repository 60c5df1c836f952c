//! Checkpoints: one versioned JSON envelope for every learner, read and written here only.
//!
//! A checkpoint is one JSON object: a header, then the learner's body (config, tables, previous
//! step, RNG: everything needed to continue a run exactly). The header is
//!
//! | learner | header |
//! | --- | --- |
//! | kohonen ([`Agent`](crate::Agent)) | `"format": "sonarq-agent", "version": 1` |
//! | grid, linear, grow | `"format": "sonarq-learner", "version": 1, "learner": "grid"` (or `linear`, `grow`) |
//!
//! (the Kohonen agent's `agent.json` kept its original format when the baselines arrived). The
//! header is validated once, in `kind_of`; the body is then parsed straight into the learner's
//! own layout (its keys checked, unknown ones refused) and handed to the learner, which checks
//! every declared size against its [`limits`](crate::limits) and every table against its shape
//! before it builds anything. Files are read through [`sonarq_io::read_text_capped`] with a cap
//! of [`MAX_CHECKPOINT_BYTES`]: a directory, device or FIFO is refused before it is opened, and
//! a huge file is not read whole. Matrices stream into flat vectors as they are parsed (8 bytes
//! per number, no vector per row, no JSON tree), so parsing holds little more than the numbers.

use std::fmt;
use std::io;
use std::marker::PhantomData;
use std::path::Path;

use serde::de::value::{MapAccessDeserializer, StringDeserializer};
use serde::de::{DeserializeOwned, DeserializeSeed, Error as _, IgnoredAny, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize};

use crate::error::{LearnError, Result};
use crate::learner::LearnerKind;

/// The `format` of a Kohonen agent's checkpoint.
pub const CHECKPOINT_FORMAT: &str = "sonarq-agent";
/// The Kohonen checkpoint's format version this build reads and writes.
pub const CHECKPOINT_VERSION: u64 = 1;
/// The `format` of every other learner's checkpoint (with a `learner` tag).
pub const LEARNER_FORMAT: &str = "sonarq-learner";
/// The baseline checkpoints' format version this build reads and writes.
pub const LEARNER_VERSION: u64 = 1;
/// The largest checkpoint file read, bytes (256 MiB: about 700 000 clusters of the paper's
/// agent, L = 8, M = 3, in pretty-printed JSON).
pub const MAX_CHECKPOINT_BYTES: u64 = 256 << 20;

/// The header keys (and the application's `context`); every other key belongs to the body.
const HEADER_KEYS: [&str; 4] = ["format", "version", "learner", "context"];

/// A learner a checkpoint can hold: its kind fixes the header, its body is the rest.
pub(crate) trait Checkpointed: Sized {
    /// The learner kind, written to and expected in the header.
    const KIND: LearnerKind;
    /// The body as written (it may borrow the learner's tables).
    type Body<'a>: Serialize
    where
        Self: 'a;
    /// The body as read.
    type Read: DeserializeOwned;
    /// The body of this learner's checkpoint.
    fn body(&self) -> Self::Body<'_>;
    /// The learner from a parsed body: every size checked against its limits and every table
    /// against its shape before anything is built.
    fn from_body(body: Self::Read) -> Result<Self>;
}

/// The header of `kind`'s checkpoints: format, version and `learner` tag.
fn header_of(kind: LearnerKind) -> (&'static str, u64, Option<&'static str>) {
    match kind {
        LearnerKind::Kohonen => (CHECKPOINT_FORMAT, CHECKPOINT_VERSION, None),
        other => (LEARNER_FORMAT, LEARNER_VERSION, Some(other.name())),
    }
}

/// The written envelope: the header, then the body's keys.
#[derive(Serialize)]
struct Envelope<'a, B> {
    format: &'static str,
    version: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    learner: Option<&'static str>,
    #[serde(flatten)]
    body: B,
    /// What the application trained the learner with, opaque to it ([`context_of`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    context: Option<&'a serde_json::Value>,
}

/// The checkpoint of `learner` as pretty JSON with a trailing newline, with the application's
/// `context` after the body when given.
pub(crate) fn to_json<C: Checkpointed>(learner: &C, context: Option<&serde_json::Value>) -> String {
    let (format, version, tag) = header_of(C::KIND);
    let envelope = Envelope { format, version, learner: tag, body: learner.body(), context };
    let mut text = serde_json::to_string_pretty(&envelope)
        .unwrap_or_else(|e| unreachable!("a checkpoint of plain numbers always serialises: {e}"));
    text.push('\n');
    text
}

/// The text of the checkpoint file at `path`, at most [`MAX_CHECKPOINT_BYTES`].
///
/// A file that cannot be read (missing, not a regular file, too large) is [`LearnError::Io`];
/// one that is not UTF-8 is [`LearnError::InvalidCheckpoint`].
pub(crate) fn read_text(path: &Path) -> Result<String> {
    sonarq_io::read_text_capped(path, MAX_CHECKPOINT_BYTES).map_err(|source| {
        if source.kind() == io::ErrorKind::InvalidData {
            LearnError::InvalidCheckpoint { path: path.to_owned(), reason: source.to_string() }
        } else {
            LearnError::Io { path: path.to_owned(), source }
        }
    })
}

/// The error for invalid checkpoint data in `path`.
fn invalid(path: &Path, reason: String) -> LearnError {
    LearnError::InvalidCheckpoint { path: path.to_owned(), reason }
}

/// A JSON error, with what kind of problem it is.
fn json_error(e: &serde_json::Error) -> String {
    match e.classify() {
        serde_json::error::Category::Syntax | serde_json::error::Category::Eof => {
            format!("not valid JSON ({e})")
        }
        serde_json::error::Category::Data | serde_json::error::Category::Io => e.to_string(),
    }
}

/// Which learner wrote the checkpoint `text`: its header (`format`, `version`, `learner`),
/// validated; `path` only labels errors. The whole text must be valid JSON.
pub(crate) fn kind_of(text: &str, path: &Path) -> Result<LearnerKind> {
    let mut de = serde_json::Deserializer::from_str(text);
    let header = (&mut de).deserialize_map(HeaderVisitor).and_then(|h| de.end().map(|()| h));
    let header = header.map_err(|e| invalid(path, json_error(&e)))?;
    let (supported, agent_format) = match header.format {
        Some(Tag::Text(f)) if f == CHECKPOINT_FORMAT => (CHECKPOINT_VERSION, true),
        Some(Tag::Text(f)) if f == LEARNER_FORMAT => (LEARNER_VERSION, false),
        _ => {
            return Err(invalid(
                path,
                format!(
                    "missing or wrong `format` (expected \"{CHECKPOINT_FORMAT}\" or \"{LEARNER_FORMAT}\")"
                ),
            ));
        }
    };
    match header.version {
        Some(Tag::Int(v)) if v == supported => {}
        Some(Tag::Int(found)) => {
            return Err(LearnError::CheckpointVersion { path: path.to_owned(), found, supported });
        }
        _ => return Err(invalid(path, "missing or non-integer `version`".to_owned())),
    }
    let name = match (agent_format, header.learner) {
        (true, None) => return Ok(LearnerKind::Kohonen),
        (true, Some(_)) => {
            return Err(invalid(path, format!("a \"{CHECKPOINT_FORMAT}\" checkpoint has no `learner` tag")));
        }
        (false, Some(Tag::Text(name))) => name,
        (false, _) => {
            return Err(invalid(
                path,
                "missing or non-string `learner` (expected grid, linear or grow)".to_owned(),
            ));
        }
    };
    LearnerKind::ALL
        .into_iter()
        .find(|&k| header_of(k).2 == Some(name.as_str()))
        .ok_or_else(|| invalid(path, format!("unknown `learner` {name:?} (expected grid, linear or grow)")))
}

/// The application's `context` of the checkpoint `text` (any learner's; `None` when it has none):
/// what it was trained with, for the application to read back (sonarq: the task, coding and
/// actions an evaluation needs). `path` only labels errors.
pub fn context_of(text: &str, path: &Path) -> Result<Option<serde_json::Value>> {
    /// Only the `context` key; every other key is skipped.
    #[derive(Deserialize)]
    struct ContextOnly {
        context: Option<serde_json::Value>,
    }
    serde_json::from_str::<ContextOnly>(text).map(|c| c.context).map_err(|e| invalid(path, json_error(&e)))
}

/// The application's `context` of the checkpoint file at `path` ([`context_of`], at most
/// [`MAX_CHECKPOINT_BYTES`] read).
pub fn read_context(path: &Path) -> Result<Option<serde_json::Value>> {
    context_of(&read_text(path)?, path)
}

/// Parses the checkpoint `text` as `C`'s, whose header must say `C::KIND`; `path` only labels
/// errors.
pub(crate) fn from_json<C: Checkpointed>(text: &str, path: &Path) -> Result<C> {
    let kind = kind_of(text, path)?;
    if kind != C::KIND {
        return Err(invalid(
            path,
            format!("this is a {} learner's checkpoint, not a {} one", kind.name(), C::KIND.name()),
        ));
    }
    body_of(text, path)
}

/// Parses the body of the checkpoint `text` (whose header [`kind_of`] has validated) into `C`.
pub(crate) fn body_of<C: Checkpointed>(text: &str, path: &Path) -> Result<C> {
    let mut de = serde_json::Deserializer::from_str(text);
    let body =
        (&mut de).deserialize_map(BodyVisitor::<C::Read>(PhantomData)).and_then(|b| de.end().map(|()| b));
    let body = body.map_err(|e| invalid(path, json_error(&e)))?;
    C::from_body(body).map_err(|e| invalid(path, e.to_string()))
}

/// One header value: a string, an integer, or anything else (skipped without being kept).
enum Tag {
    Text(String),
    Int(u64),
    Other,
}

impl<'de> Deserialize<'de> for Tag {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_any(TagVisitor)
    }
}

struct TagVisitor;

impl<'de> Visitor<'de> for TagVisitor {
    type Value = Tag;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("any JSON value")
    }

    fn visit_str<E>(self, v: &str) -> Result<Tag, E> {
        Ok(Tag::Text(v.to_owned()))
    }

    fn visit_u64<E>(self, v: u64) -> Result<Tag, E> {
        Ok(Tag::Int(v))
    }

    fn visit_i64<E>(self, _: i64) -> Result<Tag, E> {
        Ok(Tag::Other)
    }

    fn visit_f64<E>(self, _: f64) -> Result<Tag, E> {
        Ok(Tag::Other)
    }

    fn visit_bool<E>(self, _: bool) -> Result<Tag, E> {
        Ok(Tag::Other)
    }

    fn visit_unit<E>(self) -> Result<Tag, E> {
        Ok(Tag::Other)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Tag, A::Error> {
        while seq.next_element::<IgnoredAny>()?.is_some() {}
        Ok(Tag::Other)
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Tag, A::Error> {
        while map.next_entry::<IgnoredAny, IgnoredAny>()?.is_some() {}
        Ok(Tag::Other)
    }
}

/// The header keys of a checkpoint, each at most once.
#[derive(Default)]
struct Header {
    format: Option<Tag>,
    version: Option<Tag>,
    learner: Option<Tag>,
}

/// Reads the header keys and skips every other value (without keeping it).
struct HeaderVisitor;

impl<'de> Visitor<'de> for HeaderVisitor {
    type Value = Header;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a checkpoint object")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Header, A::Error> {
        let mut header = Header::default();
        while let Some(key) = map.next_key::<String>()? {
            let slot = match key.as_str() {
                "format" => &mut header.format,
                "version" => &mut header.version,
                "learner" => &mut header.learner,
                _ => {
                    map.next_value::<IgnoredAny>()?;
                    continue;
                }
            };
            if slot.is_some() {
                return Err(A::Error::custom(format!("duplicate field `{key}`")));
            }
            *slot = Some(map.next_value()?);
        }
        Ok(header)
    }
}

/// The entries of a checkpoint object without its header keys.
struct SkipHeader<A>(A);

impl<'de, A: MapAccess<'de>> MapAccess<'de> for SkipHeader<A> {
    type Error = A::Error;

    fn next_key_seed<K: DeserializeSeed<'de>>(&mut self, seed: K) -> Result<Option<K::Value>, A::Error> {
        while let Some(key) = self.0.next_key::<String>()? {
            if HEADER_KEYS.contains(&key.as_str()) {
                self.0.next_value::<IgnoredAny>()?;
            } else {
                return seed.deserialize(StringDeserializer::new(key)).map(Some);
            }
        }
        Ok(None)
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, A::Error> {
        self.0.next_value_seed(seed)
    }
}

/// Deserialises a body from a checkpoint object, its header keys skipped.
struct BodyVisitor<B>(PhantomData<B>);

impl<'de, B: Deserialize<'de>> Visitor<'de> for BodyVisitor<B> {
    type Value = B;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a checkpoint object")
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<B, A::Error> {
        B::deserialize(MapAccessDeserializer::new(SkipHeader(map)))
    }
}

/// A body's previous (state, action), checked against `n_states` and `n_actions`.
pub(crate) fn checked_previous(
    previous: Option<[usize; 2]>,
    n_states: usize,
    n_actions: usize,
) -> Result<Option<(usize, usize)>> {
    match previous {
        Some([k, a]) if k < n_states && a < n_actions => Ok(Some((k, a))),
        Some([k, a]) => Err(LearnError::OutOfRange {
            what: "previous",
            value: format!("[{k}, {a}]"),
            reason: "must name a state and an action of the tables",
        }),
        None => Ok(None),
    }
}
