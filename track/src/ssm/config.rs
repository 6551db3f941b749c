//! [`SsmConfig`]: every term of the protective separation distance, with its unit, default and
//! source. `#[serde(default, deny_unknown_fields)]` throughout, serde defaults equal to
//! `Default`; [`SsmConfig::validate`] names the dotted field (`stopping.delay`).

use serde::{Deserialize, Serialize};

use super::stopping::StoppingModel;
use crate::error::TrackError;
use crate::estimate::CHI2_2DOF_95;
use crate::validate::{check_positive, check_range, check_time, path};

/// Largest distance any term may be (m).
const MAX_DISTANCE: f32 = 10.0;
/// Largest speed (m/s).
const MAX_SPEED: f32 = 10.0;

/// The terms of ISO/TS 15066's protective separation distance that are not measured each
/// frame. `Default`: the standard's person, this simulator's UR10 and ToF rings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SsmConfig {
    /// `v_h`, the person's speed toward the arm. Default: the standard's constant 1.6 m/s
    /// (2.0 m/s within 0.5 m).
    pub human_speed: HumanSpeed,
    /// The sensing period (s), > 0; with `latency` it is the reaction time
    /// `T_r = sensor_period + latency`. Default 0.030: the ToF rangers' 30 ms timing budget
    /// (ST VL53L0X default; the env's `physics.sensor_period`).
    pub sensor_period: f32,
    /// Processing latency from the end of a sensing period to the arm's controller acting on
    /// it (s), >= 0. Default 0.010: the detector and tracker take under 1 ms here
    /// (`insideout bench`); 10 ms leaves a UR controller cycle (8 ms at 125 Hz) and margin.
    pub latency: f32,
    /// How the arm stops: `T_s` and `S_s` from its joint speeds.
    pub stopping: StoppingModel,
    /// `C`, the intrusion distance (m), >= 0. Default 0: the simulated person is a capsule
    /// without arms, and separation is measured from its surface. A real cell takes `C` from
    /// ISO 13855:2010 (e.g. 0.85 m where a reaching arm is not detected).
    pub intrusion: f32,
    /// `Z_d`, the person's position uncertainty from the tracker's covariance.
    pub position_uncertainty: PositionUncertainty,
    /// `Z_r`, the arm's position uncertainty (m), >= 0. Default 0.001: the UR10's pose
    /// repeatability is ±0.1 mm (Universal Robots' UR10 data sheet), rounded up to 1 mm; the
    /// link capsules are the simulator's own.
    pub robot_uncertainty: f32,
}

impl Default for SsmConfig {
    fn default() -> Self {
        SsmConfig {
            human_speed: HumanSpeed::default(),
            sensor_period: 0.030,
            latency: 0.010,
            stopping: StoppingModel::default(),
            intrusion: 0.0,
            position_uncertainty: PositionUncertainty::default(),
            robot_uncertainty: 0.001,
        }
    }
}

impl SsmConfig {
    /// The reaction time `T_r = sensor_period + latency` (s).
    pub fn reaction_time(&self) -> f32 {
        self.sensor_period + self.latency
    }

    /// The terms that hold a protective stop already under way (ISO/TS 15066:2016, 5.5.4):
    /// the frame that decided the stop is held to the full `S_p`; each later frame of the
    /// stop only to what is left of the brake. So no reaction time (the stop is decided and
    /// acting), no stopping delay (the brake is on), and `v_h` fixed at `v_h`, its value at the
    /// decision (the standard's close-speed switch must not raise `S_p` partway through a stop
    /// that was already long enough). `C`, `Z_d` and `Z_r` stay.
    pub fn braking_residual(&self, v_h: f32) -> SsmConfig {
        SsmConfig {
            human_speed: HumanSpeed {
                source: SpeedSource::Standard,
                speed: v_h,
                close_speed: v_h,
                close_distance: 0.0,
                ..self.human_speed
            },
            sensor_period: 0.0,
            latency: 0.0,
            stopping: StoppingModel {
                delay: 0.0,
                ..self.stopping
            },
            ..self.clone()
        }
    }

    /// Checks every field; the error names the first bad one as a dotted path from this config
    /// (`latency`, `stopping.deceleration[2]`, `position_uncertainty.k`).
    pub fn validate(&self) -> Result<(), TrackError> {
        self.human_speed.validate("human_speed")?;
        check_time("sensor_period", self.sensor_period, false)?;
        check_time("latency", self.latency, true)?;
        self.stopping.validate("stopping")?;
        check_distance("intrusion", self.intrusion)?;
        self.position_uncertainty.validate("position_uncertainty")?;
        check_distance("robot_uncertainty", self.robot_uncertainty)?;
        Ok(())
    }
}

/// Where `v_h` comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpeedSource {
    /// The standard's constant: `speed`, or `close_speed` when the separation is below
    /// `close_distance`. ISO/TS 15066:2016, 5.5.4.2.3, requires it whenever the person's speed
    /// is not monitored by the safety-rated sensing system; it is the default here because the
    /// trackers are not safety-rated.
    #[default]
    Standard,
    /// The tracked speed toward the arm plus `k` standard deviations of it (never below 0).
    /// The standard allows a monitored directed speed in place of the constant only when the
    /// monitoring itself is part of the safety function (ISO/TS 15066:2016, 5.5.4.2.3, with
    /// ISO 13849-1 for its reliability): for studies, not for a certified cell.
    Tracked,
}

/// `v_h`, the person's directed speed toward the arm.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HumanSpeed {
    /// The standard's constant, or the tracked speed. Default `standard`.
    pub source: SpeedSource,
    /// Walking speed toward the hazard (m/s), > 0. Default 1.6 (ISO 13855:2010, 6.2.3,
    /// `K = 1600 mm/s`; ISO/TS 15066:2016, 5.5.4.2.3).
    pub speed: f32,
    /// The speed used when the separation is below `close_distance` (m/s), >= `speed`.
    /// Default 2.0 (ISO 13855:2010: `K = 2000 mm/s` for distances up to 500 mm).
    pub close_speed: f32,
    /// Below this separation `close_speed` applies (m), >= 0. Default 0.5 (ISO 13855:2010).
    pub close_distance: f32,
    /// With `source = "tracked"`: standard deviations of the tracked speed added to its mean,
    /// > 0. Default 2.0.
    pub k: f32,
}

impl Default for HumanSpeed {
    fn default() -> Self {
        HumanSpeed {
            source: SpeedSource::Standard,
            speed: 1.6,
            close_speed: 2.0,
            close_distance: 0.5,
            k: 2.0,
        }
    }
}

impl HumanSpeed {
    /// Checks the fields; `prefix` is this block's dotted path (`human_speed`).
    pub fn validate(&self, prefix: &str) -> Result<(), TrackError> {
        check_speed(&path(prefix, "speed"), self.speed, false)?;
        check_speed(&path(prefix, "close_speed"), self.close_speed, false)?;
        if self.close_speed < self.speed {
            return Err(TrackError::config(
                path(prefix, "close_speed"),
                format!(
                    "must be at least {} = {}, got {}",
                    path(prefix, "speed"),
                    self.speed,
                    self.close_speed
                ),
            ));
        }
        check_distance(&path(prefix, "close_distance"), self.close_distance)?;
        check_factor(&path(prefix, "k"), self.k)
    }

    /// `v_h` (m/s) at `separation` (m). `toward` is the tracked speed toward the arm and its
    /// standard deviation (m/s), used with [`SpeedSource::Tracked`]; without it (no track) the
    /// standard's constant applies.
    pub fn value(&self, separation: f32, toward: Option<(f32, f32)>) -> f32 {
        match (self.source, toward) {
            (SpeedSource::Tracked, Some((mean, sigma))) => mean.max(0.0) + self.k * sigma,
            _ if separation < self.close_distance => self.close_speed,
            _ => self.speed,
        }
    }
}

/// Which region of the tracker's position covariance `Z_d` covers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UncertaintyRegion {
    /// `k` standard deviations of the separation itself: of the position error along the
    /// line from the closest arm point to the person (the separation's linearised spread).
    #[default]
    Along,
    /// The 95 % ellipse's semi-major axis, `sqrt(5.991 λ_max)`: any direction (larger).
    Ellipse95,
}

/// `Z_d`, from the tracker's position covariance.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PositionUncertainty {
    /// Along the line to the closest link, or the 95 % region. Default `along`.
    pub region: UncertaintyRegion,
    /// With `region = "along"`: standard deviations, > 0. Default 3.0 (a one-sided 0.13 %
    /// tail for a Gaussian error; the trackers' errors have heavier tails than that).
    pub k: f32,
}

impl Default for PositionUncertainty {
    fn default() -> Self {
        PositionUncertainty {
            region: UncertaintyRegion::Along,
            k: 3.0,
        }
    }
}

impl PositionUncertainty {
    /// Checks the fields; `prefix` is this block's dotted path (`position_uncertainty`).
    pub fn validate(&self, prefix: &str) -> Result<(), TrackError> {
        check_factor(&path(prefix, "k"), self.k)
    }

    /// `Z_d` (m) for the 2×2 position covariance `cov` (m²) and `along`, the floor-plane part
    /// of the unit vector from the closest arm point to the person (its length is at most 1:
    /// how much a floor error changes the separation). A non-finite covariance gives infinity.
    pub fn value(&self, cov: [[f32; 2]; 2], along: [f32; 2]) -> f32 {
        let (a, b, d) = (cov[0][0], 0.5 * (cov[0][1] + cov[1][0]), cov[1][1]);
        if !(a.is_finite() && b.is_finite() && d.is_finite()) {
            return f32::INFINITY;
        }
        match self.region {
            UncertaintyRegion::Along => {
                let (u, v) = (along[0], along[1]);
                let var = a * u * u + 2.0 * b * u * v + d * v * v;
                self.k * var.max(0.0).sqrt()
            }
            UncertaintyRegion::Ellipse95 => {
                let half_trace = 0.5 * (a + d);
                let lambda = half_trace + (0.25 * (a - d) * (a - d) + b * b).sqrt();
                (CHI2_2DOF_95 * lambda.max(0.0)).sqrt()
            }
        }
    }
}

/// A distance (m): finite, `>= 0`, at most [`MAX_DISTANCE`].
fn check_distance(field: &str, v: f32) -> Result<(), TrackError> {
    check_range(field.to_string(), v, 0.0, MAX_DISTANCE)
}

/// A speed (m/s): finite, `> 0` (or `>= 0`), at most [`MAX_SPEED`].
fn check_speed(field: &str, v: f32, allow_zero: bool) -> Result<(), TrackError> {
    check_positive(field.to_string(), v, allow_zero)?;
    check_range(field.to_string(), v, 0.0, MAX_SPEED)
}

/// A number of standard deviations: finite, `> 0`, at most 10.
fn check_factor(field: &str, v: f32) -> Result<(), TrackError> {
    check_positive(field.to_string(), v, false)?;
    check_range(field.to_string(), v, 0.0, 10.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_round_trip() {
        let c = SsmConfig::default();
        c.validate().unwrap();
        let text = toml::to_string(&c).unwrap();
        let back: SsmConfig = toml::from_str(&text).unwrap();
        assert_eq!(back, c);
        // A partial block keeps the block's defaults; an unknown field is an error.
        let p: SsmConfig = toml::from_str("[stopping]\ndelay = 0.05\n").unwrap();
        assert_eq!(p.stopping.delay, 0.05);
        assert_eq!(p.stopping.deceleration, c.stopping.deceleration);
        assert!(toml::from_str::<SsmConfig>("latencyy = 0.1\n").is_err());
        assert_eq!(c.reaction_time(), 0.040);
    }

    #[test]
    fn bad_values_name_their_field() {
        type Edit = fn(&mut SsmConfig);
        let cases: Vec<(Edit, &str)> = vec![
            (|c| c.latency = -0.01, "latency"),
            (|c| c.latency = f32::NAN, "latency"),
            (|c| c.sensor_period = 0.0, "sensor_period"),
            (|c| c.sensor_period = 30.0, "sensor_period"),
            (|c| c.stopping.delay = -1.0, "stopping.delay"),
            (
                |c| c.stopping.deceleration[2] = 0.0,
                "stopping.deceleration[2]",
            ),
            (
                |c| c.stopping.deceleration[5] = f32::INFINITY,
                "stopping.deceleration[5]",
            ),
            (|c| c.intrusion = -0.1, "intrusion"),
            (|c| c.robot_uncertainty = f32::NAN, "robot_uncertainty"),
            (|c| c.position_uncertainty.k = 0.0, "position_uncertainty.k"),
            (
                |c| c.position_uncertainty.k = -2.0,
                "position_uncertainty.k",
            ),
            (|c| c.human_speed.k = 0.0, "human_speed.k"),
            (|c| c.human_speed.speed = f32::NAN, "human_speed.speed"),
            (
                |c| c.human_speed.close_speed = 1.0,
                "human_speed.close_speed",
            ),
            (
                |c| c.human_speed.close_distance = -0.5,
                "human_speed.close_distance",
            ),
        ];
        for (set, field) in cases {
            let mut c = SsmConfig::default();
            set(&mut c);
            let e = c.validate().unwrap_err();
            assert_eq!(e.field(), Some(field), "{e}");
            assert!(e.to_string().contains(field), "{e}");
        }
    }

    #[test]
    fn standard_speed_switches_at_half_a_metre() {
        let h = HumanSpeed::default();
        assert_eq!(h.value(0.6, None), 1.6);
        assert_eq!(h.value(0.5, None), 1.6);
        assert_eq!(h.value(0.49, None), 2.0);
        // The standard's constant ignores a track; the tracked source uses it.
        assert_eq!(h.value(1.0, Some((0.3, 0.1))), 1.6);
        let t = HumanSpeed {
            source: SpeedSource::Tracked,
            ..h
        };
        assert!((t.value(1.0, Some((0.3, 0.1))) - 0.5).abs() < 1e-6);
        // Walking away counts as standing still, plus the uncertainty.
        assert!((t.value(1.0, Some((-1.0, 0.1))) - 0.2).abs() < 1e-6);
        assert_eq!(t.value(1.0, None), 1.6);
    }

    #[test]
    fn position_uncertainty_along_the_line_and_the_ellipse() {
        // σx = 0.2, σy = 0.1.
        let cov = [[0.04, 0.0], [0.0, 0.01]];
        let z = PositionUncertainty::default();
        assert!((z.value(cov, [1.0, 0.0]) - 0.6).abs() < 1e-6);
        assert!((z.value(cov, [0.0, 1.0]) - 0.3).abs() < 1e-6);
        // A line half out of the floor plane: half the spread.
        assert!((z.value(cov, [0.5, 0.0]) - 0.3).abs() < 1e-6);
        let e = PositionUncertainty {
            region: UncertaintyRegion::Ellipse95,
            ..z
        };
        assert!((e.value(cov, [0.0, 1.0]) - (5.991f32 * 0.04).sqrt()).abs() < 1e-6);
        assert_eq!(
            z.value([[f32::NAN, 0.0], [0.0, 1.0]], [1.0, 0.0]),
            f32::INFINITY
        );
    }
}
