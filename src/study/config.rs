//! [`StudyConfig`]: the layout study's grid — a list of sensor layouts ([`LayoutConfig`]), the
//! paper pipeline each runs through, and the episode length — and how one layout becomes a
//! [`PaperConfig`] ([`StudyConfig::paper_for`]). `Default` is the built-in grid, sized to finish
//! in under 15 minutes on 2 cores.

use std::path::Path;

use insideout_env::{ConfigError, EnvError, SensorKind, TofConfig};
use serde::{Deserialize, Serialize};

use crate::config_file::read_onto_default;
use crate::error::{Error, Result};
use crate::paper::{PaperConfig, build_trackers};

/// Episodes simulated per layout by default (70 % train, 15 % validate, 6 episodes held out):
/// 40 of the paper's 100, so that the five default layouts finish in under 15 minutes on 2
/// cores even when the machine is shared (about 4 minutes quiet). The 8×8 multizone layouts
/// dominate the time: the ray filters weigh every zone (1536 readings a frame with 8 sensors
/// per ring).
pub const DEFAULT_EPISODES: usize = 40;

/// Episode length (s) by default: half the paper's minute.
pub const DEFAULT_EPISODE_SECONDS: f32 = 30.0;

/// One layout of the grid: which rangers, how many, on which links.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LayoutConfig {
    /// The row's name in the table and the JSON; non-empty and unique in the grid.
    pub name: String,
    /// The rangers: a whole `sensors` section of the env config (rings, sensors per ring, kind,
    /// fields of view, the multizone block). It replaces `paper.env.sensors`; fields it leaves
    /// out keep the env's defaults (the paper's three rings of 16 single-zone sensors).
    pub sensors: TofConfig,
    /// The env's step (s) for this layout, a whole number of physics steps. Unset: the paper's
    /// `paper.env.physics.sensor_period` (30 ms) when every ring is single-zone, else the
    /// slowest multizone frame period rounded up to whole physics steps (68 ms for an 8×8 part
    /// at 15 Hz): the env reports every sensor once per step.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensor_period: Option<f32>,
}

impl Default for LayoutConfig {
    /// The paper's layout.
    fn default() -> Self {
        LayoutConfig {
            name: "paper".into(),
            sensors: TofConfig::default(),
            sensor_period: None,
        }
    }
}

impl LayoutConfig {
    /// `per_ring` sensors of `kind` on each of the paper's three rings (8×8 zones when
    /// multizone), named `name`.
    pub fn on_paper_rings(name: &str, kind: SensorKind, per_ring: usize) -> LayoutConfig {
        LayoutConfig {
            name: name.into(),
            sensors: TofConfig {
                kind,
                sensors_per_ring: per_ring,
                ..TofConfig::default()
            },
            sensor_period: None,
        }
    }

    /// The layout's kind: `"single_zone"` or `"multizone"` when every ring carries the same,
    /// `"mixed"` otherwise.
    pub fn kind_name(&self) -> &'static str {
        let s = &self.sensors;
        match (
            s.uses(SensorKind::SingleZone),
            s.uses(SensorKind::Multizone),
        ) {
            (true, true) => "mixed",
            (false, true) => SensorKind::Multizone.name(),
            _ => SensorKind::SingleZone.name(),
        }
    }

    /// Zones per sensor: the multizone part's (16 or 64) when any ring carries one, else 1.
    pub fn zones(&self) -> usize {
        let s = &self.sensors;
        s.readings_per_sensor(if s.uses(SensorKind::Multizone) {
            SensorKind::Multizone
        } else {
            SensorKind::SingleZone
        })
    }
}

/// Everything the layout study depends on. `Default`: the built-in grid (see
/// [`StudyConfig::default_layouts`]), [`DEFAULT_EPISODES`] episodes of
/// [`DEFAULT_EPISODE_SECONDS`] per layout, the paper's detectors and trackers without the
/// paper's own networks (never chosen: the residual network beats them, and they cost time),
/// the detector-fed filters' noise fitted to each layout's detector
/// ([`PaperConfig::meas_sigma_per_detector_rmse`] 2.1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StudyConfig {
    /// The paper pipeline every layout runs through; per layout its `env.sensors`,
    /// `env.physics.sensor_period` and `env.episode.max_steps` are replaced (see
    /// [`StudyConfig::paper_for`]), everything else (episodes, split, training, trackers,
    /// the person) is shared.
    pub paper: PaperConfig,
    /// Length of every episode (s), the same in every layout whatever its frame rate:
    /// `max_steps = round(episode_seconds / sensor period)`. In (0, 3600]. Default 30.
    pub episode_seconds: f32,
    /// The layouts, in table order; at least one.
    pub layouts: Vec<LayoutConfig>,
    /// Trackers never reported as a layout's best (they are still run). Default
    /// `["ray_pf_exact"]`: it knows the simulator's exact ray pattern, a model-matched bound
    /// that does not transfer to a real sensor, so a layout's best is its best honest tracker.
    pub exclude_from_best: Vec<String>,
}

impl Default for StudyConfig {
    fn default() -> Self {
        StudyConfig {
            paper: PaperConfig {
                episodes: DEFAULT_EPISODES,
                paper_network: false,
                // Layouts' detectors span 0.02-0.25 m: each layout's filters get noise
                // fitted to its own detector, at the paper's ratio.
                meas_sigma_per_detector_rmse: Some(2.1),
                ..PaperConfig::default()
            },
            episode_seconds: DEFAULT_EPISODE_SECONDS,
            layouts: StudyConfig::default_layouts(),
            exclude_from_best: vec!["ray_pf_exact".into()],
        }
    }
}

impl StudyConfig {
    /// The built-in grid, on the paper's three rings (upper arm, forearm, wrist 2): single-zone
    /// VL53L0X-like rangers, 8 and 16 per ring (16 is the paper's), and 8×8 multizone
    /// VL53L5CX-like ones, 2, 4 and 8 per ring.
    pub fn default_layouts() -> Vec<LayoutConfig> {
        vec![
            LayoutConfig::on_paper_rings("single_zone 3x8", SensorKind::SingleZone, 8),
            LayoutConfig::on_paper_rings("single_zone 3x16", SensorKind::SingleZone, 16),
            LayoutConfig::on_paper_rings("multizone8x8 3x2", SensorKind::Multizone, 2),
            LayoutConfig::on_paper_rings("multizone8x8 3x4", SensorKind::Multizone, 4),
            LayoutConfig::on_paper_rings("multizone8x8 3x8", SensorKind::Multizone, 8),
        ]
    }

    /// Reads a TOML or JSON file. Whatever it leaves out keeps this config's `Default`: single
    /// fields of `paper` merge into the study's defaults, while a `layouts` array replaces the
    /// built-in grid whole (each entry's left-out fields take [`LayoutConfig`]'s defaults). The
    /// result is validated.
    pub fn from_file(path: &Path) -> Result<StudyConfig> {
        let cfg: StudyConfig = read_onto_default(path)?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Checks everything before anything is simulated: the shared pipeline, the episode
    /// length, and every layout as the paper config it becomes. A layout's errors name its
    /// dotted field (`layouts[1].sensors.multizone.zones`).
    pub fn validate(&self) -> Result<()> {
        self.paper.validate()?;
        let s = self.episode_seconds;
        if !(s.is_finite() && s > 0.0 && s <= 3600.0) {
            return Err(Error::invalid(
                "episode_seconds",
                format!("{s}: must be in (0, 3600] s"),
            ));
        }
        // Each layout replaces the rangers whole: a changed base section would be ignored.
        if self.paper.env.sensors != TofConfig::default() {
            return Err(Error::invalid(
                "paper.env.sensors",
                "the rangers are set per layout (`layouts[k].sensors`), not in the shared pipeline",
            ));
        }
        if self.layouts.is_empty() {
            return Err(Error::invalid("layouts", "name at least one layout"));
        }
        let layout = self.paper.env.sensors.layout();
        let names: Vec<&str> = build_trackers(&self.paper, &layout, 0)?
            .into_iter()
            .map(|(n, _)| n)
            .collect();
        for (k, x) in self.exclude_from_best.iter().enumerate() {
            if !names.contains(&x.as_str()) {
                return Err(Error::invalid(
                    format!("exclude_from_best[{k}]"),
                    format!("{x:?} is no tracker: the trackers are {}", names.join(", ")),
                ));
            }
        }
        if names
            .iter()
            .all(|n| self.exclude_from_best.iter().any(|x| x == n))
        {
            return Err(Error::invalid(
                "exclude_from_best",
                "leaves no tracker to be a layout's best",
            ));
        }
        for (k, layout) in self.layouts.iter().enumerate() {
            if layout.name.trim().is_empty() {
                return Err(Error::invalid(
                    format!("layouts[{k}].name"),
                    "must not be empty",
                ));
            }
            if self.layouts[..k].iter().any(|l| l.name == layout.name) {
                return Err(Error::invalid(
                    format!("layouts[{k}].name"),
                    format!("{:?} names two layouts", layout.name),
                ));
            }
            self.paper_for(layout)
                .and_then(|p| p.validate())
                .map_err(|e| in_layout(k, e))?;
        }
        Ok(())
    }

    /// The paper config one layout runs: `paper` with the layout's rangers, its sensor period
    /// (see [`LayoutConfig::sensor_period`]) and as many steps as `episode_seconds` take at it.
    /// Not validated.
    pub fn paper_for(&self, layout: &LayoutConfig) -> Result<PaperConfig> {
        let mut cfg = self.paper.clone();
        cfg.env.sensors = layout.sensors.clone();
        let physics = &mut cfg.env.physics;
        let period = match (layout.sensor_period, layout.sensors.slowest_frame()) {
            (Some(p), _) => p,
            (None, None) => physics.sensor_period,
            // The frame rounded up to whole physics steps; the tolerance keeps an exact
            // multiple (1/15 s is not one of 2 ms) from gaining a step to rounding.
            (None, Some((_, frame))) => {
                let steps = (frame / physics.dt - 1e-3).ceil().max(1.0);
                (steps * physics.dt).max(physics.sensor_period)
            }
        };
        if !(period.is_finite() && period > 0.0) {
            return Err(Error::invalid(
                "sensor_period",
                format!("{period}: must be a positive time (s)"),
            ));
        }
        physics.sensor_period = period;
        cfg.env.episode.max_steps = (self.episode_seconds / period).round().max(1.0) as u32;
        Ok(cfg)
    }
}

/// A layout's error with the layout's index in its field: an env field `f` becomes
/// `layouts[k].f` (the sensor period, set on the layout, `layouts[k].sensor_period`); other
/// errors are prefixed with `layouts[k]`.
fn in_layout(k: usize, e: Error) -> Error {
    let field = |f: &str| {
        let f = match f {
            "physics.sensor_period" => "sensor_period",
            f => f,
        };
        format!("layouts[{k}].{f}")
    };
    match e {
        Error::Env(EnvError::Config(ConfigError::Invalid {
            field: f,
            value,
            reason,
        })) => Error::invalid(field(&f), format!("{value}: {reason}")),
        Error::Invalid { field: f, reason } => Error::invalid(field(&f), reason),
        other => Error::invalid(format!("layouts[{k}]"), other.to_string()),
    }
}
