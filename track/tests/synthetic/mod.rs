//! Synthetic worlds for the filter tests: a random-turn walker like the env's (no physics) and
//! hand-built ToF readings of a capsule person from rings of sensors, with the sensor layout
//! that explains them. A hand-built frame carries its readings' classes beside them
//! ([`Frame::labels`]): the truth of this world, which is what the filters' unit tests hand
//! the filters (no twin here: there is no arm to tell the person from).

#![allow(dead_code)] // each test file uses part of it

use insideout_env::geometry::ray_vertical_capsule;
use insideout_env::rapier3d::prelude::Vector as Vec3;
use insideout_env::{Cone, Label, Reading, SensorLayout, SensorSpec};
use insideout_track::FrameInput;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, Normal, StandardNormal};

/// Frame period (s).
pub const DT: f32 = 0.03;

/// Sensors per synthetic ring.
pub const PER_RING: usize = 16;

/// A VL53L0X-like cone sampled by 9 rays, as the env's default sensors (no noise).
pub fn cone() -> Cone {
    Cone {
        half_angle: 12.5f32.to_radians(),
        max_range: 2.0,
        rays: 9,
        noise_abs: 0.0,
        noise_rel: 0.0,
        bias_abs: 0.0,
        bias_rel: 0.0,
        invalid: 0.0,
        dropout: 0.0,
        zone: None,
    }
}

/// The layout of `rings` synthetic rings of 16 sensors, ring-major.
pub fn layout(rings: usize) -> SensorLayout {
    SensorLayout {
        sensors: (0..rings * PER_RING)
            .map(|i| SensorSpec {
                link: 2,
                ring: i / PER_RING,
                cone: cone(),
            })
            .collect(),
    }
}

/// A walk at `speed` m/s whose heading diffuses at `turn` rad/√s inside the default room,
/// reflecting at the walls and the 0.6 m disc. Returns (x, y, vx, vy) per frame.
pub fn walk(seed: u64, frames: usize, speed: f32, turn: f32) -> Vec<[f32; 4]> {
    let mut rng = StdRng::seed_from_u64(seed);
    let (mut x, mut y) = (1.2f32, -1.0f32);
    let mut th: f32 = rng.random_range(-std::f32::consts::PI..std::f32::consts::PI);
    let mut out = Vec::with_capacity(frames);
    for _ in 0..frames {
        let n: f32 = StandardNormal.sample(&mut rng);
        th += turn * DT.sqrt() * n;
        let (mut vx, mut vy) = (speed * th.cos(), speed * th.sin());
        if (x + vx * DT).abs() > 2.0 {
            vx = -vx;
        }
        if (y + vy * DT).abs() > 2.0 {
            vy = -vy;
        }
        let (nx, ny) = (x + vx * DT, y + vy * DT);
        let r = nx.hypot(ny);
        if r < 0.6 {
            let (ux, uy) = (nx / r, ny / r);
            let vr = vx * ux + vy * uy;
            if vr < 0.0 {
                vx -= 2.0 * vr * ux;
                vy -= 2.0 * vr * uy;
            }
        }
        th = vy.atan2(vx);
        x += vx * DT;
        y += vy * DT;
        out.push([x, y, vx, vy]);
    }
    out
}

/// Gaussian measurement noise per axis.
pub fn noisy(p: [f32; 4], sigma: f32, rng: &mut StdRng) -> [f32; 2] {
    let n = Normal::new(0.0, sigma).unwrap();
    [p[0] + n.sample(rng), p[1] + n.sample(rng)]
}

/// RMSE (2-D Euclidean) of estimates against truth.
pub fn rmse(pairs: &[([f32; 2], [f32; 2])]) -> f32 {
    let s: f32 = pairs
        .iter()
        .map(|(a, b)| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2))
        .sum();
    (s / pairs.len().max(1) as f32).sqrt()
}

/// One frame's readings and their classes (one per reading, same order).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Frame {
    /// The readings, sensor-layout order.
    pub readings: Vec<Reading>,
    /// What each reading hit, as this synthetic world knows it.
    pub labels: Vec<Label>,
}

impl Frame {
    /// The frame as a tracker's input: readings only.
    pub fn input(&self, dt: f32) -> FrameInput<'_> {
        FrameInput::readings(dt, &self.readings, &self.labels)
    }

    /// Readings classed as the person.
    pub fn humans(&self) -> usize {
        self.labels.iter().filter(|l| **l == Label::Human).count()
    }

    /// Whether any reading is classed as the person.
    pub fn sees(&self) -> bool {
        self.humans() > 0
    }

    /// Appends `other`'s readings and classes (another ring of the same frame).
    pub fn extend(&mut self, other: Frame) {
        self.readings.extend(other.readings);
        self.labels.extend(other.labels);
    }

    /// The readings classed as the person, mutably.
    pub fn humans_mut(&mut self) -> impl Iterator<Item = &mut Reading> {
        self.readings
            .iter_mut()
            .zip(&self.labels)
            .filter(|(_, l)| **l == Label::Human)
            .map(|(r, _)| r)
    }
}

/// Readings of a person (capsule of radius `radius`, height 1.75) at `(px, py)` from a ring of
/// 16 horizontal sensors of radius 0.08 m at height `z` around `centre`, sensor `k` looking
/// along the angle `phase + k·22.5°`, each cone sampled by the env's 9-ray pattern with the
/// ring's axis (+z) as `up`, range 2 m, the nearest return per sensor (no noise). No floor in
/// this world: a cone that misses reads `NoReturn` at 2 m.
pub fn ring_at(centre: [f32; 2], z: f32, phase: f32, px: f32, py: f32, radius: f32) -> Frame {
    let c = cone();
    let (readings, labels) = (0..PER_RING)
        .map(|k| {
            let a = phase + k as f32 * std::f32::consts::TAU / PER_RING as f32;
            let axis = Vec3::new(a.cos(), a.sin(), 0.0);
            let o = Vec3::new(centre[0] + 0.08 * a.cos(), centre[1] + 0.08 * a.sin(), z);
            let nearest = c
                .pattern(axis.to_array(), [0.0, 0.0, 1.0])
                .filter_map(|d| {
                    ray_vertical_capsule(o, Vec3::from(d), px, py, radius, 1.75 - radius, radius)
                })
                .filter(|&t| t <= 2.0)
                .fold(None, |m: Option<f32>, t| Some(m.map_or(t, |m| m.min(t))));
            let (distance, label) = match nearest {
                Some(t) => (t, Label::Human),
                None => (2.0, Label::NoReturn),
            };
            let reading = Reading {
                distance,
                origin: o.to_array(),
                direction: axis.to_array(),
                up: [0.0, 0.0, 1.0],
                point: (o + axis * distance).to_array(),
                ..Reading::default()
            };
            (reading, label)
        })
        .unzip();
    Frame { readings, labels }
}

/// [`ring_at`] for a person of radius 0.2 m, ring at `centre`, no phase.
pub fn ring_readings(centre: [f32; 2], z: f32, px: f32, py: f32) -> Frame {
    ring_at(centre, z, 0.0, px, py, 0.2)
}

/// A reading at `distance` from a sensor at `origin` looking along +x, tilted up by
/// `elev_deg` (negative: down), its `up` in the x-z plane.
pub fn aimed(origin: [f32; 3], elev_deg: f32, distance: f32) -> Reading {
    let e = elev_deg.to_radians();
    let direction = [e.cos(), 0.0, e.sin()];
    Reading {
        distance,
        origin,
        direction,
        up: [-e.sin(), 0.0, e.cos()],
        point: [
            origin[0] + distance * direction[0],
            origin[1],
            origin[2] + distance * direction[2],
        ],
        ..Reading::default()
    }
}
