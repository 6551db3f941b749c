//! The shapes the analytic caster tests, in the world frame: [`Capsule`] (the arm's links, the
//! person), [`Cylinder`] (the base), [`Cuboid`] (the floor slab). Plain data, the bottom of the
//! caster's files: the scene (`scene.rs`) fills them from rapier's colliders, the scalar
//! (`scalar.rs`) and packet (`packet.rs`) ray tests and the cull (`cull.rs`) read them, and
//! this file imports none of those.

use rapier3d::prelude::Vector;

/// A capsule, world frame: segment start `a`, axis `ba = b − a`, `ba·ba` and its inverse
/// (0 for a point segment), squared radius.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Capsule {
    pub a: Vector,
    pub ba: Vector,
    pub baba: f32,
    pub inv_baba: f32,
    pub rr: f32,
}

impl Capsule {
    pub(crate) fn new(a: Vector, b: Vector, radius: f32) -> Self {
        let ba = b - a;
        let baba = ba.dot(ba);
        Capsule {
            a,
            ba,
            baba,
            inv_baba: if baba > 0.0 { 1.0 / baba } else { 0.0 },
            rr: radius * radius,
        }
    }
}

/// A finite cylinder (world frame): centre, unit axis, half height, radius.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Cylinder {
    pub centre: Vector,
    pub axis: Vector,
    pub half_height: f32,
    pub radius: f32,
}

/// An oriented box (world frame): centre, the rows of the world-to-box rotation, half extents.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Cuboid {
    pub centre: Vector,
    pub rows: [Vector; 3],
    pub half: Vector,
}
