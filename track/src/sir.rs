//! The one SIR core both particle filters are built on (Arulampalam et al. 2002, the paper's
//! Algorithm 1): a [`SirFilter`] holds the cloud, its weights, the motion model and the
//! gate / re-initialisation logic, and borrows everything measurement-specific from a
//! [`MeasurementModel`] — the adskalman habit of a filter that takes its models through
//! traits. [`crate::ParticleFilter`] is this core with a Gaussian position model,
//! [`crate::RayParticleFilter`] with the ray beam model.
//!
//! One step: the model turns the [`FrameInput`] into this frame's [`Evidence`] (nothing,
//! a rejected measurement, or a [`Likelihood`] with where the person must be and a gate
//! floor); the core moves the cloud and weighs it in one pass, re-initialises on first lock,
//! a failed gate or degenerate weights, takes the estimate in the normalising pass, and
//! resamples below the ESS threshold. It never hands out NaN: a non-finite estimate restarts
//! the cloud around the last good one.

use insideout_env::{Footprints, Room};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

use crate::chunk::stage_seed;
use crate::cloud::{Cloud, Particles, RadiusPrior};
use crate::config::{CloudConfig, GateConfig, InitConfig};
use crate::error::TrackError;
use crate::estimate::Estimate;
use crate::likelihood::Likelihood;
use crate::motion::MotionModel;
use crate::relock::Relock;
use crate::room::validate_room;
use crate::tracker::{FrameInput, Tracker, check_dt};
use crate::update::{FilterStats, Update};

/// The parts of a particle tracker's config the core reads.
pub trait SirConfig {
    /// The cloud.
    fn cloud(&self) -> &CloudConfig;
    /// Where a (re)initialised cloud starts.
    fn init(&self) -> &InitConfig;
    /// How particles move.
    fn motion(&self) -> &MotionModel;
    /// When a measurement restarts the filter.
    fn gate(&self) -> &GateConfig;
    /// Checks the whole config; the error names the dotted field.
    fn validate(&self) -> Result<(), TrackError>;
}

/// What one frame says, as a [`MeasurementModel`] reads it.
#[derive(Clone, Debug)]
pub enum Evidence<L> {
    /// Nothing to weigh by (no detection, no readings): the step only predicts.
    Nothing,
    /// The frame's measurement is unusable (not finite, far outside the room): the step only
    /// predicts and counts it in [`FilterStats::rejected`].
    Rejected,
    /// Weigh the predicted cloud.
    Weigh(Weigh<L>),
}

/// A usable measurement.
#[derive(Clone, Debug)]
pub struct Weigh<L> {
    /// The log-likelihood over particle states.
    pub likelihood: L,
    /// Where the measurement puts the person, when it says (a detection; the centre implied
    /// by human returns): the core (re)initialises around it on first lock and when the gate
    /// fails. `None`: the measurement only shapes the cloud (readings without a human return)
    /// and never locks the filter.
    pub anchor: Option<[f32; 2]>,
    /// Re-initialise when the largest gate statistic ([`Likelihood::add`]) is below this or
    /// NaN; `None` = never.
    pub gate_floor: Option<f32>,
    /// Whether a cloud re-initialised around `anchor` is weighed by this frame's likelihood
    /// too: yes when the anchor is a coarse guess the likelihood refines (the ray model), no
    /// when it is the measurement itself (a detection), which weighing again would count
    /// twice.
    pub refine_anchor: bool,
}

/// Turns a frame into evidence for the SIR core: the measurement half of a particle filter.
pub trait MeasurementModel: Send {
    /// The tracker's whole config (its shared blocks are read through [`SirConfig`]).
    type Config: SirConfig;
    /// This model's per-frame likelihood.
    type Likelihood: Likelihood;

    /// The config the model was built from.
    fn config(&self) -> &Self::Config;

    /// This frame's evidence. `room` is the filter's fenced cell.
    ///
    /// # Errors
    /// When the frame cannot be read against the model (readings that do not match the
    /// sensor layout); the filter is left unchanged.
    fn evidence(
        &mut self,
        frame: &FrameInput<'_>,
        room: &Room,
    ) -> Result<Evidence<Self::Likelihood>, TrackError>;

    /// The prior of the per-particle body radius, for a model that estimates it; `None`
    /// (the default): the radius state stays 0.
    fn radius_prior(&self) -> Option<RadiusPrior> {
        None
    }
}

/// A SIR particle filter on the state (x, y, vx, vy) (plus the body radius where the model
/// estimates it), world frame, borrowing its measurement model `M`.
///
/// Degenerate cases: a rejected measurement only predicts; weights that are all zero or NaN,
/// or a measurement beyond the gate from every particle, re-initialise the cloud around the
/// measurement (or, without an anchor, around the last estimate with its spread); a long run
/// without measurements spreads the cloud, which stays inside the room because particles
/// reflect at its walls.
#[derive(Clone, Debug)]
pub struct SirFilter<M: MeasurementModel> {
    model: M,
    cloud: Cloud,
    est: Estimate,
    locked: bool,
    relock: Relock,
    stats: FilterStats,
    rng: SmallRng,
}

impl<M: MeasurementModel> SirFilter<M> {
    /// A filter at the prior (uniform over `room`), its generator seeded with `seed`.
    ///
    /// # Errors
    /// [`TrackError::InvalidConfig`] naming the first bad field of the model's config or of
    /// the room.
    pub fn with_model(model: M, room: Room, seed: u64) -> Result<Self, TrackError> {
        model.config().validate()?;
        validate_room(&room)?;
        let n = model.config().cloud().num_particles;
        let cloud = Cloud::new(n, room, model.radius_prior());
        let mut f = SirFilter {
            model,
            cloud,
            est: Estimate {
                mean: [0.0; 4],
                cov: [[0.0; 4]; 4],
            },
            locked: false,
            relock: Relock::default(),
            stats: FilterStats::default(),
            rng: SmallRng::seed_from_u64(seed),
        };
        f.reset(seed);
        Ok(f)
    }

    /// The measurement model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The configuration.
    pub fn config(&self) -> &M::Config {
        self.model.config()
    }

    /// The fenced cell the cloud is confined to.
    pub fn room(&self) -> &Room {
        self.cloud.room()
    }

    /// This filter with its cloud kept clear of the cell's fixtures too (walls, pillars,
    /// tables: where no person can stand; the env's [`Footprints`] of the cell map the robot's
    /// integrator entered, for the smallest body the prior allows), its prior drawn again from
    /// the filter's own generator. The paper's trackers get the env's cell map. Without
    /// fixtures the filter is returned as it was (its prior not redrawn).
    pub fn with_fixtures(mut self, fixtures: Footprints) -> Self {
        if fixtures.is_empty() {
            return self;
        }
        self.cloud.set_fixtures(fixtures);
        let seed = self.rng.next_u64();
        Tracker::reset(&mut self, seed);
        self
    }

    /// The particles (structure of arrays).
    pub fn particles(&self) -> &Particles {
        &self.cloud.p
    }

    /// The particles' unnormalised weights.
    pub fn weights(&self) -> &[f32] {
        &self.cloud.w
    }

    /// Weighted mean of the particles' body radius (m); 0 for a model that does not estimate
    /// it.
    pub(crate) fn mean_radius(&self) -> f32 {
        self.cloud.mean_radius()
    }

    fn predict(&mut self, dt: f32, seed: u64) -> Option<Estimate> {
        let motion = self.model.config().motion().step(dt);
        self.cloud
            .predict_weigh::<M::Likelihood>(Some(&motion), dt, stage_seed(seed, 1), None)
            .estimate
    }

    /// Re-initialises around `anchor` (or the last estimate), then, when the anchor is only
    /// a guess, weighs the new cloud by the frame's likelihood without moving it.
    fn restart(&mut self, w: &Weigh<M::Likelihood>, seed: u64) -> Result<(), TrackError> {
        let init = *self.model.config().init();
        let (centre, spread) = match w.anchor {
            Some(c) => (c, init.pos_sigma),
            None => (self.est.position(), self.spread()),
        };
        let centre = self.cloud.room().project(centre);
        let keep = self.locked;
        self.cloud
            .init_gaussian(centre, spread, init.vel_sigma, keep, stage_seed(seed, 3));
        self.locked |= w.anchor.is_some();
        if !w.refine_anchor {
            return Ok(());
        }
        let res = self
            .cloud
            .predict_weigh(None, 0.0, stage_seed(seed, 4), Some(&w.likelihood));
        let cloud_cfg = *self.model.config().cloud();
        match self.cloud.normalise(res.logw_max) {
            Some((ess, _)) if ess < cloud_cfg.ess_threshold * self.cloud.len() as f32 => {
                self.cloud
                    .resample(cloud_cfg.resampling, stage_seed(seed, 6))?;
            }
            Some(_) => {}
            // The frame explains none of the new cloud: keep it unweighed.
            None => {
                self.cloud
                    .init_gaussian(centre, spread, init.vel_sigma, keep, stage_seed(seed, 7))
            }
        }
        Ok(())
    }

    /// The last estimate's position spread, at least the init spread (m).
    fn spread(&self) -> f32 {
        let e = &self.est;
        e.cov[0][0]
            .max(e.cov[1][1])
            .sqrt()
            .max(self.model.config().init().pos_sigma)
    }

    /// Counts the outcome and stores the estimate: the one the step's passes took, or, after
    /// a re-initialisation, a fresh one.
    fn finish(&mut self, u: Update, seed: u64, est: Option<Estimate>) -> Update {
        self.stats.count(u);
        let est = est.unwrap_or_else(|| self.cloud.estimate());
        if est.is_finite() {
            self.est = est;
        } else {
            // Cannot happen from finite inputs; if it does, restart around the last good
            // estimate rather than hand out NaN.
            let c = self.cloud.room().project(self.est.position());
            let vel = self.model.config().init().vel_sigma;
            self.cloud
                .init_gaussian(c, self.spread(), vel, true, stage_seed(seed, 5));
            self.est = self.cloud.estimate();
            self.stats.reinitialised += 1;
        }
        u
    }
}

impl<M: MeasurementModel> Tracker for SirFilter<M> {
    fn step(&mut self, frame: &FrameInput<'_>) -> Result<Update, TrackError> {
        check_dt(frame.dt)?;
        let room = *self.cloud.room();
        let evidence = self.model.evidence(frame, &room)?;
        let seed = self.rng.next_u64();
        let dt = frame.dt;
        self.relock.tick(dt);
        let w = match evidence {
            Evidence::Nothing => {
                let est = self.predict(dt, seed);
                return Ok(self.finish(Update::Predicted, seed, est));
            }
            Evidence::Rejected => {
                let est = self.predict(dt, seed);
                return Ok(self.finish(Update::Rejected, seed, est));
            }
            Evidence::Weigh(w) => w,
        };
        if !self.locked && w.anchor.is_some() {
            self.restart(&w, seed)?;
            return Ok(self.finish(Update::Reinitialised, seed, None));
        }
        let motion = self.model.config().motion().step(dt);
        let res =
            self.cloud
                .predict_weigh(Some(&motion), dt, stage_seed(seed, 1), Some(&w.likelihood));
        let gate_failed = w
            .gate_floor
            .is_some_and(|g| res.gate_max.is_nan() || res.gate_max < g);
        let normalised = if gate_failed {
            None
        } else {
            self.cloud.normalise(res.logw_max)
        };
        let Some((ess, est)) = normalised else {
            // A locked filter's gate failure waits for its confirmation: until then the
            // measurement is set aside and the cloud stays as predicted.
            if gate_failed
                && let Some(at) = w.anchor
                && !self.relock.confirms(self.model.config().gate(), at)
            {
                self.cloud.unweigh();
                return Ok(self.finish(Update::Rejected, seed, None));
            }
            self.restart(&w, seed)?;
            return Ok(self.finish(Update::Reinitialised, seed, None));
        };
        self.relock.clear();
        let cloud_cfg = *self.model.config().cloud();
        let resampled = ess < cloud_cfg.ess_threshold * self.cloud.len() as f32;
        if resampled {
            // normalise() succeeded, so the weights have positive mass.
            self.cloud
                .resample(cloud_cfg.resampling, stage_seed(seed, 2))?;
        }
        Ok(self.finish(Update::Corrected { resampled }, seed, Some(est)))
    }

    fn estimate(&self) -> Estimate {
        self.est
    }

    fn reset(&mut self, seed: u64) {
        self.rng = SmallRng::seed_from_u64(seed);
        let vel = self.model.config().init().vel_sigma;
        self.cloud.init_uniform(vel, self.rng.next_u64());
        self.est = self.cloud.estimate();
        self.locked = false;
        self.relock = Relock::default();
        self.stats = FilterStats::default();
    }

    fn stats(&self) -> FilterStats {
        self.stats
    }

    fn is_locked(&self) -> bool {
        self.locked
    }

    fn particles(&self) -> Option<&Particles> {
        Some(&self.cloud.p)
    }
}

#[cfg(test)]
impl<M: MeasurementModel> SirFilter<M> {
    /// The log-weights, for tests that poison them.
    pub(crate) fn logw_mut(&mut self) -> &mut [f32] {
        &mut self.cloud.logw
    }
}
