//! [`PaperReport`]: what the experiment measured, and the flat JSON of `insideout paper --json`.

use std::path::PathBuf;

use insideout_learn::Evaluation;
use serde::Serialize;

use super::association::AssociationScore;
use super::config::TrackSplit;
use super::metrics::{FrameSet, Scores};

/// Wall time of each stage (s).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct StageSeconds {
    /// Simulating the episodes.
    pub simulate: f64,
    /// Training and evaluating the detectors.
    pub train: f64,
    /// Running the trackers over the held-out episodes (and drawing the figure).
    pub track: f64,
}

/// One row of the detector table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DetectorRow {
    /// Stable identifier: the detector's `--kind` name in snake_case (`residual`, `paper`,
    /// `hit_points`, `circle_fit`, `pushed_out`, `oracle_circle_fit`), as in the JSON's
    /// `detector_<id>_rmse` keys.
    pub id: String,
    /// Display name.
    pub name: String,
    /// RMSE on held-out frames with >= 1 human return (m).
    pub rmse: f32,
    /// RMSE on the validation split (m): how the trackers' detector is chosen.
    pub val_rmse: f32,
    /// Whether this detector feeds the trackers.
    pub chosen: bool,
    /// Frames scored.
    pub frames: usize,
}

/// What the experiment measured.
#[derive(Clone, Debug, Serialize)]
pub struct PaperReport {
    /// Tracker scores (the best detector feeds the PF and KF).
    pub scores: Scores,
    /// The twin's association of the held-out readings against the truth labels.
    pub association: AssociationScore,
    /// Whether the estimators were handed the truth labels instead of the twin's classes.
    pub oracle_labels: bool,
    /// Every detector on the held-out frames, best first.
    pub detectors: Vec<DetectorRow>,
    /// The chosen detector's evaluation (per number of human returns).
    pub best: Evaluation,
    /// Episodes the trackers ran on (held-out test episodes unless `track_split` says
    /// otherwise).
    pub test_episodes: usize,
    /// The split the trackers ran on.
    pub track_split: TrackSplit,
    /// The measurement standard deviation (m per axis) the detector-fed filters used: their
    /// own, or fitted to the detector (`meas_sigma_per_detector_rmse`).
    pub meas_sigma: f32,
    /// Training throughput of the best network (samples/s).
    pub train_samples_per_s: f64,
    /// Wall time (s).
    pub seconds: f64,
    /// Where the time went.
    pub stages: StageSeconds,
    /// The figure files written.
    pub figures: Vec<PathBuf>,
}

impl PaperReport {
    /// The flat JSON object of `insideout paper --json`. Every key is a fixed snake_case
    /// identifier a script can type: per tracker `<tracker>_rmse` (frames with input),
    /// `_rmse_gap1s`, `_rmse_all`, `_cover95`; per detector `detector_<id>_rmse`,
    /// `_val_rmse`, `_frames` ([`DetectorRow::id`]); the chosen detector by number of true
    /// person returns `nn_rmse_returns_<k>` (the last `_<k>_plus`); the association
    /// `assoc_*`; the run's `frames*`, `seconds*`. The CLI adds `command`, `commit` and
    /// `machine` ([`crate::provenance::Provenance`]).
    pub fn to_json(&self) -> serde_json::Value {
        let s = &self.scores;
        let mut m = serde_json::Map::new();
        let num = |x: f64| serde_json::json!(if x.is_finite() { Some(x) } else { None });
        m.insert("nn_rmse".into(), num(s.detector.value()));
        m.insert("oracle_labels".into(), self.oracle_labels.into());
        let a = &self.association;
        m.insert("assoc_person_precision".into(), num(a.person.precision));
        m.insert("assoc_person_recall".into(), num(a.person.recall));
        m.insert("assoc_arm_precision".into(), num(a.arm.precision));
        m.insert("assoc_arm_recall".into(), num(a.arm.recall));
        m.insert(
            "assoc_background_precision".into(),
            num(a.background.precision),
        );
        m.insert("assoc_background_recall".into(), num(a.background.recall));
        m.insert(
            "assoc_person_as_background".into(),
            a.person_as_background.into(),
        );
        m.insert(
            "assoc_background_as_person".into(),
            a.background_as_person.into(),
        );
        m.insert("assoc_person_as_arm".into(), a.person_as_arm.into());
        m.insert("assoc_arm_as_person".into(), a.arm_as_person.into());
        for (k, name) in s.trackers.iter().enumerate() {
            m.insert(format!("{name}_rmse"), num(s.rmse(k, FrameSet::WithInput)));
            m.insert(
                format!("{name}_rmse_gap1s"),
                num(s.rmse(k, FrameSet::Gap1s)),
            );
            m.insert(format!("{name}_rmse_all"), num(s.rmse(k, FrameSet::All)));
            m.insert(format!("{name}_cover95"), num(s.cover95(k)));
        }
        for d in &self.detectors {
            m.insert(format!("detector_{}_rmse", d.id), num(d.rmse as f64));
            m.insert(
                format!("detector_{}_val_rmse", d.id),
                num(d.val_rmse as f64),
            );
            m.insert(format!("detector_{}_frames", d.id), d.frames.into());
        }
        if let Some(d) = self.detectors.iter().find(|d| d.chosen) {
            m.insert("detector_chosen".into(), d.id.clone().into());
        }
        m.insert(
            "nn_frames_with_output".into(),
            self.best.overall.frames.into(),
        );
        m.insert("nn_missed".into(), self.best.missed.into());
        let pooled = self.best.by_returns.len();
        for (k, row) in self.best.by_returns.iter().enumerate() {
            let key = if k + 1 == pooled {
                format!("nn_rmse_returns_{}_plus", k + 1)
            } else {
                format!("nn_rmse_returns_{}", k + 1)
            };
            m.insert(key, num(row.rmse as f64));
        }
        m.insert("assoc_readings".into(), a.readings.into());
        m.insert("assoc_person_truth".into(), a.person.truth.into());
        m.insert("coverage".into(), num(s.coverage()));
        m.insert("frames".into(), serde_json::json!(s.frames));
        m.insert(
            "frames_with_input".into(),
            serde_json::json!(s.tracks[0][FrameSet::WithInput as usize].n),
        );
        m.insert(
            "frames_gap1s".into(),
            serde_json::json!(s.tracks[0][FrameSet::Gap1s as usize].n),
        );
        m.insert(
            "frames_all".into(),
            serde_json::json!(s.tracks[0][FrameSet::All as usize].n),
        );
        m.insert(
            "test_episodes".into(),
            serde_json::json!(self.test_episodes),
        );
        m.insert(
            "track_split".into(),
            serde_json::json!(self.track_split.name()),
        );
        m.insert("pf_meas_sigma".into(), num(self.meas_sigma as f64));
        m.insert("train_samples_per_s".into(), num(self.train_samples_per_s));
        m.insert("seconds".into(), num(self.seconds));
        m.insert("seconds_simulate".into(), num(self.stages.simulate));
        m.insert("seconds_train".into(), num(self.stages.train));
        m.insert("seconds_track".into(), num(self.stages.track));
        serde_json::Value::Object(m)
    }
}
