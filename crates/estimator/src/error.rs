//! Errors of the estimator: bad input (dimensions, non-finite numbers, out-of-range parameters)
//! and failures of the LP solver.

use thiserror::Error;

/// Everything that can go wrong in `v2xgw-estimator`. No operation panics on bad input; it
/// returns one of these instead.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum EstimatorError {
    /// Two operands (or an operand and a parameter) do not have matching dimensions.
    #[error("dimension mismatch in {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// The operation or argument being checked.
        what: &'static str,
        /// The dimension the operation needs.
        expected: usize,
        /// The dimension it was given.
        found: usize,
    },
    /// An input contains NaN or an infinity.
    #[error("non-finite value in {what}")]
    NonFinite {
        /// The argument holding the bad number.
        what: &'static str,
    },
    /// A parameter is outside its allowed range (negative radius, zero order, ...).
    #[error("invalid parameter {name}: {reason}")]
    InvalidParameter {
        /// The parameter's name.
        name: &'static str,
        /// Why it was rejected.
        reason: &'static str,
    },
    /// An operation was given an empty list where it needs at least one element.
    #[error("empty input to {what}")]
    Empty {
        /// The operation.
        what: &'static str,
    },
    /// The LP solver failed to set up or did not reach a solution.
    #[error("LP solver failed: {status}")]
    Solver {
        /// The solver's status or setup error, as text.
        status: String,
    },
    /// A measurement or alignment time lies before the track's time (the filter only runs
    /// forward).
    #[error("time {time} s is before the track's time {track_time} s")]
    OutOfOrder {
        /// The track's current time, s.
        track_time: f64,
        /// The requested time, s.
        time: f64,
    },
    /// A linear system that must be solvable was singular.
    #[error("singular matrix in {what}")]
    Singular {
        /// The operation.
        what: &'static str,
    },
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, EstimatorError>;

/// Checks that every number in `values` is finite.
pub(crate) fn check_finite<'a>(
    values: impl IntoIterator<Item = &'a f64>,
    what: &'static str,
) -> Result<()> {
    // A fold without early exit: it vectorises, and the values are almost always finite.
    if values.into_iter().fold(true, |ok, v| ok & v.is_finite()) {
        Ok(())
    } else {
        Err(EstimatorError::NonFinite { what })
    }
}

/// Checks that `found == expected`.
pub(crate) fn check_dim(what: &'static str, expected: usize, found: usize) -> Result<()> {
    if expected == found {
        Ok(())
    } else {
        Err(EstimatorError::DimensionMismatch {
            what,
            expected,
            found,
        })
    }
}
