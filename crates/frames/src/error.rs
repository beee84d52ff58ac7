//! Errors of the frames layer.

use thiserror::Error;

/// What can go wrong when turning a station report into a measurement.
///
/// Unavailable inputs are not errors (they are `None` and fall back to configured bounds);
/// numbers that are present but not usable are.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FramesError {
    /// A present input is NaN or infinite. `field` names the input, e.g. `"object.x_distance_m"`.
    #[error("frames: input `{field}` is not finite ({value})")]
    NonFinite {
        /// Name of the offending input field.
        field: &'static str,
        /// The value received.
        value: f64,
    },
    /// A finite input lies outside its physical range (e.g. a negative length or confidence).
    #[error("frames: input `{field}` = {value} is out of range: {expected}")]
    OutOfRange {
        /// Name of the offending input field.
        field: &'static str,
        /// The value received.
        value: f64,
        /// The range that was expected, in words.
        expected: &'static str,
    },
    /// A position the measurement needs is unavailable (the sender's reference position, or
    /// an object's x or y, out of range in the message).
    #[error("frames: the position of `{field}` is unavailable")]
    PositionUnavailable {
        /// Whose position: `"sender"` or `"object"`.
        field: &'static str,
    },
    /// An input is in a form its message version does not send (a CPM v1 object with a
    /// polar velocity).
    #[error("frames: input `{field}` does not match the object's frame: expected {expected}")]
    FrameMismatch {
        /// Name of the offending input field.
        field: &'static str,
        /// What the frame calls for, in words.
        expected: &'static str,
    },
    /// The estimator refused a set, strip or heading interval built from the inputs.
    #[error("frames: {0}")]
    Estimator(#[from] v2xgw_estimator::EstimatorError),
    /// A set's centre and generators do not fit together (or have fewer than 2 rows).
    #[error(
        "frames: set dimensions do not match: {expected} (centre {centre}, generator rows {rows})"
    )]
    Dimension {
        /// What was expected, in words.
        expected: &'static str,
        /// Rows of the generator matrix received.
        rows: usize,
        /// Length of the centre received.
        centre: usize,
    },
}

impl FramesError {
    /// The kind of error, for counters and logs (`"non_finite"`, `"out_of_range"`, ...).
    pub fn kind(&self) -> &'static str {
        match self {
            FramesError::NonFinite { .. } => "non_finite",
            FramesError::OutOfRange { .. } => "out_of_range",
            FramesError::PositionUnavailable { .. } => "position_unavailable",
            FramesError::FrameMismatch { .. } => "frame_mismatch",
            FramesError::Estimator(_) => "estimator",
            FramesError::Dimension { .. } => "dimension",
        }
    }
}

/// Checks that a present value is finite; returns it unchanged.
pub(crate) fn finite(field: &'static str, value: f64) -> Result<f64, FramesError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(FramesError::NonFinite { field, value })
    }
}

/// Checks that every value derived from the inputs is finite: finite but huge inputs can
/// overflow when scaled or summed, and an infinite (or NaN) bound must not reach the estimator.
pub(crate) fn finite_all(
    field: &'static str,
    values: impl IntoIterator<Item = f64>,
) -> Result<(), FramesError> {
    values
        .into_iter()
        .try_for_each(|v| finite(field, v).map(drop))
}

/// Checks that an optional value, when present, is finite.
pub(crate) fn finite_opt(
    field: &'static str,
    value: Option<f64>,
) -> Result<Option<f64>, FramesError> {
    value.map(|v| finite(field, v)).transpose()
}

/// Checks that a value is finite and `>= 0`.
pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<f64, FramesError> {
    let v = finite(field, value)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(FramesError::OutOfRange {
            field,
            value: v,
            expected: ">= 0",
        })
    }
}

/// Checks that an optional value, when present, is finite and `>= 0`.
pub(crate) fn non_negative_opt(
    field: &'static str,
    value: Option<f64>,
) -> Result<Option<f64>, FramesError> {
    value.map(|v| non_negative(field, v)).transpose()
}
