//! [`RunLogWriter`]: writes a run log to a `.partial` file and renames it into place.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use mcap::records::Metadata;
use mcap::{Compression, WriteOptions};

use crate::channels::{secs_to_ns, Topic, MESSAGE_ENCODING, SCHEMA_ENCODING};
use crate::error::RunLogError;
use crate::metadata;
use crate::records::{LogRecord, RunMetadata, METADATA_NAME};

/// Options of a [`RunLogWriter`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WriterOptions {
    /// Target uncompressed chunk size, bytes; a chunk is closed and written once it grows
    /// past this. A killed run loses at most the open chunk. Default 1 MiB: about 190 logged
    /// steps of the 9-joint, 16-muscle model with `/tf` and `/scene` every 10th step
    /// (5.4 kB of JSON per step, measured by `files_use_lz4_chunks_and_have_a_summary`).
    pub chunk_size: u64,
}

impl Default for WriterOptions {
    fn default() -> Self {
        WriterOptions {
            chunk_size: 1024 * 1024,
        }
    }
}

/// What [`RunLogWriter::finish`] wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WriteSummary {
    /// The finished log.
    pub path: PathBuf,
    /// Messages written per channel, in [`Topic::ALL`] order.
    pub messages: Vec<(Topic, u64)>,
    /// File size, bytes.
    pub bytes: u64,
}

/// The sibling file a log is written to until it is finished: `NAME.mcap` →
/// `NAME.mcap.partial`. A killed run leaves this file; [`crate::RunLog::open`] reads what
/// it completed.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".partial");
    path.with_file_name(name)
}

/// Writes one run log.
///
/// The MCAP goes to [`partial_path`] while the run goes on and is renamed onto the final
/// path only by [`finish`](Self::finish), so an earlier log at that path stays whole until
/// the new one is complete. If the writer is dropped without `finish` (an error or panic in
/// the caller), the `.partial` file is closed as a complete MCAP and the final path is not
/// touched; if the process is killed, the `.partial` file keeps every chunk written so far.
///
/// Records are checked before they are written: equal array lengths, a finite,
/// non-negative time stamp, and time stamps that do not go back on a channel.
pub struct RunLogWriter {
    mcap: mcap::Writer<BufWriter<File>>,
    partial: PathBuf,
    target: PathBuf,
    channels: [u16; 7],
    state: [ChannelState; 7],
}

#[derive(Debug, Clone, Copy, Default)]
struct ChannelState {
    messages: u64,
    last_ns: Option<u64>,
}

impl RunLogWriter {
    /// Starts a log at `path` with [`WriterOptions::default`]; see
    /// [`create_with_options`](Self::create_with_options).
    ///
    /// # Errors
    /// As [`create_with_options`](Self::create_with_options).
    pub fn create(path: impl AsRef<Path>, meta: &RunMetadata) -> Result<Self, RunLogError> {
        Self::create_with_options(path, meta, WriterOptions::default())
    }

    /// Starts a log at `path`: creates `path.partial` (replacing a stale one left by an
    /// interrupted run), writes the metadata record and declares every channel with its
    /// schema, and flushes that first chunk to disk. Call this before simulating, so an
    /// unwritable output folder fails before any work is done.
    ///
    /// # Errors
    /// [`RunLogError::NoFolder`] if the parent folder does not exist,
    /// [`RunLogError::NotAFilePath`] if `path` is a folder, [`RunLogError::Io`] if the
    /// `.partial` file cannot be created (no permission, full disk),
    /// [`RunLogError::BadMetadataValue`] if the metadata cannot be encoded.
    pub fn create_with_options(
        path: impl AsRef<Path>,
        meta: &RunMetadata,
        options: WriterOptions,
    ) -> Result<Self, RunLogError> {
        let target = path.as_ref().to_owned();
        if target.file_name().is_none() || target.is_dir() {
            return Err(RunLogError::NotAFilePath { path: target });
        }
        // never rename over a device, FIFO or socket (`--log /dev/null`, issue #26), nor
        // over a symbolic link (the file it leads to is replaced)
        crate::output::check_regular(&target)?;
        let target = crate::output::rename_target(&target);
        let folder = match target.parent() {
            Some(p) if p.as_os_str().is_empty() => PathBuf::from("."),
            Some(p) => p.to_owned(),
            None => return Err(RunLogError::NotAFilePath { path: target }),
        };
        if !folder.is_dir() {
            return Err(RunLogError::NoFolder {
                path: target,
                folder,
            });
        }
        let meta_map = metadata::to_map(meta).map_err(|reason| RunLogError::BadMetadataValue {
            path: target.clone(),
            reason,
        })?;
        let partial = partial_path(&target);
        let file = OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(true)
            .open(&partial)
            .map_err(|source| RunLogError::Io {
                action: "cannot create",
                path: partial.clone(),
                source,
            })?;
        let mcap_err = |source| RunLogError::Mcap {
            path: partial.clone(),
            source,
        };
        let mut mcap = WriteOptions::new()
            .compression(Some(Compression::Lz4))
            .chunk_size(Some(options.chunk_size.max(1)))
            .library(format!("metab-runlog {}", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .map_err(mcap_err)?;
        mcap.write_metadata(&Metadata {
            name: METADATA_NAME.into(),
            metadata: meta_map,
        })
        .map_err(mcap_err)?;
        let mut channels = [0u16; 7];
        for (slot, topic) in channels.iter_mut().zip(Topic::ALL) {
            let schema = mcap
                .add_schema(
                    topic.schema_name(),
                    SCHEMA_ENCODING,
                    topic.schema().as_bytes(),
                )
                .map_err(mcap_err)?;
            *slot = mcap
                .add_channel(schema, topic.name(), MESSAGE_ENCODING, &BTreeMap::new())
                .map_err(mcap_err)?;
        }
        // Put the declarations on disk now: a run killed before its first full chunk still
        // leaves a file that names its channels.
        mcap.flush().map_err(mcap_err)?;
        Ok(RunLogWriter {
            mcap,
            partial,
            target,
            channels,
            state: [ChannelState::default(); 7],
        })
    }

    /// Logs one record on its channel ([`LogRecord::TOPIC`]).
    ///
    /// # Errors
    /// [`RunLogError::BadRecord`] for unequal array lengths, a missing, negative or
    /// non-finite time stamp, or one earlier than the channel's previous message (nothing is
    /// written then, and the writer stays usable); [`RunLogError::Mcap`] if writing fails.
    pub fn write<R: LogRecord>(&mut self, record: &R) -> Result<(), RunLogError> {
        let topic = R::TOPIC;
        let bad = |reason: String| RunLogError::BadRecord {
            path: self.partial.clone(),
            topic,
            reason,
        };
        record.check_shape().map_err(bad)?;
        let t = record
            .time_s()
            .ok_or_else(|| bad("the record has no time stamp (it is empty)".into()))?;
        let ns = secs_to_ns(t)
            .ok_or_else(|| bad(format!("time stamp {t} s is negative or not finite")))?;
        let index = topic_index(topic);
        if let Some(last) = self.state[index].last_ns {
            if ns < last {
                return Err(bad(format!(
                    "time stamp {t} s is earlier than the previous message's ({} s)",
                    last as f64 * 1e-9
                )));
            }
        }
        let data = serde_json::to_vec(record).map_err(|e| bad(e.to_string()))?;
        let state = &mut self.state[index];
        self.mcap
            .write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: self.channels[index],
                    // The sequence number wraps after 2^32 messages, as MCAP allows.
                    sequence: state.messages as u32,
                    log_time: ns,
                    publish_time: ns,
                },
                &data,
            )
            .map_err(|source| RunLogError::Mcap {
                path: self.partial.clone(),
                source,
            })?;
        state.messages += 1;
        state.last_ns = Some(ns);
        Ok(())
    }

    /// Closes the open chunk and flushes it to disk now, so a run killed after this loses
    /// nothing written before it (e.g. after each optimiser generation).
    ///
    /// # Errors
    /// [`RunLogError::Mcap`] if writing fails.
    pub fn flush_chunk(&mut self) -> Result<(), RunLogError> {
        self.mcap.flush().map_err(|source| RunLogError::Mcap {
            path: self.partial.clone(),
            source,
        })
    }

    /// Messages written so far on `topic`.
    pub fn message_count(&self, topic: Topic) -> u64 {
        self.state[topic_index(topic)].messages
    }

    /// The final path of the log.
    pub fn path(&self) -> &Path {
        &self.target
    }

    /// The `.partial` file being written.
    pub fn partial_path(&self) -> &Path {
        &self.partial
    }

    /// Writes the summary and footer, syncs the file and renames it onto the final path
    /// (atomically replacing an earlier log there).
    ///
    /// # Errors
    /// [`RunLogError::Mcap`] or [`RunLogError::Io`]; the `.partial` file is left in place
    /// and the final path untouched.
    pub fn finish(mut self) -> Result<WriteSummary, RunLogError> {
        let mcap_err = |source| RunLogError::Mcap {
            path: self.partial.clone(),
            source,
        };
        self.mcap.finish().map_err(mcap_err)?;
        let io_err = |action, path: &Path| {
            let path = path.to_owned();
            move |source| RunLogError::Io {
                action,
                path,
                source,
            }
        };
        let file = self
            .mcap
            .into_inner()
            .into_inner()
            .map_err(|e| e.into_error())
            .map_err(io_err("cannot write", &self.partial))?;
        file.sync_all()
            .map_err(io_err("cannot sync", &self.partial))?;
        let bytes = file
            .metadata()
            .map_err(io_err("cannot stat", &self.partial))?
            .len();
        drop(file);
        // (checked again: something may have appeared there while the run went on)
        crate::output::check_regular(&self.target)?;
        std::fs::rename(&self.partial, &self.target)
            .map_err(io_err("cannot rename the finished log onto", &self.target))?;
        // Make the rename durable where the platform allows syncing a folder.
        if let Some(folder) = self.target.parent() {
            let folder: Cow<'_, Path> = if folder.as_os_str().is_empty() {
                Cow::Owned(PathBuf::from("."))
            } else {
                Cow::Borrowed(folder)
            };
            if let Ok(dir) = File::open(&folder) {
                let _ = dir.sync_all();
            }
        }
        Ok(WriteSummary {
            path: self.target.clone(),
            messages: Topic::ALL
                .into_iter()
                .map(|t| (t, self.state[topic_index(t)].messages))
                .collect(),
            bytes,
        })
    }
}

impl std::fmt::Debug for RunLogWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunLogWriter")
            .field("path", &self.target)
            .field("partial", &self.partial)
            .finish_non_exhaustive()
    }
}

fn topic_index(topic: Topic) -> usize {
    // `Topic::ALL` lists the variants in declaration order.
    topic as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writer_and_log_can_move_between_threads() {
        fn send<T: Send>() {}
        send::<RunLogWriter>();
        send::<crate::RunLog>();
    }

    #[test]
    fn partial_path_is_a_sibling() {
        assert_eq!(
            partial_path(Path::new("out/walk.mcap")),
            PathBuf::from("out/walk.mcap.partial")
        );
        assert_eq!(
            partial_path(Path::new("walk.mcap")),
            PathBuf::from("walk.mcap.partial")
        );
    }
}
