//! Output paths that are safe to write (issue #26, items 1 and 2): an output must not be
//! one of the command's inputs (the same file by canonical path or by device and inode,
//! so hard links and symbolic links count), and must not be an existing non-regular file
//! (a device such as `/dev/null`, a FIFO, a socket): the writers here finish by renaming
//! a `.partial` file onto the output, which would replace the device node for the whole
//! machine. Such outputs are refused; every command that writes a file can call
//! [`check_output`] before it starts.

use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

/// Why an output path is refused.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OutputError {
    /// The output is one of the inputs.
    #[error(
        "refusing to write {}: it is the input {} (writing would destroy it)",
        output.display(),
        input.display()
    )]
    IsAnInput {
        /// The output path.
        output: PathBuf,
        /// The input it names.
        input: PathBuf,
    },
    /// The output exists and is not a regular file.
    #[error(
        "refusing to write {}: it exists and is {what}, not a regular file (an output is \
         written beside it and renamed into place, which would replace it)",
        path.display()
    )]
    NotRegular {
        /// The output path.
        path: PathBuf,
        /// What it is ("a device", "a FIFO", ...).
        what: &'static str,
    },
}

/// What kind of non-regular file `meta` describes, or `None` for a regular file.
fn non_regular(meta: &std::fs::Metadata) -> Option<&'static str> {
    use std::os::unix::fs::FileTypeExt;
    let t = meta.file_type();
    if t.is_file() {
        None
    } else if t.is_dir() {
        Some("a folder")
    } else if t.is_block_device() || t.is_char_device() {
        Some("a device")
    } else if t.is_fifo() {
        Some("a FIFO")
    } else if t.is_socket() {
        Some("a socket")
    } else {
        Some("not a regular file")
    }
}

/// Refuses `output` if it exists and is not a regular file (followed through symbolic
/// links: `/dev/stdout` is a link to a device).
///
/// # Errors
/// [`OutputError::NotRegular`].
pub fn check_regular(output: &Path) -> Result<(), OutputError> {
    match std::fs::metadata(output) {
        Ok(meta) => match non_regular(&meta) {
            Some(what) => Err(OutputError::NotRegular {
                path: output.to_owned(),
                what,
            }),
            None => Ok(()),
        },
        // absent (or unreadable: the write will say why)
        Err(_) => Ok(()),
    }
}

/// The file a write to `output` should rename onto: `output` itself, or, where it is a
/// symbolic link, the file it leads to (so that the link is kept, and a link such as
/// `/dev/stdout` is never replaced by a regular file).
pub fn rename_target(output: &Path) -> PathBuf {
    match std::fs::symlink_metadata(output) {
        Ok(m) if m.file_type().is_symlink() => {
            std::fs::canonicalize(output).unwrap_or_else(|_| output.to_owned())
        }
        _ => output.to_owned(),
    }
}

/// Refuses `output` if it is one of `inputs` (same canonical path, or same device and
/// inode), or exists and is not a regular file. Inputs that do not exist are skipped.
///
/// # Errors
/// [`OutputError::IsAnInput`] or [`OutputError::NotRegular`].
pub fn check_output<P: AsRef<Path>>(output: &Path, inputs: &[P]) -> Result<(), OutputError> {
    check_regular(output)?;
    let Ok(out_meta) = std::fs::metadata(output) else {
        return Ok(()); // a new file cannot be an existing input
    };
    let out_canon = std::fs::canonicalize(output).ok();
    for input in inputs {
        let input = input.as_ref();
        let Ok(meta) = std::fs::metadata(input) else {
            continue;
        };
        let same_inode = meta.dev() == out_meta.dev() && meta.ino() == out_meta.ino();
        let same_path = out_canon.is_some() && std::fs::canonicalize(input).ok() == out_canon;
        if same_inode || same_path {
            return Err(OutputError::IsAnInput {
                output: output.to_owned(),
                input: input.to_owned(),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inputs_links_and_devices_are_refused() {
        let dir = std::env::temp_dir().join(format!("metab-output-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let input = dir.join("step.json");
        std::fs::write(&input, "{}").unwrap();
        let other = dir.join("other.json");
        std::fs::write(&other, "{}").unwrap();
        let hard = dir.join("hard.json");
        std::fs::hard_link(&input, &hard).unwrap();
        let soft = dir.join("soft.json");
        std::os::unix::fs::symlink(&input, &soft).unwrap();
        let dotted = dir.join(".").join("step.json");
        for out in [&input, &hard, &soft, &dotted] {
            let e = check_output(out, &[&other, &input]).unwrap_err();
            assert!(matches!(e, OutputError::IsAnInput { .. }), "{out:?}: {e}");
        }
        check_output(&other, &[&input]).unwrap();
        check_output(&dir.join("new.mcap"), &[&input]).unwrap();
        for dev in ["/dev/null", "/dev/stdout"] {
            // (/dev/stdout is a regular file when the tests' output goes to one)
            if Path::new(dev).exists() && !std::fs::metadata(dev).is_ok_and(|m| m.is_file()) {
                let e = check_output(Path::new(dev), &[&input]).unwrap_err();
                assert!(matches!(e, OutputError::NotRegular { .. }), "{e}");
            }
        }
        let e = check_regular(&dir).unwrap_err();
        assert!(e.to_string().contains("a folder"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
