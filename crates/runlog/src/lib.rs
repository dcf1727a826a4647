//! Run logs of `metab` in MCAP: what a run was (metadata), what it did (typed channels),
//! and a Foxglove 3D view of it, readable back bit for bit and recoverable after a crash.
//!
//! This crate sits beside the simulation chain and depends on none of it (no MuJoCo, no
//! gait types): it defines plain serde records ([`JointState`], [`MuscleState`],
//! [`EnergyState`], [`GroundReaction`], [`OptimiserProgress`], [`RunMetadata`]) and the CLI
//! converts into them.
//!
//! # File layout
//! - A Metadata record `metab.run` ([`RunMetadata`]: command line, config, model file and
//!   its SHA-256, parameter vector, seed, crate version, git commit, sampling), written
//!   before any chunk so even a file cut off early says what it was.
//! - Seven channels ([`Topic`]), all declared in the first chunk whether used or not:
//!   `/joint_state`, `/muscles`, `/energy`, `/grf`, `/optimiser`, and `/tf`
//!   (`foxglove.FrameTransforms`) and `/scene` (`foxglove.SceneUpdate`) for Foxglove's 3D
//!   panel. Every message is JSON (`message_encoding = "json"`) with a JSON Schema embedded
//!   (`schema_encoding = "jsonschema"`); the two Foxglove schemas are Foxglove's own.
//! - Log time and publish time are the simulated time in nanoseconds (the generation
//!   number in seconds on `/optimiser`), never decreasing on a channel.
//! - Numbers are exact: serde_json writes the shortest decimal that reads back to the same
//!   `f64`, and this crate turns on serde_json's `float_roundtrip` so it is read back bit
//!   for bit (without it about one value in five comes back one ULP off). NaN and ±∞ are
//!   the strings `"NaN"`, `"inf"`, `"-inf"` ([`real`]).
//!
//! # Compression: lz4
//! Chunks are lz4-compressed (the mcap crate built with `default-features = false,
//! features = ["lz4"]`). zstd compresses JSON somewhat better but its C library adds about
//! 33 s to a clean build; lz4 builds quickly, decodes fast, and Foxglove and the Python
//! `mcap` reader read it. Chunks are closed every 1 MiB of uncompressed data
//! ([`WriterOptions::chunk_size`]) or on [`RunLogWriter::flush_chunk`], so a killed run
//! loses at most the open chunk.
//!
//! # Crash safety
//! [`RunLogWriter::create`] writes to `NAME.mcap.partial` and [`RunLogWriter::finish`]
//! renames it onto `NAME.mcap`, so an earlier log there is never partly overwritten.
//! [`RunLog::open`] reads a complete file, or recovers every complete chunk of a truncated
//! or damaged one and says so in [`Recovery`] (a killed run loses its open chunk, whose
//! header is still a placeholder); input that is not MCAP, MCAP from another
//! tool, or a file missing channels is a typed [`RunLogError`], never a panic.
//!
//! # For the commands
//! - `metab replay FILE`: [`RunLog::open`], print the [`RunLog`] (its `Display` is a short
//!   summary) and [`Recovery`], re-simulate from [`RunMetadata`], then
//!   [`compare::first_divergence`] per channel; `--export csv|mot` via [`export`].
//! - `metab plot`: the typed vectors of [`RunLog`] ([`RunLog::require`] for what it needs).
//! - Logging commands: [`RunLogWriter::create`] before simulating, [`LogRecord`]s through
//!   [`RunLogWriter::write`], [`RunLogWriter::finish`] at the end; [`sha256_file`] for the
//!   model hash; [`foxglove::FrameTransform::from_mujoco`] and [`foxglove::body_scene`] for
//!   the 3D view.
//!
//! # Example
//! ```
//! use metab_runlog::{
//!     foxglove::FrameTransform, foxglove::FrameTransforms, JointState, RunLog, RunLogWriter,
//!     RunMetadata, Sampling, Topic,
//! };
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let dir = std::env::temp_dir().join(format!("metab-runlog-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir)?;
//! let path = dir.join("walk.mcap");
//!
//! let meta = RunMetadata {
//!     command_line: vec!["metab".into(), "walk".into()],
//!     config: serde_json::json!({ "speed": 1.2 }),
//!     model_name: "models/gait2d.xml".into(),
//!     model_sha256: metab_runlog::sha256_hex(b"<mujoco/>"),
//!     params: vec![0.1, -0.25],
//!     seed: Some(7),
//!     crate_version: "0.1.0".into(),
//!     git_commit: None,
//!     sampling: Sampling::every_step(0.001),
//! };
//! // Fails here, before any simulation, if the folder is not writable.
//! let mut log = RunLogWriter::create(&path, &meta)?;
//! for step in 0..3 {
//!     let t = step as f64 * 0.001;
//!     log.write(&JointState {
//!         t,
//!         names: vec!["hip_r".into()],
//!         qpos: vec![0.1 * t],
//!         qvel: vec![0.1],
//!     })?;
//!     log.write(&FrameTransforms {
//!         transforms: vec![FrameTransform::from_mujoco(
//!             t, "pelvis", "world", [0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 0.0],
//!         )],
//!     })?;
//! }
//! log.finish()?;
//!
//! let run = RunLog::open(&path)?;
//! assert!(run.recovery.complete);
//! assert_eq!(run.metadata, meta);
//! assert_eq!(run.joint_states[2].qpos[0], 0.1 * 0.002);
//! run.require(&[Topic::JointState])?;
//! let mut csv = Vec::new();
//! metab_runlog::export::write_joint_csv(&run, &mut csv)?;
//! assert!(String::from_utf8(csv)?.starts_with("t,qpos:hip_r,qvel:hip_r\n"));
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok(())
//! # }
//! ```
#![warn(missing_docs)]

mod channels;
pub mod compare;
mod error;
pub mod export;
pub mod foxglove;
mod hash;
mod metadata;
pub mod output;
mod reader;
pub mod real;
mod records;
mod writer;

pub use channels::{Topic, MESSAGE_ENCODING, SCHEMA_ENCODING};
pub use error::{ExportError, RunLogError};
pub use hash::{sha256_file, sha256_hex};
pub use output::{check_output, check_regular, OutputError};
pub use reader::{Recovery, RunLog};
pub use records::{
    EnergyState, GroundReaction, JointState, LogRecord, MuscleState, OptimiserProgress,
    RunMetadata, Sampling, FORMAT_VERSION, METADATA_NAME,
};
pub use writer::{partial_path, RunLogWriter, WriteSummary, WriterOptions};
