//! The crate's one error type.

use thiserror::Error;

/// Everything that can go wrong in `insideout-track`.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum TrackError {
    /// A config field is out of its legal range.
    #[error("invalid config field `{field}`: {reason}")]
    InvalidConfig {
        /// The offending field as a dotted path from the tracker config, e.g.
        /// `cloud.num_particles` or `motion.walk.speed_max`.
        field: String,
        /// Why it is rejected.
        reason: String,
    },
    /// A time step that is negative or not finite.
    #[error("time step must be finite and >= 0 s, got {0}")]
    InvalidTimeStep(f32),
    /// A frame's readings do not match the sensor layout the ray model was built for, so
    /// reading `i` cannot be explained by sensor `i`.
    #[error("the frame has {got} readings but the sensor layout has {expected} sensors")]
    ReadingCount {
        /// Sensors in the layout.
        expected: usize,
        /// Readings in the frame.
        got: usize,
    },
    /// Input to a metric that cannot be scored: a non-finite point, a parameter out of range,
    /// too many objects.
    #[error("invalid metric input: {0}")]
    InvalidInput(String),
    /// Resampling weights with no positive finite mass (all zero, negative or NaN).
    #[error("resampling weights have no positive finite mass ({len} weights)")]
    DegenerateWeights {
        /// How many weights were given.
        len: usize,
    },
}

impl TrackError {
    /// An [`TrackError::InvalidConfig`] naming `field`.
    pub(crate) fn config(field: impl Into<String>, reason: impl Into<String>) -> Self {
        TrackError::InvalidConfig {
            field: field.into(),
            reason: reason.into(),
        }
    }

    /// An [`TrackError::InvalidInput`].
    pub(crate) fn input(reason: impl Into<String>) -> Self {
        TrackError::InvalidInput(reason.into())
    }

    /// The dotted field an [`TrackError::InvalidConfig`] names (`None` for other errors).
    pub fn field(&self) -> Option<&str> {
        match self {
            TrackError::InvalidConfig { field, .. } => Some(field),
            _ => None,
        }
    }
}
