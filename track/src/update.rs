//! What a filter step did, and the running counts of it.

use serde::{Deserialize, Serialize};

/// The outcome of one filter step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Update {
    /// No measurement: motion model only (Algorithm 1's invalid-input branch).
    Predicted,
    /// Predicted, then corrected by the measurement; `resampled` when the effective sample
    /// size fell below the threshold (always `false` for the Kalman filter).
    Corrected {
        /// Whether the particles were resampled.
        resampled: bool,
    },
    /// The measurement was not finite, lay too far outside the workspace, or failed a locked
    /// filter's gate and awaits its confirmation ([`crate::GateConfig::confirm_radius`]):
    /// ignored, and the step only predicted.
    Rejected,
    /// The filter restarted from the measurement (first lock, a confirmed measurement beyond
    /// the gate from every particle, or degenerate weights).
    Reinitialised,
}

/// Counts of step outcomes since the filter was built.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct FilterStats {
    /// Steps with no measurement.
    pub predicted: u64,
    /// Steps corrected by a measurement.
    pub corrected: u64,
    /// Measurements rejected (non-finite or outside the workspace by more than the margin).
    pub rejected: u64,
    /// Re-initialisations, the first lock included.
    pub reinitialised: u64,
    /// Resampling events.
    pub resampled: u64,
}

impl FilterStats {
    pub(crate) fn count(&mut self, u: Update) {
        match u {
            Update::Predicted => self.predicted += 1,
            Update::Corrected { resampled } => {
                self.corrected += 1;
                self.resampled += resampled as u64;
            }
            Update::Rejected => self.rejected += 1,
            Update::Reinitialised => self.reinitialised += 1,
        }
    }
}
