//! Typed errors of the energy crate.

use thiserror::Error;

/// An invalid parameter or muscle state.
///
/// Every variant names the offending field, so a caller (the CLI, a C ABI, another
/// project) can report it without guessing.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum EnergyError {
    /// A value that must be a finite number was NaN or infinite.
    #[error("`{field}` must be a finite number, got {value:?}")]
    NotFinite {
        /// Name of the field.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A value outside its allowed range.
    #[error("`{field}` = {value:?} is out of range: {expected}")]
    OutOfRange {
        /// Name of the field.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range, in words.
        expected: &'static str,
    },
    /// A name that is not one of the allowed ones.
    #[error("`{field}` = \"{value}\" is not known: expected {expected}")]
    UnknownName {
        /// Name of the field.
        field: &'static str,
        /// The name given.
        value: String,
        /// The allowed names, in words.
        expected: &'static str,
    },
    /// A computed rate came out NaN or infinite for inputs that passed validation (the
    /// inputs' magnitudes together overflow); the message names the term and the state.
    #[error("the {term} rate is not finite ({value}) for this muscle state: {inputs}")]
    NonFiniteRate {
        /// The rate term (`activation_heat`, ..., `total`).
        term: &'static str,
        /// The value computed.
        value: f64,
        /// The inputs, in words.
        inputs: String,
    },
    /// A value that the chosen model needs was not given.
    #[error("`{field}` is required by {needed_by}")]
    Missing {
        /// Name of the missing field.
        field: &'static str,
        /// What needs it.
        needed_by: &'static str,
    },
}

/// Checks that `value` is finite.
pub(crate) fn finite(field: &'static str, value: f64) -> Result<f64, EnergyError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(EnergyError::NotFinite { field, value })
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64, EnergyError> {
    finite(field, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(EnergyError::OutOfRange {
            field,
            value,
            expected: "> 0",
        })
    }
}

/// Checks that `value` is finite and within `[lo, hi]`.
pub(crate) fn within(
    field: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    expected: &'static str,
) -> Result<f64, EnergyError> {
    finite(field, value)?;
    if (lo..=hi).contains(&value) {
        Ok(value)
    } else {
        Err(EnergyError::OutOfRange {
            field,
            value,
            expected,
        })
    }
}

/// Checks that `value` is finite, > 0 and within `range` (a physical magnitude from
/// [`crate::limits`]; `expected` states the range in words).
pub(crate) fn magnitude(
    field: &'static str,
    value: f64,
    range: (f64, f64),
    expected: &'static str,
) -> Result<f64, EnergyError> {
    positive(field, value)?;
    within(field, value, range.0, range.1, expected)
}
