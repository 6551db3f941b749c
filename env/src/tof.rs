//! The time-of-flight rangers: [`TofConfig`] (by default three rings of 16 single-zone
//! sensors on the arm's links, each modelled after ST's VL53L0X: one distance per reading, 25°
//! field of view, 2 m range; a ring may carry multizone sensors instead, [`SensorKind`] and
//! [`crate::zones`]) and the ranger model that turns a caster's noise-free return into a
//! [`Reading`].
//!
//! Every reading — a single-zone sensor's, or one zone of a multizone sensor — goes through
//! the same model, with its kind's parameters (its [`Cone`]): a return beyond the kind's range
//! is no target; the range gets a bias `bias_abs + bias_rel · d` and Gaussian noise of standard
//! deviation `noise_abs + noise_rel · d` (d the true range); the reading may be lost (dropout)
//! or flagged invalid. The reading reports its [`Status`] and its range sigma
//! (`noise_abs + noise_rel · distance`, at the reported distance, as a sensor estimates it).
//! It carries only what a real robot has; the true hit of the ray that returned goes to
//! [`crate::Info::true_hits`].
//!
//! Timing: the env reports every sensor once per step, so its step (`physics.sensor_period`)
//! follows the slowest sensor: it must be at least every multizone kind's frame period
//! ([`crate::EnvConfig::validate`] checks it). The single-zone kind reports every step.

use rand::{RngExt, rngs::StdRng};
use rand_distr::{Distribution, StandardNormal};
use rapier3d::prelude::{Pose, Vector};
use serde::{Deserialize, Serialize};

use crate::caster::CasterKind;
use crate::error::ConfigError;
use crate::field::Field;
use crate::label::Label;
use crate::reading::Reading;
use crate::robot::{LINK_NAMES, NUM_JOINTS};
use crate::robot_model::RobotModel;
use crate::sensor::{Cone, Return, Sensor, SensorLayout, SensorSpec, place, ring_mounts};
use crate::status::Status;
use crate::validate::{check_finite, check_positive};
use crate::zones::{MultizoneConfig, SensorKind};

/// One ring of rangers around a link.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RingConfig {
    /// The link it is strapped to: 1 = shoulder, 2 = upper arm, 3 = forearm, 4..=6 = wrists.
    pub link: usize,
    /// Where along the link's main segment the ring sits, 0 = proximal end, 1 = distal end.
    pub position: f32,
    /// The ranger this ring carries; unset, `sensors.kind`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kind: Option<SensorKind>,
}

impl Default for RingConfig {
    /// A ring at the middle of the upper arm.
    fn default() -> Self {
        RingConfig {
            link: 2,
            position: 0.5,
            kind: None,
        }
    }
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
    /// Whether every reading (single-zone or zone) casts one more ray, along its continuous
    /// field of view's steepest direction into the floor, so that the floor is ranged at its
    /// nearest point in the field as a real ranger sees it; the sampled rays alone find it
    /// beyond that at a slant ([`crate::low_level::Field`]). Default true; false gives the
    /// sampled rays only (the MuJoCo comparison's scenes, which cast exactly those).
    pub floor_ray: bool,
    /// Range noise standard deviation proportional to the range (fraction). Default 0.015.
    pub noise_rel: f32,
    /// Range noise standard deviation floor (m). Default 0.005.
    pub noise_abs: f32,
    /// Probability that a reading is lost (reported as [`Label::Dropout`]). Default 0.
    pub dropout: f32,
    /// Range bias at zero range (m) of the single-zone ranger. Default 0.
    pub bias_abs: f32,
    /// Range bias proportional to the range, single-zone, in (−0.5, 0.5). Default 0.
    pub bias_rel: f32,
    /// Probability that a single-zone reading is flagged invalid ([`Status::Invalid`],
    /// labelled [`Label::Dropout`]). Default 0.
    pub invalid: f32,
    /// The ray caster: `"analytic"` (default; closed-form tests, same results) or `"rapier"`
    /// (rapier's query pipeline, the reference).
    pub caster: CasterKind,
    /// The ranger of every ring that does not name its own (`rings[k].kind`):
    /// `"single_zone"` (default: the fields above) or `"multizone"` (`multizone`).
    pub kind: SensorKind,
    /// The multizone ranger (used by multizone rings only). Default an 8×8 VL53L5CX.
    pub multizone: MultizoneConfig,
}

impl Default for TofConfig {
    fn default() -> Self {
        TofConfig {
            rings: vec![
                RingConfig {
                    link: 2,
                    position: 0.5,
                    kind: None,
                },
                RingConfig {
                    link: 3,
                    position: 0.5,
                    kind: None,
                },
                RingConfig {
                    link: 5,
                    position: 0.5,
                    kind: None,
                },
            ],
            sensors_per_ring: 16,
            standoff: 0.01,
            fov: 25.0_f32.to_radians(),
            max_range: 2.0,
            rays_per_sensor: 9,
            floor_ray: true,
            noise_rel: 0.015,
            noise_abs: 0.005,
            dropout: 0.0,
            bias_abs: 0.0,
            bias_rel: 0.0,
            invalid: 0.0,
            caster: CasterKind::default(),
            kind: SensorKind::default(),
            multizone: MultizoneConfig::default(),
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
        for (name, v) in [
            ("sensors.dropout", self.dropout),
            ("sensors.invalid", self.invalid),
        ] {
            check_finite(name, v)?;
            if !(0.0..=1.0).contains(&v) {
                return Err(ConfigError::invalid(
                    name,
                    v,
                    "a probability must be in [0, 1]",
                ));
            }
        }
        check_finite("sensors.bias_abs", self.bias_abs)?;
        if self.bias_abs.abs() > 0.5 {
            return Err(ConfigError::invalid(
                "sensors.bias_abs",
                self.bias_abs,
                "must be in [-0.5, 0.5] m",
            ));
        }
        check_finite("sensors.bias_rel", self.bias_rel)?;
        if self.bias_rel.abs() >= 0.5 {
            return Err(ConfigError::invalid(
                "sensors.bias_rel",
                self.bias_rel,
                "must be in (-0.5, 0.5)",
            ));
        }
        if self.uses(SensorKind::Multizone) {
            self.multizone.validate("sensors.multizone")?;
            let zones = self.num_readings();
            if zones > 1 << 16 {
                return Err(ConfigError::invalid(
                    "sensors.sensors_per_ring",
                    self.sensors_per_ring,
                    format!("{zones} readings per frame: at most 65536"),
                ));
            }
        }
        Ok(())
    }

    /// The kind of ring `k`: its own, or `sensors.kind`.
    pub fn ring_kind(&self, k: usize) -> SensorKind {
        self.rings.get(k).and_then(|r| r.kind).unwrap_or(self.kind)
    }

    /// Whether some ring carries `kind`.
    pub fn uses(&self, kind: SensorKind) -> bool {
        (0..self.rings.len()).any(|k| self.ring_kind(k) == kind)
    }

    /// Total number of sensors (rings × sensors per ring); a multizone sensor counts once.
    pub fn num_sensors(&self) -> usize {
        self.rings.len() * self.sensors_per_ring
    }

    /// Readings per frame: one per single-zone sensor, one per zone of a multizone sensor.
    pub fn num_readings(&self) -> usize {
        (0..self.rings.len())
            .map(|k| self.sensors_per_ring * self.readings_per_sensor(self.ring_kind(k)))
            .sum()
    }

    /// Readings one sensor of `kind` gives per frame (1, or its zones).
    pub fn readings_per_sensor(&self, kind: SensorKind) -> usize {
        match kind {
            SensorKind::SingleZone => 1,
            SensorKind::Multizone => self.multizone.zone_count(),
        }
    }

    /// Rays cast per frame (every reading's sampled rays).
    pub fn rays_per_frame(&self) -> usize {
        (0..self.rings.len())
            .map(|k| {
                self.sensors_per_ring
                    * match self.ring_kind(k) {
                        SensorKind::SingleZone => self.rays_per_sensor,
                        SensorKind::Multizone => {
                            self.multizone.zone_count() * self.multizone.rays_per_zone
                        }
                    }
            })
            .sum()
    }

    /// The longest range of any kind in use (m): how far the casters look.
    pub fn scan_range(&self) -> f32 {
        let mut r = if self.uses(SensorKind::SingleZone) {
            self.max_range
        } else {
            0.0
        };
        if self.uses(SensorKind::Multizone) {
            r = r.max(self.multizone.max_range);
        }
        r
    }

    /// The slowest frame period among the kinds in use (s) and the field that sets it: what
    /// `physics.sensor_period` must reach. `None` when only single-zone rings are used (they
    /// report every step).
    pub fn slowest_frame(&self) -> Option<(&'static str, f32)> {
        self.uses(SensorKind::Multizone).then_some((
            "sensors.multizone.frame_period",
            self.multizone.frame_period,
        ))
    }

    /// The single-zone sensors' cone.
    pub fn cone(&self) -> Cone {
        Cone {
            half_angle: 0.5 * self.fov,
            max_range: self.max_range,
            rays: self.rays_per_sensor,
            noise_abs: self.noise_abs,
            noise_rel: self.noise_rel,
            bias_abs: self.bias_abs,
            bias_rel: self.bias_rel,
            invalid: self.invalid,
            dropout: self.dropout,
            zone: None,
        }
    }

    /// The cone of zone (i, j) of the multizone sensors.
    pub fn zone_cone(&self, i: usize, j: usize) -> Cone {
        let m = &self.multizone;
        let cell = m.cell(i, j);
        Cone {
            half_angle: cell.equal_area_half_angle(),
            max_range: m.max_range,
            rays: m.rays_per_zone,
            noise_abs: m.noise_abs,
            noise_rel: m.noise_rel,
            bias_abs: m.bias_abs,
            bias_rel: m.bias_rel,
            invalid: m.invalid,
            dropout: m.dropout,
            zone: Some(cell),
        }
    }

    /// The cones of one sensor of ring `k`, in reading order (zones row-major).
    fn ring_cones(&self, k: usize) -> Vec<Cone> {
        match self.ring_kind(k) {
            SensorKind::SingleZone => vec![self.cone()],
            SensorKind::Multizone => {
                let n = self.multizone.zones;
                (0..n * n).map(|z| self.zone_cone(z / n, z % n)).collect()
            }
        }
    }

    /// The readings in order, as a tracker may know them: one entry per single-zone sensor,
    /// one per zone of a multizone sensor (a sensor's zones together, row-major).
    pub fn layout(&self) -> SensorLayout {
        let mut sensors = Vec::with_capacity(self.num_readings());
        for (ring, r) in self.rings.iter().enumerate() {
            let cones = self.ring_cones(ring);
            for _ in 0..self.sensors_per_ring {
                sensors.extend(cones.iter().map(|&cone| SensorSpec {
                    link: r.link,
                    ring,
                    cone,
                }));
            }
        }
        SensorLayout { sensors }
    }

    /// The readings' link-frame geometry on the links of `model`, in layout
    /// order: a multizone sensor gives one [`Sensor`] per zone (same origin and `up`, the
    /// zone's rays). What a robot's software places its readings with from its joint angles
    /// ([`Sensor::place_reading`]), as a replay of a log without the sensors' poses does.
    pub fn place(&self, model: &RobotModel) -> Vec<Sensor> {
        let mut out = Vec::with_capacity(self.num_readings());
        for (k, r) in self.rings.iter().enumerate() {
            match self.ring_kind(k) {
                SensorKind::SingleZone => out.extend(place(
                    &[(r.link, r.position)],
                    self.sensors_per_ring,
                    self.standoff,
                    &self.cone(),
                    model,
                )),
                SensorKind::Multizone => {
                    let m = &self.multizone;
                    let mounts = ring_mounts(
                        model,
                        r.link,
                        r.position,
                        self.sensors_per_ring,
                        self.standoff,
                    );
                    for mount in mounts {
                        for z in 0..m.zone_count() {
                            let cell = m.cell(z / m.zones, z % m.zones);
                            out.push(
                                Sensor::new(
                                    mount.link,
                                    mount.origin,
                                    cell.rays(mount.dir, mount.axis, m.rays_per_zone),
                                    mount.axis,
                                )
                                .with_field(Field::Square {
                                    corners: cell.corners(mount.dir, mount.axis),
                                }),
                            );
                        }
                    }
                }
            }
        }
        out
    }
}

/// Turns a noise-free nearest return into a reading with the range model of `cone` (the
/// reading's kind): no target beyond its range, bias and range noise, dropouts and invalid
/// readings, the reported status and sigma; and fills the world-frame geometry. `link_pose` is
/// the world pose of the sensor's link; `floor_dir`, when set, is the world direction of the
/// ray that returned (the floor ray, not one of the sensor's own). Returns the truth of the
/// reading: the true hit of the ray that returned (world frame, m; the reading's `point` when there is no return, a dropout
/// or an invalid reading) and what it hit. Writes the reading into `out` field by field: built on the stack and
/// copied, each reading cost a store-forwarding stall (31 % of the 48-ray scan's samples in
/// `perf record`, the caller's copy inlined there).
pub(crate) fn make_reading(
    cone: &Cone,
    sensor: &Sensor,
    link_pose: &Pose,
    ret: Option<Return>,
    floor_dir: Option<Vector>,
    rng: &mut StdRng,
    out: &mut Reading,
) -> ([f32; 3], Label) {
    let origin = link_pose.transform_point(sensor.origin);
    let dir = link_pose.transform_vector(sensor.rays[0]);
    // Draw the noise variates unconditionally so the random stream does not depend on what was
    // hit; the dropout and invalid draws only when their probability is set (the default
    // single-zone ranger draws one normal per reading, as it always has).
    let n: f32 = StandardNormal.sample(rng);
    let dropped = cone.dropout > 0.0 && rng.random::<f32>() < cone.dropout;
    let invalid = cone.invalid > 0.0 && rng.random::<f32>() < cone.invalid;
    // The casters look as far as the longest-ranged kind: a farther return is no target here.
    let ret = ret.filter(|r| r.distance <= cone.max_range);
    let (distance, label, status) = match ret {
        _ if dropped => (cone.max_range, Label::Dropout, Status::Dropout),
        Some(_) if invalid => (cone.max_range, Label::Dropout, Status::Invalid),
        None => (cone.max_range, Label::NoReturn, Status::NoTarget),
        Some(r) => {
            let sigma = cone.noise_abs + cone.noise_rel * r.distance;
            (
                (r.distance + cone.bias(r.distance) + sigma * n).clamp(0.0, cone.max_range),
                r.label,
                Status::Valid,
            )
        }
    };
    let point = origin + dir * distance;
    let hit = match ret {
        Some(r) if status == Status::Valid => {
            // The centre ray's direction is `dir`, already transformed.
            let along = match floor_dir {
                Some(d) => d,
                None if r.ray == 0 => dir,
                None => link_pose
                    .transform_vector(sensor.rays[(r.ray as usize).min(sensor.rays.len() - 1)]),
            };
            origin + along * r.distance
        }
        _ => point,
    };
    out.distance = distance;
    out.origin = origin.into();
    out.direction = dir.into();
    out.up = link_pose.transform_vector(sensor.up).into();
    out.point = point.into();
    out.status = status;
    out.sigma = cone.noise_sigma(distance);
    (hit.into(), label)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_lists_every_sensor_in_reading_order() {
        let cfg = TofConfig::default();
        let l = cfg.layout();
        assert_eq!(l.len(), 48);
        assert_eq!(l.sensors[0].link, 2);
        assert_eq!(l.sensors[16].link, 3);
        assert_eq!(l.sensors[47].ring, 2);
        assert!((l.sensors[5].cone.half_angle - 12.5f32.to_radians()).abs() < 1e-6);
        assert_eq!(l.sensors[5].cone.rays, 9);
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
                kind: None,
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
