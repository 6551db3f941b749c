//! The ray filter's measurement model: how likely a frame of raw ToF readings is if the person
//! (a vertical capsule) stands at a floor point with a given body radius. The geometry of one
//! cone is in [`crate::beam`]; this file holds the config ([`RayModelConfig`]: which cone
//! model, the body prior, the model-error terms), the [`RayModel`] built from it and the
//! sensor layout, and the per-frame [`RayLikelihood`].
//!
//! Each reading `i` is explained by entry `i` of the [`SensorLayout`] (a single-zone sensor, or
//! one zone of a multizone sensor): its cone's half-angle, range, calibrated bias and (for the
//! exact model) sampled ray pattern; its range noise is the sigma the reading reports
//! ([`Reading::sigma`], the layout's noise model when it reports none). Beam model (Thrun et al.,
//! *Probabilistic Robotics*, 6.3), per reading at distance `d`:
//! - `Human`: Gaussian in `d` around the expected range (the sensor's noise and a model-error
//!   floor in quadrature), times a Gaussian in the lateral miss, plus a uniform outlier floor.
//!   Because the expected range accounts for the body radius, the estimate is not pulled to
//!   the body surface the way averaging hit points is.
//! - `NoReturn`, `Static`, `Robot`: the person is not in the cone before `d`: a particle whose
//!   capsule the cone would reach earlier (and at a visible height) keeps only the miss
//!   probability `1 - hit_prob`.
//! - `Dropout`: no evidence, nor are near-vertical rays, non-finite readings, and human
//!   returns whose floor point lies beyond the gate's margin outside the room (a person inside
//!   the fence cannot have produced them).

use insideout_env::{Body, Label, Reading, Room, SensorLayout};
use serde::{Deserialize, Serialize};

use crate::beam::{Beam, ConeRay, Heights};
use crate::error::TrackError;
use crate::fast_math;
use crate::likelihood::{Likelihood, ParticleView};
use crate::validate::{check_open_unit, check_positive, path};

/// How the model samples a sensor's cone.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ConeModel {
    /// The simulator's ray pattern (the layout's `cone.rays` rays, [`insideout_env::Cone::pattern`],
    /// from each reading's `direction` and `up`): exact for the simulator, unavailable to a
    /// real single-zone sensor.
    Exact,
    /// The continuous cone as a floor-plane wedge: what a real sensor allows. The default.
    #[default]
    Wedge,
}

/// What the model assumes about the person's shape: an unknown radius within a range (the
/// filter estimates it per particle) and a height.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BodyPrior {
    /// Smallest body (capsule) radius (m), > 0. Default 0.15 (a slim adult).
    pub radius_min: f32,
    /// Largest body radius (m), in [radius_min, 1]. Default 0.25 (a broad adult, or one
    /// carrying something).
    pub radius_max: f32,
    /// Body height, floor to top (m), at least twice `radius_max`. Default 1.75.
    pub height: f32,
    /// Random-walk intensity of each particle's radius (m/√s), >= 0: lets the estimate
    /// follow a radius that changes (a person who picks something up). Default 0.
    pub radius_jitter: f32,
    /// Smallest spread of the particles' radii (m), >= 0, kept by the kernel that re-spreads
    /// the radius after every resampling (Liu–West: copies are pulled 5% toward the mean and
    /// jittered so the cloud's spread stays what it was), so resampling does not collapse the
    /// radius onto the few values that survived the first frames, nor does a gap forget it.
    /// Default 0.003.
    pub radius_spread_min: f32,
}

impl Default for BodyPrior {
    fn default() -> Self {
        BodyPrior {
            radius_min: 0.15,
            radius_max: 0.25,
            height: 1.75,
            radius_jitter: 0.0,
            radius_spread_min: 0.003,
        }
    }
}

impl BodyPrior {
    /// Checks the fields; `prefix` is this block's dotted path (`model.body`).
    pub fn validate(&self, prefix: &str) -> Result<(), TrackError> {
        check_positive(path(prefix, "radius_min"), self.radius_min, false)?;
        if !(self.radius_max.is_finite()
            && self.radius_max >= self.radius_min
            && self.radius_max <= 1.0)
        {
            return Err(TrackError::config(
                path(prefix, "radius_max"),
                format!(
                    "must be in [radius_min = {}, 1], got {}",
                    self.radius_min, self.radius_max
                ),
            ));
        }
        if !(self.height.is_finite() && self.height >= 2.0 * self.radius_max && self.height <= 3.0)
        {
            return Err(TrackError::config(
                path(prefix, "height"),
                format!(
                    "must be in [2 radius_max = {}, 3], got {}",
                    2.0 * self.radius_max,
                    self.height
                ),
            ));
        }
        check_positive(path(prefix, "radius_jitter"), self.radius_jitter, true)?;
        check_positive(
            path(prefix, "radius_spread_min"),
            self.radius_spread_min,
            true,
        )
    }

    /// A known body exactly: radius fixed at `body.radius`, its height.
    pub fn matched(self, body: &Body) -> Self {
        BodyPrior {
            radius_min: body.radius,
            radius_max: body.radius,
            height: body.height,
            radius_jitter: 0.0,
            radius_spread_min: 0.0,
        }
    }

    /// The middle of the radius range (m): the guess used before the readings say more.
    pub fn radius_mid(&self) -> f32 {
        0.5 * (self.radius_min + self.radius_max)
    }
}

/// Parameters of the ray beam model. `Default`: the continuous cone (what a real sensor
/// allows) with its calibration, for a person of unknown size (see the fields).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RayModelConfig {
    /// How the cone is sampled. Default [`ConeModel::Wedge`].
    pub cone: ConeModel,
    /// The person's shape.
    pub body: BodyPrior,
    /// Range standard deviation floor for what the model leaves out (m), > 0, added in
    /// quadrature to each sensor's own noise: the capsule's rounded ends and, with the wedge,
    /// the gap between a continuous cone and the nearest of the simulator's sampled rays —
    /// errors that repeat from frame to frame, so a tight value makes the filter
    /// overconfident. Default 0.13, the wedge's: with the body radius unknown its estimate
    /// reads low (a 0.25 m person as 0.20–0.21 m) and a tighter range turns that into a
    /// confident offset (see [`crate::RandomTurn::pos_sigma`] for what was measured; 0.08,
    /// the calibration for the simulator's own person, is no longer the default).
    /// [`crate::RayPfConfig::exact_cone`] uses 0.022.
    pub range_sigma: f32,
    /// Standard deviation of how far outside the cone a capsule can still return (m), > 0.
    /// Default 0.02 (the wedge's: its edge is the cone's; the exact model's rays leave gaps at
    /// the rim, so it uses 0.05).
    pub lateral_sigma: f32,
    /// The width of negative evidence's edge (m), positive: the scale of the logistic by which
    /// the chance that a cone would have seen the body rises across the cone's edge. A wide
    /// edge penalises bodies the cone narrowly missed, and broad ones more, which biases the
    /// radius estimate low; the exact rays are exact, so [`crate::RayPfConfig::exact_cone`]
    /// keeps the edge sharp (0.005). Default 0.02 (the wedge's).
    pub miss_sigma: f32,
    /// Probability that a `Human` reading is not explained by the geometry, in (0, 1). Default
    /// 0.02.
    pub outlier_prob: f32,
    /// Probability that a capsule inside the cone, nearer than the return, would have
    /// produced the return, in (0, 1). Default 0.6: the sampled rays leave gaps at the cone's
    /// rim, and a lower value keeps negative evidence from overruling the motion model.
    pub hit_prob: f32,
    /// How many independent readings a frame's `Human` zones count as at most (> 0): when more
    /// zones than this see the person, every zone term of the frame is weighted by
    /// `zone_budget / zones seeing the person` (an exponent on its likelihood); a single-zone
    /// reading always weighs 1. The zones of a multizone sensor look at one body surface
    /// through one lens, and what the model leaves out (the capsule's shape, a square zone
    /// taken as a round cone, the body-radius prior) errs the same way in neighbouring zones:
    /// counted as independent, a frame of dozens of zones makes the filter confident far
    /// beyond its accuracy, and more so the more zones see the person. Default 8
    /// ([`crate::RayPfConfig::exact_cone`]: 32), calibrated on validation episodes (reset seeds
    /// 1000–1002, 3 × 30 s, 8×8 rangers on the paper's rings, 4 and 8 per ring:
    /// `MZ_PER_RING=4 RAY_ZONE_BUDGET=8 cargo run --release -p insideout-track --example
    /// track_env -- 3 441`): the 95 % region held the truth 63.5 % of the time with every
    /// zone counted (4 per ring), 99.2–100 % with a budget of 3, 93.6–94.9 % with 12, and
    /// 97.6 % (4 per ring) and 98.7 % (8 per ring) with 8, which also tracks a little better
    /// than counting every zone (0.047 against 0.051 m on frames with input, 4 per ring).
    pub zone_budget: f32,
}

impl Default for RayModelConfig {
    fn default() -> Self {
        RayModelConfig {
            cone: ConeModel::Wedge,
            body: BodyPrior::default(),
            range_sigma: 0.13,
            lateral_sigma: 0.02,
            miss_sigma: 0.02,
            outlier_prob: 0.02,
            hit_prob: 0.6,
            zone_budget: 8.0,
        }
    }
}

impl RayModelConfig {
    /// Checks every field; `prefix` is this block's dotted path (`model`).
    pub fn validate(&self, prefix: &str) -> Result<(), TrackError> {
        self.body.validate(&path(prefix, "body"))?;
        check_positive(path(prefix, "range_sigma"), self.range_sigma, false)?;
        check_positive(path(prefix, "lateral_sigma"), self.lateral_sigma, false)?;
        check_positive(path(prefix, "miss_sigma"), self.miss_sigma, false)?;
        check_open_unit(path(prefix, "outlier_prob"), self.outlier_prob)?;
        check_open_unit(path(prefix, "hit_prob"), self.hit_prob)?;
        check_positive(path(prefix, "zone_budget"), self.zone_budget, false)
    }
}

/// Checks that every sensor's cone can be modelled; the error names
/// `layout.sensors[i].cone.<field>`.
fn validate_layout(layout: &SensorLayout) -> Result<(), TrackError> {
    for (i, s) in layout.sensors.iter().enumerate() {
        let f = |name: &str| format!("layout.sensors[{i}].cone.{name}");
        let c = &s.cone;
        if !(c.half_angle > 0.0 && c.half_angle < std::f32::consts::FRAC_PI_2) {
            return Err(TrackError::config(
                f("half_angle"),
                format!("must be in (0, π/2) rad, got {}", c.half_angle),
            ));
        }
        check_positive(f("max_range"), c.max_range, false)?;
        check_positive(f("noise_abs"), c.noise_abs, true)?;
        check_positive(f("noise_rel"), c.noise_rel, true)?;
        if c.rays == 0 {
            return Err(TrackError::config(f("rays"), "must be at least 1"));
        }
    }
    Ok(())
}

/// The beam model for one sensor layout.
#[derive(Clone, Debug)]
pub struct RayModel {
    cfg: RayModelConfig,
    layout: SensorLayout,
}

impl RayModel {
    /// The model of `cfg` for the sensors of `layout` (reading `i` comes from
    /// `layout.sensors[i]`).
    ///
    /// # Errors
    /// [`TrackError::InvalidConfig`] naming the first bad field (`model.…` or
    /// `layout.sensors[i].cone.…`).
    pub fn new(cfg: RayModelConfig, layout: &SensorLayout) -> Result<Self, TrackError> {
        cfg.validate("model")?;
        validate_layout(layout)?;
        Ok(RayModel {
            cfg,
            layout: layout.clone(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &RayModelConfig {
        &self.cfg
    }

    /// The sensor layout the readings are explained by.
    pub fn layout(&self) -> &SensorLayout {
        &self.layout
    }

    /// One frame's readings, each classed by `labels` (one per reading), prepared as a
    /// likelihood. `room` and `reject_margin` (m) drop person returns from outside the fence.
    /// An empty slice means no readings arrived (an empty likelihood).
    ///
    /// # Errors
    /// [`TrackError::ReadingCount`] when the readings are neither empty nor one per sensor, or
    /// the classes are not one per reading.
    pub fn likelihood(
        &self,
        readings: &[Reading],
        labels: &[Label],
        room: Option<(&Room, f32)>,
    ) -> Result<RayLikelihood, TrackError> {
        if !readings.is_empty() && readings.len() != self.layout.len() {
            return Err(TrackError::ReadingCount {
                expected: self.layout.len(),
                got: readings.len(),
            });
        }
        if labels.len() != readings.len() {
            return Err(TrackError::ReadingCount {
                expected: readings.len(),
                got: labels.len(),
            });
        }
        let exact = self.heights();
        // Beyond this a beam's lateral terms (Gaussian, logistic edge) are below 1%.
        let grow = self.cfg.body.radius_max + 3.0 * self.cfg.lateral_sigma.max(self.cfg.miss_sigma);
        let mut rays = Vec::new();
        let mut beams = Vec::with_capacity(readings.len());
        let (mut humans, mut zone_humans) = (0, 0);
        for ((r, &label), spec) in readings.iter().zip(labels).zip(&self.layout.sensors) {
            if label == Label::Human
                && let Some((room, margin)) = room
            {
                // Written so that a NaN point counts as outside.
                let inside = room.distance_outside([r.point[0], r.point[1]]) <= margin;
                if !inside {
                    continue;
                }
            }
            let Some(b) = Beam::new(r, label, &spec.cone, grow, exact, &mut rays) else {
                continue;
            };
            // The sensor's reported sigma for this reading (a zone's own); a reading without
            // one (0: hand-built) gets the layout's noise model.
            let reported = spec.cone.sigma_of(r.sigma, b.d);
            let sigma = self.cfg.range_sigma.hypot(reported);
            humans += b.human as usize;
            let zone = spec.cone.zone.is_some();
            zone_humans += (zone && b.human) as usize;
            beams.push(Scored {
                weight: 1.0,
                zone,
                inv_sigma: 1.0 / sigma,
                inv_sigma_d: b.d / sigma,
                peak: (1.0 - self.cfg.outlier_prob) / (sigma * (2.0 * std::f32::consts::PI).sqrt()),
                floor: self.cfg.outlier_prob / b.max_range,
                ramp_lo: b.d - sigma,
                inv_ramp: 0.5 / sigma,
                beam: b,
            });
        }
        if zone_humans as f32 > self.cfg.zone_budget {
            let w = self.cfg.zone_budget / zone_humans as f32;
            beams
                .iter_mut()
                .filter(|b| b.zone)
                .for_each(|b| b.weight = w);
        }
        Ok(RayLikelihood {
            cfg: self.cfg,
            beams,
            rays,
            humans,
        })
    }

    /// `ln p(readings | person of radius `radius` at (x, y))` up to a constant (the same for
    /// every position and radius).
    ///
    /// # Errors
    /// As [`RayModel::likelihood`].
    pub fn log_likelihood(
        &self,
        readings: &[Reading],
        labels: &[Label],
        x: f32,
        y: f32,
        radius: f32,
    ) -> Result<f32, TrackError> {
        let mut l = [0.0f32];
        let view = ParticleView {
            x: &[x],
            y: &[y],
            vx: &[0.0],
            vy: &[0.0],
            radius: &[radius],
        };
        self.likelihood(readings, labels, None)?.add(view, &mut l);
        Ok(l[0])
    }

    /// Expected 3-D range (m) of sensor `sensor`'s nearest return from a person of radius
    /// `radius` centred at `(x, y)`, and the capsule's signed lateral margin (m): how far it
    /// lies outside the cone, negative by how deep the cone reaches into it, by this model's
    /// cone. `None` when the reading carries no evidence
    /// or there is no such sensor.
    pub fn expected_range(
        &self,
        sensor: usize,
        reading: &Reading,
        x: f32,
        y: f32,
        radius: f32,
    ) -> Option<(f32, f32)> {
        let spec = self.layout.sensors.get(sensor)?;
        let mut rays = Vec::new();
        // The geometry of a return from the person, whatever the reading was classed.
        let b = Beam::new(
            reading,
            Label::Human,
            &spec.cone,
            0.0,
            self.heights(),
            &mut rays,
        )?;
        if !b.exact {
            return Some(b.wedge(x, y, radius, self.cfg.body.height));
        }
        let (mut t, mut m, mut s) = ([0.0f32], [0.0f32], [0.0f32]);
        b.exact(
            &rays,
            &[x],
            &[y],
            &[radius],
            self.cfg.body.height,
            &mut t,
            &mut m,
            &mut s,
        );
        Some((t[0], m[0]))
    }
}

impl RayModel {
    /// The body's heights for the exact rays (`None`: the wedge).
    fn heights(&self) -> Option<Heights> {
        (self.cfg.cone == ConeModel::Exact).then_some(Heights {
            radius_max: self.cfg.body.radius_max,
            top: self.cfg.body.height,
        })
    }
}

/// A beam with the constants of its likelihood precomputed.
#[derive(Clone, Debug)]
struct Scored {
    beam: Beam,
    /// The exponent on this beam's likelihood term ([`RayModelConfig::zone_budget`]).
    weight: f32,
    /// Whether the reading is a multizone sensor's zone.
    zone: bool,
    /// 1 / σ and d / σ (σ the range standard deviation at this distance).
    inv_sigma: f32,
    inv_sigma_d: f32,
    /// Gaussian peak density `(1 - outlier) / (σ √2π)` and the uniform outlier density.
    peak: f32,
    floor: f32,
    /// Negative evidence ramps from 0 at `d - σ` to 1 at `d - 3σ`.
    ramp_lo: f32,
    inv_ramp: f32,
}

/// One frame's readings as a likelihood over particle states (position and radius).
#[derive(Clone, Debug)]
pub struct RayLikelihood {
    cfg: RayModelConfig,
    beams: Vec<Scored>,
    rays: Vec<ConeRay>,
    humans: usize,
}

impl RayLikelihood {
    /// Whether no reading carries evidence.
    pub fn is_empty(&self) -> bool {
        self.beams.is_empty()
    }

    /// How many usable readings are `Human`.
    pub fn humans(&self) -> usize {
        self.humans
    }

    /// The person's centre implied by the `Human` readings: each return's floor point pushed
    /// one body radius (the prior's middle) further along its ray, averaged. `None` without a
    /// usable human return.
    pub fn human_centre(&self) -> Option<[f32; 2]> {
        let rad = self.cfg.body.radius_mid();
        let (mut sx, mut sy, mut n) = (0.0, 0.0, 0);
        for b in self.beams.iter().map(|s| &s.beam).filter(|b| b.human) {
            let reach = b.d / b.inv_h + rad;
            sx += b.o[0] + reach * b.u[0];
            sy += b.o[1] + reach * b.u[1];
            n += 1;
        }
        (n > 0).then(|| [sx / n as f32, sy / n as f32])
    }

    /// `(ln p, gate)` of one beam for a body its cone would meet at range `t` (m) with the
    /// signed lateral margin `miss` (m); `gate` is the Gaussian exponent of a `Human` beam.
    #[inline(always)]
    fn human_term(&self, s: &Scored, t: f32, miss: f32) -> (f32, f32) {
        let zl = miss.max(0.0) / self.cfg.lateral_sigma;
        let zr = s.inv_sigma_d - t * s.inv_sigma;
        let g = -0.5 * (zr * zr + zl * zl);
        (fast_math::ln(s.peak * fast_math::exp(g) + s.floor), g)
    }

    /// `ln p` of a beam that saw something other than the person, for a body it would meet at
    /// range `t` with the signed lateral margin `miss` (both infinite for a body the cone
    /// cannot see). The chance the cone would have seen the body rises smoothly across the
    /// cone's edge (a logistic of scale `miss_sigma`, half of `hit_prob` on the edge): a body
    /// the cone only grazes is often missed by its rays, and a hard edge would penalise broad
    /// bodies for every graze.
    #[inline(always)]
    fn other_term(&self, s: &Scored, t: f32, miss: f32) -> f32 {
        let edge = 1.0 / (1.0 + fast_math::exp(1.7 * miss / self.cfg.miss_sigma));
        let ramp = ((s.ramp_lo - t) * s.inv_ramp).clamp(0.0, 1.0);
        let p = self.cfg.hit_prob * edge * ramp;
        fast_math::ln(1.0 - p)
    }
}

impl Likelihood for RayLikelihood {
    /// Gate statistic: the sum of the `Human` beams' Gaussian exponents (0 without any).
    fn add(&self, p: ParticleView<'_>, logw: &mut [f32]) -> f32 {
        let n = p.len();
        let (x, y, rad) = (p.x, &p.y[..n], &p.radius[..n]);
        let logw = &mut logw[..n];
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
        let top = self.cfg.body.height;
        for s in &self.beams {
            let b = &s.beam;
            if !b.human && b.misses(&bb) {
                continue;
            }
            if b.exact {
                b.exact(
                    &self.rays[b.rays.clone()],
                    x,
                    y,
                    rad,
                    top,
                    &mut t,
                    &mut miss,
                    &mut ts,
                );
            } else {
                for i in 0..n {
                    (t[i], miss[i]) = b.wedge(x[i], y[i], rad[i], top);
                }
            }
            if b.human {
                for i in 0..n {
                    let (l, g) = self.human_term(s, t[i], miss[i]);
                    logw[i] += s.weight * l;
                    gate[i] += g;
                }
            } else {
                for i in 0..n {
                    logw[i] += s.weight * self.other_term(s, t[i], miss[i]);
                }
            }
        }
        if self.humans > 0 {
            gate.iter().fold(f32::NEG_INFINITY, |a, &g| a.max(g))
        } else {
            0.0
        }
    }
}
