//! The motion model shared by every filter: constant velocity driven by white acceleration
//! noise, optionally with the velocity relaxing toward zero (an Ornstein–Uhlenbeck velocity).
//!
//! Why damping: the env's walker turns by a heading random walk of 1 rad/√s, so its velocity
//! decorrelates as `exp(-t σ²/2)`, a time constant of 2 s; a filter that keeps the last
//! velocity forever walks out of the room during the multi-second gaps in which no sensor
//! sees the person.

/// The discretised motion model for one step of `dt` seconds, per axis:
/// `x' = x + cx v + k Δv`, `v' = cv v + Δv`, `Δv ~ N(0, qvv)`; and the exact process-noise
/// covariance entries (`qxx`, `qxv`, `qvv`) the Kalman filter uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// Velocity-to-position gain (s): `dt`, or `τ(1 - e^{-dt/τ})` with damping.
    pub cx: f32,
    /// Velocity retention: 1, or `e^{-dt/τ}`.
    pub cv: f32,
    /// Position noise variance (m²).
    pub qxx: f32,
    /// Position–velocity noise covariance (m²/s).
    pub qxv: f32,
    /// Velocity noise variance (m²/s²).
    pub qvv: f32,
}

impl Motion {
    /// The model for a step of `dt` s with acceleration noise of spectral density
    /// `accel_sigma²` (m²/s³) and velocity damping time constant `tau` (s, `None` = none).
    pub fn new(dt: f32, accel_sigma: f32, tau: Option<f32>) -> Self {
        let dt = dt as f64;
        let q = (accel_sigma as f64).powi(2);
        let (cx, cv, qxx, qxv, qvv) = match tau {
            None => (dt, 1.0, q * dt.powi(3) / 3.0, q * dt * dt / 2.0, q * dt),
            Some(tau) => {
                let tau = tau as f64;
                let a = 1.0 / tau;
                let e = (-a * dt).exp();
                let one_e = -(-a * dt).exp_m1();
                // The closed form cancels catastrophically when dt << tau; there the series
                // q dt³/3 (1 - 3a dt/4) is exact to O((a dt)²).
                let qxx = if a * dt < 1e-3 {
                    q * dt.powi(3) / 3.0 * (1.0 - 0.75 * a * dt)
                } else {
                    q / (a * a) * (dt - 2.0 * one_e / a + (1.0 - e * e) / (2.0 * a))
                };
                (
                    tau * one_e,
                    e,
                    qxx,
                    q / (2.0 * a * a) * one_e * one_e,
                    q / (2.0 * a) * (1.0 - e * e),
                )
            }
        };
        Motion {
            cx: cx as f32,
            cv: cv as f32,
            qxx: qxx.max(0.0) as f32,
            qxv: qxv as f32,
            qvv: qvv.max(0.0) as f32,
        }
    }

    /// Standard deviation of the velocity increment (m/s).
    pub fn sv(&self) -> f32 {
        self.qvv.sqrt()
    }

    /// Gain from the velocity increment to the position increment (s): `qxv / qvv`, so that a
    /// particle's (Δx, Δv) has the right correlation (the small conditional position variance
    /// `qxx - qxv²/qvv`, about `q dt³/12`, is dropped: 1.5 mm at 30 ms).
    pub fn k(&self) -> f32 {
        if self.qvv > 0.0 {
            self.qxv / self.qvv
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn damping_tends_to_constant_velocity_for_long_tau() {
        let a = Motion::new(0.03, 0.7, None);
        let b = Motion::new(0.03, 0.7, Some(1e6));
        for (u, v) in [
            (a.cx, b.cx),
            (a.cv, b.cv),
            (a.qxx, b.qxx),
            (a.qxv, b.qxv),
            (a.qvv, b.qvv),
        ] {
            assert!((u - v).abs() <= 1e-4 * u.abs().max(1e-9), "{a:?} vs {b:?}");
        }
        // Stationary velocity variance q τ / 2 for a long step.
        let c = Motion::new(100.0, 1.0, Some(2.0));
        assert!((c.qvv - 1.0).abs() < 1e-4 && c.cv < 1e-6, "{c:?}");
        assert!((a.k() - 0.015).abs() < 1e-6);
    }
}
