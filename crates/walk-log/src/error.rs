//! Typed errors of the walking run logs.

use std::path::PathBuf;

use metab_gait::GaitError;
use metab_muscle::MuscleError;
use metab_runlog::RunLogError;
use thiserror::Error;

/// What can go wrong while assembling, writing or reading a walking run log.
#[derive(Debug, Error)]
pub enum WalkLogError {
    /// The muscle file does not load.
    #[error("loading muscles from {}: {source}", path.display())]
    Muscles {
        /// The muscle file.
        path: PathBuf,
        /// Why.
        #[source]
        source: MuscleError,
    },
    /// The MJCF does not load as a gait model.
    #[error("loading the model {}: {source}", path.display())]
    Model {
        /// The MJCF.
        path: PathBuf,
        /// Why.
        #[source]
        source: GaitError,
    },
    /// The log cannot be started (unwritable path, ...).
    #[error("cannot start the run log {}: {source}", path.display())]
    Start {
        /// The log.
        path: PathBuf,
        /// Why.
        #[source]
        source: RunLogError,
    },
    /// Bad sampling options.
    #[error("{0}")]
    Sampling(String),
    /// A log that is not a (readable) walking-simulation log.
    #[error("{0}")]
    NotWalking(String),
    /// A simulation outcome without the trajectory a log needs.
    #[error("{0}")]
    NoTrajectory(&'static str),
    /// The gait layer (simulation, step parameters, shipped muscles).
    #[error(transparent)]
    Gait(#[from] GaitError),
    /// The run-log layer (writing records, hashing files).
    #[error(transparent)]
    RunLog(#[from] RunLogError),
    /// The optimiser log was finished twice, or stopped at a write error.
    #[error("{0}")]
    Optimiser(String),
    /// Serialising the configuration.
    #[error("serialising the walking configuration: {0}")]
    Json(#[from] serde_json::Error),
}
