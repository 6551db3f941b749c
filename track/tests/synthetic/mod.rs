//! Synthetic worlds for the filter tests: a random-turn walker like the env's (no physics) and
//! hand-built ToF readings of a capsule person from a ring of sensors.

#![allow(dead_code)] // each test file uses part of it

use insideout_env::capsule::ray_vertical_capsule;
use insideout_env::tof::cone_directions;
use insideout_env::{Label, Reading};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, Normal, StandardNormal};
use rapier3d::prelude::Vector as Vec3;

/// Frame period (s).
pub const DT: f32 = 0.03;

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

/// Readings of a person (capsule radius 0.2, height 1.75) at `(px, py)` from 16 horizontal
/// sensors on a ring of radius 0.08 at height `z` around `centre`, each a 9-ray 25° cone,
/// range 2 m, the nearest return per sensor (no noise). No floor in this world: a ray that
/// misses reads `NoReturn` at 2 m.
pub fn ring_readings(centre: [f32; 2], z: f32, px: f32, py: f32) -> Vec<Reading> {
    let half = 12.5f32.to_radians();
    (0..16)
        .map(|k| {
            let a = k as f32 * std::f32::consts::TAU / 16.0;
            let axis = Vec3::new(a.cos(), a.sin(), 0.0);
            let o = Vec3::new(centre[0] + 0.08 * a.cos(), centre[1] + 0.08 * a.sin(), z);
            let nearest = cone_directions(axis, Vec3::Z, half, 9)
                .iter()
                .filter_map(|&d| ray_vertical_capsule(o, d, px, py, 0.2, 1.55, 0.2).map(|t| (t, d)))
                .filter(|&(t, _)| t <= 2.0)
                .fold(None, |m: Option<(f32, Vec3)>, h| {
                    Some(m.map_or(h, |m| if h.0 < m.0 { h } else { m }))
                });
            let (distance, label, hit) = match nearest {
                Some((t, d)) => (t, Label::Human, o + d * t),
                None => (2.0, Label::NoReturn, o + axis * 2.0),
            };
            Reading {
                distance,
                label,
                origin: o.to_array(),
                direction: axis.to_array(),
                point: (o + axis * distance).to_array(),
                hit: hit.to_array(),
            }
        })
        .collect()
}
