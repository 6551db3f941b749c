//! Multizone rangers — ST's VL53L5CX / VL53L8CX / VL53L7CX and ams' TMF8828 class: one part
//! that reports a 4×4 or 8×8 grid of distances over a square field of view. Here:
//! [`SensorKind`] (which ranger a ring carries), [`MultizoneConfig`] (its parameters, with
//! defaults from the datasheets and a published characterisation) and the zone grid
//! ([`ZoneCell`], the sampled rays of one zone).
//!
//! ## Zone geometry
//! A sensor's frame has +z along its optical axis and +x along `up` (for a ring sensor, the
//! link's axis); +y = z × x. A direction with sensor-frame components (x, y, z), z > 0, has the
//! angles α = atan(x / z) and β = atan(y / z). The field of view is the rectangle
//! α ∈ [−F₀/2, F₀/2], β ∈ [−F₁/2, F₁/2] (`fov = [F₀, F₁]`, each in (0°, 90°]), and zone (i, j)
//! of an n × n grid is the cell α ∈ [−F₀/2 + i·F₀/n, −F₀/2 + (i+1)·F₀/n), β likewise with j:
//! the cells tile the field of view without gaps or overlaps (the far edges belong to the last
//! row and column). A sensor's zones are readings `i·n + j` in its block of the layout.
//!
//! Each zone is its own narrow cone to the casters: its rays are the cell's centre (ray 0, the
//! reading's `direction`) and `rays_per_zone − 1` more spread over the cell by the R2
//! low-discrepancy sequence; the zone reads the nearest return among them, with the same labels
//! and own-link exclusion as a single-zone sensor. The reported distance is the range along
//! the zone's centre ray (ST's drivers report the perpendicular distance, range × cos of the
//! zone's angle from the axis: the same information given the zone's direction).
//!
//! ## Sources for the defaults
//! - Field of view, range, zones and frame rates: ST's VL53L5CX datasheet (DS13754) and its
//!   driver manual (UM2884): 45° × 45° (63° diagonal), up to 400 cm, 4×4 at up to 60 Hz and
//!   8×8 at up to 15 Hz; the VL53L8CX has the same grid and square FoV (65° diagonal), the
//!   VL53L7CX 60° × 60° (90° diagonal); ams' TMF8828 (DS000693) 8×8 over 63° diagonal up to
//!   5 m, ±3 % / ±10 mm.
//! - Measured effects: Caroleo, Albini, De Martini, Barfoot and Maiolino, *Tiny LiDARs for
//!   Manipulator Self-Awareness: Sensor Characterization and Initial Localization
//!   Experiments*, arXiv:2503.03449 (2025), and Caroleo, Albini and Maiolino, *On the
//!   Characterisation of the Time-of-Flight VL53L5CX Sensor by STMicroelectronics for Indoor
//!   Robotics Applications* (2025): VL53L5CX units on a manipulator show a near-linear
//!   range-dependent bias, larger uncertainty on dark targets, and invalid measurements below
//!   10 % of zones. The defaults below follow those findings in form; the coefficients
//!   (`bias_rel` 1 %, `invalid` 5 %) are our choice inside the reported bounds, not values
//!   fitted in the papers — replace them with a calibration of your units.

use rapier3d::prelude::Vector;
use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::validate::{check_finite, check_positive};

/// Which ranger a ring carries.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SensorKind {
    /// One distance per sensor over a round cone (VL53L0X-like): the `sensors.fov`,
    /// `sensors.max_range`, `sensors.rays_per_sensor` and noise fields. The default, and the
    /// paper's.
    #[default]
    SingleZone,
    /// A 4×4 or 8×8 grid of zones over a square field of view: `sensors.multizone`.
    Multizone,
}

impl SensorKind {
    /// The snake-case name used in configs and reports.
    pub fn name(self) -> &'static str {
        match self {
            SensorKind::SingleZone => "single_zone",
            SensorKind::Multizone => "multizone",
        }
    }
}

/// The multizone ranger of rings whose kind is [`SensorKind::Multizone`]. `Default`: a
/// VL53L5CX in 8×8 mode at its fastest rate (see the module docs for the sources).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MultizoneConfig {
    /// Zones per side: 4 (a 4×4 grid) or 8 (8×8). Default 8.
    pub zones: usize,
    /// Field of view (rad) along the sensor's +x (for a ring sensor: along the link) and
    /// across it, each in (0°, 90°]. Default 45° × 45° (VL53L5CX, VL53L8CX; a VL53L7CX is
    /// 60° × 60°).
    pub fov: [f32; 2],
    /// Maximum range (m); nothing farther gives a return. Default 4.0 (ST: up to 400 cm).
    pub max_range: f32,
    /// Rays the simulator samples each zone with, in 1..=64; 1 = the zone's centre ray only.
    /// Default 4.
    pub rays_per_zone: usize,
    /// Frame period (s): one full grid of distances. At least 1/60 s for 4×4 and 1/15 s for
    /// 8×8 (the parts' fastest rates). Default 1/15 s. The env reports every sensor once per
    /// step, so `physics.sensor_period` must be at least this: the env's step follows the
    /// slowest sensor.
    pub frame_period: f32,
    /// Range noise standard deviation floor (m), >= 0. Default 0.005 (the single-zone
    /// default: the study then compares geometry, not noise).
    pub noise_abs: f32,
    /// Range noise standard deviation proportional to the range, >= 0. Default 0.015.
    pub noise_rel: f32,
    /// Range bias at zero range (m): the reading is `true + bias_abs + bias_rel · true` plus
    /// noise. Default 0.
    pub bias_abs: f32,
    /// Range bias proportional to the range, in (−0.5, 0.5). Default 0.01 (a near-linear
    /// range-dependent bias, as Caroleo et al. measured; the slope is our choice).
    pub bias_rel: f32,
    /// Probability that a zone's measurement is invalid ([`crate::Status::Invalid`]), in
    /// [0, 1]. Default 0.05 (Caroleo et al.: invalid rates below 10 %).
    pub invalid: f32,
    /// Probability that a zone's reading is lost ([`crate::Status::Dropout`]), in [0, 1].
    /// Default 0.
    pub dropout: f32,
}

impl Default for MultizoneConfig {
    fn default() -> Self {
        MultizoneConfig {
            zones: 8,
            fov: [45.0_f32.to_radians(); 2],
            max_range: 4.0,
            rays_per_zone: 4,
            frame_period: 1.0 / 15.0,
            noise_abs: 0.005,
            noise_rel: 0.015,
            bias_abs: 0.0,
            bias_rel: 0.01,
            invalid: 0.05,
            dropout: 0.0,
        }
    }
}

/// The fastest frame rate (Hz) of an n × n grid: 60 for 4×4, 15 for 8×8 (VL53L5CX/L8CX/L7CX).
pub fn max_frame_rate(zones: usize) -> Option<f32> {
    match zones {
        4 => Some(60.0),
        8 => Some(15.0),
        _ => None,
    }
}

impl MultizoneConfig {
    /// Checks every field; `prefix` is this block's dotted path (`sensors.multizone`).
    pub fn validate(&self, prefix: &str) -> Result<(), ConfigError> {
        let f = |name: &str| format!("{prefix}.{name}");
        let Some(rate) = max_frame_rate(self.zones) else {
            return Err(ConfigError::invalid(
                f("zones"),
                self.zones,
                "must be 4 (a 4×4 grid) or 8 (8×8)",
            ));
        };
        for (k, v) in self.fov.iter().enumerate() {
            let name = f(&format!("fov[{k}]"));
            check_finite(&name, *v)?;
            if !(*v > 0.0 && *v <= std::f32::consts::FRAC_PI_2 * (1.0 + 1e-6)) {
                return Err(ConfigError::invalid(
                    name,
                    v,
                    format!(
                        "field of view must be in (0°, 90°], i.e. (0, π/2] rad; got {:.1}°",
                        v.to_degrees()
                    ),
                ));
            }
        }
        check_positive(&f("max_range"), self.max_range)?;
        if self.rays_per_zone == 0 || self.rays_per_zone > 64 {
            return Err(ConfigError::invalid(
                f("rays_per_zone"),
                self.rays_per_zone,
                "must be in 1..=64",
            ));
        }
        check_finite(&f("frame_period"), self.frame_period)?;
        let fastest = 1.0 / rate;
        if self.frame_period < fastest * (1.0 - 1e-4) || self.frame_period > 1.0 {
            return Err(ConfigError::invalid(
                f("frame_period"),
                self.frame_period,
                format!(
                    "a {n}×{n} sensor delivers at most {rate} frames/s: the frame period must be in [{fastest:.4}, 1] s",
                    n = self.zones
                ),
            ));
        }
        for (name, v) in [("noise_abs", self.noise_abs), ("noise_rel", self.noise_rel)] {
            check_finite(&f(name), v)?;
            if v < 0.0 {
                return Err(ConfigError::invalid(f(name), v, "noise must be >= 0"));
            }
        }
        check_finite(&f("bias_abs"), self.bias_abs)?;
        if self.bias_abs.abs() > 0.5 {
            return Err(ConfigError::invalid(
                f("bias_abs"),
                self.bias_abs,
                "must be in [-0.5, 0.5] m",
            ));
        }
        check_finite(&f("bias_rel"), self.bias_rel)?;
        if self.bias_rel.abs() >= 0.5 {
            return Err(ConfigError::invalid(
                f("bias_rel"),
                self.bias_rel,
                "must be in (-0.5, 0.5)",
            ));
        }
        for (name, v) in [("invalid", self.invalid), ("dropout", self.dropout)] {
            check_finite(&f(name), v)?;
            if !(0.0..=1.0).contains(&v) {
                return Err(ConfigError::invalid(
                    f(name),
                    v,
                    "a probability must be in [0, 1]",
                ));
            }
        }
        Ok(())
    }

    /// Zones per sensor (n²).
    pub fn zone_count(&self) -> usize {
        self.zones * self.zones
    }

    /// Zone (i, j) of this grid.
    pub fn cell(&self, i: usize, j: usize) -> ZoneCell {
        ZoneCell {
            zones: self.zones as u8,
            i: i as u8,
            j: j as u8,
            fov: self.fov,
        }
    }
}

/// One zone of a multizone sensor: its place in the n × n grid and the grid's field of view.
/// See the module docs for the angles.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ZoneCell {
    /// Zones per side, n.
    pub zones: u8,
    /// Row: the cell's index along the sensor's +x (`up`), 0..n.
    pub i: u8,
    /// Column: its index along +y, 0..n.
    pub j: u8,
    /// The sensor's field of view (rad) along +x and +y.
    pub fov: [f32; 2],
}

/// R2 sequence constants (Roberts 2018): 1/φ₂ and 1/φ₂², φ₂ the plastic number.
const R2: [f64; 2] = [0.754_877_666_246_692_8, 0.569_840_290_998_053_2];

impl ZoneCell {
    /// The cell's angle ranges (rad): `[α_lo, α_hi]` and `[β_lo, β_hi]`.
    pub fn bounds(&self) -> [[f32; 2]; 2] {
        let n = self.zones as f32;
        let along = |k: u8, f: f32| {
            let w = f / n;
            [-0.5 * f + k as f32 * w, -0.5 * f + (k as f32 + 1.0) * w]
        };
        [along(self.i, self.fov[0]), along(self.j, self.fov[1])]
    }

    /// The angles (α, β) (rad) of the point `(u, v)` ∈ [0, 1)² of the cell.
    fn angles_at(&self, u: f32, v: f32) -> (f32, f32) {
        let [a, b] = self.bounds();
        (a[0] + u * (a[1] - a[0]), b[0] + v * (b[1] - b[0]))
    }

    /// Half-angle (rad) of the round cone with the cell's solid angle (small-angle): what a
    /// model that treats the zone as a cone uses.
    pub fn equal_area_half_angle(&self) -> f32 {
        let n = self.zones as f32;
        (self.fov[0] * self.fov[1] / (std::f32::consts::PI * n * n)).sqrt()
    }

    /// The cell's `m` sampled rays for a sensor of unit axis `ez` and reference direction `ex`
    /// (any frame; `ex` is made perpendicular to `ez`): ray 0 through the cell's centre, the
    /// others at the R2 points `(frac(½ + k/φ₂), frac(½ + k/φ₂²))` of the cell.
    pub fn rays(&self, ez: Vector, ex: Vector, m: usize) -> Vec<Vector> {
        let (ex, ey) = frame(ez, ex);
        (0..m)
            .map(|k| {
                let u = (0.5 + k as f64 * R2[0]).fract() as f32;
                let v = (0.5 + k as f64 * R2[1]).fract() as f32;
                let (a, b) = self.angles_at(u, v);
                (ex * a.tan() + ey * b.tan() + ez).normalize()
            })
            .collect()
    }

    /// The unit directions of the cell's four corners, in order around it, for a sensor of unit
    /// axis `ez` and reference direction `ex` (as [`ZoneCell::rays`]): the edges of the zone's
    /// continuous field of view.
    pub fn corners(&self, ez: Vector, ex: Vector) -> [Vector; 4] {
        let (ex, ey) = frame(ez, ex);
        let [a, b] = self.bounds();
        [(a[0], b[0]), (a[1], b[0]), (a[1], b[1]), (a[0], b[1])]
            .map(|(a, b)| (ex * a.tan() + ey * b.tan() + ez).normalize())
    }

    /// The sensor's axis, recovered from the cell's centre direction `centre` (a reading's
    /// `direction`) and the sensor's reference direction `ex` (its `up`, perpendicular to the
    /// axis): the centre is
    /// `normalize(tan α·ex + tan β·ey + ez)`, so removing `ex` leaves `sin β·ey + cos β·ez`,
    /// which a rotation by −β about `ex` turns into `ez`.
    pub fn sensor_axis(&self, centre: Vector, ex: Vector) -> Vector {
        let (_, b) = self.angles_at(0.5, 0.5);
        let ex = ex.normalize();
        let w = (centre - ex * centre.dot(ex)).normalize();
        (w * b.cos() + ex.cross(w) * b.sin()).normalize()
    }

    /// Whether direction `d` (the frame of `ez`, `ex`) lies in this cell.
    pub fn contains(&self, d: Vector, ez: Vector, ex: Vector) -> bool {
        zone_of(d, ez, ex, self.fov, self.zones as usize)
            == Some((self.i as usize, self.j as usize))
    }
}

/// The sensor frame's +x and +y for axis `ez` and reference `ex` (made perpendicular).
fn frame(ez: Vector, ex: Vector) -> (Vector, Vector) {
    let ex = (ex - ez * ex.dot(ez)).normalize();
    (ex, ez.cross(ex))
}

/// The zone (i, j) of an n × n grid over `fov` that direction `d` falls in, for a sensor of
/// axis `ez` and reference `ex`; `None` outside the field of view (or behind the sensor).
pub fn zone_of(
    d: Vector,
    ez: Vector,
    ex: Vector,
    fov: [f32; 2],
    n: usize,
) -> Option<(usize, usize)> {
    let (ex, ey) = frame(ez, ex);
    let z = d.dot(ez);
    if z <= 0.0 {
        return None;
    }
    let index = |t: f32, f: f32| {
        let a = t.atan();
        if a < -0.5 * f || a > 0.5 * f {
            return None;
        }
        let k = ((a + 0.5 * f) / f * n as f32).floor() as usize;
        Some(k.min(n - 1))
    };
    Some((index(d.dot(ex) / z, fov[0])?, index(d.dot(ey) / z, fov[1])?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rays_stay_in_their_cell_and_the_axis_is_recovered() {
        let cfg = MultizoneConfig::default();
        // A reading's `up` is perpendicular to the sensor's axis, as `sensor_axis` assumes.
        let ez = Vector::new(0.3, -0.8, 0.2).normalize();
        let ex = (Vector::Z - ez * ez.z).normalize();
        for i in 0..8 {
            for j in 0..8 {
                let cell = cfg.cell(i, j);
                let rays = cell.rays(ez, ex, 9);
                for r in &rays {
                    assert!((r.length() - 1.0).abs() < 1e-5);
                    assert!(cell.contains(*r, ez, ex), "({i}, {j}): {r:?}");
                }
                let axis = cell.sensor_axis(rays[0], ex);
                assert!(
                    (axis - ez).length() < 1e-5,
                    "({i}, {j}): {axis:?} vs {ez:?}"
                );
            }
        }
    }

    #[test]
    fn validation_names_the_field() {
        let bad = [
            (
                MultizoneConfig {
                    zones: 6,
                    ..Default::default()
                },
                "zones",
            ),
            (
                MultizoneConfig {
                    fov: [0.0, 0.5],
                    ..Default::default()
                },
                "fov[0]",
            ),
            (
                MultizoneConfig {
                    fov: [0.5, 1.6],
                    ..Default::default()
                },
                "fov[1]",
            ),
            (
                MultizoneConfig {
                    frame_period: 0.05,
                    ..Default::default()
                },
                "frame_period",
            ),
            (
                MultizoneConfig {
                    rays_per_zone: 0,
                    ..Default::default()
                },
                "rays_per_zone",
            ),
            (
                MultizoneConfig {
                    invalid: 1.5,
                    ..Default::default()
                },
                "invalid",
            ),
        ];
        for (cfg, field) in bad {
            let e = cfg.validate("sensors.multizone").unwrap_err().to_string();
            assert!(e.contains(&format!("sensors.multizone.{field}")), "{e}");
        }
        MultizoneConfig::default()
            .validate("sensors.multizone")
            .unwrap();
        // 4×4 runs at up to 60 Hz; 90° is allowed.
        MultizoneConfig {
            zones: 4,
            frame_period: 1.0 / 60.0,
            fov: [std::f32::consts::FRAC_PI_2; 2],
            ..Default::default()
        }
        .validate("sensors.multizone")
        .unwrap();
    }
}
