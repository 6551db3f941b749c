//! Beyond the paper: a particle filter on the raw ToF readings — the SIR core ([`SirFilter`])
//! with the beam model of [`RayModel`] ([`RayMeasurement`]). Every reading counts: human
//! returns pull the cloud to where the body's surface must be, and "no return" / floor /
//! robot returns push it out of the cones that saw nothing, so in a long gap the cloud
//! shrinks into the parts of the room no sensor is looking at instead of coasting on the last
//! velocity. Each particle also carries a body radius, drawn from the prior range, so the
//! filter learns the person's size from the readings instead of being told it.

use insideout_env::{HumanConfig, Room, SensorLayout};
use serde::{Deserialize, Serialize};

use crate::cloud::RadiusPrior;
use crate::config::{CloudConfig, GateConfig, InitConfig};
use crate::error::TrackError;
use crate::motion::{MotionModel, RandomTurn};
use crate::ray_model::{ConeModel, RayLikelihood, RayModel, RayModelConfig};
use crate::sir::{Evidence, MeasurementModel, SirConfig, SirFilter, Weigh};
use crate::tracker::FrameInput;

/// Ray particle filter settings. `Default` = [`RayPfConfig::continuous_cone`]: what a real
/// single-zone sensor allows, for a person of unknown size and gait in a fenced cell. Serde:
///
/// ```toml
/// [cloud]
/// num_particles = 1000
/// [motion]
/// kind = "random_turn"
/// pos_sigma = 0.35
/// [motion.walk]
/// turn_sigma = 1.5
/// [model]
/// cone = "wedge"
/// range_sigma = 0.13
/// [model.body]
/// radius_min = 0.15
/// radius_max = 0.25
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RayPfConfig {
    /// The particle cloud.
    pub cloud: CloudConfig,
    /// Where a cloud (re)initialised from human returns starts: `pos_sigma` around the
    /// returns' implied centre (the cone leaves the bearing uncertain; the same frame's
    /// readings then weigh the cloud).
    pub init: InitConfig,
    /// Rejection (human returns from beyond the fence) and re-initialisation (when, for every
    /// particle, the human returns sit on average farther than `reinit_sigmas` standard
    /// deviations from their expected ranges).
    pub gate: GateConfig,
    /// How particles move. Default the random-turn walk ([`RandomTurn::default`]): it
    /// predicts the gaps between returns better than constant velocity.
    pub motion: MotionModel,
    /// The beam model.
    pub model: RayModelConfig,
}

impl Default for RayPfConfig {
    fn default() -> Self {
        RayPfConfig {
            cloud: CloudConfig::default(),
            init: InitConfig::default(),
            gate: GateConfig::default(),
            motion: MotionModel::RandomTurn(RandomTurn::default()),
            model: RayModelConfig::default(),
        }
    }
}

impl RayPfConfig {
    /// The continuous-cone model (the floor-plane wedge), what a real single-zone sensor
    /// allows: it does not know the simulator's sampled rays, so it leaves more unexplained,
    /// and its range sigma (0.13 m) and position noise (0.35 m/√s) are wider and its lateral
    /// edge sharper (0.02 m). The same as `Default`.
    pub fn continuous_cone() -> Self {
        RayPfConfig::default()
    }

    /// The exact-cone model: knows the simulator's ray pattern (from the layout), so it
    /// explains the readings more tightly — range sigma 0.022 m, lateral sigma 0.05 m, a sharp
    /// edge for negative evidence (`miss_sigma` 0.005 m: the rays are exact), position noise
    /// 0.06 m/√s, a frame's zones worth up to 32 readings (`zone_budget`). Does not transfer
    /// to a real sensor.
    pub fn exact_cone() -> Self {
        let mut c = RayPfConfig::default();
        c.model.cone = ConeModel::Exact;
        c.model.range_sigma = 0.022;
        c.model.lateral_sigma = 0.05;
        c.model.miss_sigma = 0.005;
        // Its exact rays leave less unmodelled, so a frame's zones may count for more
        // (calibrated as `RayModelConfig::zone_budget`'s default: 96.1-98.9 % coverage).
        c.model.zone_budget = 32.0;
        if let MotionModel::RandomTurn(t) = &mut c.motion {
            t.pos_sigma = 0.06;
        }
        c
    }

    /// The same config with the priors set to a known person: the motion model's person
    /// terms ([`MotionModel::matched`]) and the body fixed to `human.body`
    /// ([`crate::BodyPrior::matched`]). The facade's `--matched-priors`; never a default.
    pub fn matched(mut self, human: &HumanConfig) -> Self {
        self.motion = self.motion.matched(human);
        self.model.body = self.model.body.matched(&human.body);
        self
    }

    /// Checks every field; the error names the first bad one (`model.body.radius_min`).
    pub fn validate(&self) -> Result<(), TrackError> {
        self.cloud.validate("cloud")?;
        self.init.validate("init", true)?;
        self.gate.validate("gate")?;
        self.motion.validate("motion")?;
        self.model.validate("model")
    }
}

impl SirConfig for RayPfConfig {
    fn cloud(&self) -> &CloudConfig {
        &self.cloud
    }
    fn init(&self) -> &InitConfig {
        &self.init
    }
    fn motion(&self) -> &MotionModel {
        &self.motion
    }
    fn gate(&self) -> &GateConfig {
        &self.gate
    }
    fn validate(&self) -> Result<(), TrackError> {
        RayPfConfig::validate(self)
    }
}

/// The measurement half of the ray filter: the frame's readings through the beam model.
#[derive(Clone, Debug)]
pub struct RayMeasurement {
    cfg: RayPfConfig,
    model: RayModel,
}

impl RayMeasurement {
    /// The beam model.
    pub fn model(&self) -> &RayModel {
        &self.model
    }
}

impl MeasurementModel for RayMeasurement {
    type Config = RayPfConfig;
    type Likelihood = RayLikelihood;

    fn config(&self) -> &RayPfConfig {
        &self.cfg
    }

    /// Uses `frame.readings` with their classes `frame.labels` (empty: none arrived). With
    /// returns classed as the person the
    /// evidence is anchored at their implied centre and gated; without, it only shapes the
    /// cloud (negative evidence) and never locks the filter.
    fn evidence(
        &mut self,
        frame: &FrameInput<'_>,
        room: &Room,
    ) -> Result<Evidence<RayLikelihood>, TrackError> {
        let l = self.model.likelihood(
            frame.readings,
            frame.labels,
            Some((room, self.cfg.gate.reject_margin)),
        )?;
        if l.is_empty() {
            return Ok(Evidence::Nothing);
        }
        let humans = l.humans();
        let anchor = l.human_centre();
        let gate_floor = if humans > 0 {
            self.cfg
                .gate
                .reinit_sigmas
                .map(|g| -0.5 * g * g * humans as f32)
        } else {
            None
        };
        Ok(Evidence::Weigh(Weigh {
            likelihood: l,
            anchor,
            gate_floor,
            refine_anchor: true,
        }))
    }

    fn radius_prior(&self) -> Option<RadiusPrior> {
        let b = &self.cfg.model.body;
        Some(RadiusPrior {
            min: b.radius_min,
            max: b.radius_max,
            jitter: b.radius_jitter,
            spread_min: b.radius_spread_min,
        })
    }
}

/// Particle filter whose measurement is the raw readings (see [`SirFilter`] for the
/// degenerate cases).
///
/// Before the first human return the cloud is the prior (uniform over the room), already
/// shaped by the negative evidence; the first human return re-initialises it around the
/// returns' implied centre and weighs it by the same frame. Readings with non-finite numbers,
/// dropouts and near-vertical rays are skipped.
pub type RayParticleFilter = SirFilter<RayMeasurement>;

impl RayParticleFilter {
    /// A filter at the prior for the sensors of `layout` (reading `i` of every frame comes
    /// from `layout.sensors[i]`), its generator seeded with `seed`.
    ///
    /// # Errors
    /// [`TrackError::InvalidConfig`] naming the first bad field of the config, the room or
    /// the layout (`layout.sensors[3].cone.half_angle`).
    pub fn new(
        cfg: RayPfConfig,
        room: Room,
        layout: &SensorLayout,
        seed: u64,
    ) -> Result<Self, TrackError> {
        cfg.validate()?;
        let model = RayModel::new(cfg.model, layout)?;
        SirFilter::with_model(RayMeasurement { cfg, model }, room, seed)
    }

    /// The estimated body radius (m): the particles' weighted mean.
    pub fn body_radius(&self) -> f32 {
        self.mean_radius()
    }
}
