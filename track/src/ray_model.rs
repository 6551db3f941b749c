//! The measurement model of the ray filter: how likely a set of raw ToF readings is if the
//! person (a vertical capsule of known radius and height) stands at a floor point.
//!
//! Geometry. Each reading is one sensor's nearest return inside its cone. Rays run close to
//! horizontal and the capsule is vertical, so the model works in the floor plane: the cone
//! becomes a wedge around the centre ray's horizontal direction (half-angle widened by
//! `1 / cos(elevation)`), and the expected range is the distance from the sensor to the nearest
//! capsule point inside the wedge (`D - r` when the capsule's centre is inside the wedge,
//! the edge ray's hit otherwise), converted back to a 3-D range along the centre ray's
//! elevation. A capsule beside the wedge gets a lateral miss distance instead of a range.
//! Modelling the cone matters: with a 25° cone the nearest return often comes from an edge
//! ray, and a centre-ray-only model would place the person on the centre line.
//!
//! Beam model (Thrun et al., *Probabilistic Robotics*, 6.3), per reading at distance `d`:
//! - `Human`: Gaussian in `d` around the expected range (sensor noise plus a model-error
//!   floor), times a Gaussian in the lateral miss, plus a uniform outlier floor. Because the
//!   expected range already accounts for the body radius, the estimate is not pulled to the
//!   body surface the way averaging hit points is.
//! - `NoReturn`, `Static`, `Robot`: the person is not in the cone before `d`: a particle whose
//!   capsule the cone would reach earlier (and at a visible height) keeps only the miss
//!   probability `1 - hit_prob`.
//! - `Dropout`: no evidence. Rays steeper than about 78° from horizontal are skipped too: in the
//!   floor plane their wedge degenerates, and they see at most the person's head or feet.

use insideout_env::{HumanConfig, Label, Reading, TofConfig};
use serde::{Deserialize, Serialize};

use crate::error::{TrackError, check_positive};
use crate::fast_math;
use crate::particles::Likelihood;

/// Parameters of the ray beam model. Defaults: the env's default person and sensors.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RayModel {
    /// Body (capsule) radius (m). Default 0.2.
    pub body_radius: f32,
    /// Body height, floor to top (m). Default 1.75.
    pub body_height: f32,
    /// Half of the sensor's field of view (rad). Default 12.5° (VL53L0X: 25° full).
    pub cone_half_angle: f32,
    /// Sensor range (m); also the outlier floor's support. Default 2.0.
    pub max_range: f32,
    /// Range standard deviation floor (m). Default 0.05: the sensor's 5 mm plus the cone's
    /// discrete rays, tilted rays and the capsule's rounded ends, which the wedge model
    /// ignores; errors that repeat from frame to frame, so a tight value makes the filter
    /// overconfident (on the env, 0.02 covered the truth 38% of the time, 0.05 70%).
    pub range_sigma_abs: f32,
    /// Range standard deviation proportional to the range. Default 0.015 (the sensor's 1.5%).
    pub range_sigma_rel: f32,
    /// Standard deviation of how far outside the wedge a capsule can still return (m).
    /// Default 0.05 (the rays sample the cone, so its edge is not sharp).
    pub lateral_sigma: f32,
    /// Probability that a `Human` reading is not explained by the geometry. Default 0.02.
    pub outlier_prob: f32,
    /// Probability that a capsule inside the cone, nearer than the return, would have produced
    /// the return. Default 0.6: the 9 sampled rays leave gaps at the cone's rim, and a lower
    /// value keeps negative evidence from overruling the motion model.
    pub hit_prob: f32,
}

impl Default for RayModel {
    fn default() -> Self {
        RayModel {
            body_radius: 0.2,
            body_height: 1.75,
            cone_half_angle: 12.5f32.to_radians(),
            max_range: 2.0,
            range_sigma_abs: 0.05,
            range_sigma_rel: 0.015,
            lateral_sigma: 0.05,
            outlier_prob: 0.02,
            hit_prob: 0.6,
        }
    }
}

/// Smallest horizontal fraction of a centre ray (cos of its elevation) the model uses.
const MIN_HORIZONTAL: f32 = 0.2;

/// One reading prepared for the particle loops.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Beam {
    o: [f32; 3],
    /// Unit horizontal direction of the centre ray.
    u: [f32; 2],
    /// 1 / (horizontal fraction of the centre ray).
    inv_h: f32,
    /// Vertical component of the unit centre ray.
    dz: f32,
    /// Sine and cosine of the wedge half-angle in the floor plane.
    sin_w: f32,
    cos_w: f32,
    d: f32,
    sigma: f32,
    human: bool,
    /// Floor-plane box (xmin, xmax, ymin, ymax) outside which this beam cannot affect a
    /// particle (negative beams only).
    reach: [f32; 4],
}

impl RayModel {
    /// The model for the env's person and sensors (radius, height, field of view, range and
    /// range noise taken from the configs; the model-error terms keep their defaults).
    pub fn for_env(human: &HumanConfig, tof: &TofConfig) -> Self {
        let d = RayModel::default();
        RayModel {
            body_radius: human.radius,
            body_height: human.height,
            cone_half_angle: 0.5 * tof.fov,
            max_range: tof.max_range,
            range_sigma_abs: d.range_sigma_abs.max(tof.noise_abs),
            range_sigma_rel: tof.noise_rel,
            ..d
        }
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), TrackError> {
        check_positive("body_radius", self.body_radius, false)?;
        check_positive("body_height", self.body_height, false)?;
        check_positive("cone_half_angle", self.cone_half_angle, true)?;
        if self.cone_half_angle >= std::f32::consts::FRAC_PI_2 {
            return Err(TrackError::config("cone_half_angle", "must be below π/2"));
        }
        check_positive("max_range", self.max_range, false)?;
        check_positive("range_sigma_abs", self.range_sigma_abs, false)?;
        check_positive("range_sigma_rel", self.range_sigma_rel, true)?;
        check_positive("lateral_sigma", self.lateral_sigma, false)?;
        for (f, v) in [
            ("outlier_prob", self.outlier_prob),
            ("hit_prob", self.hit_prob),
        ] {
            if !(v > 0.0 && v < 1.0) {
                return Err(TrackError::config(f, format!("must be in (0, 1), got {v}")));
            }
        }
        Ok(())
    }

    fn beam(&self, r: &Reading) -> Option<Beam> {
        let human = match r.label {
            Label::Human => true,
            Label::NoReturn | Label::Static | Label::Robot => false,
            Label::Dropout => return None,
        };
        let [dx, dy, dz] = r.direction;
        let h = dx.hypot(dy);
        if h.is_nan()
            || h < MIN_HORIZONTAL
            || !r.distance.is_finite()
            || !r.origin.iter().all(|v| v.is_finite())
        {
            return None;
        }
        let u = [dx / h, dy / h];
        let sin_w = (self.cone_half_angle.sin() / h).min(1.0);
        let cos_w = (1.0 - sin_w * sin_w).sqrt();
        let d = r.distance.clamp(0.0, self.max_range);
        let sigma = self.range_sigma_abs.hypot(self.range_sigma_rel * d);
        // Box around the wedge out to the return's horizontal reach, grown by the body and
        // three lateral sigmas.
        let l = d * h;
        let e1 = [u[0] * cos_w - u[1] * sin_w, u[0] * sin_w + u[1] * cos_w];
        let e2 = [u[0] * cos_w + u[1] * sin_w, -u[0] * sin_w + u[1] * cos_w];
        let pts = [
            [0.0, 0.0],
            [l * e1[0], l * e1[1]],
            [l * e2[0], l * e2[1]],
            [l * u[0], l * u[1]],
        ];
        let grow = self.body_radius + 3.0 * self.lateral_sigma;
        let mut reach = [
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::INFINITY,
            f32::NEG_INFINITY,
        ];
        for p in pts {
            reach[0] = reach[0].min(r.origin[0] + p[0] - grow);
            reach[1] = reach[1].max(r.origin[0] + p[0] + grow);
            reach[2] = reach[2].min(r.origin[1] + p[1] - grow);
            reach[3] = reach[3].max(r.origin[1] + p[1] + grow);
        }
        Some(Beam {
            o: r.origin,
            u,
            inv_h: 1.0 / h,
            dz,
            sin_w,
            cos_w,
            d,
            sigma,
            human,
            reach,
        })
    }

    /// Expected 3-D range (m) of the reading's nearest return from a person centred at `(x, y)`,
    /// and how far (m) the capsule lies outside the cone (0 when the cone reaches it). With a
    /// positive miss the range is that of the cone edge's closest approach.
    pub fn expected_range(&self, r: &Reading, x: f32, y: f32) -> Option<(f32, f32)> {
        let b = self.beam(r)?;
        Some(self.geometry(&b, x, y))
    }

    #[inline(always)]
    fn geometry(&self, b: &Beam, x: f32, y: f32) -> (f32, f32) {
        let rad = self.body_radius;
        let (wx, wy) = (x - b.o[0], y - b.o[1]);
        let s = wx * b.u[0] + wy * b.u[1];
        let l = (wx * b.u[1] - wy * b.u[0]).abs();
        let dist = (wx * wx + wy * wy).sqrt();
        let inside = l * b.cos_w <= s * b.sin_w;
        let a = s * b.cos_w + l * b.sin_w;
        let off = (l * b.cos_w - s * b.sin_w).abs();
        // Behind the sensor the closest approach is the origin itself.
        let off = if a < 0.0 { dist } else { off };
        let miss = if inside { 0.0 } else { (off - rad).max(0.0) };
        let chord = (rad * rad - off * off).max(0.0).sqrt();
        let t_edge = (a - chord).max(0.0);
        let t_h = if inside {
            (dist - rad).max(0.0)
        } else {
            t_edge
        };
        (t_h * b.inv_h, miss)
    }

    /// `(ln p, gate)` of one beam for a person at `(x, y)`; `gate` is the Gaussian exponent
    /// of a `Human` beam (0 for the others).
    #[inline(always)]
    fn beam_log_likelihood(&self, b: &Beam, x: f32, y: f32) -> (f32, f32) {
        let (t, miss) = self.geometry(b, x, y);
        let zl = miss / self.lateral_sigma;
        if b.human {
            let zr = (b.d - t) / b.sigma;
            let g = -0.5 * (zr * zr + zl * zl);
            let peak = (1.0 - self.outlier_prob) / (b.sigma * (2.0 * std::f32::consts::PI).sqrt());
            let floor = self.outlier_prob / self.max_range;
            (fast_math::ln(peak * fast_math::exp(g) + floor), g)
        } else {
            let zc = b.o[2] + t * b.dz;
            let slack = t * self.cone_half_angle.sin();
            let visible = zc - slack <= self.body_height && zc + slack >= 0.0;
            let ramp = ((b.d - b.sigma - t) / (2.0 * b.sigma)).clamp(0.0, 1.0);
            let p = self.hit_prob * fast_math::exp(-0.5 * zl * zl) * ramp;
            let p = if visible { p } else { 0.0 };
            (fast_math::ln(1.0 - p), 0.0)
        }
    }

    /// `ln p(readings | person at (x, y))` up to a constant (the same for every position).
    pub fn log_likelihood(&self, readings: &[Reading], x: f32, y: f32) -> f32 {
        readings
            .iter()
            .filter_map(|r| self.beam(r))
            .map(|b| self.beam_log_likelihood(&b, x, y).0)
            .sum()
    }

    /// The person's centre implied by the `Human` readings: each return's floor point pushed
    /// one body radius further along its ray, averaged. `None` without a usable human return.
    pub fn human_centre(&self, readings: &[Reading]) -> Option<[f32; 2]> {
        let (mut sx, mut sy, mut n) = (0.0, 0.0, 0);
        for b in readings
            .iter()
            .filter(|r| r.is_human())
            .filter_map(|r| self.beam(r))
        {
            let reach = b.d / b.inv_h + self.body_radius;
            sx += b.o[0] + reach * b.u[0];
            sy += b.o[1] + reach * b.u[1];
            n += 1;
        }
        (n > 0).then(|| [sx / n as f32, sy / n as f32])
    }

    pub(crate) fn prepare(&self, readings: &[Reading]) -> Beams {
        let beams: Vec<Beam> = readings.iter().filter_map(|r| self.beam(r)).collect();
        let humans = beams.iter().filter(|b| b.human).count();
        Beams {
            model: *self,
            beams,
            humans,
        }
    }
}

/// A step's readings prepared for the particle loops.
pub(crate) struct Beams {
    model: RayModel,
    beams: Vec<Beam>,
    /// How many beams are `Human`.
    pub humans: usize,
}

impl Beams {
    /// Whether any beam carries evidence.
    pub fn is_empty(&self) -> bool {
        self.beams.is_empty()
    }
}

impl Likelihood for Beams {
    /// Gate statistic: the sum of the `Human` beams' Gaussian exponents (0 without any).
    fn add(&self, x: &[f32], y: &[f32], logw: &mut [f32]) -> f32 {
        let n = x.len();
        let mut bb = [
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::INFINITY,
            f32::NEG_INFINITY,
        ];
        for i in 0..n {
            bb[0] = bb[0].min(x[i]);
            bb[1] = bb[1].max(x[i]);
            bb[2] = bb[2].min(y[i]);
            bb[3] = bb[3].max(y[i]);
        }
        let mut gate = if self.humans > 0 {
            vec![0.0f32; n]
        } else {
            Vec::new()
        };
        for b in &self.beams {
            if b.human {
                for i in 0..n {
                    let (l, g) = self.model.beam_log_likelihood(b, x[i], y[i]);
                    logw[i] += l;
                    gate[i] += g;
                }
            } else {
                let r = &b.reach;
                if r[1] < bb[0] || r[0] > bb[1] || r[3] < bb[2] || r[2] > bb[3] {
                    continue;
                }
                for i in 0..n {
                    logw[i] += self.model.beam_log_likelihood(b, x[i], y[i]).0;
                }
            }
        }
        gate.iter().fold(
            if self.humans > 0 {
                f32::NEG_INFINITY
            } else {
                0.0
            },
            |a, &g| a.max(g),
        )
    }
}
