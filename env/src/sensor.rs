//! Where the sensors are and what they see: each sensor's [`Cone`] and mounting
//! ([`SensorLayout`], the fact a ray-level tracker is given), its link-frame geometry
//! ([`Sensor`], what the casters use) and the sampled cone pattern ([`cone_directions`]).
//!
//! A sensor's cone is sampled by a fixed pattern of rays: the centre ray, then a sunflower
//! spiral out to the cone's edge. The reading is the nearest return among them, as a
//! single-zone ToF sensor reports. Frames: a sensor's origin and rays are fixed in its link's
//! DH frame; the sensor frame has +z along the centre ray and +x along `up` (for a ring, the
//! link's axis).

use rapier3d::prelude::{Pose, Vector};
use serde::{Deserialize, Serialize};

use crate::field::Field;
use crate::label::Label;
use crate::reading::Reading;
use crate::robot_model::RobotModel;
use crate::simd::{F, LANES};
use crate::zones::ZoneCell;

/// One sensor's field of view and range model: what a tracker needs to know to explain its
/// readings. All sensors of the default rings share one.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cone {
    /// Half of the field of view (rad).
    pub half_angle: f32,
    /// Maximum range (m); a reading of `max_range` is no return.
    pub max_range: f32,
    /// Rays the simulator samples the cone with (1 = the centre ray; see `cone_directions`).
    /// A real single-zone sensor integrates its cone continuously: a model that uses this
    /// pattern knows something only the simulator knows.
    pub rays: usize,
    /// Range noise standard deviation floor (m).
    pub noise_abs: f32,
    /// Range noise standard deviation proportional to the range.
    pub noise_rel: f32,
    /// Range bias at zero range (m): readings are `true + bias(true)` plus noise. 0 for the
    /// default single-zone ranger.
    #[serde(default)]
    pub bias_abs: f32,
    /// Range bias proportional to the range.
    #[serde(default)]
    pub bias_rel: f32,
    /// Probability that a reading is flagged invalid ([`crate::Status::Invalid`]).
    #[serde(default)]
    pub invalid: f32,
    /// Probability that a reading is lost ([`crate::Status::Dropout`]).
    #[serde(default)]
    pub dropout: f32,
    /// For a zone of a multizone sensor, which cell of its grid it is: the zone is the cell's
    /// square of directions (`half_angle` is then the equal-area cone's, for models that treat
    /// it as round, and `rays` the rays per zone). `None` for a single-zone sensor.
    #[serde(default)]
    pub zone: Option<ZoneCell>,
}

impl Cone {
    /// The world-frame directions of the simulator's ray pattern for a sensor whose centre
    /// ray is `axis` and reference direction `up` (a reading's `direction` and `up`).
    /// For a zone, the rays of its cell, the sensor's axis recovered from the zone's centre
    /// `axis` and `up` ([`ZoneCell::sensor_axis`]).
    pub fn pattern(&self, axis: [f32; 3], up: [f32; 3]) -> impl Iterator<Item = [f32; 3]> {
        let (axis, up) = (Vector::from(axis), Vector::from(up));
        match &self.zone {
            None => cone_directions(axis, up, self.half_angle, self.rays),
            Some(cell) => cell.rays(cell.sensor_axis(axis, up), up, self.rays),
        }
        .into_iter()
        .map(|v| v.to_array())
    }

    /// The range bias at true distance `d` (m).
    pub fn bias(&self, d: f32) -> f32 {
        self.bias_abs + self.bias_rel * d
    }

    /// Standard deviation of the range noise at distance `d` (m).
    pub fn noise_sigma(&self, d: f32) -> f32 {
        self.noise_abs + self.noise_rel * d
    }

    /// A measured range with the calibrated bias taken out (`true + bias(true)` inverted),
    /// at least 0 (m).
    pub fn unbiased(&self, d: f32) -> f32 {
        ((d - self.bias_abs) / (1.0 + self.bias_rel)).max(0.0)
    }

    /// The range sigma of a reading at (unbiased) range `d`: the one the sensor reported with
    /// it, or, where it reported none (0: a hand-built reading), this cone's noise model (m).
    pub fn sigma_of(&self, reported: f32, d: f32) -> f32 {
        if reported > 0.0 && reported.is_finite() {
            reported
        } else {
            self.noise_sigma(d)
        }
    }
}

/// One sensor as a tracker may know it: where it is mounted and its cone.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SensorSpec {
    /// The link it is strapped to (1..=6).
    pub link: usize,
    /// Index of its ring in the config's ring list.
    pub ring: usize,
    /// Its field of view and range model.
    pub cone: Cone,
}

/// Every sensor of the robot, in reading order: `layout.sensors[i]` produced
/// `observation.readings[i]`. Built once from the config ([`crate::TofConfig::layout`]) and
/// passed to whatever models the readings (the ray filter), so no consumer has to infer the
/// sensors from the order or geometry of the data.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SensorLayout {
    /// One entry per sensor, in reading order.
    pub sensors: Vec<SensorSpec>,
}

impl SensorLayout {
    /// Number of sensors (readings per frame).
    pub fn len(&self) -> usize {
        self.sensors.len()
    }

    /// Whether there are no sensors.
    pub fn is_empty(&self) -> bool {
        self.sensors.is_empty()
    }
}

/// A sensor fixed on a link: origin and ray directions in the link's DH frame.
#[derive(Clone, Debug)]
pub struct Sensor {
    /// Link index 1..=6.
    pub link: usize,
    /// Origin in the link frame (m).
    pub origin: Vector,
    /// Unit ray directions in the link frame; `[0]` is the centre ray.
    pub rays: Vec<Vector>,
    /// The sensor frame's unit +x in the link frame (the pattern's reference direction).
    pub up: Vector,
    /// The continuous field of view the rays sample (link frame): where the floor ray goes
    /// ([`crate::TofConfig::floor_ray`]).
    pub field: Field,
    /// `rays` in packets of [`LANES`] for the analytic caster: x, y and z lanes (link frame),
    /// the last packet padded with copies of the last ray (a copy never wins a tie: the
    /// earlier ray does).
    pub(crate) packets: Vec<[F; 3]>,
    /// [`Sensor::cos_half_angle`] and the half-angle's sine, computed once.
    pub(crate) cos_half: f32,
    pub(crate) sin_half: f32,
}

impl Sensor {
    /// A sensor on `link` at `origin` with the unit `rays` (at least one; `[0]` the centre
    /// ray) and reference direction `up`, all in the link frame. Its field of view is the
    /// round cone about the centre ray through the widest ray ([`Sensor::with_field`] sets
    /// another).
    pub fn new(link: usize, origin: Vector, rays: Vec<Vector>, up: Vector) -> Sensor {
        assert!(!rays.is_empty(), "a sensor casts at least one ray");
        let packets = rays
            .chunks(LANES)
            .map(|c| {
                let lane = |k: usize| c[k.min(c.len() - 1)];
                let v: [Vector; LANES] = std::array::from_fn(lane);
                [
                    F::from(v.map(|d| d.x)),
                    F::from(v.map(|d| d.y)),
                    F::from(v.map(|d| d.z)),
                ]
            })
            .collect();
        let axis = rays[0];
        let cos_half = rays
            .iter()
            .map(|r| r.dot(axis).min(1.0))
            .fold(1.0, f32::min);
        Sensor {
            link,
            origin,
            field: Field::round(axis, cos_half.clamp(-1.0, 1.0).acos()),
            rays,
            up,
            packets,
            cos_half,
            sin_half: (1.0 - cos_half * cos_half).max(0.0).sqrt(),
        }
    }

    /// The sensor with the continuous field of view `field` (link frame) in place of the one its
    /// rays span.
    pub fn with_field(mut self, field: Field) -> Sensor {
        self.field = field;
        self
    }

    /// Sets `reading`'s origin, direction, up and point (world frame) for this sensor on a
    /// link at `link_pose` (world frame), as the env places the readings it makes.
    pub fn place_reading(&self, link_pose: &Pose, reading: &mut Reading) {
        let origin = link_pose.transform_point(self.origin);
        let dir = link_pose.transform_vector(self.rays[0]);
        reading.origin = origin.into();
        reading.direction = dir.into();
        reading.up = link_pose.transform_vector(self.up).into();
        reading.point = (origin + dir * reading.distance).into();
    }

    /// Cosine of the cone's half-angle as sampled: the widest ray's angle from the centre ray
    /// (1 for a single ray).
    pub fn cos_half_angle(&self) -> f32 {
        self.cos_half
    }
}

/// The noise-free nearest return of one sensor, as found by a ray caster: distance and what it hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Return {
    /// Distance along the ray that hit (m).
    pub distance: f32,
    /// What it hit.
    pub label: Label,
    /// Index of the sensor's ray that hit (into [`Sensor::rays`]; 0 for a single ray).
    pub ray: u16,
}

/// The sunflower pattern of `n` rays in a cone of half-angle `half` around `axis`: ray 0 on the
/// axis, then rays at polar angles `half·sqrt(k/(n-1))` and golden-angle azimuths measured from
/// `up` in the plane normal to `axis`, the last on the edge.
pub fn cone_directions(axis: Vector, up: Vector, half: f32, n: usize) -> Vec<Vector> {
    let e1 = up.normalize();
    let e2 = axis.cross(e1);
    let golden = std::f32::consts::PI * (3.0 - 5.0_f32.sqrt());
    (0..n)
        .map(|k| {
            if k == 0 {
                return axis;
            }
            let theta = half * (k as f32 / (n - 1) as f32).sqrt();
            let phi = golden * k as f32;
            (axis * theta.cos() + (e1 * phi.cos() + e2 * phi.sin()) * theta.sin()).normalize()
        })
        .collect()
}

/// Places `per_ring` sensors evenly around each ring `(link, position along the link)`,
/// pointing radially outward, `standoff` (m) off the link's capsule surface, each with the
/// cone `cone` (link-frame geometry, computed once).
pub(crate) fn place(
    rings: &[(usize, f32)],
    per_ring: usize,
    standoff: f32,
    cone: &Cone,
    model: &RobotModel,
) -> Vec<Sensor> {
    rings
        .iter()
        .flat_map(|&(link, position)| ring_mounts(model, link, position, per_ring, standoff))
        .map(|m| {
            Sensor::new(
                m.link,
                m.origin,
                cone_directions(m.dir, m.axis, cone.half_angle, cone.rays),
                m.axis,
            )
            .with_field(Field::round(m.dir, cone.half_angle))
        })
        .collect()
}

/// Where one sensor of a ring sits, in its link's frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Mount {
    /// Link index 1..=6.
    pub link: usize,
    /// Origin (m).
    pub origin: Vector,
    /// Unit outward (radial) direction: the sensor's axis.
    pub dir: Vector,
    /// Unit link axis: the sensor frame's +x.
    pub axis: Vector,
}

/// The `per_ring` mounts of a ring at `position` along `link`, evenly spaced, pointing
/// radially outward, `standoff` (m) off the capsule surface.
pub(crate) fn ring_mounts(
    model: &RobotModel,
    link: usize,
    position: f32,
    per_ring: usize,
    standoff: f32,
) -> impl Iterator<Item = Mount> {
    let main = model.main_capsule(link);
    let (a, b) = (main.a, main.b);
    let axis = (b - a).normalize();
    let centre = a.lerp(b, position);
    // Any vector not parallel to the axis seeds the ring's in-plane basis.
    let seed = if axis.x.abs() < 0.9 {
        Vector::X
    } else {
        Vector::Y
    };
    let u0 = (seed - axis * seed.dot(axis)).normalize();
    let u1 = axis.cross(u0);
    let r = main.radius + standoff;
    (0..per_ring).map(move |s| {
        let phi = std::f32::consts::TAU * s as f32 / per_ring as f32;
        let dir = u0 * phi.cos() + u1 * phi.sin();
        Mount {
            link,
            origin: centre + dir * r,
            dir,
            axis,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cone_rays_stay_inside_the_cone_and_reach_its_edge() {
        let half = 12.5_f32.to_radians();
        let rays = cone_directions(Vector::X, Vector::Z, half, 9);
        assert_eq!(rays[0], Vector::X);
        let mut widest = 0.0f32;
        for r in &rays {
            let ang = r.dot(Vector::X).clamp(-1.0, 1.0).acos();
            assert!(ang <= half + 1e-5, "ray outside cone: {ang}");
            widest = widest.max(ang);
        }
        assert!((widest - half).abs() < 1e-4, "edge ray at {widest}");
        // Ray 1 sits at polar angle half·sqrt(1/8) and azimuth one golden angle from `up`.
        let golden = std::f32::consts::PI * (3.0 - 5.0_f32.sqrt());
        let theta = half * (1.0f32 / 8.0).sqrt();
        let want = Vector::new(
            theta.cos(),
            -golden.sin() * theta.sin(),
            golden.cos() * theta.sin(),
        );
        assert!(
            (rays[1] - want).length() < 1e-5,
            "{:?} vs {want:?}",
            rays[1]
        );
    }

    #[test]
    fn layout_points_radially_outward() {
        let cone = Cone {
            half_angle: 0.2,
            max_range: 2.0,
            rays: 9,
            noise_abs: 0.0,
            noise_rel: 0.0,
            bias_abs: 0.0,
            bias_rel: 0.0,
            invalid: 0.0,
            dropout: 0.0,
            zone: None,
        };
        let s = place(
            &[(2, 0.5), (3, 0.5), (5, 0.5)],
            16,
            0.01,
            &cone,
            &RobotModel::ur10(&crate::RobotConfig::default()),
        );
        assert_eq!(s.len(), 48);
        for sensor in &s {
            let (a, b) = crate::kinematics::link_axis(sensor.link);
            let axis = (b - a).normalize();
            assert!(
                sensor.rays[0].dot(axis).abs() < 1e-5,
                "centre ray not perpendicular to the link"
            );
            assert!((sensor.up - axis).length() < 1e-6);
            // The origin lies off the link axis, in the centre ray's direction.
            let rel = sensor.origin - a;
            let radial = rel - axis * rel.dot(axis);
            assert!(radial.normalize().dot(sensor.rays[0]) > 0.999);
        }
    }
}
