//! [`McapSink`]: the log as a chunked, compressed MCAP file that Foxglove opens as it is.
//!
//! # Crash safety
//!
//! Messages go into chunks of at most [`crate::RecordConfig::chunk_bytes`] uncompressed bytes; a
//! full chunk is compressed and written to the file at once, and [`McapSink::flush`] ends the
//! current chunk early. If the process dies (SIGKILL; power is another matter: only
//! [`McapSink::finish`] fsyncs), every chunk written so far stays readable by a linear reader
//! that tolerates a missing footer, e.g. `mcap`'s `MessageStream` with
//! `Options::IgnoreEndMagic`, or `mcap recover`. [`McapSink::finish`] writes the summary and
//! footer.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use mcap::records::{MessageHeader, Metadata};

use crate::config::Compression;
use crate::error::{RecordError, Result};
use crate::sink::{ChannelSpec, OutMessage, Sink};

/// What a finished MCAP file holds besides its messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct McapSummary {
    /// Chunks in the file.
    pub chunks: u64,
    /// File size, bytes.
    pub bytes: u64,
}

/// An MCAP file being written. Channels get MCAP ids as they are declared.
pub struct McapSink {
    writer: Option<mcap::Writer<BufWriter<File>>>,
    path: PathBuf,
    /// MCAP channel id of each [`crate::ChannelId`], by index.
    ids: Vec<Option<u16>>,
}

impl std::fmt::Debug for McapSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapSink")
            .field("path", &self.path)
            .field("channels", &self.ids.iter().flatten().count())
            .field("finished", &self.writer.is_none())
            .finish_non_exhaustive()
    }
}

impl McapSink {
    /// Creates (truncating) the MCAP file at `path`, chunked at `chunk_bytes` uncompressed
    /// bytes. The file is written in place, not through a temporary file: a run that dies keeps
    /// what it wrote.
    pub fn create(path: &Path, compression: Compression, chunk_bytes: u64) -> Result<Self> {
        let file = File::create(path).map_err(|e| RecordError::io(path, e))?;
        let compression = match compression {
            Compression::Zstd => Some(mcap::Compression::Zstd),
            Compression::Lz4 => Some(mcap::Compression::Lz4),
            Compression::None => None,
        };
        let writer = mcap::WriteOptions::new()
            .compression(compression)
            .chunk_size(Some(chunk_bytes))
            // The training loop is the busy thread; compress on it rather than spawn workers.
            .compression_threads(0)
            .library(concat!("sonarq-record ", env!("CARGO_PKG_VERSION"), " (mcap-rs)"))
            .create(BufWriter::with_capacity(64 * 1024, file))?;
        Ok(Self { writer: Some(writer), path: path.to_path_buf(), ids: Vec::new() })
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Writes a metadata record `name` with `entries`.
    pub fn write_metadata(&mut self, name: &str, entries: BTreeMap<String, String>) -> Result<()> {
        self.writer_mut()?.write_metadata(&Metadata { name: name.to_owned(), metadata: entries })?;
        Ok(())
    }

    /// Ends the current chunk and hands everything written so far to the OS: after this, a
    /// killed process leaves a file whose messages up to here all read back.
    pub fn flush(&mut self) -> Result<()> {
        self.writer_mut()?.flush()?;
        Ok(())
    }

    /// Bytes that have reached the OS so far.
    pub fn bytes_so_far(&self) -> u64 {
        std::fs::metadata(&self.path).map_or(0, |m| m.len())
    }

    /// Whether [`McapSink::finish`] has run.
    pub fn is_finished(&self) -> bool {
        self.writer.is_none()
    }

    /// Writes the summary and footer and fsyncs the file. Later writes fail; a second call
    /// returns an error.
    pub fn finish(&mut self) -> Result<McapSummary> {
        let Some(mut writer) = self.writer.take() else { return Err(after_finish()) };
        // Finish the file whatever failed, then report the first error.
        let summary = writer.finish();
        let file = writer.into_inner().into_inner().map_err(|e| RecordError::io(&self.path, e.into_error()));
        let summary = summary?;
        let file = file?;
        file.sync_all().map_err(|e| RecordError::io(&self.path, e))?;
        let bytes = file.metadata().map_err(|e| RecordError::io(&self.path, e))?.len();
        Ok(McapSummary { chunks: summary.chunk_indexes.len() as u64, bytes })
    }

    fn writer_mut(&mut self) -> Result<&mut mcap::Writer<BufWriter<File>>> {
        self.writer.as_mut().ok_or_else(after_finish)
    }
}

impl Sink for McapSink {
    fn add_channel(&mut self, channel: &ChannelSpec) -> Result<()> {
        let writer = self.writer_mut()?;
        let schema = &channel.schema;
        let schema_id = writer.add_schema(&schema.name, &schema.encoding, &schema.data)?;
        let id =
            writer.add_channel(schema_id, &channel.topic, &channel.message_encoding, &channel.metadata)?;
        let index = usize::from(channel.id.0);
        if self.ids.len() <= index {
            self.ids.resize(index + 1, None);
        }
        self.ids[index] = Some(id);
        Ok(())
    }

    fn write(&mut self, message: &OutMessage<'_>) -> Result<()> {
        let Some(&Some(channel_id)) = self.ids.get(usize::from(message.channel.0)) else {
            return Err(RecordError::input("channel", format!("#{} was never declared", message.channel.0)));
        };
        let header = MessageHeader {
            channel_id,
            sequence: message.sequence,
            log_time: message.log_time_ns,
            publish_time: message.log_time_ns,
        };
        self.writer_mut()?.write_to_known_channel(&header, message.data)?;
        Ok(())
    }
}

fn after_finish() -> RecordError {
    RecordError::Mcap(mcap::McapError::AttemptedWriteAfterFailure)
}
