//! The paper's tracker: a SIR particle filter (Arulampalam et al. 2002) on the state
//! (x, y, vx, vy) with a constant-velocity motion model and a Gaussian likelihood around the
//! detector's floor position. Algorithm 1: with a valid detection predict and correct, without
//! one only predict.

use insideout_env::HumanConfig;
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::chunk::stage_seed;
use crate::error::{TrackError, check_positive};
use crate::estimate::Estimate;
use crate::particles::{Likelihood, ParticleSet, Particles, Propagation};
use crate::random_turn::RandomTurn;
use crate::resampling::Resampling;
use crate::update::{FilterStats, Update};
use crate::workspace::Workspace;

/// Particle filter settings. Defaults suit the env's default scenario: detections every 30 ms
/// in about 3 frames of 4, detector error about 5 cm, a person walking about 1 m/s with a
/// heading random walk of 1 rad/√s in a 4 m square.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PfConfig {
    /// Number of particles. Default 1000 (the paper's scale; the update takes microseconds).
    pub num_particles: usize,
    /// Square root of the white-acceleration spectral density per axis (m/s^1.5). Default 1.2.
    /// A 1 m/s walker turning at 1 rad/√s has a velocity variance of 0.5 m²/s² per axis that
    /// decorrelates in τ = 2 s, i.e. q = 2 · 0.5 / τ = 0.5 m²/s³ (0.7²); the default is wider
    /// because a constant-velocity model misses the turns and the walls, and 0.7 made the 95%
    /// region too small in gaps.
    pub accel_sigma: f32,
    /// Measurement standard deviation per axis (m). Default 0.15. The env's detectors err by
    /// 0.11–0.13 m RMS (2-D, about 0.09 per axis), with heavy tails (one return leaves the
    /// bearing inside a 25° cone open) and errors that persist from frame to frame, which a
    /// filter assuming independent noise would average away; 0.05 held the truth in the 95%
    /// region 46% of the time, 0.09 70%, 0.14 88%, at the same RMSE.
    pub meas_sigma: f32,
    /// Position spread of a (re-)initialised cloud around the measurement (m). Default 0.1.
    pub init_pos_sigma: f32,
    /// Velocity spread of a (re-)initialised cloud, zero mean (m/s per axis). Default 0.7 (a
    /// 1 m/s walk in an unknown direction).
    pub init_vel_sigma: f32,
    /// Resample when the effective sample size drops below this fraction of the particles.
    /// Default 0.5.
    pub ess_threshold: f32,
    /// Resampling scheme. Default systematic.
    pub resampling: Resampling,
    /// The room: particles reflect at its walls. Default the env's 2 m half-side, 0.6 m disc.
    pub workspace: Workspace,
    /// Velocity damping time constant (s); `None` = pure constant velocity as in the paper.
    /// Default `Some(2.0)`: the walker's velocity correlation time, so the cloud does not
    /// coast through the walls during multi-second gaps.
    pub damping_tau: Option<f32>,
    /// Re-initialise around a measurement farther than this many `meas_sigma` from every
    /// particle; `None` = never. Default `Some(5.0)` (without it the filter loses lock after
    /// long gaps).
    pub reinit_gate: Option<f32>,
    /// Measurements farther than this outside the workspace square are rejected (m). Default
    /// 0.5.
    pub reject_margin: f32,
    /// Optional motion model beyond the paper: the random-turn walk instead of constant
    /// velocity (`accel_sigma` and `damping_tau` are then unused). Default `None` (the paper's
    /// constant velocity).
    #[serde(default)]
    pub random_turn: Option<RandomTurn>,
}

impl Default for PfConfig {
    fn default() -> Self {
        PfConfig {
            num_particles: 1000,
            accel_sigma: 1.2,
            meas_sigma: 0.15,
            init_pos_sigma: 0.1,
            init_vel_sigma: 0.7,
            ess_threshold: 0.5,
            resampling: Resampling::Systematic,
            workspace: Workspace::default(),
            damping_tau: Some(2.0),
            reinit_gate: Some(5.0),
            reject_margin: 0.5,
            random_turn: None,
        }
    }
}

impl PfConfig {
    /// The defaults with the workspace of the env's walking human.
    pub fn for_human(h: &HumanConfig) -> Self {
        PfConfig {
            workspace: Workspace::from_human(h),
            ..PfConfig::default()
        }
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
        check_positive("meas_sigma", self.meas_sigma, false)?;
        if let Some(t) = &self.random_turn {
            t.validate()?;
        }
        check_positive("reject_margin", self.reject_margin, true)
    }
}

/// The checks the particle filters share.
#[allow(clippy::too_many_arguments)]
pub(crate) fn validate_common(
    num_particles: usize,
    accel_sigma: f32,
    init_pos_sigma: f32,
    init_vel_sigma: f32,
    ess_threshold: f32,
    workspace: &Workspace,
    damping_tau: Option<f32>,
    reinit_gate: Option<f32>,
) -> Result<(), TrackError> {
    if num_particles == 0 || num_particles > u32::MAX as usize {
        return Err(TrackError::config(
            "num_particles",
            format!("must be in 1..=2^32-1, got {num_particles}"),
        ));
    }
    check_positive("accel_sigma", accel_sigma, true)?;
    check_positive("init_pos_sigma", init_pos_sigma, true)?;
    check_positive("init_vel_sigma", init_vel_sigma, true)?;
    if !(0.0..=1.0).contains(&ess_threshold) {
        return Err(TrackError::config(
            "ess_threshold",
            format!("must be in [0, 1], got {ess_threshold}"),
        ));
    }
    workspace.validate()?;
    if let Some(t) = damping_tau {
        check_positive("damping_tau", t, false)?;
    }
    if let Some(g) = reinit_gate {
        check_positive("reinit_gate", g, false)?;
    }
    Ok(())
}

/// Checks a step length.
pub(crate) fn check_dt(dt: f32) -> Result<(), TrackError> {
    if dt.is_finite() && dt >= 0.0 {
        Ok(())
    } else {
        Err(TrackError::InvalidTimeStep(dt))
    }
}

/// The Gaussian position likelihood; its gate statistic is the log-likelihood itself.
struct PositionLikelihood {
    z: [f32; 2],
    /// `-1 / (2 σ²)`.
    scale: f32,
}

impl Likelihood for PositionLikelihood {
    fn add(&self, x: &[f32], y: &[f32], logw: &mut [f32]) -> f32 {
        let n = x.len().min(y.len()).min(logw.len());
        let (x, y, logw) = (&x[..n], &y[..n], &mut logw[..n]);
        for i in 0..n {
            let (dx, dy) = (x[i] - self.z[0], y[i] - self.z[1]);
            logw[i] += self.scale * (dx * dx + dy * dy);
        }
        // The gate statistic, the largest log-likelihood, is `scale` times the smallest squared
        // distance: a separate lane-wise loop, so that both loops vectorise (a float minimum
        // in one accumulator would serialise the first).
        let mut dmin = [f32::INFINITY; 8];
        let bx = x.chunks_exact(8).zip(y.chunks_exact(8));
        for (cx, cy) in bx {
            for l in 0..8 {
                let (dx, dy) = (cx[l] - self.z[0], cy[l] - self.z[1]);
                let d2 = dx * dx + dy * dy;
                dmin[l] = if d2 < dmin[l] { d2 } else { dmin[l] };
            }
        }
        let mut best = dmin.iter().fold(f32::INFINITY, |a, &b| a.min(b));
        for i in n - n % 8..n {
            let (dx, dy) = (x[i] - self.z[0], y[i] - self.z[1]);
            best = best.min(dx * dx + dy * dy);
        }
        self.scale * best
    }
}

/// The paper's SIR particle filter on position measurements.
///
/// Degenerate cases: a measurement that is not finite or lies more than
/// [`PfConfig::reject_margin`] outside the workspace is rejected (counted in
/// [`FilterStats::rejected`]) and the step only predicts; weights that are all zero or NaN, or a
/// measurement beyond the gate from every particle, re-initialise the cloud around the
/// measurement; a long run without measurements spreads the cloud, which stays inside the
/// workspace because particles reflect at its walls.
#[derive(Clone, Debug)]
pub struct ParticleFilter {
    cfg: PfConfig,
    set: ParticleSet,
    est: Estimate,
    locked: bool,
    stats: FilterStats,
}

impl ParticleFilter {
    /// A filter whose cloud starts as the prior: uniform over the workspace. The first accepted
    /// measurement re-initialises it around that measurement.
    pub fn new<R: Rng + ?Sized>(cfg: PfConfig, rng: &mut R) -> Result<Self, TrackError> {
        cfg.validate()?;
        let mut set = ParticleSet::new(cfg.num_particles, cfg.workspace);
        set.init_uniform(cfg.init_vel_sigma, rng.next_u64());
        let est = set.estimate();
        Ok(ParticleFilter {
            cfg,
            set,
            est,
            locked: false,
            stats: FilterStats::default(),
        })
    }

    /// Advances the filter by `dt` seconds; with `Some(z)` (a floor position, m, world frame)
    /// it also corrects by the measurement.
    ///
    /// # Errors
    /// [`TrackError::InvalidTimeStep`] for a negative or non-finite `dt`.
    pub fn step<R: Rng + ?Sized>(
        &mut self,
        dt: f32,
        z: Option<[f32; 2]>,
        rng: &mut R,
    ) -> Result<Update, TrackError> {
        check_dt(dt)?;
        let seed = rng.next_u64();
        let z = match z {
            Some(z) if !self.accepts(z) => {
                let est = self.predict(dt, seed);
                return Ok(self.finish(Update::Rejected, seed, est));
            }
            z => z,
        };
        let Some(z) = z else {
            let est = self.predict(dt, seed);
            return Ok(self.finish(Update::Predicted, seed, est));
        };
        if !self.locked {
            self.reinit(z, seed);
            return Ok(self.finish(Update::Reinitialised, seed, None));
        }
        let motion = self.propagation(dt);
        let s = self.cfg.meas_sigma;
        let lik = PositionLikelihood {
            z,
            scale: -0.5 / (s * s),
        };
        let w = self
            .set
            .predict_weigh(&motion, stage_seed(seed, 1), Some(&lik));
        if let Some(g) = self.cfg.reinit_gate
            && (w.gate_max.is_nan() || w.gate_max < -0.5 * g * g)
        {
            self.reinit(z, seed);
            return Ok(self.finish(Update::Reinitialised, seed, None));
        }
        let Some((ess, est)) = self.set.normalise(w.logw_max) else {
            self.reinit(z, seed);
            return Ok(self.finish(Update::Reinitialised, seed, None));
        };
        let resampled = ess < self.cfg.ess_threshold * self.set.len() as f32;
        if resampled {
            // normalise() succeeded, so the weights have positive mass.
            self.set
                .resample(self.cfg.resampling, stage_seed(seed, 2))?;
        }
        Ok(self.finish(Update::Corrected { resampled }, seed, Some(est)))
    }

    fn accepts(&self, z: [f32; 2]) -> bool {
        z[0].is_finite()
            && z[1].is_finite()
            && self.cfg.workspace.distance_outside(z) <= self.cfg.reject_margin
    }

    fn propagation(&self, dt: f32) -> Propagation {
        let c = &self.cfg;
        Propagation::new(dt, c.accel_sigma, c.damping_tau, c.random_turn.as_ref())
    }

    fn predict(&mut self, dt: f32, seed: u64) -> Option<Estimate> {
        let motion = self.propagation(dt);
        self.set
            .predict_weigh::<PositionLikelihood>(&motion, stage_seed(seed, 1), None)
            .estimate
    }

    fn reinit(&mut self, z: [f32; 2], seed: u64) {
        let z = self.cfg.workspace.project(z);
        self.set.init_gaussian(
            z,
            self.cfg.init_pos_sigma,
            [0.0, 0.0],
            self.cfg.init_vel_sigma,
            stage_seed(seed, 3),
        );
        self.locked = true;
    }

    /// Counts the outcome and stores the estimate: the one the step's passes took, or, after
    /// a re-initialisation, a fresh one.
    fn finish(&mut self, u: Update, seed: u64, est: Option<Estimate>) -> Update {
        self.stats.count(u);
        let est = est.unwrap_or_else(|| self.set.estimate());
        if est.is_finite() {
            self.est = est;
        } else {
            // Cannot happen from finite inputs; if it does, restart around the last good
            // estimate rather than hand out NaN.
            let c = self.cfg.workspace.project(self.est.position());
            let spread = self.est.cov[0][0]
                .max(self.est.cov[1][1])
                .sqrt()
                .max(self.cfg.init_pos_sigma);
            self.set.init_gaussian(
                c,
                spread,
                [0.0, 0.0],
                self.cfg.init_vel_sigma,
                stage_seed(seed, 4),
            );
            self.est = self.set.estimate();
            self.stats.reinitialised += 1;
        }
        u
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

    /// Whether a measurement has been accepted since construction.
    pub fn is_locked(&self) -> bool {
        self.locked
    }

    /// Step outcome counts.
    pub fn stats(&self) -> FilterStats {
        self.stats
    }

    /// The configuration.
    pub fn config(&self) -> &PfConfig {
        &self.cfg
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::StdRng;

    #[test]
    fn config_errors_name_the_field() {
        let bad = |f: fn(&mut PfConfig)| {
            let mut c = PfConfig::default();
            f(&mut c);
            c.validate()
        };
        assert!(matches!(
            bad(|c| c.num_particles = 0),
            Err(TrackError::InvalidConfig {
                field: "num_particles",
                ..
            })
        ));
        assert!(matches!(
            bad(|c| c.meas_sigma = f32::NAN),
            Err(TrackError::InvalidConfig {
                field: "meas_sigma",
                ..
            })
        ));
        assert!(matches!(
            bad(|c| c.accel_sigma = -1.0),
            Err(TrackError::InvalidConfig {
                field: "accel_sigma",
                ..
            })
        ));
        assert!(bad(|c| c.ess_threshold = 1.5).is_err());
        assert!(bad(|c| c.damping_tau = Some(0.0)).is_err());
        assert!(PfConfig::default().validate().is_ok());
        let mut rng = StdRng::seed_from_u64(0);
        let cfg = PfConfig {
            num_particles: 0,
            ..PfConfig::default()
        };
        assert!(ParticleFilter::new(cfg, &mut rng).is_err());
    }

    #[test]
    fn nan_weights_reinitialise_instead_of_propagating() {
        let mut rng = StdRng::seed_from_u64(5);
        let mut pf = ParticleFilter::new(PfConfig::default(), &mut rng).unwrap();
        pf.step(0.03, Some([1.0, 1.0]), &mut rng).unwrap();
        for l in pf.set.logw.iter_mut() {
            *l = f32::NAN;
        }
        let u = pf.step(0.03, Some([1.02, 1.0]), &mut rng).unwrap();
        assert_eq!(u, Update::Reinitialised);
        assert!(pf.estimate().is_finite());
        assert!((pf.estimate().position()[0] - 1.02).abs() < 0.02);
        // All log-weights -inf (every weight zero), gate off: the same.
        let cfg = PfConfig {
            reinit_gate: None,
            ..PfConfig::default()
        };
        let mut pf = ParticleFilter::new(cfg, &mut rng).unwrap();
        pf.step(0.03, Some([1.0, 1.0]), &mut rng).unwrap();
        pf.set.logw.fill(f32::NEG_INFINITY);
        assert_eq!(
            pf.step(0.03, Some([1.0, 1.0]), &mut rng).unwrap(),
            Update::Reinitialised
        );
        assert!(pf.estimate().is_finite());
    }

    #[test]
    fn same_seed_same_run() {
        let run = || {
            let mut rng = StdRng::seed_from_u64(9);
            let mut pf = ParticleFilter::new(PfConfig::default(), &mut rng).unwrap();
            for k in 0..50 {
                let z = (k % 4 != 0).then_some([1.0 + 0.01 * k as f32, -1.0]);
                pf.step(0.03, z, &mut rng).unwrap();
            }
            pf.estimate()
        };
        assert_eq!(run(), run());
    }
}
