//! Time-of-flight rangers: three rings of 16 single-zone sensors on the arm's links, each
//! modelled after ST's VL53L0X (one distance per reading, 25° field of view, 2 m range).
//!
//! A sensor's cone is sampled by a fixed pattern of rays (the centre ray, then a sunflower
//! spiral out to the cone's edge); the reading is the nearest return among them, as a
//! single-zone ToF sensor reports. Rays are cast (by `caster.rs`, or rapier's query pipeline) past
//! the sensor's own link, and each return is labelled by what it hit. Range noise
//! is Gaussian with a standard deviation proportional to the range plus a floor.
//!
//! Frames: a sensor's origin and directions are fixed in its link's DH frame; readings carry
//! them in the world frame. The sensor frame has +z along the centre ray.

use rand::{RngExt, rngs::StdRng};
use rand_distr::{Distribution, StandardNormal};
use rapier3d::prelude::{Pose, Vector};
use serde::{Deserialize, Serialize};

use crate::caster::CasterKind;
use crate::config::{check_finite, check_positive};
use crate::error::ConfigError;
use crate::robot::{LINK_NAMES, NUM_JOINTS, link_axis};

/// One ring of rangers around a link.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RingConfig {
    /// The link it is strapped to: 1 = shoulder, 2 = upper arm, 3 = forearm, 4..=6 = wrists.
    pub link: usize,
    /// Where along the link's main segment the ring sits, 0 = proximal end, 1 = distal end.
    pub position: f32,
}

/// The sensor rings and the ranger model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TofConfig {
    /// The rings. Default: upper arm, forearm and wrist 2, each at mid-link.
    pub rings: Vec<RingConfig>,
    /// Sensors per ring, evenly spaced, pointing radially outward. Default 16 (every 22.5°).
    pub sensors_per_ring: usize,
    /// Gap between a link's capsule surface and the sensor's origin (m). Default 0.01.
    pub standoff: f32,
    /// Full field of view of one sensor (rad), in (0, π). Default 25° (0.4363 rad).
    pub fov: f32,
    /// Maximum range (m); nothing farther gives a return. Default 2.0.
    pub max_range: f32,
    /// Rays sampled per sensor inside its cone; 1 = centre ray only. Default 9.
    pub rays_per_sensor: usize,
    /// Range noise standard deviation proportional to the range (fraction). Default 0.015.
    pub noise_rel: f32,
    /// Range noise standard deviation floor (m). Default 0.005.
    pub noise_abs: f32,
    /// Probability that a reading is lost (reported as [`Label::Dropout`]). Default 0.
    pub dropout: f32,
    /// The ray caster: `"analytic"` (default; closed-form tests, same results) or `"rapier"`
    /// (rapier's query pipeline, the reference).
    pub caster: CasterKind,
}

impl Default for TofConfig {
    fn default() -> Self {
        TofConfig {
            rings: vec![
                RingConfig {
                    link: 2,
                    position: 0.5,
                },
                RingConfig {
                    link: 3,
                    position: 0.5,
                },
                RingConfig {
                    link: 5,
                    position: 0.5,
                },
            ],
            sensors_per_ring: 16,
            standoff: 0.01,
            fov: 25.0_f32.to_radians(),
            max_range: 2.0,
            rays_per_sensor: 9,
            noise_rel: 0.015,
            noise_abs: 0.005,
            dropout: 0.0,
            caster: CasterKind::default(),
        }
    }
}

impl TofConfig {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.rings.is_empty() {
            return Err(ConfigError::invalid(
                "sensors.rings",
                "[]",
                "at least one ring is needed",
            ));
        }
        for (k, r) in self.rings.iter().enumerate() {
            if r.link == 0 || r.link > NUM_JOINTS {
                return Err(ConfigError::invalid(
                    format!("sensors.rings[{k}].link"),
                    r.link,
                    format!("no such link: use 1..=6 ({})", LINK_NAMES[1..].join(", ")),
                ));
            }
            check_finite(&format!("sensors.rings[{k}].position"), r.position)?;
            if !(0.0..=1.0).contains(&r.position) {
                return Err(ConfigError::invalid(
                    format!("sensors.rings[{k}].position"),
                    r.position,
                    "must be in [0, 1] (fraction along the link)",
                ));
            }
        }
        if self.sensors_per_ring == 0 || self.sensors_per_ring > 1024 {
            return Err(ConfigError::invalid(
                "sensors.sensors_per_ring",
                self.sensors_per_ring,
                "must be in 1..=1024",
            ));
        }
        check_finite("sensors.standoff", self.standoff)?;
        if self.standoff < 0.0 {
            return Err(ConfigError::invalid(
                "sensors.standoff",
                self.standoff,
                "must be >= 0",
            ));
        }
        check_finite("sensors.fov", self.fov)?;
        if self.fov <= 0.0 || self.fov >= std::f32::consts::PI {
            return Err(ConfigError::invalid(
                "sensors.fov",
                self.fov,
                "field of view must be in (0, π) rad, i.e. (0°, 180°)",
            ));
        }
        check_positive("sensors.max_range", self.max_range)?;
        if self.rays_per_sensor == 0 || self.rays_per_sensor > 1024 {
            return Err(ConfigError::invalid(
                "sensors.rays_per_sensor",
                self.rays_per_sensor,
                "must be in 1..=1024",
            ));
        }
        for (name, v) in [
            ("sensors.noise_rel", self.noise_rel),
            ("sensors.noise_abs", self.noise_abs),
        ] {
            check_finite(name, v)?;
            if v < 0.0 {
                return Err(ConfigError::invalid(name, v, "noise must be >= 0"));
            }
        }
        check_finite("sensors.dropout", self.dropout)?;
        if !(0.0..=1.0).contains(&self.dropout) {
            return Err(ConfigError::invalid(
                "sensors.dropout",
                self.dropout,
                "a probability must be in [0, 1]",
            ));
        }
        Ok(())
    }

    /// Total number of sensors (rings × sensors per ring).
    pub fn num_sensors(&self) -> usize {
        self.rings.len() * self.sensors_per_ring
    }
}

/// What a reading's return came from, told by the physics engine (the paper's data association).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Label {
    /// Nothing within range.
    #[default]
    NoReturn,
    /// The person: the only returns that observe the human.
    Human,
    /// Another link of the arm (self-occlusion).
    Robot,
    /// The floor or other static geometry.
    Static,
    /// The sensor reported no valid measurement (random dropout): no evidence either way.
    Dropout,
}

/// One sensor's reading, in the world frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Reading {
    /// Measured distance (m), noise included, clamped to [0, max_range] as the sensor's output
    /// register is. `max_range` when there is no return or a dropout.
    pub distance: f32,
    /// What the nearest return hit.
    pub label: Label,
    /// Sensor origin, world frame (m).
    pub origin: [f32; 3],
    /// Unit centre direction of the sensor, world frame.
    pub direction: [f32; 3],
    /// `origin + distance · direction`: where a robot that only knows its own kinematics places
    /// the return (the sub-ray that hit is unknown to a real sensor). World frame (m).
    pub point: [f32; 3],
    /// Where the nearest return really came from: the noise-free hit of the cone ray that
    /// returned, world frame (m); `point` when there is no return. Simulation ground truth — a
    /// single-zone sensor cannot report it — kept for oracle baselines and debugging.
    pub hit: [f32; 3],
}

impl Reading {
    /// Whether this reading observes the human.
    pub fn is_human(&self) -> bool {
        self.label == Label::Human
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
}

impl Sensor {
    /// Cosine of the cone's half-angle as sampled: the widest ray's angle from the centre ray
    /// (1 for a single ray).
    pub fn cos_half_angle(&self) -> f32 {
        let axis = self.rays[0];
        self.rays
            .iter()
            .map(|r| r.dot(axis).min(1.0))
            .fold(1.0, f32::min)
    }
}

/// The sunflower pattern of `n` rays in a cone of half-angle `half` around `axis`: ray 0 on the
/// axis, then rays at polar angles `half·sqrt(k/(n-1))` and golden-angle azimuths, the last on the edge.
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

/// Places the sensors of every ring on their links (link-frame geometry, computed once).
pub fn layout(cfg: &TofConfig, link_radius: &[f32; NUM_JOINTS]) -> Vec<Sensor> {
    let mut out = Vec::with_capacity(cfg.num_sensors());
    for ring in &cfg.rings {
        let (a, b) = link_axis(ring.link);
        let axis = (b - a).normalize();
        let centre = a.lerp(b, ring.position);
        // Any vector not parallel to the axis seeds the ring's in-plane basis.
        let seed = if axis.x.abs() < 0.9 {
            Vector::X
        } else {
            Vector::Y
        };
        let u0 = (seed - axis * seed.dot(axis)).normalize();
        let u1 = axis.cross(u0);
        let r = link_radius[ring.link - 1] + cfg.standoff;
        for s in 0..cfg.sensors_per_ring {
            let phi = std::f32::consts::TAU * s as f32 / cfg.sensors_per_ring as f32;
            let dir = u0 * phi.cos() + u1 * phi.sin();
            out.push(Sensor {
                link: ring.link,
                origin: centre + dir * r,
                rays: cone_directions(dir, axis, cfg.fov / 2.0, cfg.rays_per_sensor),
            });
        }
    }
    out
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

/// Turns a noise-free nearest return into a reading: adds range noise and dropouts, and fills the
/// world-frame geometry. `link_pose` is the world pose of the sensor's link.
pub fn make_reading(
    cfg: &TofConfig,
    sensor: &Sensor,
    link_pose: &Pose,
    ret: Option<Return>,
    rng: &mut StdRng,
) -> Reading {
    let origin = link_pose.transform_point(sensor.origin);
    let dir = link_pose.transform_vector(sensor.rays[0]);
    // Draw the noise variates unconditionally so the random stream does not depend on what was hit.
    let n: f32 = StandardNormal.sample(rng);
    let dropped = cfg.dropout > 0.0 && rng.random::<f32>() < cfg.dropout;
    let (distance, label) = match ret {
        _ if dropped => (cfg.max_range, Label::Dropout),
        None => (cfg.max_range, Label::NoReturn),
        Some(r) => {
            let sigma = cfg.noise_abs + cfg.noise_rel * r.distance;
            ((r.distance + sigma * n).clamp(0.0, cfg.max_range), r.label)
        }
    };
    let point = origin + dir * distance;
    let hit = match ret {
        Some(r) if !dropped => {
            let sub = link_pose
                .transform_vector(sensor.rays[(r.ray as usize).min(sensor.rays.len() - 1)]);
            origin + sub * r.distance
        }
        _ => point,
    };
    Reading {
        distance,
        label,
        origin: origin.into(),
        direction: dir.into(),
        point: point.into(),
        hit: hit.into(),
    }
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
    }

    #[test]
    fn layout_points_radially_outward() {
        let cfg = TofConfig::default();
        let s = layout(&cfg, &crate::RobotConfig::default().link_radius);
        assert_eq!(s.len(), 48);
        for sensor in &s {
            let (a, b) = link_axis(sensor.link);
            let axis = (b - a).normalize();
            assert!(
                sensor.rays[0].dot(axis).abs() < 1e-5,
                "centre ray not perpendicular to the link"
            );
            // The origin lies off the link axis, in the centre ray's direction.
            let rel = sensor.origin - a;
            let radial = rel - axis * rel.dot(axis);
            assert!(radial.normalize().dot(sensor.rays[0]) > 0.999);
        }
    }

    #[test]
    fn fov_out_of_range_is_rejected() {
        for fov in [0.0, -0.1, std::f32::consts::PI, f32::NAN] {
            let cfg = TofConfig {
                fov,
                ..TofConfig::default()
            };
            assert!(
                cfg.validate()
                    .unwrap_err()
                    .to_string()
                    .contains("sensors.fov")
            );
        }
        let cfg = TofConfig {
            rings: vec![RingConfig {
                link: 7,
                position: 0.5,
            }],
            ..TofConfig::default()
        };
        assert!(
            cfg.validate()
                .unwrap_err()
                .to_string()
                .contains("sensors.rings[0].link")
        );
    }
}
