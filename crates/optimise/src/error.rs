//! Typed errors of the optimiser crate.

use thiserror::Error;

/// Everything that can go wrong when configuring or running an optimisation.
#[derive(Debug, Error)]
pub enum OptimiseError {
    /// A configuration value is out of range or inconsistent.
    #[error("invalid optimiser configuration: {0}")]
    InvalidConfig(String),
    /// A vector has the wrong length.
    #[error("{what} has length {got}, expected {expected}")]
    DimensionMismatch {
        /// What was measured.
        what: &'static str,
        /// Length required.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// A point lies outside its box (or is not finite).
    #[error("coordinate {index} = {value} is outside its bounds [{lower}, {upper}]")]
    OutOfBounds {
        /// Coordinate index.
        index: usize,
        /// Offending value.
        value: f64,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// Step parameters lie outside the problem's ranges; the message names the setting
    /// (e.g. `step_duration_range_s`).
    #[error("{0}")]
    OutsideRanges(String),
    /// The covariance matrix became numerically unusable (non-finite entries).
    #[error("CMA-ES covariance matrix is not finite (generation {generation})")]
    NumericalBreakdown {
        /// Generation at which it happened.
        generation: u64,
    },
    /// Checkpoint handling (missing, already present, unreadable).
    #[error("checkpoint: {0}")]
    Checkpoint(String),
    /// The walking problem could not be set up.
    #[error("walking problem: {0}")]
    Problem(String),
    /// Another process holds the output directory's lock.
    #[error(
        "{dir} is in use by another optimiser{holder}: wait for it to finish, or choose another --out"
    )]
    Locked {
        /// The output directory.
        dir: String,
        /// " (pid N)" when known, else empty.
        holder: String,
    },
    /// File input/output.
    #[error("{path}: {source}")]
    Io {
        /// File concerned.
        path: String,
        /// Underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The caller's stop flag ([`crate::driver::Invocation::stop`]) ended the run; its
    /// checkpoint holds the last finished generation.
    #[error("stopped before the end of the search (resumable from its checkpoint)")]
    Stopped,
    /// SIGINT/SIGTERM arrived before anything could be saved to resume from.
    #[error("interrupted (SIGINT/SIGTERM) {0}")]
    Interrupted(String),
    /// An error raised inside argmin's executor or the cost function.
    #[error("optimisation run failed: {0}")]
    Run(String),
}
