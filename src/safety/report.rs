//! [`SafetyReport`]: what the safety experiment measured, one [`EyesRow`] per eyes, and the JSON
//! of `insideout safety --json`.

use std::path::PathBuf;

use serde::Serialize;

use super::calibration::Calibration;
use super::fault::FaultRow;
use crate::paper::StageSeconds;

/// One eyes' scores over every held-out episode, against the ground truth.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EyesRow {
    /// `oracle`, `pf`, `kf`, `ray_pf`, `detector` or `blind`.
    pub eyes: String,
    /// Frames in which the arm moved faster than the truth allows: the true separation below
    /// the `S_p` of the true person state for the arm's actual joint speeds (a stopped arm is
    /// never in violation).
    pub violations: usize,
    /// Held-out episodes with at least one violation.
    pub violation_episodes: usize,
    /// Frames in which the arm moved while touching the person (true separation <= 0).
    pub contacts: usize,
    /// The smallest true separation in any frame (m); the person may walk into a stopped arm.
    pub min_separation: f32,
    /// The smallest true separation while the arm moved (m).
    pub min_separation_moving: f32,
    /// The smallest true `separation - S_p` while the arm moved (m): negative in a violation.
    pub min_margin_moving: f32,
    /// Frames stopped while the oracle, at the same moment of the same episode, ran at full
    /// speed.
    pub false_stops: usize,
    /// Frames whose eyes failed (an error, or an estimate that is not finite): each one a
    /// protective stop.
    pub fault_frames: usize,
    /// Joint-space path covered / the unsupervised arm's path over the same episodes.
    pub productivity: f64,
    /// `productivity` / the oracle's.
    pub productivity_vs_oracle: f64,
    /// Share of frames stopped (speed override 0).
    pub stopped_fraction: f64,
    /// Share of frames at full speed.
    pub full_fraction: f64,
    /// Mean speed override.
    pub mean_scale: f64,
    /// Frames scored.
    pub frames: usize,
    /// Joint-space path covered (rad).
    pub path: f64,
    /// Goals reached per episode: throughput as a task counts it.
    pub goals_per_episode: f64,
    /// Goals reached / the unsupervised arm's.
    pub goals_vs_free: f64,
    /// Goals reached / the oracle's.
    pub goals_vs_oracle: f64,
    #[serde(skip)]
    pub(crate) goals: usize,
    #[serde(skip)]
    pub(crate) episodes: usize,
    #[serde(skip)]
    pub(crate) stopped_frames: usize,
    #[serde(skip)]
    pub(crate) full_frames: usize,
    #[serde(skip)]
    pub(crate) scale_sum: f64,
}

impl EyesRow {
    pub(crate) fn new(eyes: &str) -> EyesRow {
        EyesRow {
            eyes: eyes.to_string(),
            violations: 0,
            violation_episodes: 0,
            contacts: 0,
            min_separation: f32::INFINITY,
            min_separation_moving: f32::INFINITY,
            min_margin_moving: f32::INFINITY,
            false_stops: 0,
            fault_frames: 0,
            productivity: 0.0,
            productivity_vs_oracle: 0.0,
            stopped_fraction: 0.0,
            full_fraction: 0.0,
            mean_scale: 0.0,
            frames: 0,
            path: 0.0,
            goals_per_episode: 0.0,
            goals_vs_free: 0.0,
            goals_vs_oracle: 0.0,
            goals: 0,
            episodes: 0,
            stopped_frames: 0,
            full_frames: 0,
            scale_sum: 0.0,
        }
    }

    /// Turns the sums into shares, given the unsupervised and the oracle's paths and goals.
    pub(crate) fn finish(
        &mut self,
        free_path: f64,
        oracle_path: f64,
        free_goals: usize,
        oracle_goals: usize,
    ) {
        let share = |a: usize, b: usize| if b > 0 { a as f64 / b as f64 } else { f64::NAN };
        self.goals_per_episode = share(self.goals, self.episodes);
        self.goals_vs_free = share(self.goals, free_goals);
        self.goals_vs_oracle = share(self.goals, oracle_goals);
        let n = self.frames.max(1) as f64;
        self.productivity = self.path / free_path;
        self.productivity_vs_oracle = self.path / oracle_path;
        self.stopped_fraction = self.stopped_frames as f64 / n;
        self.full_fraction = self.full_frames as f64 / n;
        self.mean_scale = self.scale_sum / n;
    }
}

/// What the safety experiment measured.
#[derive(Clone, Debug, Serialize)]
pub struct SafetyReport {
    /// The seed of every random draw.
    pub seed: u64,
    /// Held-out episodes run closed loop.
    pub episodes: usize,
    /// Frames per eyes (every held-out frame, resets included).
    pub frames: usize,
    /// Wall time (s).
    pub seconds: f64,
    /// Where it went (`track` is the closed loop).
    pub stages: StageSeconds,
    /// The detector the eyes use.
    pub detector: String,
    /// Its RMSE on the held-out frames with a human return, open loop (m).
    pub detector_rmse: f32,
    /// Its RMSE on the validation episodes (m): the detector-alone eyes' spread.
    pub detector_val_rmse: f32,
    /// The blind cell's fixed speed override.
    pub blind_scale: f32,
    /// One row per eyes, the oracle first.
    pub rows: Vec<EyesRow>,
    /// Z_d's multiplier of each sensing eyes, calibrated on the validation episodes (empty
    /// with `calibration.enabled = false`: every eyes used `ssm.position_uncertainty.k`).
    pub calibration: Vec<Calibration>,
    /// One row per injected fault (`insideout safety --faults`; empty without).
    pub faults: Vec<FaultRow>,
    /// The figure files written.
    pub figures: Vec<PathBuf>,
}

impl SafetyReport {
    /// The JSON of `insideout safety --json`: `{"episodes": n, "seconds": s, "rows": [...]}`
    /// with every row's scores, plus the run's context (`seed`, `frames`, `detector`, ...).
    /// Non-finite numbers (a minimum over no frames) are `null`.
    pub fn to_json(&self) -> serde_json::Value {
        let mut v = serde_json::to_value(self).unwrap_or(serde_json::Value::Null);
        if let Some(m) = v.as_object_mut() {
            m.remove("stages");
            m.insert("seconds_simulate".into(), self.stages.simulate.into());
            m.insert("seconds_train".into(), self.stages.train.into());
            m.insert("seconds_closed_loop".into(), self.stages.track.into());
        }
        v
    }

    /// The row of `eyes`.
    pub fn row(&self, eyes: &str) -> Option<&EyesRow> {
        self.rows.iter().find(|r| r.eyes == eyes)
    }
}
