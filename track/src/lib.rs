//! # insideout-track
//!
//! Filters that track a walking person's floor position (x, y) around a robot arm, world
//! frame, SI units, behind one [`Tracker`] trait: each frame the caller hands every tracker
//! the same [`FrameInput`] (the time step, a detector's output if any, the raw readings), and
//! reads back an [`Estimate`] (mean, covariance, 95% region). So an experiment loops over
//! named `Box<dyn Tracker>`, and a new filter is one file and one line.
//!
//! - [`ParticleFilter`]: the paper's tracker (Algorithm 1), a SIR particle filter after
//!   Arulampalam et al. (2002) with a Gaussian likelihood around the detection.
//! - [`KalmanFilter`]: the constant-velocity Kalman filter on the same detections, the
//!   baseline.
//! - [`RayParticleFilter`]: beyond the paper, a particle filter that skips the detector and
//!   weighs particles by the raw readings through a beam model of the person's capsule
//!   ([`RayModel`]), using "no return" and "return from something else" as evidence of where
//!   the person is *not*, and estimating the person's body radius as it goes.
//!
//! **One SIR core.** Both particle filters are [`SirFilter`] with a different
//! [`MeasurementModel`]: the core owns the cloud, weights, motion model, gating and
//! re-initialisation; the model turns a frame into [`Evidence`] — a [`Likelihood`] the core
//! calls per chunk of particles, where the person must be, and the gate floor. A filter
//! borrows its models through traits (the adskalman habit), and owns its random generator,
//! seeded at construction and by [`Tracker::reset`].
//!
//! **Facts are given, not copied.** The fenced cell is the env's [`insideout_env::Room`],
//! passed to every constructor (an installer knows the fence); the ray model is given the
//! [`insideout_env::SensorLayout`] and explains reading `i` by sensor `i`'s cone; the
//! random-turn motion moves particles by the env's one walk law
//! ([`insideout_env::WalkStep::advance`]). The priors are the trackers' own — "a person in a
//! fenced cell": unknown radius in 0.15–0.25 m, any adult's gait — not the simulator's walker;
//! `matched(&HumanConfig)` on each config grants the simulator's person on request.
//!
//! **Configs** are blocks with one validation each ([`CloudConfig`], [`InitConfig`],
//! [`GateConfig`], [`MotionModel`] — constant velocity or random turn —, [`RayModelConfig`]),
//! all `#[serde(default, deny_unknown_fields)]` with serde defaults equal to `Default`; an
//! error names the dotted field (`cloud.num_particles`, `motion.walk.speed_max`).
//!
//! **Speed.** The cloud is a structure of arrays, weights are max-shifted log-weights (no
//! underflow to all-zero weights), every per-particle loop is a plain map or a lane-wise
//! reduction, so it vectorises; process noise comes from Box–Muller on four xoshiro lanes with
//! branch-free `ln`/`sqrt`/sine, and the estimate's moments are taken in the pass that
//! normalises the weights. Work is split into fixed-size chunks that each draw from their own
//! generator, so large clouds spread over rayon's threads and the same seed gives the same run
//! whatever the thread count; a single chunk runs on the calling thread. A 1,000-particle
//! update takes ~15 µs (`examples/filter_timing`).
//!
//! **Calibration.** The defaults widen every noise the data showed to be correlated from frame
//! to frame (detector errors, the ray model's leftovers), because a filter that treats them as
//! independent averages them away and reports a 95% region that holds the truth half the
//! time. The priors are wide enough for any adult: measured on `examples/track_env`
//! (validation seeds 1000..1003, never the paper's held-out reset seeds 86..100) on persons of
//! radius 0.15–0.25 m, mean speed 0.5–1.6 m/s and heading noise 1–2 rad/√s, every tracker's
//! 95% region held the truth in 92–99% of the frames, against 10–99% before (priors matched
//! to the simulator's walker, radius fixed at 0.2 m). The ray filter estimates the body
//! radius per particle (a static state kept spread by the Liu–West kernel after each
//! resampling); the exact cone reads it to about 1 cm, the continuous cone low.
//!
//! Files, one concept each: `tracker.rs` (the trait), `sir.rs` (the core), `likelihood.rs`,
//! `cloud.rs` (particles and their passes), `moments.rs`, `resampling.rs`, `motion/`
//! (constant velocity, random turn, each with its kernel), `room.rs` (the reflection kernel),
//! `config.rs` (the shared blocks), `particle_filter.rs`, `kalman.rs`, `beam.rs` (cone
//! geometry), `ray_model.rs` (beam likelihood and its config), `ray_filter.rs`, `estimate.rs`,
//! `update.rs`, `error.rs`; helpers `chunk.rs`, `normal.rs`, `fast_math.rs`, `validate.rs`,
//! `serde_opt.rs`.

#![warn(missing_docs)]

mod beam;
mod chunk;
mod cloud;
mod config;
mod error;
mod estimate;
mod fast_math;
mod kalman;
mod likelihood;
pub mod metrics;
mod moments;
mod motion;
mod multi_target;
mod normal;
mod particle_filter;
mod ray_filter;
mod ray_model;
mod relock;
mod resampling;
mod room;
mod serde_opt;
mod sir;
pub mod ssm;
mod tracker;
mod update;
mod validate;

pub use cloud::{Particles, RadiusPrior};
pub use config::{CloudConfig, GateConfig, InitConfig, MAX_PARTICLES};
pub use error::TrackError;
pub use estimate::{CHI2_2DOF_95, Estimate};
pub use kalman::{KalmanFilter, KfConfig};
pub use likelihood::{Likelihood, ParticleView};
pub use motion::{ConstantVelocity, MotionModel, RandomTurn};
pub use multi_target::{MultiConfig, MultiTracker, PointMeasurement, Track};
pub use particle_filter::{ParticleFilter, PfConfig, PositionLikelihood, PositionModel};
pub use ray_filter::{RayMeasurement, RayParticleFilter, RayPfConfig};
pub use ray_model::{BodyPrior, ConeModel, RayLikelihood, RayModel, RayModelConfig};
pub use resampling::{Resampling, resample};
pub use room::reflect;
pub use sir::{Evidence, MeasurementModel, SirConfig, SirFilter, Weigh};
pub use tracker::{FrameInput, Tracker};
pub use update::{FilterStats, Update};

/// The names a tracking loop types every day.
pub mod prelude {
    pub use crate::{
        ConeModel, Estimate, FilterStats, FrameInput, KalmanFilter, KfConfig, MotionModel,
        ParticleFilter, PfConfig, RayParticleFilter, RayPfConfig, Resampling, TrackError, Tracker,
        Update,
    };
}
