//! Where the shipped data (the repository's `models/` folder: the gait2d models, muscle
//! sets, the shipped gait and sweep) is found at run time (issue #26, item 12: a `metab`
//! that was installed, copied or kept after its clone moved could not run its defaults).
//!
//! [`models_dir`] is, in this order:
//! 1. the folder named by the environment variable [`MODELS_ENV`] (`METAB_MODELS`), if set;
//! 2. the `models/` folder of the source tree the program was built from, if it is still
//!    there (so that edits to it are seen, as before);
//! 3. a copy of the files built into the program, written once into
//!    `$XDG_CACHE_HOME/metab/` (else `~/.cache/metab/`, else the system temp folder) in a
//!    folder named by the contents' hash, so two versions never share one.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The environment variable that names the models folder.
pub const MODELS_ENV: &str = "METAB_MODELS";

/// Set to `1`, the source tree's `models/` is not looked at (step 2 of the module docs is
/// skipped): how a test sees what a copied binary sees where mount namespaces are not
/// available.
pub const IGNORE_BUILD_TREE_ENV: &str = "METAB_IGNORE_BUILD_TREE";

/// The `models/` folder of the source tree this was built from (it may be gone).
pub const BUILD_MODELS_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models");

/// Every file of `models/` at build time: (path relative to `models/`, bytes).
pub static EMBEDDED: &[(&str, &[u8])] = include!(concat!(env!("OUT_DIR"), "/models.rs"));

/// The folder the shipped data is read from (see the module docs).
pub fn models_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(resolve)
}

/// `models_dir()/rel`.
pub fn model_file(rel: &str) -> PathBuf {
    models_dir().join(rel)
}

fn resolve() -> PathBuf {
    if let Some(dir) = std::env::var_os(MODELS_ENV).filter(|d| !d.is_empty()) {
        return PathBuf::from(dir);
    }
    let built = Path::new(BUILD_MODELS_DIR);
    let ignore_built = std::env::var_os(IGNORE_BUILD_TREE_ENV).is_some_and(|v| v == "1");
    if !ignore_built && built.join("gait2d.xml").is_file() {
        // (named without the crate's `../..` in messages and logs)
        return built.canonicalize().unwrap_or_else(|_| built.to_owned());
    }
    match extract() {
        Ok(dir) => dir,
        // (the build-tree path: the error reading a file then names it)
        Err(_) => built.to_owned(),
    }
}

/// FNV-1a over the embedded names and bytes (a folder name, not a security check).
fn contents_hash() -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for (name, bytes) in EMBEDDED {
        for b in name.bytes().chain([0]).chain(bytes.iter().copied()) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

fn cache_root() -> PathBuf {
    if let Some(d) = std::env::var_os("XDG_CACHE_HOME").filter(|d| !d.is_empty()) {
        return PathBuf::from(d).join("metab");
    }
    if let Some(h) = std::env::var_os("HOME").filter(|d| !d.is_empty()) {
        return PathBuf::from(h).join(".cache").join("metab");
    }
    std::env::temp_dir().join("metab")
}

/// Writes the embedded files into the cache (once: a complete copy is reused) and returns
/// its folder. The copy is written beside and renamed into place, so a half-written copy is
/// never used.
pub fn extract() -> std::io::Result<PathBuf> {
    extract_into(&cache_root())
}

fn extract_into(root: &Path) -> std::io::Result<PathBuf> {
    let dir = root.join(format!("models-{:016x}", contents_hash()));
    if dir.join("gait2d.xml").is_file() {
        return Ok(dir);
    }
    std::fs::create_dir_all(root)?;
    let tmp = root.join(format!(
        ".models-{:016x}.{}.partial",
        contents_hash(),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&tmp);
    for (rel, bytes) in EMBEDDED {
        let p = tmp.join(rel);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent)?;
        }
        std::fs::write(&p, bytes)?;
    }
    match std::fs::rename(&tmp, &dir) {
        Ok(()) => Ok(dir),
        // another process finished first: use its copy
        Err(_) if dir.join("gait2d.xml").is_file() => {
            let _ = std::fs::remove_dir_all(&tmp);
            Ok(dir)
        }
        Err(e) => Err(e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_copy_is_the_models_folder() {
        assert!(EMBEDDED.iter().any(|(n, _)| *n == "gait2d.xml"));
        assert!(EMBEDDED.iter().any(|(n, _)| *n == "sweep-1/sweep.json"));
        let root = std::env::temp_dir().join(format!("metab-data-{}", std::process::id()));
        let dir = extract_into(&root).unwrap();
        for (rel, bytes) in EMBEDDED {
            assert_eq!(std::fs::read(dir.join(rel)).unwrap(), *bytes, "{rel}");
            let built = std::fs::read(Path::new(BUILD_MODELS_DIR).join(rel)).unwrap();
            assert_eq!(built, *bytes, "{rel}");
        }
        // a second call reuses it
        assert_eq!(extract_into(&root).unwrap(), dir);
        std::fs::remove_dir_all(&root).unwrap();
    }
}
