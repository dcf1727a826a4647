//! Errors of the gait model.

use thiserror::Error;

/// Everything that can go wrong building or simulating the gait model.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum GaitError {
    /// The MJCF lacks something the gait layer needs, or has it in another form.
    #[error("model {path}: {what}")]
    Model {
        /// The model file.
        path: String,
        /// What is missing or wrong.
        what: String,
    },
    /// An excitation pattern is invalid.
    #[error("excitation of {muscle}: {what}")]
    InvalidExcitation {
        /// Muscle name.
        muscle: String,
        /// The problem.
        what: String,
    },
    /// Step parameters (file contents) are invalid.
    #[error("step parameters: {0}")]
    InvalidParams(String),
    /// Simulation options are invalid.
    #[error("simulation options: {0}")]
    InvalidOptions(String),
    /// Reading or parsing a data file failed.
    #[error("data: {0}")]
    Data(String),
    /// A file could not be read.
    #[error("reading {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A JSON file did not parse.
    #[error("parsing {path}: {source}")]
    Json {
        /// The file.
        path: String,
        /// The parse error.
        #[source]
        source: serde_json::Error,
    },
    /// The run is not physical (diverged): e.g. a negative whole-body metabolic energy.
    #[error("the run is not physical (the simulation diverged): {0}")]
    NonPhysical(String),
    /// The physics engine reported an error.
    #[error("physics engine: {0}")]
    Physics(String),
    /// A muscle model error.
    #[error("muscle {muscle}: {what}")]
    Muscle {
        /// Muscle name.
        muscle: String,
        /// The problem.
        what: String,
    },
}
