//! [`StudyReport`]: what the layout study measured, one [`LayoutRow`] per layout, and the JSON
//! of `insideout study --json`.

use std::path::PathBuf;

use serde::Serialize;

/// One layout's results: its geometry and cost, what its frames hold, and its best tracker.
/// Serialised with exactly the keys of `insideout study --json`; a value that could not be
/// measured (no frame in its set) is NaN here and `null` in the JSON.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LayoutRow {
    /// The layout's name.
    pub name: String,
    /// `"single_zone"`, `"multizone"` or (rings of both kinds) `"mixed"`.
    pub kind: String,
    /// Zones per sensor: 1 for single-zone, 16 or 64 for a multizone part.
    pub zones: usize,
    /// Sensors on the arm (a multizone part counts once).
    pub sensors: usize,
    /// Rays the simulator casts per frame (every zone's or cone's sampled rays).
    pub rays_per_frame: usize,
    /// Fraction of the held-out frames with at least one human return.
    pub coverage: f64,
    /// The robot twin's person class on the held-out readings against the truth labels:
    /// precision (NaN when it classed none as the person).
    pub assoc_person_precision: f64,
    /// The same: recall (NaN when the person gave no return).
    pub assoc_person_recall: f64,
    /// The chosen detector's RMSE on held-out frames with a human return (m).
    pub detector_rmse: f64,
    /// The tracker with the lowest RMSE on all frames after the first detection, among those
    /// not in [`StudyConfig::exclude_from_best`](super::StudyConfig::exclude_from_best).
    pub best_tracker: String,
    /// Its RMSE on frames with a human return (m).
    pub tracker_rmse: f64,
    /// Its RMSE on frames without a return, at most 1 s after the last one (m).
    pub tracker_rmse_gap1s: f64,
    /// Its RMSE on all frames after the episode's first detection (m).
    pub tracker_rmse_all: f64,
    /// How often the truth lay in its 95 % region (over all frames after the first detection).
    pub cover95: f64,
    /// Simulation speed: frames simulated per second of wall time (all threads).
    pub frames_per_s: f64,
}

/// What the study measured.
#[derive(Clone, Debug, Serialize)]
pub struct StudyReport {
    /// Wall time of the whole study (s).
    pub seconds: f64,
    /// One row per layout, in the config's order.
    pub layouts: Vec<LayoutRow>,
    /// The figure files written.
    #[serde(skip)]
    pub figures: Vec<PathBuf>,
}

impl StudyReport {
    /// The JSON object of `insideout study --json`: `{"seconds": s, "layouts": [row, ...]}`.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "seconds": finite(self.seconds),
            "layouts": self.layouts,
        })
    }
}

/// `x`, or `None` (JSON `null`) when it is not finite.
fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}
