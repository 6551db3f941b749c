//! The measurement model of the ray filter: how likely a set of raw ToF readings is if the
//! person (a vertical capsule of known radius and height) stands at a floor point.
//!
//! Geometry. Each reading is one sensor's nearest return inside its cone, and the env samples
//! each cone with a fixed pattern of rays (9 in a sunflower, [`cone_rays`]). Given whole rings
//! of readings (as the env emits them) the model recovers each ring's axis from neighbouring
//! sensors' centre rays, rebuilds the pattern and casts its exact rays against the body's
//! vertical cylinder: the expected range is the nearest ray's hit, and a capsule that no ray
//! meets gets the floor-plane distance to the nearest ray as a lateral miss. This matters:
//! with a 25° cone the return usually comes from an off-axis ray, and on the env the exact
//! rays halved the ray filter's error (0.079 -> 0.043 m on frames with returns) against the
//! fallback below.
//!
//! Fallback (single readings, or `rays_per_sensor = 0`): a floor-plane wedge. Rays run close
//! to horizontal and the capsule is vertical, so the cone becomes a wedge around the centre
//! ray's horizontal direction (half-angle widened by `1 / cos(elevation)`), and the expected
//! range is the distance from the sensor to the nearest capsule point inside the wedge (`D - r`
//! when the capsule's centre is inside the wedge, the edge ray's hit otherwise), converted back
//! to a 3-D range along the centre ray's elevation. A capsule beside the wedge gets a lateral
//! miss distance instead of a range.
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
    /// Range standard deviation floor (m). Default 0.03: the sensor's 5 mm plus what the
    /// model leaves out (the capsule's rounded ends; with the wedge model also the cone's
    /// discrete rays), errors that repeat from frame to frame, so a tight value makes the
    /// filter overconfident. End to end (`insideout paper --episodes 20`, exact rays, turn
    /// position noise 0.1) 0.03 gave RMSE 0.047 m on frames with returns and a 95% region
    /// holding the truth 98.7% of the time (0.04 with position noise 0.15: 0.051 m, 99.2%);
    /// with the wedge model 0.05 held it only 70% of the time and 0.07 94%.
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
    /// Rays each sensor samples its cone with, in the env's sunflower pattern (ray 0 on the
    /// axis; see [`cone_rays`]). With more than one, and readings given whole rings of
    /// `sensors_per_ring` (ring-major, as the env emits them), the model casts those exact
    /// rays against the capsule instead of the floor-plane wedge: the nearest return is the
    /// nearest of the rays' hits, and a cone that saw nothing says exactly where the body
    /// cannot be. 0 = the wedge model. Default 9 (the env's).
    #[serde(default)]
    pub rays_per_sensor: usize,
    /// Sensors per ring, needed to recover each ring's axis (the pattern's reference
    /// direction) from consecutive readings' centre rays. Default 16.
    #[serde(default)]
    pub sensors_per_ring: usize,
}

/// Most rays per sensor the exact cone model takes.
pub const MAX_CONE_RAYS: usize = 16;

/// The env's sunflower cone pattern: `n` unit rays within `half` (rad) of `axis`; ray 0 on the
/// axis, ray `k` at polar angle `half·sqrt(k/(n-1))` and azimuth `k` golden angles measured
/// from `up` (the ring's axis) in the plane normal to `axis`. Mirrors
/// through [`insideout_env::tof::cone_directions`], the env's own pattern.
pub fn cone_rays(axis: [f32; 3], up: [f32; 3], half: f32, n: usize) -> Vec<[f32; 3]> {
    use insideout_env::rapier3d::prelude::Vector;
    insideout_env::tof::cone_directions(Vector::from(axis), Vector::from(up), half, n)
        .into_iter()
        .map(|v| v.to_array())
        .collect()
}

fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// One cone ray prepared for the capsule test in the floor plane.
#[derive(Clone, Copy, Debug, Default)]
struct ConeRay {
    /// Horizontal part of the unit ray.
    d: [f32; 2],
    /// 1 / |horizontal part|².
    inv_a: f32,
    dz: f32,
}

impl Default for RayModel {
    fn default() -> Self {
        RayModel {
            body_radius: 0.2,
            body_height: 1.75,
            cone_half_angle: 12.5f32.to_radians(),
            max_range: 2.0,
            range_sigma_abs: 0.03,
            range_sigma_rel: 0.015,
            lateral_sigma: 0.05,
            outlier_prob: 0.02,
            hit_prob: 0.6,
            rays_per_sensor: 9,
            sensors_per_ring: 16,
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
    /// The exact cone rays (`n_rays` of them; 0 = wedge model).
    rays: [ConeRay; MAX_CONE_RAYS],
    n_rays: usize,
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
            rays_per_sensor: tof.rays_per_sensor.min(MAX_CONE_RAYS),
            sensors_per_ring: tof.sensors_per_ring,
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
        if self.rays_per_sensor > MAX_CONE_RAYS {
            return Err(TrackError::config(
                "rays_per_sensor",
                format!("at most {MAX_CONE_RAYS}, got {}", self.rays_per_sensor),
            ));
        }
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

    fn beam(&self, r: &Reading, up: Option<[f32; 3]>) -> Option<Beam> {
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
        let mut rays = [ConeRay::default(); MAX_CONE_RAYS];
        let mut n_rays = 0;
        if let Some(up) = up
            && self.rays_per_sensor > 1
        {
            for (k, c) in cone_rays(r.direction, up, self.cone_half_angle, self.rays_per_sensor)
                .into_iter()
                .enumerate()
            {
                let a = c[0] * c[0] + c[1] * c[1];
                // A ray (nearly) vertical cannot meet a vertical body at a usable range.
                rays[k] = ConeRay {
                    d: [c[0], c[1]],
                    inv_a: if a > 1e-6 { 1.0 / a } else { 0.0 },
                    dz: c[2],
                };
            }
            n_rays = self.rays_per_sensor;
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
            rays,
            n_rays,
        })
    }

    /// The ring axis of each reading (the cone pattern's reference) when the readings come as
    /// whole rings, ring-major: the normal of consecutive sensors' centre rays, oriented as the
    /// env's ring basis (`u1 = axis × u0`, so `d_s × d_{s+1}` points along the axis).
    fn ring_axes(&self, readings: &[Reading]) -> Vec<Option<[f32; 3]>> {
        let spr = self.sensors_per_ring;
        if self.rays_per_sensor <= 1 || spr < 3 || !readings.len().is_multiple_of(spr) {
            return vec![None; readings.len()];
        }
        (0..readings.len())
            .map(|i| {
                let next = i - i % spr + (i % spr + 1) % spr;
                let c = cross(readings[i].direction, readings[next].direction);
                let l = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
                (l.is_finite() && l > 1e-3).then(|| [c[0] / l, c[1] / l, c[2] / l])
            })
            .collect()
    }

    /// Expected 3-D range (m) of the reading's nearest return from a person centred at `(x, y)`,
    /// and how far (m) the capsule lies outside the cone (0 when the cone reaches it). With a
    /// positive miss the range is that of the cone edge's closest approach.
    ///
    /// A single reading carries no ring context, so this is the floor-plane wedge model.
    pub fn expected_range(&self, r: &Reading, x: f32, y: f32) -> Option<(f32, f32)> {
        let b = self.beam(r, None)?;
        Some(self.geometry(&b, x, y))
    }

    /// The exact cone's `(range, miss)` for every particle of a chunk, into `t` and `miss`
    /// (`ts` is scratch): each ray against the body's vertical cylinder (capsule ends ignored:
    /// they matter only for rays grazing the head or feet). A ray passing above the head or
    /// below the floor there carries no information. When some ray hits, the range is the
    /// nearest hit and the miss 0; otherwise the miss is how far, in the floor plane, the body
    /// lies from the nearest ray, and the range is where that ray passes it, as in the wedge
    /// model.
    fn geometry_rays(
        &self,
        b: &Beam,
        x: &[f32],
        y: &[f32],
        t: &mut [f32],
        miss: &mut [f32],
        ts: &mut [f32],
    ) {
        let n = x
            .len()
            .min(y.len())
            .min(t.len())
            .min(miss.len())
            .min(ts.len());
        let (x, y) = (&x[..n], &y[..n]);
        let (t, miss, ts) = (&mut t[..n], &mut miss[..n], &mut ts[..n]);
        let rad = self.body_radius;
        let r2 = rad * rad;
        let top = self.body_height;
        t.fill(f32::INFINITY);
        miss.fill(f32::INFINITY);
        ts.fill(f32::INFINITY);
        for ray in &b.rays[..b.n_rays] {
            for i in 0..n {
                let (wx, wy) = (x[i] - b.o[0], y[i] - b.o[1]);
                let proj = ray.d[0] * wx + ray.d[1] * wy;
                // Closest approach along the 3-D ray (s) and squared floor-plane distance.
                let s = proj * ray.inv_a;
                let w2 = wx * wx + wy * wy;
                let perp2 = (w2 - proj * s).max(0.0);
                let ahead = s > 0.0;
                let through = perp2 <= r2;
                let th = s - ((r2 - perp2).max(0.0) * ray.inv_a).sqrt();
                let at = if through { th } else { s };
                let z = b.o[2] + at * ray.dz;
                let zok = z >= 0.0 && z <= top;
                let hit = ahead && through && th >= 0.0 && zok;
                let tk = if hit { th } else { f32::INFINITY };
                let gap = if ahead { perp2.sqrt() } else { w2.sqrt() } - rad;
                let mk = if hit {
                    0.0
                } else if zok && ahead {
                    gap.max(0.0)
                } else {
                    f32::INFINITY
                };
                t[i] = if tk < t[i] { tk } else { t[i] };
                let better = mk < miss[i];
                miss[i] = if better { mk } else { miss[i] };
                ts[i] = if better { s.max(0.0) } else { ts[i] };
            }
        }
        for i in 0..n {
            let any = t[i] < f32::INFINITY;
            miss[i] = if any { 0.0 } else { miss[i] };
            t[i] = if any { t[i] } else { ts[i] };
        }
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

    /// `(ln p, gate)` of one beam for a person whose capsule the beam's cone would meet at
    /// range `t` (m) after a floor-plane miss of `miss` (m); `gate` is the Gaussian exponent
    /// of a `Human` beam (0 for the others).
    #[inline(always)]
    fn beam_log_likelihood(&self, b: &Beam, t: f32, miss: f32) -> (f32, f32) {
        let zl = miss / self.lateral_sigma;
        if b.human {
            let zr = (b.d - t) / b.sigma;
            let g = -0.5 * (zr * zr + zl * zl);
            let peak = (1.0 - self.outlier_prob) / (b.sigma * (2.0 * std::f32::consts::PI).sqrt());
            let floor = self.outlier_prob / self.max_range;
            (fast_math::ln(peak * fast_math::exp(g) + floor), g)
        } else {
            // The exact rays test the body's height themselves; the wedge needs the check.
            let zc = b.o[2] + t * b.dz;
            let slack = t * self.cone_half_angle.sin();
            let visible = b.n_rays > 0 || (zc - slack <= self.body_height && zc + slack >= 0.0);
            let ramp = ((b.d - b.sigma - t) / (2.0 * b.sigma)).clamp(0.0, 1.0);
            let p = self.hit_prob * fast_math::exp(-0.5 * zl * zl) * ramp;
            let p = if visible { p } else { 0.0 };
            (fast_math::ln(1.0 - p), 0.0)
        }
    }

    /// `ln p(readings | person at (x, y))` up to a constant (the same for every position).
    pub fn log_likelihood(&self, readings: &[Reading], x: f32, y: f32) -> f32 {
        let mut l = [0.0f32];
        self.prepare(readings).add(&[x], &[y], &mut l);
        l[0]
    }

    /// The person's centre implied by the `Human` readings: each return's floor point pushed
    /// one body radius further along its ray, averaged. `None` without a usable human return.
    pub fn human_centre(&self, readings: &[Reading]) -> Option<[f32; 2]> {
        let (mut sx, mut sy, mut n) = (0.0, 0.0, 0);
        for b in readings
            .iter()
            .filter(|r| r.is_human())
            .filter_map(|r| self.beam(r, None))
        {
            let reach = b.d / b.inv_h + self.body_radius;
            sx += b.o[0] + reach * b.u[0];
            sy += b.o[1] + reach * b.u[1];
            n += 1;
        }
        (n > 0).then(|| [sx / n as f32, sy / n as f32])
    }

    pub(crate) fn prepare(&self, readings: &[Reading]) -> Beams {
        let axes = self.ring_axes(readings);
        let beams: Vec<Beam> = readings
            .iter()
            .zip(axes)
            .filter_map(|(r, up)| self.beam(r, up))
            .collect();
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
        let (mut t, mut miss, mut ts) = (vec![0.0f32; n], vec![0.0f32; n], vec![0.0f32; n]);
        let m = &self.model;
        for b in &self.beams {
            if !b.human {
                let r = &b.reach;
                if r[1] < bb[0] || r[0] > bb[1] || r[3] < bb[2] || r[2] > bb[3] {
                    continue;
                }
            }
            if b.n_rays > 0 {
                m.geometry_rays(b, x, y, &mut t, &mut miss, &mut ts);
            } else {
                for i in 0..n {
                    (t[i], miss[i]) = m.geometry(b, x[i], y[i]);
                }
            }
            if b.human {
                for i in 0..n {
                    let (l, g) = m.beam_log_likelihood(b, t[i], miss[i]);
                    logw[i] += l;
                    gate[i] += g;
                }
            } else {
                for i in 0..n {
                    logw[i] += m.beam_log_likelihood(b, t[i], miss[i]).0;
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
