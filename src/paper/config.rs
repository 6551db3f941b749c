//! [`PaperConfig`]: everything the paper experiment depends on, one serde struct whose
//! `Default` is the paper's scenario at our scale.

use std::path::Path;

use insideout_data::{MAX_FRAMES, SplitConfig};
use insideout_env::{ArmMode, EnvConfig, RobotConfig, TwinConfig};
use insideout_learn::{CircleFitConfig, TrainConfig};
use insideout_track::{KfConfig, PfConfig, RayPfConfig};
use serde::{Deserialize, Serialize};

use crate::config_file::read_onto_default;
use crate::error::{Error, Result};

/// Everything the experiment depends on; `Default` is the paper's scenario at our scale.
///
/// The detectors and trackers carry their own priors about the person (a body radius, walk
/// statistics: "a person in a fenced cell"), not the simulated person's: a deployed system is
/// not told who walks in. They are given what an installer knows — the cell's [`Room`] and
/// the robot's sensor layout — from `env`. `matched_priors` instead hands them the simulated
/// person exactly, to measure what not knowing costs.
///
/// [`Room`]: insideout_env::Room
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PaperConfig {
    /// The simulated scene. Default: the env's default scene with the arm kinematic
    /// (`robot.mode = "kinematic"`): a UR10's controller follows its commanded trajectory to
    /// millimetres, the default run's figures on frames with input agree with the dynamic
    /// arm's to 0.0003 m, and its data simulate 10× faster (3 s against 31 s for the 100
    /// episodes; README, Performance).
    pub env: EnvConfig,
    /// Episodes to simulate (each `env.episode.max_steps` frames), at least 3. Default 100
    /// (100 min of data).
    pub episodes: usize,
    /// Whole-episode split; the test share is held out for the table.
    pub split: SplitConfig,
    /// Training of the networks.
    pub train: TrainConfig,
    /// The geometric detectors' body prior (also the residual network's circle fit).
    pub fit: CircleFitConfig,
    /// Also train the paper's network, in both readings of its input (48 distances + 6 joint
    /// angles; 48 3-D points + 6 joint angles), for the table. Default true.
    pub paper_network: bool,
    /// The paper's particle filter on the detector's output.
    pub pf: PfConfig,
    /// The constant-velocity Kalman filter on the same.
    pub kf: KfConfig,
    /// The ray filter with a continuous-cone sensor model (what a real single-zone sensor
    /// allows). Default [`RayPfConfig::continuous_cone`].
    pub ray_pf: RayPfConfig,
    /// The ray filter that knows the simulator's exact cone rays. Default
    /// [`RayPfConfig::exact_cone`].
    pub ray_pf_exact: RayPfConfig,
    /// Worker threads for simulation (0 = one per core), at most 1024.
    pub threads: usize,
    /// Give every detector and tracker the true hit of the cone ray that returned (its point and
    /// direction) instead of the centre ray: an oracle a single-zone sensor cannot provide (a
    /// multi-zone sensor would come close), to measure what the 25° cone's ambiguity costs.
    /// Default false.
    pub oracle_hits: bool,
    /// The robot's background twin: how its readings are told apart (person, own arm, static
    /// background) from its own geometry and the cell map, without the simulator's labels.
    pub twin: TwinConfig,
    /// Hand every detector and tracker the simulator's truth labels instead of the twin's
    /// classes: a perfect person/background classifier no robot has, to measure what the
    /// twin's errors cost. Default false.
    pub oracle_labels: bool,
    /// Tell the detectors and trackers the simulated person's body and walk statistics
    /// exactly (the simulator's own values), instead of their own priors. Default false.
    pub matched_priors: bool,
    /// The particle filters keep their clouds clear of the cell's fixtures (`env.cell`: walls,
    /// pillars, tables, where no person can stand), as they keep them inside the room.
    /// Default true: on the validation episodes of `docs/paper_cell.toml` (seed 1) it lowers
    /// every particle filter's RMSE on every frame set (`ray_pf` with input 0.1075 → 0.0990 m,
    /// gaps ≤ 1 s 0.3598 → 0.3145 m, all frames 0.2085 → 0.1806 m; `pf` 0.1484 → 0.1429,
    /// 0.6245 → 0.5694, 0.4239 → 0.3764 m). Without fixtures it changes nothing.
    pub tracker_fixtures: bool,
    /// Which episodes the trackers run on and are scored over. Default
    /// [`TrackSplit::Test`] (the held-out table); [`TrackSplit::Validation`] is for tuning a
    /// tracker's parameters without looking at the test episodes.
    pub track_split: TrackSplit,
    /// Fit the detector-fed filters' measurement noise to the detector they are given: with
    /// `k`, `pf.meas_sigma` and `kf.meas_sigma` become `k` × the chosen detector's
    /// *validation* RMSE per axis (RMSE / √2), in place of their own values. For layouts whose
    /// detector errs far less or far more than the paper's (multizone rangers, fewer sensors):
    /// a fixed 0.15 m makes the filters lag a 0.02 m detector and trust a 0.25 m one. In
    /// (0, 100]. Default unset: the filters' own 0.15 m, which is 2.1 × the paper run's
    /// detector per axis (validation RMSE 0.102 m); the layout study sets 2.1.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub meas_sigma_per_detector_rmse: Option<f32>,
}

/// The split the trackers are run and scored on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrackSplit {
    /// The held-out test episodes: the numbers a report quotes.
    #[default]
    Test,
    /// The validation episodes: for calibrating tracker parameters.
    Validation,
}

impl TrackSplit {
    /// The snake-case name used in configs and reports.
    pub fn name(self) -> &'static str {
        match self {
            TrackSplit::Test => "test",
            TrackSplit::Validation => "validation",
        }
    }

    /// How reports and figures describe its episodes: "held-out" or "validation".
    pub fn describe(self) -> &'static str {
        match self {
            TrackSplit::Test => "held-out",
            TrackSplit::Validation => "validation",
        }
    }
}

impl Default for PaperConfig {
    fn default() -> Self {
        PaperConfig {
            env: EnvConfig {
                robot: RobotConfig {
                    mode: ArmMode::Kinematic,
                    ..RobotConfig::default()
                },
                ..EnvConfig::default()
            },
            episodes: 100,
            split: SplitConfig::default(),
            train: TrainConfig::default(),
            fit: CircleFitConfig::default(),
            paper_network: true,
            pf: PfConfig::default(),
            kf: KfConfig::default(),
            ray_pf: RayPfConfig::continuous_cone(),
            ray_pf_exact: RayPfConfig::exact_cone(),
            threads: 0,
            oracle_hits: false,
            twin: TwinConfig::default(),
            oracle_labels: false,
            matched_priors: false,
            tracker_fixtures: true,
            track_split: TrackSplit::Test,
            meas_sigma_per_detector_rmse: None,
        }
    }
}

impl PaperConfig {
    /// Reads a TOML or JSON file. Whatever it leaves out keeps this config's `Default` — whole
    /// sections and single fields of a section alike (a `[ray_pf]` table that sets one field
    /// keeps the continuous-cone calibration of the others) — and the result is validated.
    pub fn from_file(path: &Path) -> Result<PaperConfig> {
        let cfg: PaperConfig = read_onto_default(path)?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Checks every section before anything is simulated: the env, the split, training, the
    /// detector's prior, each tracker, and the sizes (a config cannot ask for more frames than
    /// a dataset may hold).
    pub fn validate(&self) -> Result<()> {
        self.env.validate()?;
        self.train.validate()?;
        self.fit.validate()?;
        let ctx = |section: &str| {
            let section = section.to_string();
            move |e: insideout_track::TrackError| Error::invalid(section, e.to_string())
        };
        self.pf.validate().map_err(ctx("pf"))?;
        self.kf.validate().map_err(ctx("kf"))?;
        self.ray_pf.validate().map_err(ctx("ray_pf"))?;
        self.ray_pf_exact.validate().map_err(ctx("ray_pf_exact"))?;
        self.twin.validate()?;
        let per_episode = self.env.episode.max_steps as usize + 1;
        if self.episodes < 3 || self.episodes.saturating_mul(per_episode) > MAX_FRAMES {
            return Err(Error::invalid(
                "episodes",
                format!(
                    "{} episodes: need at least 3 (train, validation, test) and at most {MAX_FRAMES} frames in all ({per_episode} per episode)",
                    self.episodes
                ),
            ));
        }
        let s = &self.split;
        let ok = |v: f32| v.is_finite() && v > 0.0 && v < 1.0;
        if !(ok(s.train) && ok(s.val) && s.train + s.val < 1.0) {
            return Err(Error::invalid(
                "split",
                format!(
                    "train = {}, val = {}: each must be in (0, 1) with train + val < 1",
                    s.train, s.val
                ),
            ));
        }
        if self.threads > 1024 {
            return Err(Error::invalid(
                "threads",
                format!("{}: at most 1024 (0 = one per core)", self.threads),
            ));
        }
        if let Some(k) = self.meas_sigma_per_detector_rmse
            && !(k > 0.0 && k <= 100.0)
        {
            return Err(Error::invalid(
                "meas_sigma_per_detector_rmse",
                format!("{k}: must be in (0, 100] (or left out)"),
            ));
        }
        Ok(())
    }

    /// This config with the detector-fed filters' `meas_sigma` fitted to a detector of
    /// validation RMSE `val_rmse` (m, 2-D) when `meas_sigma_per_detector_rmse` asks for it
    /// (and the RMSE is a positive number); otherwise unchanged.
    pub fn for_detector(&self, val_rmse: f32) -> PaperConfig {
        let mut cfg = self.clone();
        if let Some(k) = self.meas_sigma_per_detector_rmse
            && val_rmse.is_finite()
            && val_rmse > 0.0
        {
            let sigma = k * val_rmse / std::f32::consts::SQRT_2;
            cfg.pf.meas_sigma = sigma;
            cfg.kf.meas_sigma = sigma;
        }
        cfg
    }

    /// The detectors' body prior: their own, or the simulated person's with `matched_priors`.
    pub fn detector_fit(&self) -> CircleFitConfig {
        if self.matched_priors {
            CircleFitConfig {
                body: self.env.human.body,
                ..self.fit
            }
        } else {
            self.fit
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(name: &str, text: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("insideout-paper-cfg-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn partial_sections_keep_their_defaults() {
        let p = write(
            "partial.toml",
            "episodes = 10\n[ray_pf.cloud]\nnum_particles = 500\n[env.room]\nhalf = 2.5\n",
        );
        let cfg = PaperConfig::from_file(&p).unwrap();
        let mut want = PaperConfig {
            episodes: 10,
            ..PaperConfig::default()
        };
        want.ray_pf.cloud.num_particles = 500;
        want.env.room.half = 2.5;
        assert_eq!(cfg, want);
        // The default round-trips through TOML unchanged.
        let text = toml::to_string(&PaperConfig::default()).unwrap();
        let p = write("full.toml", &text);
        assert_eq!(PaperConfig::from_file(&p).unwrap(), PaperConfig::default());
    }

    #[test]
    fn bad_values_name_the_field_before_anything_runs() {
        for (text, field) in [
            ("[pf.cloud]\nnum_particles = 4000000000\n", "num_particles"),
            ("episodes = 2\n", "episodes"),
            ("[env.sensors]\nfov = 3.2\n", "sensors.fov"),
            ("[kf]\nmeas_sigma = -1.0\n", "meas_sigma"),
            ("[train]\nepochs = 0\n", "train.epochs"),
            ("[split]\ntrain = 0.9\nval = 0.2\n", "split"),
            ("[pf]\nmeas_sigmaa = 0.1\n", "meas_sigmaa"),
        ] {
            let p = write("bad.toml", text);
            let e = PaperConfig::from_file(&p).unwrap_err().to_string();
            assert!(e.contains(field), "{text:?} gave {e}");
        }
    }
}
