//! The baseline every tracking engineer asks for: a constant-velocity Kalman filter on the same
//! detections as the particle filter, with the same room-aware options (velocity damping, the
//! mean kept inside the room, a re-initialisation gate) so it does not drift out of the room
//! during long gaps. State (x, y, vx, vy); textbook names F, Q, H, R, P, K, S.

use insideout_env::{HumanConfig, Room};
use serde::{Deserialize, Serialize};

use crate::config::{GateConfig, InitConfig};
use crate::error::TrackError;
use crate::estimate::Estimate;
use crate::motion::ConstantVelocity;
use crate::relock::Relock;
use crate::room::validate_room;
use crate::tracker::{FrameInput, Tracker, check_dt};
use crate::update::{FilterStats, Update};
use crate::validate::check_positive;

/// Kalman filter settings; the defaults are [`crate::PfConfig`]'s, for the same reasons.
/// Serde:
///
/// ```toml
/// meas_sigma = 0.15
/// [motion]
/// accel_sigma = 2.0
/// damping_tau = 1.0
/// [gate]
/// reinit_sigmas = 5.0
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct KfConfig {
    /// Constant velocity (no `kind`: the Kalman filter has no other model).
    pub motion: ConstantVelocity,
    /// The covariance after (re)initialisation at a detection; both spreads must be > 0.
    pub init: InitConfig,
    /// Rejection, and the innovation gate (Mahalanobis) that restarts the filter.
    pub gate: GateConfig,
    /// Measurement standard deviation per axis (m), > 0. Default 0.15 (see
    /// [`crate::PfConfig::meas_sigma`] for why it is wider than the detector's RMS error).
    pub meas_sigma: f32,
}

impl Default for KfConfig {
    fn default() -> Self {
        KfConfig {
            motion: ConstantVelocity::default(),
            init: InitConfig::default(),
            gate: GateConfig::default(),
            meas_sigma: 0.15,
        }
    }
}

impl KfConfig {
    /// Checks every field; the error names the first bad one (`motion.accel_sigma`).
    pub fn validate(&self) -> Result<(), TrackError> {
        self.motion.validate("motion")?;
        self.init.validate("init", false)?;
        self.gate.validate("gate")?;
        check_positive("meas_sigma".into(), self.meas_sigma, false)
    }

    /// The same config with the motion prior set for a known person
    /// ([`ConstantVelocity::matched`]); the facade's `--matched-priors`.
    pub fn matched(mut self, human: &HumanConfig) -> Self {
        self.motion = self.motion.matched(human);
        self
    }
}

type M4 = [[f64; 4]; 4];

/// Constant-velocity Kalman filter on floor-position detections.
///
/// Before the first accepted detection the estimate is the prior: the room's centre with the
/// variance of a uniform position over the square. The position variance is capped at that
/// value too: however long the gap, the person is somewhere in the room. It needs no random
/// numbers, so [`Tracker::reset`] ignores its seed.
#[derive(Clone, Debug)]
pub struct KalmanFilter {
    cfg: KfConfig,
    room: Room,
    x: [f64; 4],
    p: M4,
    locked: bool,
    relock: Relock,
    stats: FilterStats,
}

impl KalmanFilter {
    /// A filter at the prior over `room`.
    ///
    /// # Errors
    /// [`TrackError::InvalidConfig`] naming the first bad field of the config or the room.
    pub fn new(cfg: KfConfig, room: Room) -> Result<Self, TrackError> {
        cfg.validate()?;
        validate_room(&room)?;
        let mut kf = KalmanFilter {
            cfg,
            room,
            x: [0.0; 4],
            p: [[0.0; 4]; 4],
            locked: false,
            relock: Relock::default(),
            stats: FilterStats::default(),
        };
        kf.reset(0);
        Ok(kf)
    }

    /// The configuration.
    pub fn config(&self) -> &KfConfig {
        &self.cfg
    }

    fn prior_var(&self) -> f64 {
        // Uniform on [-h, h]: variance h²/3.
        (self.room.half as f64).powi(2) / 3.0
    }

    fn reinit(&mut self, z: [f32; 2]) {
        let z = self.room.project(z);
        self.x = [z[0] as f64, z[1] as f64, 0.0, 0.0];
        let vp = (self.cfg.init.pos_sigma as f64).powi(2);
        let vv = (self.cfg.init.vel_sigma as f64).powi(2);
        self.p = diag([vp, vp, vv, vv]);
        self.locked = true;
    }

    fn predict(&mut self, dt: f32) {
        let m = self.cfg.motion.step(dt);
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
        if let Some(g) = self.cfg.gate.reinit_sigmas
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
        let room = self.room;
        let pos = [self.x[0] as f32, self.x[1] as f32];
        if !room.contains(pos) {
            let q = room.project(pos);
            let (h, k) = (room.half as f64, room.keep_out as f64);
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
}

impl Tracker for KalmanFilter {
    /// Uses `frame.detection`, with the particle filter's outcomes.
    fn step(&mut self, frame: &FrameInput<'_>) -> Result<Update, TrackError> {
        check_dt(frame.dt)?;
        let dt = frame.dt;
        self.relock.tick(dt);
        let u = match frame.detection {
            Some(z) if !self.cfg.gate.accepts(&self.room, z) => {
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
                    self.relock.clear();
                    Update::Corrected { resampled: false }
                } else if self.relock.confirms(&self.cfg.gate, z) {
                    self.reinit(z);
                    Update::Reinitialised
                } else {
                    Update::Rejected
                }
            }
        };
        self.constrain();
        self.stats.count(u);
        Ok(u)
    }

    fn estimate(&self) -> Estimate {
        Estimate {
            mean: self.x.map(|v| v as f32),
            cov: self.p.map(|r| r.map(|v| v as f32)),
        }
    }

    fn reset(&mut self, _seed: u64) {
        self.x = [0.0; 4];
        let vp = self.prior_var();
        let vv = (self.cfg.init.vel_sigma as f64).powi(2);
        self.p = diag([vp, vp, vv, vv]);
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

    /// The steady-state posterior covariance and gain of one axis of a constant-velocity
    /// model (no damping), by iterating the discrete Riccati recursion in f64 from a large
    /// prior: an independent reference for the filter's matrices.
    fn riccati(dt: f64, q: f64, r: f64) -> ([[f64; 2]; 2], [f64; 2]) {
        let f = [[1.0, dt], [0.0, 1.0]];
        let qm = [
            [q * dt.powi(3) / 3.0, q * dt * dt / 2.0],
            [q * dt * dt / 2.0, q * dt],
        ];
        let mut p = [[10.0, 0.0], [0.0, 10.0]];
        let mut k = [0.0; 2];
        for _ in 0..20_000 {
            // P⁻ = F P Fᵀ + Q.
            let fp = [
                [
                    f[0][0] * p[0][0] + f[0][1] * p[1][0],
                    f[0][0] * p[0][1] + f[0][1] * p[1][1],
                ],
                [p[1][0], p[1][1]],
            ];
            let pm = [
                [
                    fp[0][0] + fp[0][1] * f[0][1] + qm[0][0],
                    fp[0][1] + qm[0][1],
                ],
                [
                    fp[1][0] + fp[1][1] * f[0][1] + qm[1][0],
                    fp[1][1] + qm[1][1],
                ],
            ];
            // S = H P⁻ Hᵀ + R, K = P⁻ Hᵀ / S, P = (I - K H) P⁻.
            let s = pm[0][0] + r;
            k = [pm[0][0] / s, pm[1][0] / s];
            p = [
                [(1.0 - k[0]) * pm[0][0], (1.0 - k[0]) * pm[0][1]],
                [pm[1][0] - k[1] * pm[0][0], pm[1][1] - k[1] * pm[0][1]],
            ];
        }
        (p, k)
    }

    #[test]
    fn a_far_detection_restarts_the_filter_only_once_a_second_confirms_it() {
        let mut kf = KalmanFilter::new(KfConfig::default(), Room::default()).unwrap();
        let frame = |z| FrameInput::detection(0.03, Some(z));
        for _ in 0..20 {
            kf.step(&frame([1.0, 1.0])).unwrap();
        }
        // A lone detection 2.5 m away fails the innovation gate and is set aside.
        assert_eq!(kf.step(&frame([-1.5, 1.0])).unwrap(), Update::Rejected);
        assert!((kf.estimate().mean[0] - 1.0).abs() < 0.01);
        // The track goes on; then two in a row near one another restart it there.
        assert!(matches!(
            kf.step(&frame([1.0, 1.0])).unwrap(),
            Update::Corrected { .. }
        ));
        assert_eq!(kf.step(&frame([-1.5, 1.0])).unwrap(), Update::Rejected);
        assert_eq!(
            kf.step(&frame([-1.45, 1.0])).unwrap(),
            Update::Reinitialised
        );
        assert!((kf.estimate().mean[0] + 1.45).abs() < 1e-6);
        assert_eq!(kf.stats().rejected, 2);
    }

    #[test]
    fn converged_covariance_and_gain_match_the_riccati_solution() {
        let (dt, accel, sigma) = (0.03f32, 0.7f32, 0.05f32);
        let cfg = KfConfig {
            meas_sigma: sigma,
            motion: ConstantVelocity {
                accel_sigma: accel,
                damping_tau: None,
            },
            ..KfConfig::default()
        };
        let mut kf = KalmanFilter::new(cfg, Room::default()).unwrap();
        let frame = |z| FrameInput::detection(dt, Some(z));
        for _ in 0..2000 {
            kf.step(&frame([1.0, 1.0])).unwrap();
        }
        let (p, k) = riccati(dt as f64, (accel as f64).powi(2), (sigma as f64).powi(2));
        let e = kf.estimate();
        for (axis, (i, j)) in [(0, (0, 2)), (1, (1, 3))] {
            let rel = |got: f32, want: f64| ((got as f64 - want) / want).abs();
            assert!(
                rel(e.cov[i][i], p[0][0]) < 1e-4,
                "axis {axis}: {} vs {}",
                e.cov[i][i],
                p[0][0]
            );
            assert!(
                rel(e.cov[i][j], p[0][1]) < 1e-4,
                "axis {axis}: {} vs {}",
                e.cov[i][j],
                p[0][1]
            );
            assert!(
                rel(e.cov[j][j], p[1][1]) < 1e-4,
                "axis {axis}: {} vs {}",
                e.cov[j][j],
                p[1][1]
            );
        }
        assert!(e.cov[0][1].abs() < 1e-12 && e.cov[0][3].abs() < 1e-12);
        // The gain, seen through the mean: a 10 cm step in x from rest moves the position by
        // K_x · 0.1 and the velocity by K_v · 0.1 (the prediction from rest stays put).
        assert!(
            (e.mean[0] - 1.0).abs() < 1e-6 && e.velocity()[0].abs() < 1e-6,
            "{e:?}"
        );
        kf.step(&frame([1.1, 1.0])).unwrap();
        let e2 = kf.estimate();
        let (gx, gv) = (
            (e2.mean[0] - e.mean[0]) as f64 / 0.1,
            e2.mean[2] as f64 / 0.1,
        );
        assert!((gx - k[0]).abs() < 1e-4 * k[0].max(1.0), "{gx} vs {}", k[0]);
        assert!((gv - k[1]).abs() < 1e-3 * k[1], "{gv} vs {}", k[1]);
        // Sanity of the reference: the position gain of this tracker is small, 0.15..0.3.
        assert!((0.1..0.4).contains(&k[0]), "{k:?}");
    }

    /// The inverse of an n×n matrix by Gauss-Jordan elimination with partial pivoting: an
    /// independent reference for the filter's closed-form 2×2 inverse.
    fn inverse<const N: usize>(m: [[f64; N]; N]) -> [[f64; N]; N] {
        let mut a = m;
        let mut inv = [[0.0; N]; N];
        for (i, row) in inv.iter_mut().enumerate() {
            row[i] = 1.0;
        }
        for c in 0..N {
            let p = (c..N)
                .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
                .unwrap();
            a.swap(c, p);
            inv.swap(c, p);
            let d = a[c][c];
            for j in 0..N {
                a[c][j] /= d;
                inv[c][j] /= d;
            }
            for r in 0..N {
                if r != c {
                    let f = a[r][c];
                    for j in 0..N {
                        a[r][j] -= f * a[c][j];
                        inv[r][j] -= f * inv[c][j];
                    }
                }
            }
        }
        inv
    }

    /// A filter whose state has every entry of its covariance correlated (x with y as well,
    /// which the filter's own motion model never produces but a correct update must handle).
    fn correlated(gate: Option<f32>) -> KalmanFilter {
        let mut cfg = KfConfig {
            meas_sigma: 0.2,
            ..KfConfig::default()
        };
        cfg.gate.reinit_sigmas = gate;
        let mut kf = KalmanFilter::new(cfg, Room::default()).unwrap();
        // P = A Aᵀ + 0.05 I: symmetric positive definite with no zero entry.
        let a: M4 = [
            [0.6, 0.3, 0.2, -0.1],
            [-0.2, 0.5, 0.1, 0.3],
            [0.4, -0.3, 0.7, 0.2],
            [0.1, 0.2, -0.4, 0.6],
        ];
        let mut p = mul(&a, &transpose(&a));
        for (i, row) in p.iter_mut().enumerate() {
            row[i] += 0.05;
        }
        kf.p = p;
        kf.x = [0.4, -0.7, 0.3, 0.2];
        kf
    }

    /// The correction equals the information form P⁺ = (P⁻¹ + Hᵀ R⁻¹ H)⁻¹,
    /// x⁺ = x + P⁺ Hᵀ R⁻¹ (z - H x), computed by a general inverse.
    #[test]
    fn correction_matches_the_information_form_on_a_correlated_covariance() {
        let mut kf = correlated(None);
        let (x0, p0) = (kf.x, kf.p);
        let z = [0.9f32, -0.2];
        assert!(kf.correct(z));
        let r = (0.2f32 as f64).powi(2);
        let mut info = inverse(p0);
        info[0][0] += 1.0 / r;
        info[1][1] += 1.0 / r;
        let post = inverse(info);
        let y = [z[0] as f64 - x0[0], z[1] as f64 - x0[1]];
        for i in 0..4 {
            let want_x = x0[i] + (post[i][0] * y[0] + post[i][1] * y[1]) / r;
            assert!(
                (kf.x[i] - want_x).abs() < 1e-12,
                "x[{i}] {} vs {want_x}",
                kf.x[i]
            );
            for (j, want) in post[i].iter().enumerate() {
                assert!(
                    (kf.p[i][j] - want).abs() < 1e-12,
                    "P[{i}][{j}] {} vs {want}",
                    kf.p[i][j]
                );
            }
        }
        // The measurement moved both coordinates and, through the correlations, both
        // velocities: an update that dropped the cross terms would differ above.
        assert!((kf.x[2] - x0[2]).abs() > 0.01 && (kf.x[3] - x0[3]).abs() > 0.01);
    }

    /// The gate compares the Mahalanobis distance of the innovation, yᵀ S⁻¹ y with the full
    /// (correlated) S, against g²: 1 % inside is accepted, 1 % outside rejected and leaves
    /// the state untouched; a NaN distance is rejected.
    #[test]
    fn the_gate_uses_the_full_innovation_covariance() {
        let g = 3.0f32;
        let base = correlated(Some(g));
        let r = (0.2f32 as f64).powi(2);
        let s = [
            [base.p[0][0] + r, base.p[0][1]],
            [base.p[1][0], base.p[1][1] + r],
        ];
        let si = inverse(s);
        // A direction along which the cross terms matter: y = (1, 1) / √2.
        let u = [std::f64::consts::FRAC_1_SQRT_2; 2];
        let d2_unit =
            u[0] * (si[0][0] * u[0] + si[0][1] * u[1]) + u[1] * (si[1][0] * u[0] + si[1][1] * u[1]);
        // Without the cross terms the distance along u would differ by more than the 1 %
        // margins this test draws (here by 4 %).
        let diag_only = u[0] * u[0] * si[0][0] + u[1] * u[1] * si[1][1];
        assert!(
            (diag_only / d2_unit - 1.0).abs() > 0.03,
            "{diag_only} {d2_unit}"
        );
        for (scale, accepted) in [(0.99, true), (1.01, false)] {
            let len = (scale * (g as f64).powi(2) / d2_unit).sqrt();
            let z = [
                (base.x[0] + len * u[0]) as f32,
                (base.x[1] + len * u[1]) as f32,
            ];
            let mut kf = correlated(Some(g));
            assert_eq!(kf.correct(z), accepted, "scale {scale}");
            assert_eq!(kf.x == base.x, !accepted, "scale {scale}");
        }
        let mut kf = correlated(Some(g));
        assert!(!kf.correct([f32::NAN, 0.0]));
        assert_eq!(kf.x, base.x);
        // Without a gate every finite innovation is taken.
        let mut kf = correlated(None);
        assert!(kf.correct([3.0, 3.0]));
    }

    #[test]
    fn invalid_inputs() {
        let cfg = KfConfig {
            meas_sigma: f32::NAN,
            ..KfConfig::default()
        };
        assert_eq!(
            KalmanFilter::new(cfg, Room::default()).unwrap_err().field(),
            Some("meas_sigma")
        );
        let mut cfg = KfConfig::default();
        cfg.init.pos_sigma = 0.0;
        assert_eq!(
            KalmanFilter::new(cfg, Room::default()).unwrap_err().field(),
            Some("init.pos_sigma")
        );
        let mut kf = KalmanFilter::new(KfConfig::default(), Room::default()).unwrap();
        assert_eq!(
            kf.step(&FrameInput::detection(-1.0, None)),
            Err(TrackError::InvalidTimeStep(-1.0))
        );
        assert_eq!(
            kf.step(&FrameInput::detection(0.03, Some([f32::INFINITY, 0.0])))
                .unwrap(),
            Update::Rejected
        );
        assert_eq!(
            kf.step(&FrameInput::detection(0.03, Some([9.0, 0.0])))
                .unwrap(),
            Update::Rejected
        );
        assert!(!kf.is_locked());
        assert_eq!(kf.stats().rejected, 2);
        kf.step(&FrameInput::detection(0.03, Some([1.0, 1.0])))
            .unwrap();
        assert!(kf.is_locked());
        kf.reset(3);
        assert!(!kf.is_locked() && kf.stats() == FilterStats::default());
        // The prior: the room's centre, variance h²/3 per axis.
        let e = kf.estimate();
        assert_eq!(e.position(), [0.0, 0.0]);
        assert!((e.cov[0][0] - 4.0 / 3.0).abs() < 1e-6);
    }
}
