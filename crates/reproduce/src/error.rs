//! Errors of the reproduction experiments.

use std::path::PathBuf;

/// What can go wrong while running or writing the experiments.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReproduceError {
    /// The muscle model rejected an input or did not converge.
    #[error("muscle model: {0}")]
    Muscle(#[from] metab_muscle::MuscleError),
    /// The energy model rejected an input.
    #[error("energy model: {0}")]
    Energy(#[from] metab_energy::EnergyError),
    /// A muscle the experiment needs is not in the muscle set.
    #[error("muscle {0:?} is not in the muscle set")]
    MissingMuscle(String),
    /// The stimulus-timing optimiser failed.
    #[error("optimiser ({experiment}): {message}")]
    Optimiser {
        /// Which experiment.
        experiment: String,
        /// The optimiser's message.
        message: String,
    },
    /// A protocol setting is out of range.
    #[error("protocol setting {field} = {value} is out of range ({expected})")]
    Protocol {
        /// The setting.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        expected: &'static str,
    },
    /// The knee-ergometer experiment failed.
    #[error("knee ergometer: {0}")]
    Knee(#[from] crate::knee::KneeError),
    /// The walking step's gait file, body or simulation failed.
    #[error("walking step {}: {source}", gait.display())]
    Walk {
        /// The step-parameter file.
        gait: PathBuf,
        /// Why.
        #[source]
        source: metab_gait::GaitError,
    },
    /// The walking step's model or run log failed.
    #[error("walking step: {0}")]
    WalkLog(#[from] metab_walk_log::WalkLogError),
    /// A file could not be hashed or a run log not read.
    #[error("run log: {0}")]
    RunLog(#[from] metab_runlog::RunLogError),
    /// A data file the report reads (step-time curve, sweep) exists but is not usable.
    #[error("{}: {message}", path.display())]
    Data {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// A report file could not be written.
    #[error("{0}")]
    Export(#[from] metab_runlog::ExportError),
    /// A result could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}
