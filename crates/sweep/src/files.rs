//! Atomic result files and folder locks.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::error::SweepError;

/// Writes `value` as pretty JSON to `path` atomically: into a temporary file beside it,
/// synced, then renamed over `path`, so a reader sees the old file or the whole new one.
///
/// # Errors
/// An unwritable folder.
pub fn write_json_atomic<T: Serialize>(path: &Path, value: &T) -> Result<(), SweepError> {
    let text = serde_json::to_string_pretty(value).map_err(|source| SweepError::Json {
        path: path.to_owned(),
        source,
    })? + "\n";
    write_atomic(path, text.as_bytes())
}

/// Writes `bytes` to `path` atomically (temporary file + rename).
///
/// # Errors
/// An unwritable folder.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), SweepError> {
    let name = path
        .file_name()
        .map_or_else(|| "file".into(), |n| n.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let mut f = File::create(&tmp).map_err(SweepError::io(&tmp))?;
    f.write_all(bytes).map_err(SweepError::io(&tmp))?;
    f.sync_all().map_err(SweepError::io(&tmp))?;
    drop(f);
    std::fs::rename(&tmp, path).map_err(SweepError::io(path))
}

/// Reads a JSON file.
///
/// # Errors
/// A missing or unreadable file, bad JSON.
pub fn read_json<T: DeserializeOwned>(path: &Path) -> Result<T, SweepError> {
    let text = std::fs::read_to_string(path).map_err(SweepError::io(path))?;
    serde_json::from_str(&text).map_err(|source| SweepError::Json {
        path: path.to_owned(),
        source,
    })
}

/// Reads a JSON file if it exists (`None` when it does not).
///
/// # Errors
/// An unreadable file, bad JSON.
pub fn read_json_if_exists<T: DeserializeOwned>(path: &Path) -> Result<Option<T>, SweepError> {
    if path.exists() {
        read_json(path).map(Some)
    } else {
        Ok(None)
    }
}

/// An exclusive lock on a folder (an OS file lock on a file in it, released when dropped
/// or when the process ends, however it ends: no stale locks after a crash).
#[derive(Debug)]
pub struct FolderLock {
    _file: File,
    path: PathBuf,
}

impl FolderLock {
    /// Takes the lock `dir/name`, writing `holder` into it; refuses when another process
    /// (or another handle in this one) holds it.
    ///
    /// # Errors
    /// [`SweepError::Locked`] naming the holder; an unwritable folder.
    pub fn acquire(dir: &Path, name: &str, holder: &str) -> Result<Self, SweepError> {
        std::fs::create_dir_all(dir).map_err(SweepError::io(dir))?;
        let path = dir.join(name);
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(SweepError::io(&path))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                let mut text = String::new();
                let _ = file.read_to_string(&mut text);
                let holder = text.trim();
                return Err(SweepError::Locked {
                    path,
                    holder: if holder.is_empty() {
                        "holder unknown".into()
                    } else {
                        holder.to_owned()
                    },
                });
            }
            Err(TryLockError::Error(source)) => return Err(SweepError::Io { path, source }),
        }
        let write = |f: &mut File| -> std::io::Result<()> {
            f.set_len(0)?;
            f.rewind()?;
            f.write_all(holder.as_bytes())?;
            f.flush()
        };
        write(&mut file).map_err(SweepError::io(&path))?;
        Ok(FolderLock { _file: file, path })
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Who is taking a lock: process id, host and what it does.
pub fn holder(what: &str) -> String {
    format!("{what}, pid {} on {}", std::process::id(), hostname())
}

/// This machine's host name (`HOSTNAME`, else /etc/hostname, else "unknown").
pub fn hostname() -> String {
    std::env::var("HOSTNAME")
        .ok()
        .filter(|h| !h.is_empty())
        .or_else(|| {
            std::fs::read_to_string("/proc/sys/kernel/hostname")
                .ok()
                .map(|s| s.trim().to_owned())
        })
        .unwrap_or_else(|| "unknown".into())
}
