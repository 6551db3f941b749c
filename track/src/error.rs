//! The crate's one error type.

use thiserror::Error;

/// Everything that can go wrong in `insideout-track`.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum TrackError {
    /// A config field is out of its legal range.
    #[error("invalid config field `{field}`: {reason}")]
    InvalidConfig {
        /// The offending field, e.g. `"meas_sigma"`.
        field: &'static str,
        /// Why it is rejected.
        reason: String,
    },
    /// A time step that is negative or not finite.
    #[error("time step must be finite and >= 0 s, got {0}")]
    InvalidTimeStep(f32),
    /// Resampling weights with no positive finite mass (all zero, negative or NaN).
    #[error("resampling weights have no positive finite mass ({len} weights)")]
    DegenerateWeights {
        /// How many weights were given.
        len: usize,
    },
}

impl TrackError {
    pub(crate) fn config(field: &'static str, reason: impl Into<String>) -> Self {
        TrackError::InvalidConfig {
            field,
            reason: reason.into(),
        }
    }
}

/// Checks that `v` is finite and `> 0` (or `>= 0` when `allow_zero`).
pub(crate) fn check_positive(
    field: &'static str,
    v: f32,
    allow_zero: bool,
) -> Result<(), TrackError> {
    let ok = v.is_finite() && (v > 0.0 || (allow_zero && v == 0.0));
    if ok {
        Ok(())
    } else {
        let want = if allow_zero { ">= 0" } else { "> 0" };
        Err(TrackError::config(
            field,
            format!("must be finite and {want}, got {v}"),
        ))
    }
}
