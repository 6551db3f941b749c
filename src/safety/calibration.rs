//! Z_d's multiplier per eyes, calibrated on the validation episodes: how many of its own
//! standard deviations an eyes' error along the line to the arm actually needs.
//!
//! `Z_d = k σ_along` stands for the person being closer to the arm than the estimate says.
//! With `k = 3` the margin is right for a Gaussian error (a one-sided 0.13 % tail); a tracker
//! whose reported spread is wider than its error wastes the difference as stopped time, and
//! one whose spread is narrower is unsafe. [`calibrate`] runs each eyes over the validation
//! episodes (open loop, the unsupervised arm; reset per episode as in the closed loop) and
//! takes, for every frame with an estimate, the error toward the closest link capsule over
//! `σ_along` there; `k` is the split-conformal quantile of those scores at the coverage a
//! Gaussian `3σ` promises ([`DEFAULT_COVERAGE`]). The held-out episodes are not read.

use insideout_data::Dataset;
use insideout_env::{Label, Observation};
use insideout_learn::Detector;
use insideout_track::ssm::{PositionUncertainty, UncertaintyRegion};
use serde::Serialize;

use super::controller::{Sight, SsmController};
use super::eyes::{EyesKind, SensingEyes};
use crate::error::{Error, Result};
use crate::paper::PaperConfig;

/// The one-sided coverage of a Gaussian within 3 σ: what `k = 3` promises.
pub const DEFAULT_COVERAGE: f64 = 0.998_650_1;

/// Whether and at what coverage [`calibrate`] sets each eyes' `k`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CalibrationConfig {
    /// Calibrate `ssm.position_uncertainty.k` per eyes on the validation episodes (needs
    /// `region = "along"`). Default true; false keeps `k` for every eyes.
    pub enabled: bool,
    /// The share of validation scores `k` must cover, in (0, 1). Default
    /// [`DEFAULT_COVERAGE`], what `k = 3` promises a Gaussian error.
    pub coverage: f64,
}

impl Default for CalibrationConfig {
    fn default() -> Self {
        CalibrationConfig {
            enabled: true,
            coverage: DEFAULT_COVERAGE,
        }
    }
}

impl CalibrationConfig {
    /// Checks the fields against the `region` Z_d is taken over; errors name the field.
    pub fn validate(&self, region: UncertaintyRegion) -> Result<()> {
        if !(self.coverage > 0.0 && self.coverage < 1.0) {
            return Err(Error::invalid(
                "calibration.coverage",
                format!("must be a share in (0, 1), got {}", self.coverage),
            ));
        }
        if self.enabled && region != UncertaintyRegion::Along {
            return Err(Error::invalid(
                "calibration.enabled",
                "calibrates the multiplier of ssm.position_uncertainty.region = \"along\"; \
                 set it false for the 95 % ellipse",
            ));
        }
        Ok(())
    }
}

/// One eyes' calibrated multiplier.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Calibration {
    /// The eyes ([`EyesKind::name`]).
    pub eyes: String,
    /// Z_d's multiplier of `σ_along` (dimensionless): the scores' conformal quantile.
    pub k: f32,
    /// Validation frames with an estimate, scored.
    pub frames: usize,
    /// The share of them whose score the uncalibrated `k = 3` covered.
    pub covered_at_3: f64,
}

/// The split-conformal quantile of `scores` at `coverage`: the `⌈(n + 1) coverage⌉`-th
/// smallest, which a new exchangeable score stays below with probability at least `coverage`.
/// `None` when there are too few scores for that rank.
pub fn conformal_quantile(scores: &mut [f32], coverage: f64) -> Option<f32> {
    let n = scores.len();
    let rank = ((n as f64 + 1.0) * coverage).ceil() as usize;
    if rank == 0 || rank > n {
        return None;
    }
    scores.sort_by(f32::total_cmp);
    Some(scores[rank - 1])
}

/// The score of one estimate against the truth: the true position's error toward the arm
/// (how much closer the person is to the closest link capsule than `est` says, m) over the
/// estimate's standard deviation along that line (m). `None` without a finite, positive
/// spread along it.
pub fn along_line_score(
    controller: &SsmController,
    q: &[f32; 6],
    est: &insideout_track::Estimate,
    truth: [f32; 2],
    body: &insideout_env::Body,
) -> Option<f32> {
    let along = (controller.arm())
        .closest_approach(q, est.position(), body)
        .along();
    // σ along the line as Z_d takes it, so that k multiplies the same spread.
    let along_sigma = PositionUncertainty {
        region: UncertaintyRegion::Along,
        k: 1.0,
    };
    let sigma = along_sigma.value(est.position_cov(), along);
    let p = est.position();
    // `along` points from the arm to the person: a negative error along it is closer.
    let toward = -((truth[0] - p[0]) * along[0] + (truth[1] - p[1]) * along[1]);
    (sigma > 0.0 && sigma.is_finite() && toward.is_finite()).then(|| toward / sigma)
}

/// Calibrates `kind` (a sensing eyes, built from `paper` as the closed loop builds it) on the
/// episodes of `val` at `coverage` ([`CalibrationConfig::coverage`]) with `detector`
/// (validation RMSE `detector_rmse`, m), its tracker seeded from `seed` and reset per episode.
#[allow(clippy::too_many_arguments)]
pub fn calibrate(
    paper: &PaperConfig,
    coverage: f64,
    kind: EyesKind,
    controller: &SsmController,
    detector: &Detector,
    detector_rmse: f32,
    val: &Dataset,
    seed: u64,
) -> Result<Calibration> {
    let env = &paper.env;
    let layout = env.sensors.layout();
    let mut eyes = SensingEyes::new(kind, paper, &layout, detector, detector_rmse, seed)?;
    let labels: Vec<Label> = if paper.oracle_labels {
        val.truth_labels()
    } else {
        Vec::new()
    };
    let n = val.sensors();
    let dt = env.physics.sensor_period;
    let mut obs = Observation::default();
    let mut scores = Vec::with_capacity(val.len());
    for (_, range) in val.episode_ranges() {
        eyes.reset(seed);
        for i in range {
            val.observation_into(i, &mut obs);
            let frame_labels = labels.get(i * n..(i + 1) * n).unwrap_or(&[]);
            let Ok(Sight::Person(est)) = eyes.see(&obs, frame_labels, dt) else {
                continue;
            };
            if let Some(s) = along_line_score(
                controller,
                &obs.joint_angles,
                &est,
                val.truth(i),
                &env.human.body,
            ) {
                scores.push(s);
            }
        }
    }
    let frames = scores.len();
    let covered_at_3 = scores.iter().filter(|s| **s <= 3.0).count() as f64 / frames.max(1) as f64;
    let k = conformal_quantile(&mut scores, coverage).ok_or_else(|| {
        Error::invalid(
            "calibration.coverage",
            format!(
                "{} validation frames with an estimate of {} are too few for a {} quantile",
                frames,
                kind.name(),
                coverage
            ),
        )
    })?;
    Ok(Calibration {
        eyes: kind.name().into(),
        k,
        frames,
        covered_at_3,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_conformal_quantile_takes_the_rank_that_covers() {
        let mut s: Vec<f32> = (1..=99).map(|v| v as f32).collect();
        // (99 + 1) × 0.9 = 90: the 90th smallest.
        assert_eq!(conformal_quantile(&mut s, 0.9), Some(90.0));
        // (99 + 1) × 0.995 = 99.5 → rank 100 > 99 scores: not enough for that coverage.
        assert_eq!(conformal_quantile(&mut s, 0.995), None);
        let mut shuffled = vec![3.0, -1.0, 2.0];
        // (3 + 1) × 0.5 = 2: the second smallest.
        assert_eq!(conformal_quantile(&mut shuffled, 0.5), Some(2.0));
    }
}
