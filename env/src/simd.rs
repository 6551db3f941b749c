//! The SIMD lanes the ray casts run in: [`F`], one register of [`LANES`] `f32`s
//! ([`wide::f32x4`]: SSE2 on x86-64, NEON on aarch64, plain arrays elsewhere), and a
//! [`Packet`] of four directions in it. The bottom of the sensing files: the sensors keep
//! their rays in lanes (`sensor.rs`), link frames rotate them (`frame.rs`), the analytic
//! caster tests them (`analytic/`); this file imports none of those.

use rapier3d::prelude::Vector;
use wide::f32x4;

/// One SIMD register of four `f32` lanes.
pub(crate) type F = f32x4;

/// Rays per packet.
pub(crate) const LANES: usize = 4;

/// Four directions (world frame; unit to about 1e-6, as rotated), structure of arrays.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Packet {
    pub x: F,
    pub y: F,
    pub z: F,
}

impl Packet {
    /// `lanes` (x, y and z lanes of four directions) rotated by the matrix whose columns are
    /// `c0`, `c1`, `c2`.
    #[inline(always)]
    pub fn rotated(lanes: &[F; 3], c0: Vector, c1: Vector, c2: Vector) -> Packet {
        let [lx, ly, lz] = *lanes;
        let s = F::splat;
        Packet {
            x: lx * s(c0.x) + ly * s(c1.x) + lz * s(c2.x),
            y: lx * s(c0.y) + ly * s(c1.y) + lz * s(c2.y),
            z: lx * s(c0.z) + ly * s(c1.z) + lz * s(c2.z),
        }
    }

    #[inline(always)]
    pub(crate) fn dot(&self, v: &[F; 3]) -> F {
        self.x * v[0] + self.y * v[1] + self.z * v[2]
    }
}

/// Splats a vector into three lanes-wide registers.
#[inline(always)]
pub(crate) fn splat3(v: Vector) -> [F; 3] {
    [F::splat(v.x), F::splat(v.y), F::splat(v.z)]
}

/// One vector per lane, as x, y and z registers.
#[inline(always)]
pub(crate) fn lanes3(v: &[Vector; LANES]) -> [F; 3] {
    [
        F::from(v.map(|p| p.x)),
        F::from(v.map(|p| p.y)),
        F::from(v.map(|p| p.z)),
    ]
}
