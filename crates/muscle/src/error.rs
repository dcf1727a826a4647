//! Typed errors of the muscle crate.

use std::path::PathBuf;

use thiserror::Error;

/// An invalid parameter, an invalid input to the dynamics, a failed solve, or a bad
/// muscle file.
///
/// Every variant names what was wrong, so the CLI can report it without guessing.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum MuscleError {
    /// A value that must be a finite number was NaN or infinite.
    #[error("`{field}` must be a finite number, got {value:?}")]
    NotFinite {
        /// Name of the parameter or input.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A value outside its allowed range.
    #[error("`{field}` = {value:?} is out of range: {expected}")]
    OutOfRange {
        /// Name of the parameter or input.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range, in words.
        expected: &'static str,
    },
    /// The Table I time-constant rule was chosen but the muscle has no Table I values.
    #[error("time-constant rule `table_i` chosen but the muscle has no `table_i` time constants")]
    MissingTableI,
    /// The implicit CE-length update did not converge within its iteration budget.
    #[error(
        "implicit LCE update did not converge in {iterations} iterations \
         (bracket width {bracket_m} m, force residual {residual_n} N)"
    )]
    NotConverged {
        /// Iterations spent.
        iterations: u32,
        /// Width of the final root bracket, m.
        bracket_m: f64,
        /// Force residual F_CE − F_SEE at the last iterate, N.
        residual_n: f64,
    },
    /// A muscle name was asked for that the set does not contain.
    #[error("no muscle named `{0}` in the set")]
    UnknownMuscle(String),
    /// Two muscles in one set share a name.
    #[error("muscle name `{0}` appears twice in the set")]
    DuplicateMuscle(String),
    /// A muscle in a set had invalid parameters.
    #[error("muscle `{name}`: {source}")]
    InMuscle {
        /// The muscle's name.
        name: String,
        /// What was wrong with it.
        #[source]
        source: Box<MuscleError>,
    },
    /// A muscle file could not be parsed.
    #[error("muscle file is not valid: {0}")]
    Json(#[from] serde_json::Error),
    /// A muscle file could not be read.
    #[error("cannot read muscle file {path}: {source}")]
    Io {
        /// The path given.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The energy crate rejected the parameters derived from this muscle.
    #[error("energy parameters: {0}")]
    Energy(#[from] metab_energy::EnergyError),
}

/// Checks that `value` is finite.
#[inline]
pub(crate) fn finite(field: &'static str, value: f64) -> Result<f64, MuscleError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(MuscleError::NotFinite { field, value })
    }
}

/// Checks that `value` is finite and strictly positive.
#[inline]
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64, MuscleError> {
    finite(field, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(MuscleError::OutOfRange {
            field,
            value,
            expected: "> 0",
        })
    }
}

/// Checks that `value` is finite and within `[lo, hi]`.
#[inline]
pub(crate) fn within(
    field: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    expected: &'static str,
) -> Result<f64, MuscleError> {
    finite(field, value)?;
    if (lo..=hi).contains(&value) {
        Ok(value)
    } else {
        Err(MuscleError::OutOfRange {
            field,
            value,
            expected,
        })
    }
}

/// Checks that `value` is finite and within the open interval `(lo, hi)`.
#[inline]
pub(crate) fn within_open(
    field: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    expected: &'static str,
) -> Result<f64, MuscleError> {
    finite(field, value)?;
    if value > lo && value < hi {
        Ok(value)
    } else {
        Err(MuscleError::OutOfRange {
            field,
            value,
            expected,
        })
    }
}
