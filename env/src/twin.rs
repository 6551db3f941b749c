//! [`Twin`]: the robot's own model of what each sensor should read with nobody in the cell, and
//! the association that follows from it — the stage between the [`Observation`] and anything
//! that estimates the person.
//!
//! A real ranger reports a distance, a status and a sigma, never what it hit. The twin predicts,
//! for every reading, the range of the nearest background surface inside the sensor's
//! *continuous* field of view (the round cone of a single-zone sensor; for a zone of a multizone
//! sensor, the cone that circumscribes its square): the robot's own links, posed by forward
//! kinematics from the observation's joint angles with the arm's published link dimensions, and
//! the static surfaces of the [`CellMap`]. It never reads the simulator's world, its ray
//! pattern, or the person. A return clearly shorter than every background surface it could come
//! from is foreground (with one person in the cell: the person).
//!
//! Classes, per reading, as [`Label`]s so they compare one to one with the truth
//! ([`crate::Info::labels`]):
//! - the sensor's status is not valid → [`Label::NoReturn`] (no target: the cone is free out to
//!   its range) or [`Label::Dropout`] (invalid or lost: no evidence);
//! - the range, bias taken out, falls within the range span of one of the arm's parts in the
//!   cone, widened by `k_sigma` reported sigmas plus `margin` plus `arm_margin` (the arm's
//!   pose is known less well than the cell's: joint-state timing, link tolerances) →
//!   [`Label::Robot`];
//! - it is at or beyond the static background, less `k_sigma` sigmas plus `margin` →
//!   [`Label::Static`];
//! - otherwise, in front of every surface that could explain it → [`Label::Human`]
//!   (foreground: with one person in the cell, the person).
//!
//! Geometry (exact for a sphere and a plane): the nearest point of a sphere of centre `c` and
//! radius `r` inside a cone of apex `o`, axis `u`, half-angle `a` lies on the cone ray nearest in
//! angle to `c − o`; a plane's nearest point lies on the cone ray steepest toward it. A capsule is
//! the union of spheres along its segment, sampled every half radius, its nearest range made
//! conservative by the sampling's largest gap (3 % of the radius).

use serde::{Deserialize, Serialize};

use crate::cell::{CellMap, CellShape};
use crate::error::{ConfigError, EnvError};
use crate::field::round_steepest_cos;
use crate::label::Label;
use crate::observation::Observation;
use crate::reading::Reading;
use crate::robot::{NUM_JOINTS, RobotConfig, forward_kinematics, link_capsules};
use crate::sensor::{Cone, SensorLayout};
use crate::status::Status;
use crate::validate::{check_finite, check_range};

/// The twin's settings: how far in front of the background a return must be to count as
/// foreground, and the cell it predicts the background from. `Default` is the paper's cell
/// (the floor) with the margin tuned on validation episodes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TwinConfig {
    /// Foreground margin in the reading's reported range sigmas. Default 4.5: of 3.5, 4.0 and
    /// 4.5, the margin with the lowest validation RMSE of the paper's filter (`paper
    /// --validation`: 0.1080, 0.1061, 0.1044 m; the ray filter 0.0829, 0.0820, 0.0821 m). A
    /// floor return is its nearest range in the cone plus noise (the floor ray), so a lower
    /// margin keeps more of the person's feet and lets more of the floor's noise tail through
    /// as the person (`examples/association.rs` sweeps it).
    pub k_sigma: f32,
    /// Foreground margin added to `k_sigma` sigmas (m). Default 0.
    pub margin: f32,
    /// Extra tolerance (m) of the arm's own surfaces, on top of `k_sigma` sigmas and `margin`:
    /// a return this much short of a link's predicted range is still the link. Default 0.03.
    pub arm_margin: f32,
    /// The cell's static surfaces. Default: the floor.
    pub cell: CellMap,
}

impl Default for TwinConfig {
    fn default() -> Self {
        TwinConfig {
            k_sigma: 4.5,
            margin: 0.0,
            arm_margin: 0.03,
            cell: CellMap::default(),
        }
    }
}

impl TwinConfig {
    /// Checks every field; the error names the first bad one (`twin.k_sigma`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_range("twin.k_sigma", self.k_sigma, 0.0, 20.0)?;
        check_finite("twin.margin", self.margin)?;
        check_range("twin.margin", self.margin, -0.5, 0.5)?;
        check_range("twin.arm_margin", self.arm_margin, 0.0, 0.5)?;
        self.cell.validate()
    }
}

/// One frame's association: per reading (layout order), the twin's class and the predicted
/// background range.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Association {
    /// The twin's class of each reading (see the module docs).
    pub labels: Vec<Label>,
    /// The nearest static surface of the cell inside each sensor's continuous field of view
    /// (m, along the cone's ray); infinite when none is in front of the sensor. Not capped at
    /// the sensor's range. (The arm's parts are checked only against a reading's own range,
    /// where they can explain it.)
    pub background: Vec<f32>,
    /// For each "no target" reading, the nearest static surface along the sensor's axis (m):
    /// where a working sensor must range something, since its axis is where it is most
    /// sensitive (the cone's edge may graze a surface a working sensor still misses).
    /// Infinite for every other reading and where the axis meets nothing. What
    /// [`crate::SensorMonitor::check_dark`] tests a silent sensor against.
    pub axis_background: Vec<f32>,
}

impl Association {
    /// Readings classed as the person.
    pub fn person_returns(&self) -> usize {
        self.labels.iter().filter(|l| **l == Label::Human).count()
    }
}

/// A capsule of the robot's model, in the frame of the link that carries it.
#[derive(Clone, Copy, Debug)]
struct ArmPart {
    /// Carrying link, 0 (base) to 6.
    link: usize,
    a: [f32; 3],
    b: [f32; 3],
    radius: f32,
}

/// Most capsules the arm model has (two per UR10 link and the base).
const MAX_PARTS: usize = 2 * NUM_JOINTS + 1;

/// A posed capsule, world frame, with its segment's midpoint and half-length.
#[derive(Clone, Copy, Debug, Default)]
struct Capsule {
    link: usize,
    a: [f32; 3],
    b: [f32; 3],
    radius: f32,
    mid: [f32; 3],
    half_len: f32,
}

/// The background twin; see the module docs. Build once per layout, then
/// [`Twin::associate`] every frame (it keeps no state between frames).
#[derive(Clone, Debug)]
pub struct Twin {
    /// Per reading: the sensor's link, its cone, and the cosine and sine of its field's
    /// half-angle.
    cones: Vec<(usize, Cone, [f32; 2])>,
    parts: Vec<ArmPart>,
    cell: CellMap,
    k_sigma: f32,
    margin: f32,
    arm_margin: f32,
}

impl Twin {
    /// The twin of a robot with sensor `layout` (each sensor's link and cone, as the robot's
    /// integrator knows them) and the arm geometry of `robot` (its link radii and base: the
    /// published dimensions, not the simulator's live world), in the cell of `cfg`.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the bad field of `cfg` or `robot`.
    pub fn new(
        layout: &SensorLayout,
        robot: &RobotConfig,
        cfg: &TwinConfig,
    ) -> Result<Twin, ConfigError> {
        cfg.validate()?;
        robot.validate()?;
        let mut parts = vec![ArmPart {
            link: 0,
            // The base cylinder as a capsule whose top reaches the cylinder's top.
            a: [0.0, 0.0, -robot.base_radius],
            b: [0.0, 0.0, robot.base_height - robot.base_radius],
            radius: robot.base_radius,
        }];
        for i in 1..=NUM_JOINTS {
            for c in link_capsules(i, robot.link_radius[i - 1]) {
                parts.push(ArmPart {
                    link: i,
                    a: c.a.to_array(),
                    b: c.b.to_array(),
                    radius: c.radius,
                });
            }
        }
        debug_assert!(parts.len() <= MAX_PARTS);
        let cones = layout
            .sensors
            .iter()
            .map(|s| {
                let half = field_half_angle(&s.cone);
                (s.link, s.cone, [half.cos(), half.sin()])
            })
            .collect();
        Ok(Twin {
            cones,
            parts,
            cell: cfg.cell.clone(),
            k_sigma: cfg.k_sigma,
            margin: cfg.margin,
            arm_margin: cfg.arm_margin,
        })
    }

    /// Readings per frame the twin expects.
    pub fn len(&self) -> usize {
        self.cones.len()
    }

    /// Whether the layout has no sensors.
    pub fn is_empty(&self) -> bool {
        self.cones.is_empty()
    }

    /// Classifies every reading of `obs` into `out` (its buffers reused).
    ///
    /// # Errors
    /// [`EnvError::ReadingCount`] when `obs` does not hold one reading per sensor.
    pub fn associate(&self, obs: &Observation, out: &mut Association) -> Result<(), EnvError> {
        let n = self.cones.len();
        if obs.readings.len() != n {
            return Err(EnvError::ReadingCount {
                expected: n,
                got: obs.readings.len(),
            });
        }
        out.labels.clear();
        out.background.clear();
        out.axis_background.clear();
        // A non-finite joint angle poses nothing: the arm is then no background.
        let q_ok = obs.joint_angles.iter().all(|q| q.is_finite());
        let poses = forward_kinematics(&obs.joint_angles);
        let mut caps = [Capsule::default(); MAX_PARTS];
        let mut m = 0;
        if q_ok {
            for p in &self.parts {
                let (a, b) = if p.link == 0 {
                    (p.a, p.b)
                } else {
                    let pose = &poses[p.link - 1];
                    (
                        pose.transform_point(p.a.into()).to_array(),
                        pose.transform_point(p.b.into()).to_array(),
                    )
                };
                caps[m] = Capsule {
                    link: p.link,
                    a,
                    b,
                    radius: p.radius,
                    mid: std::array::from_fn(|i| 0.5 * (a[i] + b[i])),
                    half_len: 0.5 * dot(sub(b, a), sub(b, a)).sqrt(),
                };
                m += 1;
            }
        }
        for (r, &(link, cone, half)) in obs.readings.iter().zip(&self.cones) {
            let (label, bg) = self.classify(r, link, &cone, half, &caps[..m]);
            out.labels.push(label);
            out.background.push(bg);
            let silent = r.status == Status::NoTarget;
            let posed = r.origin.iter().chain(&r.direction).all(|v| v.is_finite());
            out.axis_background.push(if silent && posed {
                let axis = Field::new(r.origin, r.direction, [1.0, 0.0]);
                (self.cell.shapes.iter())
                    .map(|s| axis.shape_range(s))
                    .fold(f32::INFINITY, f32::min)
            } else {
                f32::INFINITY
            });
        }
        Ok(())
    }

    /// The class of one reading and its nearest background range.
    fn classify(
        &self,
        r: &Reading,
        link: usize,
        cone: &Cone,
        half: [f32; 2],
        caps: &[Capsule],
    ) -> (Label, f32) {
        let geometry_ok = r.origin.iter().chain(&r.direction).all(|v| v.is_finite());
        if !geometry_ok {
            return (Label::Dropout, f32::INFINITY);
        }
        let field = Field::new(r.origin, r.direction, half);
        let mut stat = f32::INFINITY;
        for s in &self.cell.shapes {
            stat = stat.min(field.shape_range(s));
        }
        let label = match r.status {
            Status::NoTarget => Label::NoReturn,
            Status::Invalid | Status::Dropout => Label::Dropout,
            Status::Valid if !r.distance.is_finite() => Label::Dropout,
            Status::Valid => {
                let d = cone.unbiased(r.distance);
                let sigma = cone.sigma_of(r.sigma, d);
                let tol = self.k_sigma * sigma + self.margin;
                let arm_tol = tol + self.arm_margin;
                // An arm part explains the return when the return lies in its range span in
                // the cone ([nearest, farthest front point]) widened by the tolerance; parts
                // whose nearest point is beyond the return are not looked at in detail.
                let limit = d + arm_tol;
                let explains = |c: &Capsule| {
                    if c.link == link {
                        return false;
                    }
                    // Ranges of the part's points lie within its bounding sphere's: a part
                    // wholly nearer or farther than the return cannot explain it.
                    // (Squared, to spare a root: l + h + tol < d, l − h − r > limit.)
                    let v = sub(c.mid, field.o);
                    let l2 = dot(v, v);
                    let below = d - c.half_len - arm_tol;
                    let above = limit + c.half_len + c.radius;
                    if (below > 0.0 && l2 < below * below) || l2 > above * above {
                        return false;
                    }
                    field
                        .capsule_span(c.a, c.b, c.radius, limit)
                        .is_some_and(|(near, far)| d >= near - arm_tol && d <= far + arm_tol)
                };
                if caps.iter().any(explains) {
                    Label::Robot
                } else if d >= stat - tol {
                    Label::Static
                } else {
                    Label::Human
                }
            }
        };
        (label, stat)
    }
}

/// The half-angle (rad) of the round cone that holds a reading's whole field of view: the
/// cone's own for a single-zone sensor; for a zone, the one through the corners of its square.
fn field_half_angle(cone: &Cone) -> f32 {
    match &cone.zone {
        None => cone.half_angle,
        Some(cell) => {
            let [a, b] = cell.bounds();
            let ta = (0.5 * (a[1] - a[0])).tan();
            let tb = (0.5 * (b[1] - b[0])).tan();
            (ta * ta + tb * tb).sqrt().atan()
        }
    }
}

/// A continuous field of view: apex, unit axis, half-angle.
#[derive(Clone, Copy, Debug)]
struct Field {
    o: [f32; 3],
    u: [f32; 3],
    cos_a: f32,
    sin_a: f32,
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl Field {
    /// The field of apex `o`, axis `dir` and a half-angle of cosine and sine `half`.
    fn new(o: [f32; 3], dir: [f32; 3], half: [f32; 2]) -> Field {
        let n = dot(dir, dir).sqrt();
        let u = if n > 0.0 {
            [dir[0] / n, dir[1] / n, dir[2] / n]
        } else {
            [0.0, 0.0, 1.0]
        };
        Field {
            o,
            u,
            cos_a: half[0],
            sin_a: half[1],
        }
    }

    /// Nearest range of a static shape in the field (m), infinite when none.
    fn shape_range(&self, s: &CellShape) -> f32 {
        match *s {
            CellShape::Plane { normal, offset } => self.plane_range(normal, offset),
            CellShape::Capsule { a, b, radius } => self
                .capsule_span(a, b, radius, f32::INFINITY)
                .map_or(f32::INFINITY, |s| s.0),
        }
    }

    /// Nearest range of the plane `normal · p = offset` (free side `> offset`) in the field.
    fn plane_range(&self, normal: [f32; 3], offset: f32) -> f32 {
        let h = dot(normal, self.o) - offset;
        if h <= 0.0 {
            // The apex is on or behind the surface: it is touching.
            return 0.0;
        }
        // φ: the angle between the axis and the way into the plane; the steepest ray of the
        // field is at max(φ − a, 0) from it.
        let cos_psi = round_steepest_cos(-dot(normal, self.u), self.cos_a, self.sin_a);
        if cos_psi <= 1e-6 {
            f32::INFINITY
        } else {
            h / cos_psi
        }
    }

    /// The sphere's nearest range in the field and the range of its centre (the farthest a
    /// point of its front can be), `None` when the field misses it.
    fn sphere_span(&self, c: [f32; 3], r: f32) -> Option<(f32, f32)> {
        let v = sub(c, self.o);
        let vu = dot(v, self.u);
        // Wholly behind the sensor's plane: outside any forward cone (half-angle < 90°).
        if vu < -r {
            return None;
        }
        let l = dot(v, v).sqrt();
        if l <= r {
            return Some((0.0, l + r));
        }
        let cos_t = vu / l;
        if cos_t >= self.cos_a {
            return Some((l - r, l));
        }
        let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
        // δ = θ − a, the angle from the nearest cone ray to the centre.
        let cos_d = cos_t * self.cos_a + sin_t * self.sin_a;
        let sin_d = sin_t * self.cos_a - cos_t * self.sin_a;
        if cos_d <= 0.0 {
            return None;
        }
        let p = l * sin_d;
        if p >= r {
            return None;
        }
        let near = l * cos_d - (r * r - p * p).sqrt();
        Some((near.max(0.0), l))
    }

    /// A capsule's span in the field (see [`Field::sphere_span`]), `None` when the field misses
    /// it or its bounding sphere lies wholly beyond `limit` (m).
    fn capsule_span(&self, a: [f32; 3], b: [f32; 3], r: f32, limit: f32) -> Option<(f32, f32)> {
        let ab = sub(b, a);
        let len = dot(ab, ab).sqrt();
        let mid = [
            0.5 * (a[0] + b[0]),
            0.5 * (a[1] + b[1]),
            0.5 * (a[2] + b[2]),
        ];
        // Cull by the bounding sphere first: most parts are outside most cones.
        let (near, _) = self.sphere_span(mid, 0.5 * len + r)?;
        if near > limit {
            return None;
        }
        let step = 0.5 * r;
        let n = (len / step).ceil().max(1.0) as usize;
        // Between two sampled spheres the capsule bulges past their union by at most this.
        let h = 0.5 * len / n as f32;
        let slack = r - (r * r - h * h).max(0.0).sqrt();
        let mut best: Option<(f32, f32)> = None;
        for k in 0..=n {
            let t = k as f32 / n as f32;
            let c = [a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]];
            if let Some((near, far)) = self.sphere_span(c, r) {
                best = Some(match best {
                    None => (near, far),
                    Some((bn, bf)) => (bn.min(near), bf.max(far)),
                });
            }
        }
        // A front point of the capsule in the field lies within a radius of some sample's centre.
        best.map(|(near, far)| ((near - slack).max(0.0), far + r))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::EnvConfig;

    fn deg(d: f32) -> f32 {
        d.to_radians()
    }

    fn cs(a: f32) -> [f32; 2] {
        [a.cos(), a.sin()]
    }

    /// First hit of the unit ray from the origin along `d` on the sphere (c, r).
    fn ray_sphere(d: [f32; 3], c: [f32; 3], r: f32) -> Option<f32> {
        let b = dot(d, c);
        let disc = b * b - (dot(c, c) - r * r);
        (disc >= 0.0).then(|| b - disc.sqrt()).filter(|t| *t >= 0.0)
    }

    #[test]
    fn a_tilted_cone_meets_the_floor_at_its_steepest_ray() {
        let e = deg(30.0);
        let a = deg(12.5);
        let f = Field::new([0.0, 0.0, 1.0], [e.cos(), 0.0, -e.sin()], cs(a));
        let r = f.plane_range([0.0, 0.0, 1.0], 0.0);
        let want = 1.0 / (e + a).sin();
        assert!((r - want).abs() < 1e-5, "{r} vs {want}");
        // Pointing up: the floor is not in the field.
        let up = Field::new([0.0, 0.0, 1.0], [0.0, 0.0, 1.0], cs(a));
        assert!(up.plane_range([0.0, 0.0, 1.0], 0.0).is_infinite());
        // Straight down: the height.
        let down = Field::new([0.0, 0.0, 1.0], [0.0, 0.0, -1.0], cs(a));
        assert!((down.plane_range([0.0, 0.0, 1.0], 0.0) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn a_sphere_beside_the_axis_is_met_by_the_cone_edge() {
        let a = deg(12.5);
        let f = Field::new([0.0; 3], [1.0, 0.0, 0.0], cs(a));
        // On the axis: its front.
        let (near, far) = f.sphere_span([1.0, 0.0, 0.0], 0.1).unwrap();
        assert!((near - 0.9).abs() < 1e-6 && (far - 1.0).abs() < 1e-6);
        // 20° off the axis at 1 m, radius 0.15: the edge ray at 12.5° passes sin(7.5°) m from
        // its centre, inside it.
        let t = deg(20.0);
        let c = [t.cos(), t.sin(), 0.0];
        let (near, _) = f.sphere_span(c, 0.15).unwrap();
        let p = deg(7.5).sin();
        let want = deg(7.5).cos() - (0.15f32 * 0.15 - p * p).sqrt();
        assert!((near - want).abs() < 1e-5, "{near} vs {want}");
        // Checked against a dense sampling of the cone.
        let mut best = f32::INFINITY;
        for i in 0..=200 {
            let th = a * i as f32 / 200.0;
            let d = [th.cos(), th.sin(), 0.0];
            if let Some(t) = ray_sphere(d, c, 0.15) {
                best = best.min(t);
            }
        }
        assert!((near - best).abs() < 1e-3, "{near} vs sampled {best}");
        // 30° off: missed.
        let t = deg(30.0);
        assert!(f.sphere_span([t.cos(), t.sin(), 0.0], 0.15).is_none());
    }

    #[test]
    fn a_capsule_span_is_conservative_and_tight() {
        let f = Field::new([0.0; 3], [1.0, 0.0, 0.0], cs(deg(12.5)));
        // A vertical capsule across the axis at 1 m: its front at 0.95 m, the sampling's
        // conservative slack at most 14 % of the radius.
        let (near, far) = f
            .capsule_span([1.0, 0.0, -1.0], [1.0, 0.0, 1.0], 0.05, f32::INFINITY)
            .unwrap();
        assert!(near <= 0.95 && near > 0.95 - 0.14 * 0.05, "{near}");
        // Wholly beyond the limit: not looked at; within it, seen.
        let short = ([1.0, 0.0, -0.1], [1.0, 0.0, 0.1]);
        assert!(f.capsule_span(short.0, short.1, 0.05, 0.5).is_none());
        assert!(f.capsule_span(short.0, short.1, 0.05, 1.0).is_some());
        // The farthest front point in the cone: the sphere at the cone's edge (1.033 m) plus r.
        assert!((1.03..=1.1).contains(&far), "{far}");
        assert!(
            f.capsule_span([1.0, 1.0, -1.0], [1.0, 1.0, 1.0], 0.05, f32::INFINITY)
                .is_none()
        );
    }

    #[test]
    fn statuses_class_without_geometry() {
        let cfg = EnvConfig::default();
        let layout = cfg.sensors.layout();
        let twin = Twin::new(&layout, &cfg.robot, &TwinConfig::default()).unwrap();
        let mut obs = Observation {
            readings: vec![Reading::default(); layout.len()],
            ..Observation::default()
        };
        for (k, r) in obs.readings.iter_mut().enumerate() {
            r.direction = [1.0, 0.0, 0.0];
            r.origin = [0.0, 0.0, 1.0];
            r.distance = 2.0;
            r.status = [Status::NoTarget, Status::Invalid, Status::Dropout][k % 3];
        }
        let mut out = Association::default();
        twin.associate(&obs, &mut out).unwrap();
        for (k, l) in out.labels.iter().enumerate() {
            let want = [Label::NoReturn, Label::Dropout, Label::Dropout][k % 3];
            assert_eq!(*l, want, "reading {k}");
        }
        obs.readings.pop();
        assert!(matches!(
            twin.associate(&obs, &mut out),
            Err(EnvError::ReadingCount {
                expected: 48,
                got: 47
            })
        ));
        let bad = TwinConfig {
            k_sigma: f32::NAN,
            ..TwinConfig::default()
        };
        let e = Twin::new(&layout, &cfg.robot, &bad)
            .unwrap_err()
            .to_string();
        assert!(e.contains("twin.k_sigma"), "{e}");
    }
}
