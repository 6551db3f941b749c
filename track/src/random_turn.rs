//! The random-turn walk: the motion model of a person who keeps walking but changes
//! direction, as the env's walker does (heading random walk, Ornstein–Uhlenbeck speed around a
//! mean, speed clamped to a band). Particles keep (vx, vy); each step turns the velocity by a
//! random angle and relaxes its length toward the mean speed.
//!
//! Why: a constant-velocity model knows only "velocity persists, with white acceleration";
//! over a one-second gap it cannot say that the person still walks at about 1 m/s, only in an
//! uncertain direction. The random-turn cloud after a gap is the arc the person can actually
//! be on, which predicts gaps better and gives an honest spread.

use insideout_env::HumanConfig;
use serde::{Deserialize, Serialize};

use crate::error::{TrackError, check_positive};

/// Random-turn walk parameters. Defaults: the env's default walker, plus a little position
/// noise for what the model leaves out.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RandomTurn {
    /// Heading random-walk intensity (rad/√s). Default 1.0.
    pub turn_sigma: f32,
    /// Mean walking speed (m/s). Default 1.0.
    pub speed_mean: f32,
    /// Stationary standard deviation of the speed (m/s). Default 0.25.
    pub speed_std: f32,
    /// Correlation time of the speed (s). Default 2.0.
    pub speed_tau: f32,
    /// Speeds are kept in [speed_min, speed_max] (m/s). Default 0.5.
    pub speed_min: f32,
    /// Default 1.5.
    pub speed_max: f32,
    /// White position noise (m/√s) for what the walk leaves out (wall and disc turns, a
    /// mismatched speed law) and to keep resampled copies apart. Default 0.1: 1.7 cm per
    /// 30 ms step (on the env's ray filter, `track_env`, 0.05 held the truth in the 95% region
    /// 75% of the time, 0.1–0.3 over 90%, at about the same error).
    pub pos_sigma: f32,
}

impl Default for RandomTurn {
    fn default() -> Self {
        RandomTurn {
            turn_sigma: 1.0,
            speed_mean: 1.0,
            speed_std: 0.25,
            speed_tau: 2.0,
            speed_min: 0.5,
            speed_max: 1.5,
            pos_sigma: 0.1,
        }
    }
}

impl RandomTurn {
    /// The env walker's statistics (position noise keeps its default).
    pub fn for_human(h: &HumanConfig) -> Self {
        RandomTurn {
            turn_sigma: h.turn_sigma,
            speed_mean: h.speed_mean,
            speed_std: h.speed_std,
            speed_tau: h.speed_tau,
            speed_min: h.speed_min,
            speed_max: h.speed_max,
            ..RandomTurn::default()
        }
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), TrackError> {
        check_positive("random_turn.turn_sigma", self.turn_sigma, true)?;
        check_positive("random_turn.speed_mean", self.speed_mean, true)?;
        check_positive("random_turn.speed_std", self.speed_std, true)?;
        check_positive("random_turn.speed_tau", self.speed_tau, false)?;
        check_positive("random_turn.speed_min", self.speed_min, true)?;
        check_positive("random_turn.pos_sigma", self.pos_sigma, true)?;
        if !(self.speed_max.is_finite() && self.speed_max >= self.speed_min) {
            return Err(TrackError::config(
                "random_turn.speed_max",
                format!(
                    "must be finite and >= speed_min = {}, got {}",
                    self.speed_min, self.speed_max
                ),
            ));
        }
        Ok(())
    }

    /// The model discretised for a step of `dt` seconds.
    pub(crate) fn step(&self, dt: f32) -> TurnStep {
        let decay = (-dt / self.speed_tau).exp();
        TurnStep {
            dt,
            turn_sd: self.turn_sigma * dt.sqrt(),
            decay,
            speed_mean: self.speed_mean,
            speed_sd: self.speed_std * (1.0 - decay * decay).max(0.0).sqrt(),
            speed_min: self.speed_min,
            speed_max: self.speed_max,
            pos_sd: self.pos_sigma * dt.sqrt(),
        }
    }
}

/// One step of the walk: `θ' = θ + turn_sd n1`, `s' = m + (s - m) decay + speed_sd n2`
/// (clamped), `p' = p + v' dt + pos_sd (n3, n4)`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TurnStep {
    pub dt: f32,
    pub turn_sd: f32,
    pub decay: f32,
    pub speed_mean: f32,
    pub speed_sd: f32,
    pub speed_min: f32,
    pub speed_max: f32,
    pub pos_sd: f32,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn discretisation_and_validation() {
        let t = RandomTurn::default().step(0.03);
        assert!((t.turn_sd - 0.173_205).abs() < 1e-5);
        // Stationary: speed_sd² / (1 - decay²) = speed_std².
        let v = t.speed_sd.powi(2) / (1.0 - t.decay.powi(2));
        assert!((v - 0.0625).abs() < 1e-4, "{v}");
        let bad = RandomTurn {
            speed_max: 0.1,
            ..RandomTurn::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(TrackError::InvalidConfig {
                field: "random_turn.speed_max",
                ..
            })
        ));
        assert!(RandomTurn::default().validate().is_ok());
    }
}
