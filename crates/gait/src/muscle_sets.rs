//! The named muscle parameter sets of the gait model.
//!
//! * `shipped` (also `default`): `models/muscles.json` (built into `metab-muscle`); the
//!   default wherever neither `--muscles` nor the step file names a set.
//! * `calibrated`: `models/muscles-calibrated.json`, the shipped set with each group's
//!   tendon slack length (and nothing else) changed so that the active fibre lengths over
//!   Winter's gait lie in 0.70–1.05 LCEOPT inside each group's EMG window (issue 14); every
//!   change, its source and reason are in that file's `_meta.changes` and the `sources`
//!   entries marked "calibrated". Check with `metab walk calibrate --muscles calibrated`.
//!
//! Anything that takes a muscle file (`--muscles`) takes these names too; a name wins
//! over a file of the same name in the working directory (write `./calibrated` for that).

use std::path::PathBuf;

use metab_muscle::MuscleSet;
use serde::{Deserialize, Serialize};

use crate::error::GaitError;
use crate::model::GaitModel;

/// `models/muscles-calibrated.json` of this repository.
pub const CALIBRATED_MUSCLES_PATH: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../models/muscles-calibrated.json"
);

/// The text of `models/muscles-calibrated.json`, built in.
pub const CALIBRATED_MUSCLES_JSON: &str = include_str!("../../../models/muscles-calibrated.json");

/// A named muscle parameter set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MuscleSetName {
    /// `models/muscles.json` (the default).
    #[default]
    Shipped,
    /// `models/muscles-calibrated.json` (issue 14).
    Calibrated,
}

impl MuscleSetName {
    /// Every named set.
    pub const ALL: [MuscleSetName; 2] = [MuscleSetName::Shipped, MuscleSetName::Calibrated];

    /// The set called `name` (`shipped`, `default`, `calibrated`), if any.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "shipped" | "default" => Some(MuscleSetName::Shipped),
            "calibrated" => Some(MuscleSetName::Calibrated),
            _ => None,
        }
    }

    /// The set's name.
    pub fn as_str(self) -> &'static str {
        match self {
            MuscleSetName::Shipped => "shipped",
            MuscleSetName::Calibrated => "calibrated",
        }
    }

    /// The file of the set in this repository; `None` for the shipped set, which is built
    /// into `metab-muscle` (runs record it as "no file").
    pub fn path(self) -> Option<PathBuf> {
        match self {
            MuscleSetName::Shipped => None,
            MuscleSetName::Calibrated => Some(crate::data::model_file("muscles-calibrated.json")),
        }
    }

    /// The named set whose repository file is `file` (`None`: the shipped set), if any:
    /// how a run that recorded a muscle file finds the set's name again.
    pub fn of_file(file: Option<&std::path::Path>) -> Option<Self> {
        let same = |a: &std::path::Path, b: &std::path::Path| {
            a == b || matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
        };
        Self::ALL.into_iter().find(|n| match (n.path(), file) {
            (None, None) => true,
            (Some(p), Some(f)) => same(&p, f),
            _ => false,
        })
    }

    /// The parameters (built in: the same on any working directory).
    ///
    /// # Errors
    /// [`GaitError::Muscle`] if the built-in text does not parse (not expected).
    pub fn load(self) -> Result<MuscleSet, GaitError> {
        match self {
            MuscleSetName::Shipped => GaitModel::shipped_muscles(),
            MuscleSetName::Calibrated => {
                MuscleSet::from_json_str(CALIBRATED_MUSCLES_JSON).map_err(|e| GaitError::Muscle {
                    muscle: "models/muscles-calibrated.json".into(),
                    what: e.to_string(),
                })
            }
        }
    }
}

/// The gait model of the body a step file names (its `model`; the repository's
/// `models/gait2d.xml` when it names none) on the muscle set it names (its `muscles`; the
/// shipped set when it names none): how to replay a step as it was made.
///
/// # Errors
/// [`GaitError`] if the named set or the model does not load.
pub fn model_for_step(p: &crate::StepParams) -> Result<GaitModel, GaitError> {
    let set = match p.muscles.as_deref().and_then(MuscleSetName::from_name) {
        Some(n) => n.load()?,
        None => MuscleSetName::Shipped.load()?,
    };
    let mjcf = crate::body_models::step_body(p.model.as_deref())?;
    GaitModel::load_matching_contact(mjcf, &set, crate::GaitOptions::default(), None)
}

impl std::fmt::Display for MuscleSetName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// What a `--muscles` argument means: a named set, or a muscle file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum MuscleSource {
    /// A named set.
    Named(MuscleSetName),
    /// A muscle file (the format of `models/muscles.json`).
    File(PathBuf),
}

impl MuscleSource {
    /// A name of [`MuscleSetName::from_name`], else a file path.
    pub fn parse(arg: &str) -> Self {
        MuscleSetName::from_name(arg).map_or_else(
            || MuscleSource::File(PathBuf::from(arg)),
            MuscleSource::Named,
        )
    }

    /// The muscle file to record and load: `None` for the shipped set (built in), the
    /// repository file for another named set, the path for a file.
    pub fn file(&self) -> Option<PathBuf> {
        match self {
            MuscleSource::Named(n) => n.path(),
            MuscleSource::File(p) => Some(p.clone()),
        }
    }

    /// The parameters.
    ///
    /// # Errors
    /// [`GaitError::Muscle`] for a file that cannot be read or parsed.
    pub fn load(&self) -> Result<MuscleSet, GaitError> {
        match self {
            MuscleSource::Named(n) => n.load(),
            MuscleSource::File(p) => MuscleSet::from_path(p).map_err(|e| GaitError::Muscle {
                muscle: p.display().to_string(),
                what: e.to_string(),
            }),
        }
    }
}

impl std::fmt::Display for MuscleSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MuscleSource::Named(n) => write!(f, "{n}"),
            MuscleSource::File(p) => write!(f, "{}", p.display()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_resolve_and_the_built_in_text_is_the_file() {
        assert_eq!(
            MuscleSource::parse("calibrated"),
            MuscleSource::Named(MuscleSetName::Calibrated)
        );
        assert_eq!(MuscleSource::parse("default").file(), None);
        assert_eq!(
            MuscleSource::parse("x/m.json"),
            MuscleSource::File("x/m.json".into())
        );
        for n in MuscleSetName::ALL {
            assert_eq!(MuscleSetName::from_name(n.as_str()), Some(n));
            n.load().unwrap();
        }
        let on_disk = std::fs::read_to_string(CALIBRATED_MUSCLES_PATH).unwrap();
        assert_eq!(on_disk, CALIBRATED_MUSCLES_JSON);
        // the calibrated set differs from the shipped one only in tendon slack lengths
        let (a, b) = (
            MuscleSetName::Shipped.load().unwrap(),
            MuscleSetName::Calibrated.load().unwrap(),
        );
        let mut changed = 0;
        for m in a.iter() {
            let (mut x, y) = (*m.params.spec(), *b.get(&m.name).unwrap().spec());
            if x.lslack_m != y.lslack_m {
                changed += 1;
            }
            x.lslack_m = y.lslack_m;
            assert_eq!(x, y, "{}: only lslack_m may differ", m.name);
        }
        assert!(changed > 0);
    }
}
