//! The arguments the walking command modules share (`optimise`, `search`, `sweep`,
//! `walk`): what `--muscles`, `--model`, `--settings`, `--budgets` and `--cadence` /
//! `--step-time` mean, the flattened model arguments of the staged searches, and the exit
//! code of an interrupted search. Each command module takes these from here and imports
//! none of the others (`walk` only dispatches to them).

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::Args;
use metab_gait::muscle_sets::MuscleSource;
use metab_optimise::driver::ModelFiles;
use metab_optimise::staged::StepTimeRule;
use metab_optimise::WalkSettings;

use super::walk_log::ModelSource;

/// Exit code of a run stopped by SIGINT/SIGTERM (checkpoint and best-so-far saved): 130,
/// the shell's code for SIGINT.
pub const EXIT_INTERRUPTED: u8 = 130;

/// The model arguments of a staged search (`walk search`, each `walk sweep` task).
#[derive(Debug, Args)]
pub struct StagedModelArgs {
    /// Muscle parameters: a named set (`shipped`, `calibrated`) or a muscle file (as
    /// `walk optimise --muscles`).
    #[arg(long, value_name = "NAME|FILE", default_value = "calibrated")]
    pub muscles: PathBuf,
    /// MJCF model [default: models/gait2d-re99.xml, the shipped gait's body: gait2d with
    /// Riener & Edrich (1999)'s passive joint moments].
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// Problem settings shared by every stage (as `walk optimise --settings`); the speed
    /// replaces its target speed, each stage its objective and step duration range.
    #[arg(long, value_name = "FILE")]
    pub settings: Option<PathBuf>,
}

impl StagedModelArgs {
    /// The model files: `--model`, else the shipped gait's body
    /// ([`metab_gait::body_models::shipped_gait_body`]), with `--muscles`.
    ///
    /// # Errors
    /// A file that does not exist or cannot be hashed.
    pub fn model_files(&self) -> anyhow::Result<ModelFiles> {
        let body = match &self.model {
            Some(m) => m.clone(),
            None => metab_gait::body_models::shipped_gait_body()?,
        };
        model_files(Some(&body), Some(&self.muscles))
    }

    /// The `--settings` file's settings (the defaults without one).
    ///
    /// # Errors
    /// An unreadable or invalid file.
    pub fn settings(&self) -> anyhow::Result<WalkSettings> {
        read_settings(self.settings.as_deref())
    }
}

/// What a `--muscles NAME|FILE` argument means (`None`: the shipped set).
pub fn muscle_source(arg: Option<&Path>) -> MuscleSource {
    match arg {
        None => MuscleSource::Named(Default::default()),
        Some(p) => p
            .to_str()
            .map_or_else(|| MuscleSource::File(p.to_path_buf()), MuscleSource::parse),
    }
}

/// The muscle file of a `--muscles NAME|FILE` argument (`None`: the shipped set, built in).
pub fn muscles_file(arg: Option<&Path>) -> Option<PathBuf> {
    muscle_source(arg).file()
}

/// The model files of a new run: absolute paths and their SHA-256 (`--model` default:
/// the repository's models/gait2d.xml).
///
/// # Errors
/// A file that does not exist or cannot be hashed.
pub fn model_files(mjcf: Option<&Path>, muscles: Option<&Path>) -> anyhow::Result<ModelFiles> {
    let absolute = |flag: &str, p: &Path| {
        std::fs::canonicalize(p).with_context(|| format!("{flag} {}", p.display()))
    };
    let default = metab_gait::default_model_path();
    let mjcf = absolute("--model", mjcf.unwrap_or(&default))?;
    let muscles = muscles_file(muscles)
        .map(|p| absolute("--muscles", &p))
        .transpose()?;
    let source = ModelSource {
        model_path: mjcf.clone(),
        muscles_path: muscles.clone(),
        timestep_s: None,
    };
    let (mjcf_sha, muscles_sha) = source.hashes()?;
    Ok(ModelFiles {
        mjcf: Some(mjcf),
        muscles,
        mjcf_sha256: Some(mjcf_sha),
        muscles_sha256: Some(muscles_sha),
    })
}

/// Parses `--budgets`: three comma-separated whole evaluation counts, or four when `free`
/// (the fourth then optional, `None` without it).
///
/// # Errors
/// A count that is not a positive whole number, or the wrong number of counts.
pub fn parse_budgets(text: &str, free: bool) -> anyhow::Result<([u64; 3], Option<u64>)> {
    let v: Vec<u64> = text
        .split(',')
        .map(|b| {
            b.trim()
                .parse::<u64>()
                .ok()
                .filter(|&n| n > 0)
                .with_context(|| format!("--budgets: {b:?} is not a positive whole number"))
        })
        .collect::<anyhow::Result<_>>()?;
    match (v.as_slice(), free) {
        ([a, b, c], _) => Ok(([*a, *b, *c], None)),
        ([a, b, c, d], true) => Ok(([*a, *b, *c], Some(*d))),
        ([_, _, _, _], false) => {
            anyhow::bail!("--budgets: a fourth budget is for stage 4, which needs --free")
        }
        _ => anyhow::bail!(
            "--budgets takes three evaluation counts (four with --free), e.g. 40000,30000,90000"
        ),
    }
}

/// The step-time rule of `--cadence` / `--step-time` (`default` when neither is given).
///
/// # Errors
/// Both given, an unknown cadence relation, a step time outside the searchable range.
pub fn step_time_rule(
    cadence: Option<&str>,
    step_time: Option<f64>,
    default: StepTimeRule,
) -> anyhow::Result<StepTimeRule> {
    match (cadence, step_time) {
        (Some(_), Some(_)) => anyhow::bail!("--cadence and --step-time exclude each other"),
        (Some("human"), None) => Ok(StepTimeRule::Human),
        (Some(c), None) => anyhow::bail!("--cadence {c:?}: the only relation is `human`"),
        (None, Some(t)) => {
            metab_optimise::staged::check_step_time(t).context("--step-time")?;
            Ok(StepTimeRule::Fixed(t))
        }
        (None, None) => Ok(default),
    }
}

/// A `--settings` file's settings (the defaults without one).
///
/// # Errors
/// An unreadable or invalid file.
pub fn read_settings(path: Option<&Path>) -> anyhow::Result<WalkSettings> {
    match path {
        None => Ok(WalkSettings::default()),
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("--settings: reading {}", p.display()))?;
            serde_json::from_str(&text)
                .with_context(|| format!("--settings: parsing {}", p.display()))
        }
    }
}
