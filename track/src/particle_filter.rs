//! The paper's tracker: the SIR core ([`SirFilter`]) with a Gaussian likelihood around a
//! detector's floor position ([`PositionModel`]). Algorithm 1: with a valid detection predict
//! and correct, without one only predict.

use insideout_env::{HumanConfig, Room};
use serde::{Deserialize, Serialize};

use crate::config::{CloudConfig, GateConfig, InitConfig};
use crate::error::TrackError;
use crate::likelihood::{Likelihood, ParticleView};
use crate::motion::MotionModel;
use crate::sir::{Evidence, MeasurementModel, SirConfig, SirFilter, Weigh};
use crate::tracker::FrameInput;
use crate::validate::check_positive;

/// Particle filter settings. `Default`: a person in a fenced cell seen by a detector at
/// 30 ms in about 3 frames of 4 — the paper's constant-velocity model, widened for any adult
/// (see [`crate::ConstantVelocity`]). Serde: one section per block, e.g.
///
/// ```toml
/// meas_sigma = 0.15
/// [cloud]
/// num_particles = 1000
/// [motion]
/// kind = "constant_velocity"
/// accel_sigma = 2.0
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PfConfig {
    /// The particle cloud.
    pub cloud: CloudConfig,
    /// Where a (re)initialised cloud starts around the detection.
    pub init: InitConfig,
    /// Rejection and re-initialisation.
    pub gate: GateConfig,
    /// How particles move. Default constant velocity (the paper's).
    pub motion: MotionModel,
    /// Measurement standard deviation per axis (m), > 0. Default 0.15. The env's detectors
    /// err by 0.10–0.13 m RMS (2-D, about 0.08 per axis), with heavy tails (one return
    /// leaves the bearing inside a 25° cone open) and errors that persist from frame to
    /// frame, which a filter assuming independent noise would average away; 0.05 held the
    /// truth in the 95% region 46% of the time, 0.09 70%, 0.14 88%, at the same RMSE.
    pub meas_sigma: f32,
}

impl Default for PfConfig {
    fn default() -> Self {
        PfConfig {
            cloud: CloudConfig::default(),
            init: InitConfig::default(),
            gate: GateConfig::default(),
            motion: MotionModel::default(),
            meas_sigma: 0.15,
        }
    }
}

impl PfConfig {
    /// Checks every field; the error names the first bad one (`cloud.num_particles`).
    pub fn validate(&self) -> Result<(), TrackError> {
        self.cloud.validate("cloud")?;
        self.init.validate("init", true)?;
        self.gate.validate("gate")?;
        self.motion.validate("motion")?;
        check_positive("meas_sigma".into(), self.meas_sigma, false)
    }

    /// The same config with the motion prior set for a known person
    /// ([`MotionModel::matched`]); the facade's `--matched-priors`.
    pub fn matched(mut self, human: &HumanConfig) -> Self {
        self.motion = self.motion.matched(human);
        self
    }
}

impl SirConfig for PfConfig {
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
        PfConfig::validate(self)
    }
}

/// The Gaussian position likelihood; its gate statistic is the log-likelihood itself,
/// `-d²/2σ²`.
#[derive(Clone, Copy, Debug)]
pub struct PositionLikelihood {
    /// The detection (m).
    pub z: [f32; 2],
    /// `-1 / (2 σ²)` (1/m²).
    pub scale: f32,
}

impl PositionLikelihood {
    /// The Gaussian of standard deviation `sigma` (m, per axis) around detection `z`.
    pub fn around(z: [f32; 2], sigma: f32) -> Self {
        PositionLikelihood {
            z,
            scale: -0.5 / (sigma * sigma),
        }
    }
}

impl Likelihood for PositionLikelihood {
    fn add(&self, p: ParticleView<'_>, logw: &mut [f32]) -> f32 {
        let n = p.x.len().min(p.y.len()).min(logw.len());
        let (x, y, logw) = (&p.x[..n], &p.y[..n], &mut logw[..n]);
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

/// The measurement half of the paper's filter: a detection, Gaussian per axis.
#[derive(Clone, Debug)]
pub struct PositionModel {
    cfg: PfConfig,
}

impl MeasurementModel for PositionModel {
    type Config = PfConfig;
    type Likelihood = PositionLikelihood;

    fn config(&self) -> &PfConfig {
        &self.cfg
    }

    /// Uses `frame.detection`: none → nothing; not finite or beyond `gate.reject_margin`
    /// outside the room → rejected; else a Gaussian around it, anchored at it, gated at
    /// `gate.reinit_sigmas` standard deviations from the nearest particle.
    fn evidence(
        &mut self,
        frame: &FrameInput<'_>,
        room: &Room,
    ) -> Result<Evidence<PositionLikelihood>, TrackError> {
        let Some(z) = frame.detection else {
            return Ok(Evidence::Nothing);
        };
        if !self.cfg.gate.accepts(room, z) {
            return Ok(Evidence::Rejected);
        }
        Ok(Evidence::Weigh(Weigh {
            likelihood: PositionLikelihood::around(z, self.cfg.meas_sigma),
            anchor: Some(z),
            gate_floor: self.cfg.gate.reinit_sigmas.map(|g| -0.5 * g * g),
            refine_anchor: false,
        }))
    }
}

/// The paper's SIR particle filter on position measurements (see [`SirFilter`] for the
/// degenerate cases).
pub type ParticleFilter = SirFilter<PositionModel>;

impl ParticleFilter {
    /// A filter whose cloud starts as the prior, uniform over `room`, its generator seeded
    /// with `seed`. The first accepted detection re-initialises it around that detection.
    ///
    /// # Errors
    /// [`TrackError::InvalidConfig`] naming the first bad field.
    pub fn new(cfg: PfConfig, room: Room, seed: u64) -> Result<Self, TrackError> {
        SirFilter::with_model(PositionModel { cfg }, room, seed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::likelihood::ParticleView;
    use crate::update::Update;
    use crate::{Resampling, Tracker};

    fn frame(z: Option<[f32; 2]>) -> FrameInput<'static> {
        FrameInput::detection(0.03, z)
    }

    #[test]
    fn config_errors_name_the_field() {
        let bad = |f: fn(&mut PfConfig)| {
            let mut c = PfConfig::default();
            f(&mut c);
            ParticleFilter::new(c, Room::default(), 0)
                .unwrap_err()
                .field()
                .map(str::to_string)
        };
        assert_eq!(
            bad(|c| c.cloud.num_particles = 0).as_deref(),
            Some("cloud.num_particles")
        );
        assert_eq!(
            bad(|c| c.meas_sigma = f32::NAN).as_deref(),
            Some("meas_sigma")
        );
        assert_eq!(
            bad(
                |c| c.motion = MotionModel::ConstantVelocity(crate::ConstantVelocity {
                    accel_sigma: -1.0,
                    damping_tau: None
                })
            )
            .as_deref(),
            Some("motion.accel_sigma")
        );
        assert_eq!(
            bad(|c| c.gate.reject_margin = -1.0).as_deref(),
            Some("gate.reject_margin")
        );
        assert_eq!(
            bad(|c| c.init.vel_sigma = -1.0).as_deref(),
            Some("init.vel_sigma")
        );
        let room = Room {
            half: 1.0,
            keep_out: 2.0,
        };
        assert_eq!(
            ParticleFilter::new(PfConfig::default(), room, 0)
                .unwrap_err()
                .field(),
            Some("room.keep_out")
        );
    }

    #[test]
    fn nan_weights_reinitialise_instead_of_propagating() {
        let mut pf = ParticleFilter::new(PfConfig::default(), Room::default(), 5).unwrap();
        pf.step(&frame(Some([1.0, 1.0]))).unwrap();
        pf.logw_mut().fill(f32::NAN);
        let u = pf.step(&frame(Some([1.02, 1.0]))).unwrap();
        assert_eq!(u, Update::Reinitialised);
        assert!(pf.estimate().is_finite());
        assert!((pf.estimate().position()[0] - 1.02).abs() < 0.03);
        // All log-weights -inf (every weight zero), gate off: the same.
        let mut cfg = PfConfig::default();
        cfg.gate.reinit_sigmas = None;
        let mut pf = ParticleFilter::new(cfg, Room::default(), 5).unwrap();
        pf.step(&frame(Some([1.0, 1.0]))).unwrap();
        pf.logw_mut().fill(f32::NEG_INFINITY);
        assert_eq!(
            pf.step(&frame(Some([1.0, 1.0]))).unwrap(),
            Update::Reinitialised
        );
        assert!(pf.estimate().is_finite());
    }

    #[test]
    fn gate_reinitialises_at_a_far_detection_once_confirmed_and_only_then() {
        let mut pf = ParticleFilter::new(PfConfig::default(), Room::default(), 2).unwrap();
        assert_eq!(
            pf.step(&frame(Some([1.0, 1.0]))).unwrap(),
            Update::Reinitialised
        );
        // 0.3 m away: 2 σ from the nearest particles at most, corrected.
        assert!(matches!(
            pf.step(&frame(Some([1.3, 1.0]))).unwrap(),
            Update::Corrected { .. }
        ));
        let before = pf.estimate();
        // 3 m away: beyond 5 σ (0.75 m) of every particle. Alone, it is set aside and the
        // estimate is the prediction (a lone stray return must not move the track)...
        assert_eq!(
            pf.step(&frame(Some([-1.5, -1.0]))).unwrap(),
            Update::Rejected
        );
        let e = pf.estimate();
        assert!(
            (e.mean[0] - before.mean[0]).abs() < 0.1 && (e.mean[1] - before.mean[1]).abs() < 0.1,
            "{e:?} moved from {before:?}"
        );
        // ... and a second one near it confirms it.
        assert_eq!(
            pf.step(&frame(Some([-1.45, -1.0]))).unwrap(),
            Update::Reinitialised
        );
        let e = pf.estimate();
        assert!(
            (e.mean[0] + 1.45).abs() < 0.05 && (e.mean[1] + 1.0).abs() < 0.05,
            "{e:?}"
        );
        assert_eq!(pf.stats().reinitialised, 2);
        assert_eq!(pf.stats().rejected, 1);
        assert_eq!(pf.stats().corrected, 1);
        // 2 m away along y alone (x where the cloud is): the gate statistic is the full
        // squared distance, not one axis's share of it.
        for want in [Update::Rejected, Update::Reinitialised] {
            assert_eq!(pf.step(&frame(Some([-1.45, 1.0]))).unwrap(), want);
        }
        assert_eq!(pf.stats().reinitialised, 3);
        // Without confirmation: at the first far detection.
        let mut cfg = PfConfig::default();
        cfg.gate.confirm_radius = None;
        let mut pf = ParticleFilter::new(cfg, Room::default(), 2).unwrap();
        pf.step(&frame(Some([1.0, 1.0]))).unwrap();
        assert_eq!(
            pf.step(&frame(Some([-1.5, -1.0]))).unwrap(),
            Update::Reinitialised
        );
    }

    #[test]
    fn the_cloud_and_init_blocks_shape_the_cloud() {
        // Spreads unlike the defaults (0.15 m, 0.7 m/s), far enough from the walls and the
        // keep-out disc (3 σ or more) that they do not clip the cloud.
        let mut cfg = PfConfig::default();
        cfg.cloud.num_particles = 2000;
        cfg.init.pos_sigma = 0.25;
        cfg.init.vel_sigma = 0.1;
        let mut pf = ParticleFilter::new(cfg, Room::default(), 3).unwrap();
        assert_eq!(pf.particles().x.len(), 2000);
        pf.step(&frame(Some([1.0, 1.0]))).unwrap();
        let e = pf.estimate();
        // A variance from 2000 draws has a standard error of 3 %; the bound is 4 of them.
        for (a, var) in [(0, 0.0625), (1, 0.0625), (2, 0.01), (3, 0.01)] {
            assert!((e.cov[a][a] / var - 1.0).abs() < 0.12, "{a}: {e:?}");
        }
    }

    #[test]
    fn reset_reproduces_the_run() {
        let run = |pf: &mut ParticleFilter| {
            for k in 0..50 {
                let z = (k % 4 != 0).then_some([1.0 + 0.01 * k as f32, -1.0]);
                pf.step(&frame(z)).unwrap();
            }
            pf.estimate()
        };
        let mut cfg = PfConfig::default();
        cfg.cloud.resampling = Resampling::Stratified;
        let mut pf = ParticleFilter::new(cfg.clone(), Room::default(), 9).unwrap();
        let a = run(&mut pf);
        pf.reset(9);
        assert!(!pf.is_locked() && pf.stats().corrected == 0);
        assert_eq!(run(&mut pf), a);
        let mut other = ParticleFilter::new(cfg, Room::default(), 9).unwrap();
        assert_eq!(run(&mut other), a);
        pf.reset(10);
        assert_ne!(run(&mut pf), a);
    }

    #[test]
    fn position_likelihood_adds_the_gaussian_exponent_and_returns_its_largest() {
        // 11 particles: one block of 8 and a tail of 3, the nearest in the tail, then in the
        // block; by hand, logw += -d²/2σ² and the gate statistic is the largest of them.
        let z = [0.62, -0.78];
        let lik = PositionLikelihood { z, scale: -2.0 };
        let x: Vec<f32> = (0..11).map(|i| 0.1 * i as f32 - 0.3).collect();
        let y: Vec<f32> = (0..11).map(|i| 1.0 - 0.2 * i as f32).collect();
        let zero = [0.0f32; 11];
        let d2 = |i: usize| (x[i] - z[0]).powi(2) + (y[i] - z[1]).powi(2);
        let view = ParticleView {
            x: &x,
            y: &y,
            vx: &zero,
            vy: &zero,
            radius: &zero,
        };
        let mut logw = [1.0f32; 11];
        let best = lik.add(view, &mut logw);
        for (i, l) in logw.iter().enumerate() {
            assert!((l - (1.0 - 2.0 * d2(i))).abs() < 1e-6, "{i}: {l}");
        }
        let nearest = (0..11).map(d2).fold(f32::INFINITY, f32::min);
        assert!((0..11).map(d2).position(|d| d == nearest) >= Some(8));
        assert!((best + 2.0 * nearest).abs() < 1e-6, "{best} {nearest}");
        // The nearest particle in the block (index 3) instead.
        let lik = PositionLikelihood {
            z: [x[3], y[3] + 0.01],
            scale: -2.0,
        };
        let best = lik.add(view, &mut [0.0; 11]);
        assert!((best + 2.0 * 0.01 * 0.01).abs() < 1e-6, "{best}");
        // A chunk shorter than one block (the last chunk of a cloud can be), nearest first.
        let short = ParticleView {
            x: &x[..5],
            y: &y[..5],
            vx: &zero[..5],
            vy: &zero[..5],
            radius: &zero[..5],
        };
        let lik = PositionLikelihood {
            z: [x[0] + 0.02, y[0]],
            scale: -2.0,
        };
        let best = lik.add(short, &mut [0.0; 5]);
        assert!((best + 2.0 * 0.02 * 0.02).abs() < 1e-6, "{best}");
    }

    #[test]
    fn the_accessors_show_the_cloud_the_estimate_is_taken_from() {
        let mut cfg = PfConfig::default();
        cfg.cloud.ess_threshold = 0.0; // never resample: the weights stay the step's
        let room = Room {
            half: 1.8,
            keep_out: 0.5,
        };
        let mut pf = ParticleFilter::new(cfg, room, 4).unwrap();
        assert_eq!(pf.room(), &room);
        pf.step(&frame(Some([1.0, 0.5]))).unwrap();
        assert!(matches!(
            pf.step(&frame(Some([1.05, 0.5]))).unwrap(),
            Update::Corrected { resampled: false }
        ));
        let (p, w) = (pf.particles(), pf.weights());
        assert_eq!((p.x.len(), w.len()), (1000, 1000));
        let total: f32 = w.iter().sum();
        let mean_x = p.x.iter().zip(w).map(|(x, w)| x * w).sum::<f32>() / total;
        let mean_y = p.y.iter().zip(w).map(|(y, w)| y * w).sum::<f32>() / total;
        let e = pf.estimate();
        assert!((mean_x - e.mean[0]).abs() < 1e-4 && (mean_y - e.mean[1]).abs() < 1e-4);
        // The weights were corrected: not all equal.
        let max = w.iter().fold(0.0f32, |a, &b| a.max(b));
        assert!(total < 0.9 * 1000.0 * max, "{total} {max}");
    }
}

/// The SIR core's restart, probed through a scripted model on the paper's config: here rather
/// than in `sir.rs`, which this file imports, so that the test does not import it back.
#[cfg(test)]
mod sir_restart {
    use std::collections::VecDeque;

    use insideout_env::Room;

    use super::{PfConfig, PositionLikelihood};
    use crate::error::TrackError;
    use crate::likelihood::{Likelihood, ParticleView};
    use crate::sir::{Evidence, MeasurementModel, SirFilter, Weigh};
    use crate::tracker::{FrameInput, Tracker};
    use crate::update::Update;

    /// What the probe model says next.
    #[derive(Clone, Copy, Debug)]
    enum Say {
        /// A detection: the paper's Gaussian, anchored at it.
        Detect([f32; 2]),
        /// Nothing: predict only.
        Nothing,
        /// Anchorless evidence that rules out every particle (log-weight −∞).
        RuleOutAll,
    }

    /// A likelihood that is either the paper's Gaussian or −∞ everywhere.
    #[derive(Clone, Copy, Debug)]
    struct ProbeLikelihood(Option<PositionLikelihood>);

    impl Likelihood for ProbeLikelihood {
        fn add(&self, p: ParticleView<'_>, logw: &mut [f32]) -> f32 {
            match &self.0 {
                Some(l) => l.add(p, logw),
                None => {
                    logw.fill(f32::NEG_INFINITY);
                    f32::NEG_INFINITY
                }
            }
        }
    }

    /// A measurement model that reads its evidence from a script, one entry per step.
    #[derive(Clone, Debug)]
    struct Probe {
        cfg: PfConfig,
        script: VecDeque<Say>,
    }

    impl MeasurementModel for Probe {
        type Config = PfConfig;
        type Likelihood = ProbeLikelihood;

        fn config(&self) -> &PfConfig {
            &self.cfg
        }

        fn evidence(
            &mut self,
            _: &FrameInput<'_>,
            _: &Room,
        ) -> Result<Evidence<ProbeLikelihood>, TrackError> {
            let weigh = |likelihood, anchor| {
                Evidence::Weigh(Weigh {
                    likelihood: ProbeLikelihood(likelihood),
                    anchor,
                    gate_floor: None,
                    refine_anchor: false,
                })
            };
            Ok(match self.script.pop_front().unwrap_or(Say::Nothing) {
                Say::Detect(z) => weigh(
                    Some(PositionLikelihood::around(z, self.cfg.meas_sigma)),
                    Some(z),
                ),
                Say::Nothing => Evidence::Nothing,
                Say::RuleOutAll => weigh(None, None),
            })
        }
    }

    #[test]
    fn an_anchorless_restart_spreads_the_cloud_as_wide_as_the_last_estimate() {
        // Lock at (1, 1) with a 0.15 m spread, predict for 0.3 s (the spread grows to
        // 0.29 m, measured), then evidence that explains no particle and names no place: the cloud
        // restarts around the last estimate with that estimate's spread, not the init's.
        let mut cfg = PfConfig::default();
        cfg.cloud.num_particles = 2000;
        let mut script = VecDeque::from([Say::Detect([1.0, 1.0])]);
        script.extend([Say::Nothing; 10]);
        script.push_back(Say::RuleOutAll);
        let model = Probe { cfg, script };
        let mut f = SirFilter::with_model(model, Room::default(), 7).unwrap();
        let frame = FrameInput::detection(0.03, None);
        for _ in 0..11 {
            f.step(&frame).unwrap();
        }
        let before = f.estimate();
        let var = before.cov[0][0].max(before.cov[1][1]);
        assert!(var > 2.0 * 0.15 * 0.15, "{before:?}");
        assert_eq!(f.step(&frame).unwrap(), Update::Reinitialised);
        let after = f.estimate();
        for a in 0..2 {
            assert!((after.mean[a] - before.mean[a]).abs() < 0.05, "{after:?}");
            assert!(
                (after.cov[a][a] / var - 1.0).abs() < 0.12,
                "{a}: {after:?} {var}"
            );
        }
        assert!(f.is_locked());
    }
}
