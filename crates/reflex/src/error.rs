//! Errors of the reflex controller and its closed-loop simulation.

use thiserror::Error;

/// What can go wrong with a reflex controller or a closed-loop run.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ReflexError {
    /// A controller file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// A controller file is not valid JSON for a controller (a missing or unknown field
    /// is named by serde; a syntax error quotes the offending line).
    #[error("{path}: {message}")]
    Json {
        /// The file.
        path: String,
        /// What is wrong, where.
        message: String,
    },
    /// A controller field or a run option is out of range.
    #[error("{field}: {what}")]
    Invalid {
        /// The field, as a JSON path (`soleus.force_gain`).
        field: String,
        /// What is wrong with it.
        what: String,
    },
    /// The gait model failed (engine error, muscle solve).
    #[error(transparent)]
    Gait(#[from] metab_gait::GaitError),
}

impl ReflexError {
    pub(crate) fn invalid(field: impl Into<String>, what: impl Into<String>) -> Self {
        ReflexError::Invalid {
            field: field.into(),
            what: what.into(),
        }
    }
}
