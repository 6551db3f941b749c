//! [`SafetyConfig`]: everything the safety experiment depends on. One serde struct; a file sets
//! only what it changes (`[paper]` for the simulation, the detectors and the trackers as in
//! `insideout paper`, `[ssm]` for the protective distance's terms, `[controller]`).

use std::path::Path;

use insideout_env::ArmMode;
use insideout_track::ssm::SsmConfig;
use serde::{Deserialize, Serialize};

use super::calibration::CalibrationConfig;
use super::controller::ControllerConfig;
use super::eyes::EyesKind;
use super::fault::FaultsConfig;
use crate::config_file::read_onto_default;
use crate::error::{Error, Result};
use crate::paper::PaperConfig;

/// Episodes simulated by default: 70 % train the detector, 15 % validate it, and the 15 %
/// held out (9 episodes of 60 s) run closed loop with every eyes — sized so that `insideout
/// safety` finishes in under 5 minutes on 2 cores.
pub const DEFAULT_EPISODES: usize = 60;

/// Everything the safety experiment depends on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SafetyConfig {
    /// The paper's pipeline that simulates the episodes and trains the detector, and its
    /// trackers. Default: [`PaperConfig`]'s, with [`DEFAULT_EPISODES`] episodes, without
    /// the paper's own networks (they are never chosen: the residual network beats them) and
    /// with the dynamic arm (`env.robot.mode = "dynamic"`: its braking lags the command).
    pub paper: PaperConfig,
    /// The protective separation distance's terms.
    pub ssm: SsmConfig,
    /// The controller's assumed person and hysteresis.
    pub controller: ControllerConfig,
    /// The eyes compared, in table order. Default all six; the oracle is needed for the false
    /// stops and is always run.
    pub eyes: Vec<EyesKind>,
    /// The monitored standstill (m/s): when scoring, the arm counts as at rest (never in
    /// violation, never in contact) when its commanded target is at rest and each of its six
    /// joint frames moved slower than this over the last frame. At the arm's points, not in
    /// rad/s: a slow base joint moves the tool 1.3 m from its axis. Default 0.05: a held arm
    /// rings after a stop from full speed at up to 0.11 rad/s for 0.1 s, then below 0.035
    /// rad/s (measured over 120 stops), under 0.05 m/s at the flange; a brake still under way
    /// moves its command, so it is never taken for a standstill.
    pub standstill_below: f32,
    /// Which held-out episode the figure shows (index among them). Default 0.
    pub figure_episode: usize,
    /// Faults to inject, each on every held-out episode (`[faults]`, or `--faults` for the
    /// defaults). Default none.
    pub faults: Option<FaultsConfig>,
    /// Z_d's multiplier calibrated per eyes on the validation episodes.
    pub calibration: CalibrationConfig,
}

impl Default for SafetyConfig {
    fn default() -> Self {
        let mut paper = PaperConfig {
            episodes: DEFAULT_EPISODES,
            paper_network: false,
            ..PaperConfig::default()
        };
        // The closed loop brakes the arm, and the servos' lag is part of how far it travels
        // before it stops: the dynamic arm, not the paper run's kinematic one.
        paper.env.robot.mode = ArmMode::Dynamic;
        SafetyConfig {
            paper,
            ssm: SsmConfig::default(),
            controller: ControllerConfig::default(),
            eyes: EyesKind::ALL.to_vec(),
            standstill_below: 0.05,
            figure_episode: 0,
            faults: None,
            calibration: CalibrationConfig::default(),
        }
    }
}

impl SafetyConfig {
    /// Reads a TOML or JSON file; whatever it leaves out keeps this config's `Default` (whole
    /// sections and single fields alike), and the result is validated.
    pub fn from_file(path: &Path) -> Result<SafetyConfig> {
        let cfg: SafetyConfig = read_onto_default(path)?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Checks every section before anything runs; errors name the dotted field.
    pub fn validate(&self) -> Result<()> {
        self.paper.validate()?;
        self.ssm.validate().map_err(|e| {
            Error::invalid(format!("ssm.{}", e.field().unwrap_or("")), e.to_string())
        })?;
        self.controller.validate()?;
        if self.eyes.is_empty() {
            return Err(Error::invalid("eyes", "name at least one eyes"));
        }
        self.check_against_env()?;
        self.calibration
            .validate(self.ssm.position_uncertainty.region)?;
        if let Some(f) = &self.faults {
            let env = &self.paper.env;
            let episode_s = env.episode.max_steps as f32 * env.physics.sensor_period;
            f.validate(&env.sensors.layout(), episode_s)?;
            if !self.eyes.contains(&f.eyes) && f.eyes != EyesKind::Oracle {
                return Err(Error::invalid(
                    "faults.eyes",
                    format!(
                        "{} is not among `eyes`: its fault-free run is the reference",
                        f.eyes.name()
                    ),
                ));
            }
        }
        if !(self.standstill_below.is_finite() && self.standstill_below >= 0.0) {
            return Err(Error::invalid(
                "standstill_below",
                format!(
                    "must be a finite speed >= 0 m/s, got {}",
                    self.standstill_below
                ),
            ));
        }
        Ok(())
    }
}

impl SafetyConfig {
    /// The terms of `S_p` that stand for facts of the cell must not promise more than the
    /// simulated cell gives: each is copied from the env by default, and a copy that drifts
    /// (a faster brake, a shorter sensing period, a smaller or faster person) makes `S_p` too
    /// small without anything else showing it. The error names the `ssm` or `controller` field
    /// and the env field it must agree with.
    fn check_against_env(&self) -> Result<()> {
        let env = &self.paper.env;
        let (ssm, robot) = (&self.ssm, &env.robot);
        if ssm.sensor_period < env.physics.sensor_period {
            return Err(Error::invalid(
                "ssm.sensor_period",
                format!(
                    "is {} s, shorter than the env's frame (paper.env.physics.sensor_period = {} s): \
                     the eyes cannot react faster than the sensors report",
                    ssm.sensor_period, env.physics.sensor_period
                ),
            ));
        }
        for (j, &a) in ssm.stopping.deceleration.iter().enumerate() {
            if a > robot.max_accel {
                return Err(Error::invalid(
                    format!("ssm.stopping.deceleration[{j}]"),
                    format!(
                        "is {a} rad/s², faster than the arm brakes \
                         (paper.env.robot.max_accel = {} rad/s²): S_s would be too short",
                        robot.max_accel
                    ),
                ));
            }
        }
        for (j, &a) in self.controller.accel_bound.iter().enumerate() {
            if a < robot.max_accel {
                return Err(Error::invalid(
                    format!("controller.accel_bound[{j}]"),
                    format!(
                        "is {a} rad/s², less than the arm's commanded trajectory accelerates \
                         (paper.env.robot.max_accel = {} rad/s²): the speed bound would not hold",
                        robot.max_accel
                    ),
                ));
            }
        }
        let lag = robot.damping / robot.stiffness;
        if robot.mode == insideout_env::ArmMode::Dynamic && ssm.stopping.delay < lag {
            return Err(Error::invalid(
                "ssm.stopping.delay",
                format!(
                    "is {} s, shorter than the dynamic arm's servo lag (paper.env.robot.damping / \
                     stiffness = {lag} s)",
                    ssm.stopping.delay
                ),
            ));
        }
        if ssm.latency < robot.override_delay {
            return Err(Error::invalid(
                "ssm.latency",
                format!(
                    "is {} s, shorter than the time an override takes to reach the arm \
                     (paper.env.robot.override_delay = {} s): T_r must cover it",
                    ssm.latency, robot.override_delay
                ),
            ));
        }
        let walk = &env.human.walk;
        if ssm.human_speed.speed < walk.speed_max {
            return Err(Error::invalid(
                "ssm.human_speed.speed",
                format!(
                    "is {} m/s, slower than the simulated person walks \
                     (paper.env.human.walk.speed_max = {} m/s)",
                    ssm.human_speed.speed, walk.speed_max
                ),
            ));
        }
        let (assumed, body) = (&self.controller.person, &env.human.body);
        if assumed.radius < body.radius || assumed.height < body.height {
            return Err(Error::invalid(
                "controller.person",
                format!(
                    "(radius {} m, height {} m) is smaller than the simulated person \
                     (paper.env.human.body: radius {} m, height {} m)",
                    assumed.radius, assumed.height, body.radius, body.height
                ),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(name: &str, text: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("insideout-safety-cfg-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn partial_files_keep_the_defaults_and_bad_fields_are_named() {
        let p = write(
            "partial.toml",
            "[paper]\nepisodes = 10\n[paper.ray_pf.cloud]\nnum_particles = 500\n[ssm.stopping]\ndelay = 0.05\n",
        );
        let cfg = SafetyConfig::from_file(&p).unwrap();
        let mut want = SafetyConfig::default();
        want.paper.episodes = 10;
        want.paper.ray_pf.cloud.num_particles = 500;
        want.ssm.stopping.delay = 0.05;
        assert_eq!(cfg, want);
        for (text, field) in [
            ("[ssm]\nlatency = -0.01\n", "ssm.latency"),
            (
                "[ssm.position_uncertainty]\nk = 0.0\n",
                "ssm.position_uncertainty.k",
            ),
            (
                "[ssm.stopping]\ndeceleration = [10.0, 10.0, 10.0, 10.0, 10.0, nan]\n",
                "ssm.stopping.deceleration[5]",
            ),
            ("[controller]\nmin_scale = 1.5\n", "controller.min_scale"),
            (
                "[controller]\nspeed_overshoot = [0.2, 0.2, 0.4, -0.1, 0.3, 0.2]\n",
                "controller.speed_overshoot[3]",
            ),
            (
                "[controller]\naccel_bound = [15.0, 15.0, 0.0, 15.0, 15.0, 15.0]\n",
                "controller.accel_bound[2]",
            ),
            ("[controller]\nspeed_bound = \"fastest\"\n", "speed_bound"),
            // Cross-checks against the env the terms describe.
            (
                "[controller]\naccel_bound = [15.0, 15.0, 15.0, 15.0, 9.0, 15.0]\n",
                "controller.accel_bound[4]",
            ),
            ("[ssm]\nsensor_period = 0.02\n", "ssm.sensor_period"),
            (
                "[ssm.stopping]\ndeceleration = [10.0, 10.0, 12.0, 10.0, 10.0, 10.0]\n",
                "ssm.stopping.deceleration[2]",
            ),
            ("[ssm.stopping]\ndelay = 0.01\n", "ssm.stopping.delay"),
            ("[ssm]\nlatency = 0.005\n", "ssm.latency"),
            ("[ssm.human_speed]\nspeed = 1.2\n", "ssm.human_speed.speed"),
            ("[controller.person]\nradius = 0.15\n", "controller.person"),
            (
                "[paper.env.physics]\nsensor_period = 0.068\n",
                "ssm.sensor_period",
            ),
            ("[paper]\nepisodes = 2\n", "episodes"),
            ("eyes = [\"sonar\"]\n", "sonar"),
        ] {
            let p = write("bad.toml", text);
            let e = SafetyConfig::from_file(&p).unwrap_err().to_string();
            assert!(e.contains(field), "{text:?} gave {e}");
        }
    }
}
