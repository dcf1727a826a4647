//! The body models (MJCF files) of the repository's `models/` folder, by file name.
//!
//! A step file names the body it was made for (`StepParams::model`, e.g.
//! `"gait2d-re99.xml"`) the way it names its muscle set; `metab walk simulate`,
//! `metab reproduce` and [`crate::muscle_sets::model_for_step`] load that body when no
//! `--model` is given. Only bare file names of files in `models/` are names; anything else
//! is a path given by the user.

use std::path::{Path, PathBuf};

use crate::error::GaitError;

/// The body of the shipped gait (`models/walk-1.2.json`) and the default of `metab walk
/// search`: gait2d with Riener & Edrich (1999)'s passive moments at hip, knee and ankle.
pub const SHIPPED_GAIT_BODY: &str = "gait2d-re99.xml";

/// The repository's `models/` folder in the source tree this was built from (the program
/// reads [`crate::data::models_dir`]).
pub const MODELS_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models");

/// The path of the repository model `name` (a bare file name such as `gait2d-re99.xml`).
///
/// # Errors
/// [`GaitError::InvalidParams`] if `name` is not a bare `.xml` file name or no such file
/// is in `models/`.
pub fn repository_model(name: &str) -> Result<PathBuf, GaitError> {
    let bare = !name.is_empty()
        && name.ends_with(".xml")
        && Path::new(name).file_name().and_then(|f| f.to_str()) == Some(name);
    let path = crate::data::models_dir().join(name);
    if !bare || !path.is_file() {
        return Err(GaitError::InvalidParams(format!(
            "model = {name:?} is not a model file of the repository's models/ folder \
             (e.g. \"gait2d.xml\", \"gait2d-re99.xml\")"
        )));
    }
    Ok(path)
}

/// The MJCF of a step file's `model` (`StepParams::model`): that repository model, or
/// `models/gait2d.xml` ([`crate::DEFAULT_MODEL_PATH`]) when the step names none.
///
/// # Errors
/// As [`repository_model`].
pub fn step_body(name: Option<&str>) -> Result<PathBuf, GaitError> {
    name.map_or_else(|| Ok(crate::default_model_path()), repository_model)
}

/// The body of the shipped gait as a path ([`SHIPPED_GAIT_BODY`]): the default body of
/// `metab walk search` and `metab walk sweep`.
///
/// # Errors
/// As [`repository_model`] (the file missing from `models/`).
pub fn shipped_gait_body() -> Result<PathBuf, GaitError> {
    repository_model(SHIPPED_GAIT_BODY)
}

/// The repository name of the MJCF at `path` (its file name) if it is a file of `models/`.
pub fn repository_model_name(path: &Path) -> Option<String> {
    let dir = crate::data::models_dir().canonicalize().ok()?;
    let file = path.canonicalize().ok()?;
    (file.parent()? == dir)
        .then(|| file.file_name()?.to_str().map(str::to_string))
        .flatten()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_bare_files_of_models() {
        let p = repository_model("gait2d.xml").unwrap();
        assert_eq!(repository_model_name(&p).as_deref(), Some("gait2d.xml"));
        for bad in [
            "",
            "gait2d",
            "../models/gait2d.xml",
            "/etc/passwd",
            "nope.xml",
        ] {
            assert!(repository_model(bad).is_err(), "{bad}");
        }
        assert_eq!(repository_model_name(Path::new("Cargo.toml")), None);
    }
}
