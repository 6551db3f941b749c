//! # insideout-track
//!
//! Filters that track a walking person's floor position (x, y) around a robot arm, world
//! frame, SI units:
//!
//! - [`ParticleFilter`]: the paper's tracker (Algorithm 1), a SIR particle filter after
//!   Arulampalam et al. (2002) on the state (x, y, vx, vy) with a constant-velocity motion model
//!   and a Gaussian likelihood around the detector's output; without a detection it only
//!   predicts.
//! - [`KalmanFilter`]: the constant-velocity Kalman filter on the same measurements, the
//!   baseline.
//! - [`RayParticleFilter`]: beyond the paper, a particle filter that skips the detector and
//!   weighs particles by the raw ToF readings through a beam model of the person's capsule
//!   ([`RayModel`]). Because the model knows the body radius it is not pulled toward the body
//!   surface (the bias the paper warns of), and it uses "no return" and "return from something
//!   else" as evidence of where the person is *not*, which keeps it honest in long gaps.
//!
//! The key design choice is the particle layout: structure of arrays, weights kept as
//! max-shifted log-weights (no underflow to all-zero weights), and work split into fixed-size
//! chunks that each draw from their own generator seeded from the step's seed and the chunk
//! index. Updates vectorise, large clouds spread over rayon's threads, and the same seed gives
//! the same run whatever the thread count.
//!
//! All filters share the motion model ([`Motion`]: constant velocity with optional velocity
//! damping), the [`Workspace`] (particles reflect at the walls; measurements far outside are
//! rejected), the [`Estimate`] type (mean, covariance, 95% region) and the step outcomes
//! ([`Update`], [`FilterStats`]). The particle filters can instead move particles by the
//! [`RandomTurn`] walk (heading random walk, speed relaxing to a mean: the env walker's law),
//! the ray filter's default: it predicts the gaps between returns better than constant
//! velocity and keeps the cloud's spread honest.
//!
//! Speed: every per-particle loop is a plain map over the arrays or a reduction into fixed
//! lanes, so it vectorises; process noise comes from [`normal::fill_pairs`] (Box–Muller on
//! four xoshiro lanes, branch-free `ln`/`sqrt`/sine), and the estimate's moments are taken in
//! the same pass that normalises the weights. A 1,000-particle update takes ~14 us, and
//! 10^6 particles run at ~140 M particle-updates/s on two threads (`examples/filter_timing`).
//!
//! Calibration: the defaults widen every noise the data showed to be correlated from frame to
//! frame (detector errors, the ray model's leftovers), because a filter that treats them as
//! independent averages them away and reports a 95% region that holds the truth half the
//! time.

pub mod chunk;
pub mod error;
pub mod estimate;
pub mod fast_math;
pub mod kalman;
pub mod motion;
pub mod normal;
pub mod particle_filter;
pub mod particles;
pub mod random_turn;
pub mod ray_filter;
pub mod ray_model;
pub mod resampling;
pub mod update;
pub mod workspace;

pub use error::TrackError;
pub use estimate::{CHI2_2DOF_95, Estimate};
pub use kalman::{KalmanFilter, KfConfig};
pub use motion::Motion;
pub use particle_filter::{ParticleFilter, PfConfig};
pub use particles::Particles;
pub use random_turn::RandomTurn;
pub use ray_filter::{RayParticleFilter, RayPfConfig};
pub use ray_model::RayModel;
pub use resampling::{Resampling, resample};
pub use update::{FilterStats, Update};
pub use workspace::Workspace;

/// The names a tracking loop types every day.
pub mod prelude {
    pub use crate::{
        Estimate, KalmanFilter, KfConfig, ParticleFilter, PfConfig, RandomTurn, RayModel,
        RayParticleFilter, RayPfConfig, Resampling, TrackError, Update, Workspace,
    };
}
