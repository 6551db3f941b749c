//! The config blocks the trackers share, each with its one validation: the particle cloud
//! ([`CloudConfig`]), where a (re)initialised estimate starts ([`InitConfig`]), and when a
//! measurement is rejected or restarts the filter ([`GateConfig`]). A tracker config is these
//! blocks plus its motion and measurement models; an error names the dotted field
//! (`cloud.num_particles`).
//!
//! Every block is `#[serde(default, deny_unknown_fields)]` and every tracker uses the block's
//! own `Default`, so a partial section in a file (`[cloud] num_particles = 500`) means the
//! same as the same change made in code.

use serde::{Deserialize, Serialize};

use crate::error::TrackError;
use crate::resampling::Resampling;
use crate::validate::{check_positive, check_range, path};

/// Most particles a cloud may hold: 10⁷, about 0.5 GB of state, scratch and weights (a
/// 10⁷-particle step takes about 0.1 s on two cores). A limit, so that a typo in a config
/// (4e9) is a named error instead of an allocation failure a minute later.
pub const MAX_PARTICLES: usize = 10_000_000;

/// The particle cloud.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CloudConfig {
    /// Number of particles, in 1..=[`MAX_PARTICLES`]. Default 1000 (the paper's scale; an
    /// update takes microseconds).
    pub num_particles: usize,
    /// Resample when the effective sample size drops below this fraction of the particles, in
    /// [0, 1]. Default 0.5.
    pub ess_threshold: f32,
    /// Resampling scheme. Default systematic.
    pub resampling: Resampling,
}

impl Default for CloudConfig {
    fn default() -> Self {
        CloudConfig {
            num_particles: 1000,
            ess_threshold: 0.5,
            resampling: Resampling::Systematic,
        }
    }
}

impl CloudConfig {
    /// Checks the fields; `prefix` is this block's dotted path (`cloud`).
    pub fn validate(&self, prefix: &str) -> Result<(), TrackError> {
        if self.num_particles == 0 || self.num_particles > MAX_PARTICLES {
            return Err(TrackError::config(
                path(prefix, "num_particles"),
                format!(
                    "must be in 1..={MAX_PARTICLES} (MAX_PARTICLES), got {}",
                    self.num_particles
                ),
            ));
        }
        check_range(path(prefix, "ess_threshold"), self.ess_threshold, 0.0, 1.0)
    }
}

/// Where a (re)initialised estimate starts: around the measurement that locked it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InitConfig {
    /// Position spread around the measurement (m), >= 0 (> 0 for the Kalman filter). Default
    /// 0.15: a detection's error (the defaults' `meas_sigma`), or for the ray filter the
    /// bearing a cone leaves open, which that frame's readings then narrow.
    pub pos_sigma: f32,
    /// Velocity spread, zero mean (m/s per axis), >= 0 (> 0 for the Kalman filter). Default
    /// 0.7: a walk of about 1 m/s in an unknown direction.
    pub vel_sigma: f32,
}

impl Default for InitConfig {
    fn default() -> Self {
        InitConfig {
            pos_sigma: 0.15,
            vel_sigma: 0.7,
        }
    }
}

impl InitConfig {
    /// Checks the fields; `prefix` is this block's dotted path (`init`). `allow_zero`: whether
    /// a spread of 0 is legal (a particle cloud may start as copies; a Kalman covariance must
    /// stay positive definite).
    pub fn validate(&self, prefix: &str, allow_zero: bool) -> Result<(), TrackError> {
        check_positive(path(prefix, "pos_sigma"), self.pos_sigma, allow_zero)?;
        check_positive(path(prefix, "vel_sigma"), self.vel_sigma, allow_zero)
    }
}

/// When a measurement is thrown away, and when it restarts the filter.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GateConfig {
    /// Re-initialise around a measurement farther than this many standard deviations from
    /// every particle (the Kalman filter: from the prediction, Mahalanobis); for the ray
    /// filter, when the human returns sit on average farther than this from their expected
    /// ranges. `None` (`"none"` in a file) = never. Default `Some(5.0)`: without it the
    /// filter loses lock after long gaps.
    #[serde(with = "crate::serde_opt")]
    pub reinit_sigmas: Option<f32>,
    /// A locked filter re-initialises only when a second measurement confirms the first that
    /// failed the gate: the next one to fail it, within `confirm_window` seconds, placing the
    /// person within this distance (m) of the first; the unconfirmed one is set aside as
    /// rejected. `None` (`"none"`): at the first failure. Default `Some(0.5)`: a background
    /// return the association took for the person (one reading, one frame: the floor's noise
    /// tail) restarted the filter metres from the person, and it coasted there through the
    /// gap after (`pf` 1.14 m on the paper run's gap ≤ 1 s frames at `twin.k_sigma` 3.5,
    /// against 0.51 m at 4.5, where few such returns pass: `insideout paper` at commit
    /// `8a33f73`), while a person really found elsewhere is seen again in the next frames.
    #[serde(with = "crate::serde_opt")]
    pub confirm_radius: Option<f32>,
    /// How long a measurement that failed the gate waits for its confirmation (s), > 0.
    /// Default 0.25 (8 frames at the paper's 30 ms).
    pub confirm_window: f32,
    /// Measurements (a detection, or a human return's floor point) farther than this outside
    /// the room's square are rejected (m), >= 0. Default 0.5.
    pub reject_margin: f32,
}

impl Default for GateConfig {
    fn default() -> Self {
        GateConfig {
            reinit_sigmas: Some(5.0),
            confirm_radius: Some(0.5),
            confirm_window: 0.25,
            reject_margin: 0.5,
        }
    }
}

impl GateConfig {
    /// Checks the fields; `prefix` is this block's dotted path (`gate`).
    pub fn validate(&self, prefix: &str) -> Result<(), TrackError> {
        if let Some(g) = self.reinit_sigmas {
            check_positive(path(prefix, "reinit_sigmas"), g, false)?;
        }
        if let Some(r) = self.confirm_radius {
            check_positive(path(prefix, "confirm_radius"), r, false)?;
        }
        check_positive(path(prefix, "confirm_window"), self.confirm_window, false)?;
        check_positive(path(prefix, "reject_margin"), self.reject_margin, true)
    }

    /// Whether a floor position is finite and within the margin of the room.
    pub(crate) fn accepts(&self, room: &insideout_env::Room, z: [f32; 2]) -> bool {
        z[0].is_finite() && z[1].is_finite() && room.distance_outside(z) <= self.reject_margin
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_block_names_its_field() {
        let cloud = |f: fn(&mut CloudConfig)| {
            let mut c = CloudConfig::default();
            f(&mut c);
            c.validate("cloud").unwrap_err().field().map(str::to_string)
        };
        assert_eq!(
            cloud(|c| c.num_particles = 0).as_deref(),
            Some("cloud.num_particles")
        );
        assert_eq!(
            cloud(|c| c.num_particles = MAX_PARTICLES + 1).as_deref(),
            Some("cloud.num_particles")
        );
        assert_eq!(
            cloud(|c| c.ess_threshold = 1.5).as_deref(),
            Some("cloud.ess_threshold")
        );
        let mut c = CloudConfig {
            num_particles: MAX_PARTICLES,
            ..CloudConfig::default()
        };
        c.validate("cloud").unwrap();
        c.num_particles = 4_000_000_000;
        let e = c.validate("cloud").unwrap_err().to_string();
        assert!(e.contains("10000000") && e.contains("4000000000"), "{e}");
        let init = InitConfig {
            pos_sigma: 0.0,
            ..InitConfig::default()
        };
        init.validate("init", true).unwrap();
        assert_eq!(
            init.validate("init", false).unwrap_err().field(),
            Some("init.pos_sigma")
        );
        let init = InitConfig {
            vel_sigma: f32::NAN,
            ..InitConfig::default()
        };
        assert_eq!(
            init.validate("init", true).unwrap_err().field(),
            Some("init.vel_sigma")
        );
        let gate = GateConfig {
            reinit_sigmas: Some(0.0),
            ..GateConfig::default()
        };
        assert_eq!(
            gate.validate("gate").unwrap_err().field(),
            Some("gate.reinit_sigmas")
        );
        for (gate, field) in [
            (
                GateConfig {
                    confirm_radius: Some(-0.2),
                    ..GateConfig::default()
                },
                "gate.confirm_radius",
            ),
            (
                GateConfig {
                    confirm_window: 0.0,
                    ..GateConfig::default()
                },
                "gate.confirm_window",
            ),
        ] {
            assert_eq!(gate.validate("gate").unwrap_err().field(), Some(field));
        }
        let gate = GateConfig {
            reject_margin: -0.1,
            ..GateConfig::default()
        };
        assert_eq!(
            gate.validate("gate").unwrap_err().field(),
            Some("gate.reject_margin")
        );
        GateConfig {
            reinit_sigmas: None,
            ..GateConfig::default()
        }
        .validate("gate")
        .unwrap();
    }
}
