//! Beyond the paper: a particle filter on the raw ToF readings. Same motion model, resampling
//! and degenerate-case handling as [`crate::ParticleFilter`]; the likelihood is the beam model
//! of [`RayModel`], so every reading counts: human returns pull the cloud to where the body's
//! surface must be, and "no return" / floor / robot returns push it out of the cones that saw
//! nothing. In a long gap the cloud therefore shrinks into the parts of the room no sensor is
//! looking at, instead of coasting on the last velocity.

use insideout_env::{HumanConfig, Reading, TofConfig};
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::chunk::stage_seed;
use crate::error::TrackError;
use crate::estimate::Estimate;
use crate::particle_filter::{check_dt, validate_common};
use crate::particles::{ParticleSet, Particles, Propagation};
use crate::random_turn::RandomTurn;
use crate::ray_model::{Beams, RayModel};
use crate::resampling::Resampling;
use crate::update::{FilterStats, Update};
use crate::workspace::Workspace;

/// Ray particle filter settings; motion defaults as [`crate::PfConfig`]'s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RayPfConfig {
    /// Number of particles. Default 1000.
    pub num_particles: usize,
    /// White-acceleration spectral density, square root (m/s^1.5). Default 0.7.
    pub accel_sigma: f32,
    /// Position spread of a cloud (re-)initialised from human returns (m). Default 0.15: the
    /// returns fix the range well but the cone leaves the bearing uncertain; the same step's
    /// readings then weigh the cloud.
    pub init_pos_sigma: f32,
    /// Velocity spread of a (re-)initialised cloud (m/s per axis). Default 0.7.
    pub init_vel_sigma: f32,
    /// Resample below this fraction of the particles as effective sample size. Default 0.5.
    pub ess_threshold: f32,
    /// Resampling scheme. Default systematic.
    pub resampling: Resampling,
    /// The room. Default the env's.
    pub workspace: Workspace,
    /// Velocity damping time constant (s). Default `Some(2.0)`.
    pub damping_tau: Option<f32>,
    /// Re-initialise when, for every particle, the human returns sit on average farther than
    /// this many standard deviations from their expected ranges. Default `Some(5.0)`.
    pub reinit_gate: Option<f32>,
    /// The beam model.
    pub model: RayModel,
    /// The random-turn walk, replacing constant velocity (`accel_sigma`, `damping_tau` then
    /// unused); `None` = constant velocity. Default `Some` with the env walker's statistics:
    /// it predicts the gaps between returns better than constant velocity.
    #[serde(default)]
    pub random_turn: Option<RandomTurn>,
}

impl Default for RayPfConfig {
    fn default() -> Self {
        RayPfConfig {
            num_particles: 1000,
            accel_sigma: 0.7,
            init_pos_sigma: 0.15,
            init_vel_sigma: 0.7,
            ess_threshold: 0.5,
            resampling: Resampling::Systematic,
            workspace: Workspace::default(),
            damping_tau: Some(2.0),
            reinit_gate: Some(5.0),
            model: RayModel::default(),
            random_turn: Some(RandomTurn::default()),
        }
    }
}

impl RayPfConfig {
    /// The defaults with the env's person, workspace and sensors.
    pub fn for_env(human: &HumanConfig, tof: &TofConfig) -> Self {
        RayPfConfig {
            workspace: Workspace::from_human(human),
            model: RayModel::for_env(human, tof),
            random_turn: Some(RandomTurn::for_human(human)),
            ..RayPfConfig::default()
        }
    }

    /// The defaults for the env with a continuous-cone sensor model (the floor-plane wedge,
    /// `model.rays_per_sensor = 0`): what a real single-zone sensor allows, since it does not
    /// sample its cone with the simulator's 9 rays. The wedge model leaves more unexplained
    /// (the nearest of 9 sampled rays lies beyond the cone's nearest point), so its range
    /// sigma and position noise are wider and its lateral edge sharper. On the env
    /// (`track_env`, 6 episodes, wedge): range sigma 0.08 m, turn position noise 0.25 m/√s,
    /// lateral sigma 0.02 m gave 0.070 m on frames with returns, 0.213 m within 1 s gaps and
    /// 97% coverage, against 0.081 m / 0.222 m / 90% with range sigma 0.08 alone.
    pub fn continuous_cone_for_env(human: &HumanConfig, tof: &TofConfig) -> Self {
        let mut c = RayPfConfig::for_env(human, tof);
        c.model.rays_per_sensor = 0;
        c.model.range_sigma_abs = 0.08;
        c.model.lateral_sigma = 0.02;
        if let Some(t) = c.random_turn.as_mut() {
            t.pos_sigma = 0.25;
        }
        c
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), TrackError> {
        validate_common(
            self.num_particles,
            self.accel_sigma,
            self.init_pos_sigma,
            self.init_vel_sigma,
            self.ess_threshold,
            &self.workspace,
            self.damping_tau,
            self.reinit_gate,
        )?;
        if let Some(t) = &self.random_turn {
            t.validate()?;
        }
        self.model.validate()
    }
}

/// Particle filter whose measurement is the raw readings.
///
/// Before the first human return the cloud is the prior (uniform over the workspace), already
/// shaped by the negative evidence; the first human return re-initialises it around the
/// returns' implied centre ([`RayModel::human_centre`]). Readings with non-finite numbers,
/// dropouts and near-vertical rays are skipped.
#[derive(Clone, Debug)]
pub struct RayParticleFilter {
    cfg: RayPfConfig,
    set: ParticleSet,
    est: Estimate,
    locked: bool,
    stats: FilterStats,
}

impl RayParticleFilter {
    /// A filter at the prior.
    pub fn new<R: Rng + ?Sized>(cfg: RayPfConfig, rng: &mut R) -> Result<Self, TrackError> {
        cfg.validate()?;
        let mut set = ParticleSet::new(cfg.num_particles, cfg.workspace);
        set.init_uniform(cfg.init_vel_sigma, rng.next_u64());
        let est = set.estimate();
        Ok(RayParticleFilter {
            cfg,
            set,
            est,
            locked: false,
            stats: FilterStats::default(),
        })
    }

    /// Advances by `dt` seconds and weighs the cloud by this frame's readings (any number, any
    /// labels; an empty slice only predicts).
    ///
    /// # Errors
    /// [`TrackError::InvalidTimeStep`] for a negative or non-finite `dt`.
    pub fn step<R: Rng + ?Sized>(
        &mut self,
        dt: f32,
        readings: &[Reading],
        rng: &mut R,
    ) -> Result<Update, TrackError> {
        check_dt(dt)?;
        let seed = rng.next_u64();
        let beams = self.cfg.model.prepare(readings);
        let c = &self.cfg;
        let motion = Propagation::new(dt, c.accel_sigma, c.damping_tau, c.random_turn.as_ref());
        let mut est = None;
        let u = if beams.is_empty() {
            est = self
                .set
                .predict_weigh::<Beams>(&motion, stage_seed(seed, 1), None)
                .estimate;
            Update::Predicted
        } else if !self.locked && beams.humans > 0 {
            self.restart(readings, &beams, seed)?;
            Update::Reinitialised
        } else {
            let w = self
                .set
                .predict_weigh(&motion, stage_seed(seed, 1), Some(&beams));
            let gate_failed = beams.humans > 0
                && self.cfg.reinit_gate.is_some_and(|g| {
                    w.gate_max.is_nan() || w.gate_max < -0.5 * g * g * beams.humans as f32
                });
            match self.set.normalise(w.logw_max) {
                Some((ess, e)) if !gate_failed => {
                    est = Some(e);
                    let resampled = ess < self.cfg.ess_threshold * self.set.len() as f32;
                    if resampled {
                        self.set
                            .resample(self.cfg.resampling, stage_seed(seed, 2))?;
                    }
                    Update::Corrected { resampled }
                }
                _ => {
                    self.restart(readings, &beams, seed)?;
                    Update::Reinitialised
                }
            }
        };
        self.stats.count(u);
        let est = est.unwrap_or_else(|| self.set.estimate());
        if est.is_finite() {
            self.est = est;
        } else {
            self.set
                .init_uniform(self.cfg.init_vel_sigma, stage_seed(seed, 5));
            self.est = self.set.estimate();
            self.stats.reinitialised += 1;
        }
        Ok(u)
    }

    /// Re-initialises around the human returns (or, without any, around the last estimate),
    /// then weighs the new cloud by the same readings.
    fn restart(
        &mut self,
        readings: &[Reading],
        beams: &Beams,
        seed: u64,
    ) -> Result<(), TrackError> {
        let (centre, spread) = match self.cfg.model.human_centre(readings) {
            Some(c) => (c, self.cfg.init_pos_sigma),
            None => {
                let e = self.est;
                let s = e.cov[0][0]
                    .max(e.cov[1][1])
                    .sqrt()
                    .max(self.cfg.init_pos_sigma);
                (e.position(), s)
            }
        };
        let centre = self.cfg.workspace.project(centre);
        self.set.init_gaussian(
            centre,
            spread,
            [0.0, 0.0],
            self.cfg.init_vel_sigma,
            stage_seed(seed, 3),
        );
        self.locked = self.locked || beams.humans > 0;
        // Zero-length step, constant velocity: weighs the fresh cloud without moving it.
        let still = Propagation::new(0.0, self.cfg.accel_sigma, self.cfg.damping_tau, None);
        let w = self
            .set
            .predict_weigh(&still, stage_seed(seed, 4), Some(beams));
        if let Some((ess, _)) = self.set.normalise(w.logw_max)
            && ess < self.cfg.ess_threshold * self.set.len() as f32
        {
            self.set
                .resample(self.cfg.resampling, stage_seed(seed, 6))?;
        } else if self.set.w.iter().all(|w| !(w.is_finite() && *w > 0.0)) {
            self.set.init_gaussian(
                centre,
                spread,
                [0.0, 0.0],
                self.cfg.init_vel_sigma,
                stage_seed(seed, 7),
            );
        }
        Ok(())
    }

    /// The weighted mean and covariance after the last step.
    pub fn estimate(&self) -> Estimate {
        self.est
    }

    /// Whether a floor point lies in the current 95% region.
    pub fn contains95(&self, p: [f32; 2]) -> bool {
        self.est.contains95(p)
    }

    /// The particles (structure of arrays).
    pub fn particles(&self) -> &Particles {
        &self.set.p
    }

    /// The particles' unnormalised weights.
    pub fn weights(&self) -> &[f32] {
        &self.set.w
    }

    /// Whether a human return has been seen since construction.
    pub fn is_locked(&self) -> bool {
        self.locked
    }

    /// Step outcome counts.
    pub fn stats(&self) -> FilterStats {
        self.stats
    }

    /// The configuration.
    pub fn config(&self) -> &RayPfConfig {
        &self.cfg
    }
}
