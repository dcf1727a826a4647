//! Typed errors. Every error that concerns a file carries its path.

use std::path::PathBuf;

use crate::channels::Topic;

/// An error writing or reading a run log.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunLogError {
    /// The folder the log should go in does not exist or is not a folder.
    #[error("cannot write a run log to {path}: folder {folder} does not exist or is not a folder")]
    NoFolder {
        /// The requested log path.
        path: PathBuf,
        /// Its parent folder.
        folder: PathBuf,
    },
    /// The requested log path is a folder, or has no file name.
    #[error("cannot write a run log to {path}: it is a folder or has no file name")]
    NotAFilePath {
        /// The requested log path.
        path: PathBuf,
    },
    /// An I/O error on a file.
    #[error("{action} {path}: {source}")]
    Io {
        /// What was being done ("cannot create", "cannot read", ...).
        action: &'static str,
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The MCAP library failed while writing.
    #[error("cannot write run log {path}: {source}")]
    Mcap {
        /// The file being written (the `.partial` file).
        path: PathBuf,
        /// The cause.
        #[source]
        source: mcap::McapError,
    },
    /// A record could not be written because its contents are invalid.
    #[error("cannot log a {topic} record to {path}: {reason}")]
    BadRecord {
        /// The file being written.
        path: PathBuf,
        /// The channel.
        topic: Topic,
        /// What is wrong.
        reason: String,
    },
    /// The metadata could not be encoded (a value serde_json cannot represent).
    #[error("cannot encode the run metadata for {path}: {reason}")]
    BadMetadataValue {
        /// The file being written.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The file does not start with the MCAP magic bytes.
    #[error("{path} is not an MCAP file (it does not start with the MCAP magic bytes)")]
    NotMcap {
        /// The file.
        path: PathBuf,
    },
    /// An MCAP file without this crate's run metadata: written by another tool, or cut off
    /// before the metadata record.
    #[error(
        "{path} is an MCAP file but not a metab run log: it has no \"metab.run\" metadata{}",
        match .stopped { Some(r) => format!(" (reading stopped early: {r})"), None => " (written by another tool?)".to_owned() }
    )]
    NotARunLog {
        /// The file.
        path: PathBuf,
        /// Why reading stopped before the end, if it did.
        stopped: Option<String>,
    },
    /// The run metadata is present but a value is missing or malformed.
    #[error("{path}: the run metadata value \"{key}\" is missing or malformed: {reason}")]
    BadMetadata {
        /// The file.
        path: PathBuf,
        /// The metadata key.
        key: String,
        /// What is wrong.
        reason: String,
    },
    /// The file was written by a version of this crate with another layout.
    #[error("{path} uses run-log format version {found}; this metab reads version {expected}")]
    UnsupportedVersion {
        /// The file.
        path: PathBuf,
        /// The version in the file.
        found: String,
        /// The version this crate reads.
        expected: u32,
    },
    /// A channel is declared with another schema or encoding than this crate writes.
    #[error("{path}: channel {topic} has schema \"{schema}\" and encoding \"{encoding}\", not this crate's")]
    ChannelMismatch {
        /// The file.
        path: PathBuf,
        /// The channel.
        topic: String,
        /// Its schema name.
        schema: String,
        /// Its message encoding.
        encoding: String,
    },
    /// A complete file lacks channels every run log declares.
    #[error("{path} lacks the run-log channels {}", topic_list(.missing))]
    MissingChannels {
        /// The file.
        path: PathBuf,
        /// The channels not declared.
        missing: Vec<Topic>,
    },
    /// The output path is refused (an input, or a device or other non-regular file).
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
    /// A command needs messages on a channel that has none.
    #[error("{path} has no {topic} messages{}", if *.complete { "" } else { " (the file is incomplete)" })]
    NoMessages {
        /// The file.
        path: PathBuf,
        /// The channel.
        topic: Topic,
        /// Whether the file was read to its end.
        complete: bool,
    },
}

fn topic_list(topics: &[Topic]) -> String {
    topics
        .iter()
        .map(|t| t.name())
        .collect::<Vec<_>>()
        .join(", ")
}

/// An error exporting a run log to CSV or OpenSim.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExportError {
    /// Writing the output failed.
    #[error("cannot write the export: {0}")]
    Io(#[from] std::io::Error),
    /// Creating, writing or renaming an output file failed.
    #[error("{action} {path}: {source}")]
    File {
        /// What was being done.
        action: &'static str,
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The output path is refused (an input, or a device or other non-regular file).
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
    /// The log has no joint states.
    #[error("the run log has no /joint_state messages to export")]
    NoJointStates,
    /// The joint names change between messages.
    #[error("joint names of /joint_state message {row} differ from the first message's")]
    InconsistentNames {
        /// Index of the message (from 0).
        row: usize,
    },
    /// A requested joint is not in the log.
    #[error("joint \"{joint}\" is not in the log (it has: {available})")]
    UnknownJoint {
        /// The requested joint name.
        joint: String,
        /// The log's joint names, comma-separated.
        available: String,
    },
    /// A value is NaN or infinite where the format needs a number.
    #[error("joint \"{joint}\" is not finite at t = {t} s; the OpenSim format needs numbers")]
    NonFinite {
        /// The joint.
        joint: String,
        /// Simulated time, s.
        t: f64,
    },
    /// A column name cannot be written in the format.
    #[error("column name {name:?} contains a tab or line break")]
    BadColumnName {
        /// The column name.
        name: String,
    },
}
