//! Per-run checkpoints on top of argmin's file checkpointing.
//!
//! argmin's executor silently resumes from any checkpoint file it finds. To make that
//! safe, every run names its checkpoint after its own run id inside its own output
//! directory (`<dir>/<run-id>.arg`), a fresh run refuses a directory that already holds a
//! checkpoint, and resuming without one is an error.
//!
//! Saving writes `<run-id>.partial.arg` and renames it over `<run-id>.arg`, so a crash
//! mid-write never leaves a truncated checkpoint behind.
//!
//! The file is sealed to its run (issue #17, item 5): a short text header
//! (`metab-checkpoint v1`, the run id, the SHA-256 of the run's settings when the
//! checkpoint is [bound](RunCheckpoint::bound_to) to them, the SHA-256 of the body) and
//! then the body, argmin's bincode of `(solver, state)`. Loading refuses a file whose
//! header is missing or names another run, whose settings hash differs from the run's
//! (an edited `run.json`), or whose body does not match its checksum.

use std::path::{Path, PathBuf};

use argmin::core::checkpointing::{Checkpoint, CheckpointingFrequency};
use argmin::core::Error;
use serde::{de::DeserializeOwned, Serialize};
use sha2::{Digest, Sha256};

use crate::error::OptimiseError;

const EXT: &str = "arg";
const PARTIAL: &str = ".partial";
const MAGIC: &str = "metab-checkpoint v1";
/// Longest header read before the body.
const MAX_HEADER: usize = 1024;

/// SHA-256 of `bytes`, 64 lower-case hex digits.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// A run's checkpoint file `<dir>/<run_id>.arg`.
#[derive(Clone, Debug)]
pub struct RunCheckpoint {
    dir: PathBuf,
    run_id: String,
    frequency: CheckpointingFrequency,
    /// SHA-256 of the run's settings, sealed into (and checked against) the file.
    settings_sha256: Option<String>,
}

impl RunCheckpoint {
    /// A checkpoint for a new run. Errors if `dir` already holds any checkpoint (a fresh run
    /// must never pick up an old one) or if `run_id` is not a plain file stem.
    pub fn fresh(
        dir: &Path,
        run_id: &str,
        frequency: CheckpointingFrequency,
    ) -> Result<Self, OptimiseError> {
        validate_id(run_id)?;
        let existing = list(dir)?;
        if let Some(first) = existing.first() {
            return Err(OptimiseError::Checkpoint(format!(
                "{} already holds a checkpoint ({}); resume it or choose another output directory",
                dir.display(),
                first.display()
            )));
        }
        Ok(RunCheckpoint {
            dir: dir.to_path_buf(),
            run_id: run_id.to_string(),
            frequency,
            settings_sha256: None,
        })
    }

    /// The checkpoint of an earlier run in `dir`. Errors if there is none, or more than one.
    pub fn resume(dir: &Path, frequency: CheckpointingFrequency) -> Result<Self, OptimiseError> {
        let existing = list(dir)?;
        match existing.as_slice() {
            [] => Err(OptimiseError::Checkpoint(format!(
                "no checkpoint to resume in {}",
                dir.display()
            ))),
            [one] => {
                let run_id = one
                    .file_stem()
                    .and_then(|s| s.to_str())
                    .ok_or_else(|| {
                        OptimiseError::Checkpoint(format!("bad checkpoint name {}", one.display()))
                    })?
                    .to_string();
                Ok(RunCheckpoint {
                    dir: dir.to_path_buf(),
                    run_id,
                    frequency,
                    settings_sha256: None,
                })
            }
            many => Err(OptimiseError::Checkpoint(format!(
                "{} holds {} checkpoints; expected one",
                dir.display(),
                many.len()
            ))),
        }
    }

    /// Whether `dir` holds a complete checkpoint (a `*.arg` file, not a `*.partial.arg` left
    /// by a save that failed, e.g. on a full disk).
    ///
    /// # Errors
    /// An unreadable folder.
    pub fn complete_in(dir: &Path) -> Result<bool, OptimiseError> {
        Ok(!list(dir)?.is_empty())
    }

    /// The run id (file stem of the checkpoint).
    pub fn run_id(&self) -> &str {
        &self.run_id
    }

    /// Path of the checkpoint file.
    pub fn path(&self) -> PathBuf {
        self.dir.join(format!("{}.{EXT}", self.run_id))
    }

    /// Whether the checkpoint file exists.
    pub fn exists(&self) -> bool {
        self.path().is_file()
    }

    /// Binds the checkpoint to the run's settings (the SHA-256 of how the run defines
    /// them, e.g. its `run.json` spec): saved into the file, and a file saved with other
    /// settings is refused on load.
    #[must_use]
    pub fn bound_to(mut self, settings_sha256: String) -> Self {
        self.settings_sha256 = Some(settings_sha256);
        self
    }

    /// The sealed file's bytes: header, then `body`.
    fn seal(&self, body: &[u8]) -> Vec<u8> {
        let mut out = format!(
            "{MAGIC}\nrun {}\nsettings {}\nsha256 {}\n\n",
            self.run_id,
            self.settings_sha256.as_deref().unwrap_or("-"),
            sha256_hex(body)
        )
        .into_bytes();
        out.extend_from_slice(body);
        out
    }

    /// The body of a sealed file, checked against its header and this run.
    fn unseal<'a>(&self, bytes: &'a [u8]) -> Result<&'a [u8], String> {
        let not_ours = || {
            "is not a metab checkpoint (damaged, or written by a version before checkpoints \
             were sealed: such a run cannot be resumed; start it again)"
                .to_string()
        };
        let end = bytes[..bytes.len().min(MAX_HEADER)]
            .windows(2)
            .position(|w| w == b"\n\n")
            .ok_or_else(not_ours)?;
        let header = std::str::from_utf8(&bytes[..end]).map_err(|_| not_ours())?;
        let body = &bytes[end + 2..];
        let mut lines = header.lines();
        if lines.next() != Some(MAGIC) {
            return Err(not_ours());
        }
        let mut field = |name: &str| {
            lines
                .next()
                .and_then(|l| l.strip_prefix(name))
                .and_then(|l| l.strip_prefix(' '))
                .ok_or_else(not_ours)
        };
        let (run, settings, sum) = (field("run")?, field("settings")?, field("sha256")?);
        if run != self.run_id {
            return Err(format!(
                "belongs to another run ({run}), not to run {}: a checkpoint cannot be moved \
                 between runs",
                self.run_id
            ));
        }
        if let Some(mine) = &self.settings_sha256 {
            if settings != mine {
                return Err(format!(
                    "was written with other settings than the run's run.json now holds \
                     (settings SHA-256 {settings} then, {mine} now): run.json was edited; \
                     restore it or start a new run"
                ));
            }
        }
        if sha256_hex(body) != sum {
            return Err(
                "is damaged: its contents do not match its checksum; the run cannot be \
                 resumed from it"
                    .to_string(),
            );
        }
        Ok(body)
    }

    /// Load the saved (solver, state), with the state's termination status cleared so the
    /// executor continues the run (a run interrupted by Ctrl-C is saved as terminated).
    pub fn load_for_resume<S, I>(&self) -> Result<(S, I), OptimiseError>
    where
        S: Serialize + DeserializeOwned,
        I: Serialize + DeserializeOwned + ClearTermination,
    {
        let loaded: Option<(S, I)> = Checkpoint::<S, I>::load(self)
            .map_err(|e| OptimiseError::Checkpoint(format!("{}: {e}", self.path().display())))?;
        let (solver, mut state) = loaded.ok_or_else(|| {
            OptimiseError::Checkpoint(format!("{} does not exist", self.path().display()))
        })?;
        state.clear_termination();
        Ok((solver, state))
    }
}

/// States whose termination status can be reset for resuming.
pub trait ClearTermination {
    /// Set the termination status back to "not terminated".
    fn clear_termination(&mut self);
}

impl<P, F> ClearTermination for argmin::core::PopulationState<P, F> {
    fn clear_termination(&mut self) {
        self.termination_status = argmin::core::TerminationStatus::NotTerminated;
    }
}

impl<S, I> Checkpoint<S, I> for RunCheckpoint
where
    S: Serialize + DeserializeOwned,
    I: Serialize + DeserializeOwned,
{
    fn save(&self, solver: &S, state: &I) -> Result<(), Error> {
        let body = bincode::serialize(&(solver, state))?;
        std::fs::create_dir_all(&self.dir)?;
        let partial = self.dir.join(format!("{}{PARTIAL}.{EXT}", self.run_id));
        let written = std::fs::write(&partial, self.seal(&body))
            .and_then(|()| std::fs::rename(&partial, self.path()));
        if let Err(e) = written {
            // (a disk that is full leaves half a file: never keep it, issue #26, item 9)
            let _ = std::fs::remove_file(&partial);
            return Err(e.into());
        }
        Ok(())
    }

    fn load(&self) -> Result<Option<(S, I)>, Error> {
        let path = self.path();
        let bytes = match std::fs::read(&path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(e.into()),
        };
        let body = self
            .unseal(&bytes)
            .map_err(|m| OptimiseError::Checkpoint(format!("checkpoint {} {m}", path.display())))?;
        let loaded = bincode::deserialize(body).map_err(|e| {
            OptimiseError::Checkpoint(format!(
                "checkpoint {} does not hold this solver's state: {e}",
                path.display()
            ))
        })?;
        Ok(Some(loaded))
    }

    fn frequency(&self) -> CheckpointingFrequency {
        self.frequency
    }
}

fn validate_id(id: &str) -> Result<(), OptimiseError> {
    let ok = !id.is_empty()
        && !id.ends_with(PARTIAL)
        && id
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    if ok {
        Ok(())
    } else {
        Err(OptimiseError::Checkpoint(format!(
            "run id {id:?} must be non-empty ASCII letters, digits, '-' or '_'"
        )))
    }
}

/// Complete checkpoints (`*.arg`, not `*.partial.arg`) in `dir`, sorted; empty if `dir` is absent.
fn list(dir: &Path) -> Result<Vec<PathBuf>, OptimiseError> {
    if !dir.exists() {
        return Ok(Vec::new());
    }
    let rd = std::fs::read_dir(dir).map_err(|source| OptimiseError::Io {
        path: dir.display().to_string(),
        source,
    })?;
    let mut out = Vec::new();
    for entry in rd {
        let entry = entry.map_err(|source| OptimiseError::Io {
            path: dir.display().to_string(),
            source,
        })?;
        let p = entry.path();
        let name = p.file_name().and_then(|s| s.to_str()).unwrap_or("");
        if p.extension().and_then(|e| e.to_str()) == Some(EXT)
            && !name.ends_with(&format!("{PARTIAL}.{EXT}"))
        {
            out.push(p);
        }
    }
    out.sort();
    Ok(out)
}
