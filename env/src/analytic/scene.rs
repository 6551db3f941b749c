//! The scene as the analytic caster holds it: [`AnalyticCaster`] and its gathering. The layout
//! — which collider is which shape, its label, its link, the world geometry of the fixed ones —
//! is read once per world; the moving colliders' poses are re-read only when the world's
//! stamp moves, into the shape arrays and the cull's bounding spheres. What a scan does with
//! them is `scan.rs`.

use rapier3d::prelude::{ColliderHandle, Pose, Vector};

use super::cull::{MAX_SHAPES, Quarters, Spheres};
use super::shapes::{Capsule, Cuboid, Cylinder};
use crate::label::Label;
use crate::robot::NUM_JOINTS;
use crate::world::World;

/// What a shape is, in the collider's own frame (as rapier stores it).
#[derive(Clone, Copy, Debug)]
pub(super) enum Local {
    /// Segment ends and radius.
    Capsule(Vector, Vector, f32),
    /// Half height (along the local y axis) and radius.
    Cylinder(f32, f32),
    /// Half extents.
    Cuboid(Vector),
}

/// One gathered collider: where its world geometry goes and where it comes from.
#[derive(Clone, Copy, Debug)]
pub(super) struct Slot {
    pub(super) collider: ColliderHandle,
    pub(super) local: Local,
    /// Its index in `capsules`, `cylinders` or `cuboids`.
    pub(super) index: u8,
}

/// The analytic ray caster: the scene's shapes in world coordinates, refreshed by
/// [`AnalyticCaster::gather`]. Holds its buffers across scans, so a scan allocates nothing once
/// the first gather of a world has sized them.
#[derive(Clone, Debug, Default)]
pub struct AnalyticCaster {
    /// The [`World::id`] and [`World::stamp`] gathered last (0: none yet).
    world_id: u64,
    stamp: u64,
    /// Per shape, in rapier's collider order: its source and slot, and its label.
    pub(super) slots: Vec<Slot>,
    pub(super) labels: Vec<Label>,
    /// The shapes whose collider hangs on a moving body: re-read when the stamp moves.
    moving: u32,
    /// The shapes that are capsules, cylinders, cuboids: one bit each.
    pub(super) of_kind: [u32; 3],
    pub(super) spheres: Spheres,
    pub(super) capsules: Vec<Capsule>,
    /// Per capsule (as `capsules`), the four spheres of its second cull.
    pub(super) quarters: Vec<Quarters>,
    /// The capsules long enough for that cull to pay (half their length at least their
    /// radius: people, pillars, the arm's long links), one bit each.
    pub(super) long: u32,
    pub(super) cylinders: Vec<Cylinder>,
    pub(super) cuboids: Vec<Cuboid>,
    /// `not_on_link[l]`: the shapes not on link `l` (0..=6); `[7]`: all of them.
    pub(super) not_on_link: [u32; NUM_JOINTS + 2],
    /// Some collider has a shape this caster cannot test, or there are too many: every cast
    /// goes to rapier.
    pub(super) unsupported: bool,
}

impl AnalyticCaster {
    /// An empty caster; call [`AnalyticCaster::gather`] before casting.
    pub fn new() -> Self {
        Self::default()
    }

    /// Brings the gathered scene to `world` as of its last physics step: the whole layout for
    /// a world not seen before, the moving colliders' poses when its stamp moved, nothing
    /// otherwise.
    pub fn gather(&mut self, world: &World) {
        if world.id() != self.world_id {
            self.layout(world);
        } else if world.stamp() == self.stamp || self.unsupported {
            return;
        } else {
            let mut m = self.moving;
            while m != 0 {
                let i = m.trailing_zeros() as usize;
                m &= m - 1;
                let slot = self.slots[i];
                if let Some(co) = world.physics.colliders.get(slot.collider) {
                    self.place(i, slot, co.position());
                }
            }
        }
        self.stamp = world.stamp();
    }

    /// Reads every collider of `world`: its shape, label, link and world geometry.
    fn layout(&mut self, world: &World) {
        self.world_id = world.id();
        self.slots.clear();
        self.labels.clear();
        self.moving = 0;
        self.of_kind = [0; 3];
        self.spheres = Spheres::default();
        self.capsules.clear();
        self.quarters.clear();
        self.long = 0;
        self.cylinders.clear();
        self.cuboids.clear();
        self.not_on_link = [0; NUM_JOINTS + 2];
        self.unsupported = world.physics.colliders.len() > MAX_SHAPES;
        if self.unsupported {
            return;
        }
        for (handle, co) in world.physics.colliders.iter() {
            let parent = co.parent();
            let link = parent.and_then(|b| world.links.iter().position(|l| *l == b));
            let shape = co.shape();
            let (kind, local) = if let Some(c) = shape.as_capsule() {
                self.capsules
                    .push(Capsule::new(Vector::ZERO, Vector::ZERO, 0.0));
                self.quarters.push(Quarters::default());
                if (c.segment.b - c.segment.a).length() * 0.5 >= c.radius {
                    self.long |= 1 << self.slots.len();
                }
                (0, Local::Capsule(c.segment.a, c.segment.b, c.radius))
            } else if let Some(c) = shape.as_cylinder() {
                self.cylinders.push(Cylinder {
                    centre: Vector::ZERO,
                    axis: Vector::Z,
                    half_height: 0.0,
                    radius: 0.0,
                });
                (1, Local::Cylinder(c.half_height, c.radius))
            } else if let Some(c) = shape.as_cuboid() {
                self.cuboids.push(Cuboid {
                    centre: Vector::ZERO,
                    rows: [Vector::X, Vector::Y, Vector::Z],
                    half: Vector::ZERO,
                });
                (2, Local::Cuboid(c.half_extents))
            } else {
                self.unsupported = true;
                return;
            };
            let index = [
                self.capsules.len(),
                self.cylinders.len(),
                self.cuboids.len(),
            ][kind]
                - 1;
            let i = self.slots.len();
            let bit = 1u32 << i;
            self.of_kind[kind] |= bit;
            for (l, m) in self.not_on_link.iter_mut().enumerate() {
                if link != Some(l) {
                    *m |= bit;
                }
            }
            let fixed = parent
                .and_then(|b| world.physics.bodies.get(b))
                .is_none_or(|b| b.is_fixed());
            if !fixed {
                self.moving |= bit;
            }
            let slot = Slot {
                collider: handle,
                local,
                index: index as u8,
            };
            self.slots.push(slot);
            self.labels
                .push(crate::world::label_of_user_data(co.user_data));
            self.place(i, slot, co.position());
        }
    }

    /// Writes shape `i`'s world geometry and bounding sphere for its collider at `pose`.
    #[inline]
    fn place(&mut self, i: usize, slot: Slot, pose: &Pose) {
        let k = slot.index as usize;
        let (centre, radius) = match slot.local {
            Local::Capsule(a, b, r) => {
                let (a, b) = (pose.transform_point(a), pose.transform_point(b));
                self.capsules[k] = Capsule::new(a, b, r);
                self.quarters[k] = Quarters::of_capsule(a, b, r);
                ((a + b) * 0.5, (b - a).length() * 0.5 + r)
            }
            Local::Cylinder(half_height, radius) => {
                self.cylinders[k] = Cylinder {
                    centre: pose.translation,
                    axis: pose.rotation * Vector::Y,
                    half_height,
                    radius,
                };
                (pose.translation, half_height.hypot(radius))
            }
            Local::Cuboid(half) => {
                // Row k of the world-to-box rotation is the box's axis k in the world frame.
                self.cuboids[k] = Cuboid {
                    centre: pose.translation,
                    rows: [
                        pose.rotation * Vector::X,
                        pose.rotation * Vector::Y,
                        pose.rotation * Vector::Z,
                    ],
                    half,
                };
                (pose.translation, half.length())
            }
        };
        self.spheres.set(i, centre, radius);
    }

    /// Whether every collider gathered is one this caster can test (capsule, cylinder, cuboid,
    /// at most 12 of them).
    pub fn supports_scene(&self) -> bool {
        !self.unsupported
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analytic::cull::{MARGIN, SPHERE_REGS};
    use crate::simd::F;

    #[test]
    fn each_shape_gets_the_smallest_sphere_about_its_centre() {
        // The cull's spheres must hold the whole shape (or a reachable shape is culled) and
        // no more (or the cull keeps what it could drop): centre and radius against the
        // farthest of the shape's extreme points, placed off the world origin and turned.
        use rapier3d::prelude::{ColliderHandle, Rotation};
        let pose = Pose::from_parts(
            Vector::new(0.7, -0.4, 1.1),
            Rotation::from_scaled_axis(Vector::new(0.3, -1.1, 0.6)),
        );
        let (a, b, r) = (
            Vector::new(-0.9, 0.1, 0.0),
            Vector::new(0.3, 0.2, 0.4),
            0.06,
        );
        let axis = (b - a).normalize();
        let (h, rc) = (0.35, 0.1);
        let half = Vector::new(0.2, 0.05, 0.6);
        let capsule: Vec<Vector> = vec![a - axis * r, b + axis * r];
        let cylinder: Vec<Vector> = [-h, h]
            .iter()
            .flat_map(|&y| (0..64).map(move |k| (k as f32, y)))
            .map(|(k, y)| {
                let t = k * std::f32::consts::TAU / 64.0;
                Vector::new(rc * t.cos(), y, rc * t.sin())
            })
            .collect();
        let cuboid: Vec<Vector> = (0..8)
            .map(|k| {
                let s = |bit: i32| if k & bit == 0 { -1.0 } else { 1.0 };
                Vector::new(s(1) * half.x, s(2) * half.y, s(4) * half.z)
            })
            .collect();
        let mut caster = AnalyticCaster::new();
        caster.capsules.push(Capsule::new(a, b, r));
        caster.quarters.push(Quarters::default());
        caster.cylinders.push(Cylinder {
            centre: Vector::ZERO,
            axis: Vector::Y,
            half_height: 0.0,
            radius: 0.0,
        });
        caster.cuboids.push(Cuboid {
            centre: Vector::ZERO,
            rows: [Vector::X, Vector::Y, Vector::Z],
            half: Vector::ZERO,
        });
        let shapes = [
            (Local::Capsule(a, b, r), capsule, (a + b) * 0.5),
            (Local::Cylinder(h, rc), cylinder, Vector::ZERO),
            (Local::Cuboid(half), cuboid, Vector::ZERO),
        ];
        for (i, (local, extremes, centre)) in shapes.into_iter().enumerate() {
            let slot = Slot {
                collider: ColliderHandle::invalid(),
                local,
                index: 0,
            };
            caster.place(i, slot, &pose);
            let at = |v: &[F; SPHERE_REGS]| v[0].as_array()[i];
            let got = Vector::new(
                at(&caster.spheres.x),
                at(&caster.spheres.y),
                at(&caster.spheres.z),
            );
            let want = pose.transform_point(centre);
            assert!(
                (got - want).length() < 1e-6,
                "shape {i}: centre {got:?}, want {want:?}"
            );
            let reach = extremes
                .iter()
                .map(|p| (pose.transform_point(*p) - want).length())
                .fold(0.0f32, f32::max);
            let rho = at(&caster.spheres.rho) - MARGIN;
            assert!(
                (rho - reach).abs() < 1e-5,
                "shape {i}: radius {rho}, farthest point {reach}"
            );
        }
    }
}
