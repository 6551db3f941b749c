//! The baseline every tracking engineer asks for: a constant-velocity Kalman filter on the same
//! position measurements, with the same workspace-aware options as the particle filter
//! (velocity damping, the mean kept inside the room, a re-initialisation gate) so it does not
//! drift out of the room during long gaps. State (x, y, vx, vy); textbook names F, Q, H, R, P.

use insideout_env::HumanConfig;
use serde::{Deserialize, Serialize};

use crate::error::{TrackError, check_positive};
use crate::estimate::Estimate;
use crate::motion::Motion;
use crate::particle_filter::check_dt;
use crate::update::{FilterStats, Update};
use crate::workspace::Workspace;

/// Kalman filter settings; the defaults match [`crate::PfConfig`]'s and for the same reasons.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KfConfig {
    /// Square root of the white-acceleration spectral density per axis (m/s^1.5). Default 1.2.
    pub accel_sigma: f32,
    /// Measurement standard deviation per axis (m). Default 0.15 (see
    /// [`crate::PfConfig::meas_sigma`] for why it is wider than the detector's RMS error).
    pub meas_sigma: f32,
    /// Initial position standard deviation around the first measurement (m). Default 0.1.
    pub init_pos_sigma: f32,
    /// Initial velocity standard deviation, zero mean (m/s). Default 0.7.
    pub init_vel_sigma: f32,
    /// The room: the mean is projected into it after each step. Default the env's.
    pub workspace: Workspace,
    /// Velocity damping time constant (s); `None` = constant velocity. Default `Some(2.0)`.
    pub damping_tau: Option<f32>,
    /// Restart from a measurement whose innovation exceeds this many standard deviations
    /// (Mahalanobis); `None` = never. Default `Some(5.0)`.
    pub reinit_gate: Option<f32>,
    /// Measurements farther than this outside the workspace square are rejected (m). Default 0.5.
    pub reject_margin: f32,
}

impl Default for KfConfig {
    fn default() -> Self {
        KfConfig {
            accel_sigma: 1.2,
            meas_sigma: 0.15,
            init_pos_sigma: 0.1,
            init_vel_sigma: 0.7,
            workspace: Workspace::default(),
            damping_tau: Some(2.0),
            reinit_gate: Some(5.0),
            reject_margin: 0.5,
        }
    }
}

impl KfConfig {
    /// The defaults with the workspace of the env's walking human.
    pub fn for_human(h: &HumanConfig) -> Self {
        KfConfig {
            workspace: Workspace::from_human(h),
            ..KfConfig::default()
        }
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), TrackError> {
        check_positive("accel_sigma", self.accel_sigma, true)?;
        check_positive("meas_sigma", self.meas_sigma, false)?;
        check_positive("init_pos_sigma", self.init_pos_sigma, false)?;
        check_positive("init_vel_sigma", self.init_vel_sigma, false)?;
        self.workspace.validate()?;
        if let Some(t) = self.damping_tau {
            check_positive("damping_tau", t, false)?;
        }
        if let Some(g) = self.reinit_gate {
            check_positive("reinit_gate", g, false)?;
        }
        check_positive("reject_margin", self.reject_margin, true)
    }
}

type M4 = [[f64; 4]; 4];

/// Constant-velocity Kalman filter on floor-position measurements.
///
/// Before the first accepted measurement the estimate is the prior: the workspace centre with
/// the variance of a uniform position over the square. The position variance is capped at that
/// value too: however long the gap, the person is somewhere in the room.
#[derive(Clone, Debug)]
pub struct KalmanFilter {
    cfg: KfConfig,
    x: [f64; 4],
    p: M4,
    locked: bool,
    stats: FilterStats,
}

impl KalmanFilter {
    /// A filter at the prior.
    pub fn new(cfg: KfConfig) -> Result<Self, TrackError> {
        cfg.validate()?;
        let mut kf = KalmanFilter {
            cfg,
            x: [0.0; 4],
            p: [[0.0; 4]; 4],
            locked: false,
            stats: FilterStats::default(),
        };
        let vp = kf.prior_var();
        let vv = (kf.cfg.init_vel_sigma as f64).powi(2);
        kf.p = diag([vp, vp, vv, vv]);
        Ok(kf)
    }

    fn prior_var(&self) -> f64 {
        // Uniform on [-h, h]: variance h²/3.
        (self.cfg.workspace.half as f64).powi(2) / 3.0
    }

    /// Advances by `dt` seconds and, with `Some(z)`, corrects by the floor-position
    /// measurement `z` (m). Same outcomes as [`crate::ParticleFilter::step`]; the Kalman
    /// filter needs no random numbers.
    ///
    /// # Errors
    /// [`TrackError::InvalidTimeStep`] for a negative or non-finite `dt`.
    pub fn step(&mut self, dt: f32, z: Option<[f32; 2]>) -> Result<Update, TrackError> {
        check_dt(dt)?;
        let u = match z {
            Some(z)
                if !(z[0].is_finite()
                    && z[1].is_finite()
                    && self.cfg.workspace.distance_outside(z) <= self.cfg.reject_margin) =>
            {
                self.predict(dt);
                Update::Rejected
            }
            None => {
                self.predict(dt);
                Update::Predicted
            }
            Some(z) if !self.locked => {
                self.reinit(z);
                Update::Reinitialised
            }
            Some(z) => {
                self.predict(dt);
                if self.correct(z) {
                    Update::Corrected { resampled: false }
                } else {
                    self.reinit(z);
                    Update::Reinitialised
                }
            }
        };
        self.constrain();
        self.stats.count(u);
        Ok(u)
    }

    fn reinit(&mut self, z: [f32; 2]) {
        let z = self.cfg.workspace.project(z);
        self.x = [z[0] as f64, z[1] as f64, 0.0, 0.0];
        let vp = (self.cfg.init_pos_sigma as f64).powi(2);
        let vv = (self.cfg.init_vel_sigma as f64).powi(2);
        self.p = diag([vp, vp, vv, vv]);
        self.locked = true;
    }

    fn predict(&mut self, dt: f32) {
        let m = Motion::new(dt, self.cfg.accel_sigma, self.cfg.damping_tau);
        let (cx, cv) = (m.cx as f64, m.cv as f64);
        // F = [[1, 0, cx, 0], [0, 1, 0, cx], [0, 0, cv, 0], [0, 0, 0, cv]].
        let mut f = diag([1.0, 1.0, cv, cv]);
        f[0][2] = cx;
        f[1][3] = cx;
        self.x = [
            self.x[0] + cx * self.x[2],
            self.x[1] + cx * self.x[3],
            cv * self.x[2],
            cv * self.x[3],
        ];
        let mut q = diag([m.qxx as f64, m.qxx as f64, m.qvv as f64, m.qvv as f64]);
        q[0][2] = m.qxv as f64;
        q[2][0] = m.qxv as f64;
        q[1][3] = m.qxv as f64;
        q[3][1] = m.qxv as f64;
        let fp = mul(&f, &self.p);
        let mut p = mul(&fp, &transpose(&f));
        for (r, qr) in p.iter_mut().zip(q.iter()) {
            for (v, qv) in r.iter_mut().zip(qr) {
                *v += qv;
            }
        }
        self.p = p;
    }

    /// Standard update with H = [I 0]; `false` when the innovation fails the gate.
    fn correct(&mut self, z: [f32; 2]) -> bool {
        let r = (self.cfg.meas_sigma as f64).powi(2);
        let y = [z[0] as f64 - self.x[0], z[1] as f64 - self.x[1]];
        let s = [
            [self.p[0][0] + r, self.p[0][1]],
            [self.p[1][0], self.p[1][1] + r],
        ];
        let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
        let si = [
            [s[1][1] / det, -s[0][1] / det],
            [-s[1][0] / det, s[0][0] / det],
        ];
        let d2 =
            y[0] * (si[0][0] * y[0] + si[0][1] * y[1]) + y[1] * (si[1][0] * y[0] + si[1][1] * y[1]);
        if let Some(g) = self.cfg.reinit_gate
            && (d2.is_nan() || d2 > (g as f64).powi(2))
        {
            return false;
        }
        // K = P Hᵀ S⁻¹ (4x2).
        let k: [[f64; 2]; 4] = std::array::from_fn(|i| {
            [
                self.p[i][0] * si[0][0] + self.p[i][1] * si[1][0],
                self.p[i][0] * si[0][1] + self.p[i][1] * si[1][1],
            ]
        });
        for (xi, ki) in self.x.iter_mut().zip(&k) {
            *xi += ki[0] * y[0] + ki[1] * y[1];
        }
        // Joseph form keeps P symmetric positive definite: (I - KH) P (I - KH)ᵀ + K R Kᵀ.
        let mut a = diag([1.0; 4]);
        for i in 0..4 {
            a[i][0] -= k[i][0];
            a[i][1] -= k[i][1];
        }
        let mut p = mul(&mul(&a, &self.p), &transpose(&a));
        for i in 0..4 {
            for j in 0..4 {
                p[i][j] += r * (k[i][0] * k[j][0] + k[i][1] * k[j][1]);
            }
        }
        self.p = p;
        true
    }

    /// Keeps the mean in the room (the outward velocity at a wall is dropped) and the position
    /// variance below the room's.
    fn constrain(&mut self) {
        let ws = self.cfg.workspace;
        let pos = [self.x[0] as f32, self.x[1] as f32];
        if !ws.contains(pos) {
            let q = ws.project(pos);
            let (h, k) = (ws.half as f64, ws.keep_out as f64);
            if self.x[0].abs() >= h && self.x[0] * self.x[2] > 0.0 {
                self.x[2] = 0.0;
            }
            if self.x[1].abs() >= h && self.x[1] * self.x[3] > 0.0 {
                self.x[3] = 0.0;
            }
            let r = self.x[0].hypot(self.x[1]);
            if r < k && r > 0.0 {
                let (nx, ny) = (self.x[0] / r, self.x[1] / r);
                let vr = self.x[2] * nx + self.x[3] * ny;
                if vr < 0.0 {
                    self.x[2] -= vr * nx;
                    self.x[3] -= vr * ny;
                }
            }
            self.x[0] = q[0] as f64;
            self.x[1] = q[1] as f64;
        }
        let cap = self.prior_var();
        for i in 0..2 {
            if self.p[i][i] > cap {
                let s = (cap / self.p[i][i]).sqrt();
                for j in 0..4 {
                    self.p[i][j] *= s;
                    self.p[j][i] *= s;
                }
            }
        }
    }

    /// Mean and covariance after the last step.
    pub fn estimate(&self) -> Estimate {
        Estimate {
            mean: self.x.map(|v| v as f32),
            cov: self.p.map(|r| r.map(|v| v as f32)),
        }
    }

    /// Whether a floor point lies in the current 95% region.
    pub fn contains95(&self, p: [f32; 2]) -> bool {
        self.estimate().contains95(p)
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
    pub fn config(&self) -> &KfConfig {
        &self.cfg
    }
}

fn diag(d: [f64; 4]) -> M4 {
    let mut m = [[0.0; 4]; 4];
    for i in 0..4 {
        m[i][i] = d[i];
    }
    m
}

fn mul(a: &M4, b: &M4) -> M4 {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..4).map(|k| a[i][k] * b[k][j]).sum()))
}

fn transpose(a: &M4) -> M4 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn static_target_converges_and_covariance_shrinks() {
        // Tuned to this test's ~3 cm measurements rather than the env detector's error.
        let cfg = KfConfig {
            meas_sigma: 0.05,
            accel_sigma: 0.7,
            ..KfConfig::default()
        };
        let mut kf = KalmanFilter::new(cfg).unwrap();
        let zs = [
            [1.0, 1.05],
            [1.04, 0.97],
            [0.97, 1.0],
            [1.01, 1.02],
            [0.98, 0.96],
        ];
        for _ in 0..20 {
            for z in zs {
                kf.step(0.03, Some(z)).unwrap();
            }
        }
        let e = kf.estimate();
        assert!(
            (e.mean[0] - 1.0).abs() < 0.03 && (e.mean[1] - 1.0).abs() < 0.03,
            "{e:?}"
        );
        assert!(e.cov[0][0] < 0.05f32.powi(2), "{e:?}");
        assert!(e.cov[0][0] > 0.0);
    }

    #[test]
    fn invalid_inputs() {
        assert!(matches!(
            KalmanFilter::new(KfConfig {
                meas_sigma: f32::NAN,
                ..KfConfig::default()
            }),
            Err(TrackError::InvalidConfig {
                field: "meas_sigma",
                ..
            })
        ));
        let mut kf = KalmanFilter::new(KfConfig::default()).unwrap();
        assert_eq!(kf.step(-1.0, None), Err(TrackError::InvalidTimeStep(-1.0)));
        assert_eq!(
            kf.step(0.03, Some([f32::INFINITY, 0.0])).unwrap(),
            Update::Rejected
        );
        assert_eq!(kf.step(0.03, Some([9.0, 0.0])).unwrap(), Update::Rejected);
        assert!(!kf.is_locked());
        assert_eq!(kf.stats().rejected, 2);
    }
}
