//! [`AnalyticCaster`]: the sensors' default ray caster, analytic ray tests over the scene's
//! few colliders.
//!
//! The scene holds about ten colliders (the floor slab, the base cylinder, one capsule per arm
//! link, the person's capsule) and every ray is at most `max_range` (2 m) long, so a generic BVH
//! walk costs more than testing every candidate directly. [`AnalyticCaster::gather`] keeps the
//! scene's layout — which collider is which shape, its label, its link, and the world geometry
//! of the fixed ones (floor, base) — for the life of a world, and re-reads only the moving
//! colliders' world poses (as of the last physics step, the poses rapier's own queries see), and
//! only when the world's [`World::stamp`] says something moved, into a structure-of-arrays
//! layout. A sensor with a cone of rays then culls, in one SIMD pass over the shapes, those
//! whose bounding sphere lies outside its cone and range, and casts its rays against the
//! survivors four at a time, one ray per SIMD lane (`packet.rs`): the rays of a cone share
//! their origin, so the origin-dependent part of each shape test is done once per shape.
//! Single-ray sensors go four to a packet instead, consecutive sensors of one link, one per
//! lane with its own origin, each shape culled by whether some lane's ray meets its bounding
//! sphere: a sensor's cull and a packet of one live ray cost it 73 ns, a lane of a shared
//! packet about 23 ns.
//!
//! The results are those of rapier's query pipeline ([`crate::world::World::cast`], kept as the
//! reference and selectable with `sensors.caster = "rapier"`): same labels, same distances to within
//! float rounding (the test `tests/caster.rs` checks 1e-4 m over thousands of random frames). As
//! there, rays are solid: an origin inside a shape reads 0 m, labelled by that shape, and the
//! sensor's own link is invisible to it. Among a sensor's rays the nearest return wins, the
//! earlier ray on a tie, as in [`crate::world::World::cast`].

use rapier3d::prelude::{ColliderHandle, Pose, Vector};

use crate::frame::Frame;
use crate::label::Label;
use crate::packet::{CapsuleFrom, CuboidFrom, CylinderFrom, F, LANES, Packet, lanes3, splat3};
use crate::robot::NUM_JOINTS;
use crate::sensor::{Return, Sensor};
use crate::world::World;

/// At most this many colliders (the scene has nine): the sphere cull runs over this many lanes
/// (three SIMD registers) and a candidate set is one bit each. A bigger scene falls back to rapier.
const MAX_SHAPES: usize = 12;
const SPHERE_REGS: usize = MAX_SHAPES / LANES;

/// A sensor's rays are cast in chunks of at most this many packets (16 rays): the world-frame
/// directions of one chunk live on the stack.
const CHUNK: usize = 4;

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

/// What a shape is, in the collider's own frame (as rapier stores it).
#[derive(Clone, Copy, Debug)]
enum Local {
    /// Segment ends and radius.
    Capsule(Vector, Vector, f32),
    /// Half height (along the local y axis) and radius.
    Cylinder(f32, f32),
    /// Half extents.
    Cuboid(Vector),
}

/// One gathered collider: where its world geometry goes and where it comes from.
#[derive(Clone, Copy, Debug)]
struct Slot {
    collider: ColliderHandle,
    local: Local,
    /// Its index in `capsules`, `cylinders` or `cuboids`.
    index: u8,
}

/// The bounding spheres of every gathered shape, structure-of-arrays in SIMD registers, so
/// that a cull over all shapes is one branch-free pass that ends in a bit mask. Unused lanes
/// hold a point far beyond any range.
#[derive(Clone, Debug)]
struct Spheres {
    x: [F; SPHERE_REGS],
    y: [F; SPHERE_REGS],
    z: [F; SPHERE_REGS],
    /// Radius, padded by [`MARGIN`] so grazing hits are never culled.
    rho: [F; SPHERE_REGS],
}

/// Where unused sphere lanes sit (m): no ray of a sane range reaches them.
const FAR: f32 = 1.0e9;

impl Default for Spheres {
    fn default() -> Self {
        Spheres {
            x: [F::splat(FAR); SPHERE_REGS],
            y: [F::splat(FAR); SPHERE_REGS],
            z: [F::splat(FAR); SPHERE_REGS],
            rho: [F::splat(0.0); SPHERE_REGS],
        }
    }
}

/// Padding of the bounding spheres (m).
const MARGIN: f32 = 1e-3;

impl Spheres {
    fn set(&mut self, i: usize, c: Vector, radius: f32) {
        let (r, l) = (i / LANES, i % LANES);
        self.x[r].as_mut_array()[l] = c.x;
        self.y[r].as_mut_array()[l] = c.y;
        self.z[r].as_mut_array()[l] = c.z;
        self.rho[r].as_mut_array()[l] = radius + MARGIN;
    }

    /// Bit `i` set when some ray of `cone` can meet sphere `i`. Without trigonometry: with `p`
    /// and `q` the centre's distances along and off the axis, and `θ` its angle off the axis,
    /// the sphere (angular radius `β`, `sin β = ρ/l`) is reached iff `θ − half ≤ β`, i.e.
    /// `l·sin(θ − half) = q·cos − p·sin ≤ ρ` while `l·cos(θ − half) = p·cos + q·sin ≥ 0`; or
    /// when the origin is inside it. A single ray is the cone of half-angle 0.
    #[inline]
    fn cone_mask(&self, cone: &Cone) -> u32 {
        let s = F::splat;
        let (ox, oy, oz) = (s(cone.origin.x), s(cone.origin.y), s(cone.origin.z));
        let (ax, ay, az) = (s(cone.axis.x), s(cone.axis.y), s(cone.axis.z));
        let (cos, sin, range) = (s(cone.cos), s(cone.sin), s(cone.range));
        let zero = s(0.0);
        let mut mask = 0u32;
        for r in 0..SPHERE_REGS {
            let (vx, vy, vz) = (self.x[r] - ox, self.y[r] - oy, self.z[r] - oz);
            let l2 = vx * vx + vy * vy + vz * vz;
            let p = vx * ax + vy * ay + vz * az;
            let q = (l2 - p * p).fast_max(zero).sqrt();
            let rho = self.rho[r];
            let reach = range + rho;
            let inside = l2.simd_le(rho * rho);
            let in_cone = (p * cos + q * sin).simd_ge(zero) & (q * cos - p * sin).simd_le(rho);
            let m = inside | (l2.simd_le(reach * reach) & in_cone);
            mask |= m.to_bitmask() << (LANES * r);
        }
        mask
    }

    /// Lane mask: the ray of each lane (origin `o`, direction `d`, out to `range`) can meet
    /// sphere `i`. [`Spheres::cone_mask`] for single rays (half-angle 0: `q ≤ ρ` and `p ≥ 0`),
    /// with lanes over rays instead of shapes, and squared to save the root.
    #[inline(always)]
    fn reached_by(&self, i: usize, o: &[F; 3], d: &Packet, range: f32) -> F {
        let (r, l) = (i / LANES, i % LANES);
        let s = F::splat;
        let vx = s(self.x[r].as_array()[l]) - o[0];
        let vy = s(self.y[r].as_array()[l]) - o[1];
        let vz = s(self.z[r].as_array()[l]) - o[2];
        let rho = s(self.rho[r].as_array()[l]);
        let reach = s(range) + rho;
        let l2 = vx * vx + vy * vy + vz * vz;
        let p = vx * d.x + vy * d.y + vz * d.z;
        let rr = rho * rho;
        let ahead = p.simd_ge(s(0.0)) & (l2 - p * p).simd_le(rr) & l2.simd_le(reach * reach);
        l2.simd_le(rr) | ahead
    }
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
    slots: Vec<Slot>,
    labels: Vec<Label>,
    /// The shapes whose collider hangs on a moving body: re-read when the stamp moves.
    moving: u32,
    /// The shapes that are capsules, cylinders, cuboids: one bit each.
    of_kind: [u32; 3],
    spheres: Spheres,
    capsules: Vec<Capsule>,
    cylinders: Vec<Cylinder>,
    cuboids: Vec<Cuboid>,
    /// `not_on_link[l]`: the shapes not on link `l` (0..=6); `[7]`: all of them.
    not_on_link: [u32; NUM_JOINTS + 2],
    /// Some collider has a shape this caster cannot test, or there are too many: every cast
    /// goes to rapier.
    unsupported: bool,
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

    /// The nearest return among `sensor`'s rays (its link at `link_pose`), as
    /// [`World::cast`] computes it, the rays cast four at a time. Falls back to `world`'s
    /// rapier cast if the scene holds a shape this caster does not know.
    pub fn cast(
        &self,
        world: &World,
        sensor: &Sensor,
        link_pose: &Pose,
        max_range: f32,
    ) -> Option<Return> {
        if self.unsupported {
            return world.cast(sensor, link_pose, max_range);
        }
        self.cast_in(sensor, &Frame::of(link_pose), max_range)
    }

    /// The nearest return of every sensor (link poses `poses`), in order, to `f(i, return)`;
    /// gathers the scene first if it moved.
    pub(crate) fn scan(
        &mut self,
        world: &World,
        sensors: &[Sensor],
        poses: &[Pose; NUM_JOINTS + 1],
        max_range: f32,
        mut f: impl FnMut(usize, Option<Return>),
    ) {
        self.gather(world);
        if self.unsupported {
            for (i, s) in sensors.iter().enumerate() {
                f(i, world.cast(s, &poses[s.link], max_range));
            }
            return;
        }
        let frames = Frame::of_links(poses);
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU has AVX (checked just above), the only requirement of
            // `scan_avx`.
            unsafe { self.scan_avx(sensors, &frames, max_range, &mut f) };
            return;
        }
        self.scan_sensors(sensors, &frames, max_range, &mut f);
    }

    /// [`AnalyticCaster::scan_sensors`] compiled for AVX: the same SSE lane operations in the
    /// three-operand VEX encoding, without the register copies two-operand SSE needs (about a
    /// quarter fewer instructions). No FMA, so the results are bit for bit those of the SSE
    /// build.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    fn scan_avx(
        &self,
        sensors: &[Sensor],
        frames: &[Frame; NUM_JOINTS + 1],
        max_range: f32,
        f: &mut impl FnMut(usize, Option<Return>),
    ) {
        self.scan_sensors(sensors, frames, max_range, f);
    }

    /// Casts every sensor against the gathered scene: a run of single-ray sensors on one link
    /// four to a packet, lane by lane ([`AnalyticCaster::cast_singles`]); a cone by itself.
    #[inline(always)]
    fn scan_sensors(
        &self,
        sensors: &[Sensor],
        frames: &[Frame; NUM_JOINTS + 1],
        max_range: f32,
        f: &mut impl FnMut(usize, Option<Return>),
    ) {
        let mut i = 0;
        while i < sensors.len() {
            let s = &sensors[i];
            let (link, frame) = (s.link, &frames[s.link]);
            if s.rays.len() > 1 {
                f(i, self.cast_in(s, frame, max_range));
                i += 1;
                continue;
            }
            let run = sensors[i..]
                .iter()
                .take(LANES)
                .take_while(|t| t.link == link && t.rays.len() == 1)
                .count();
            let group = &sensors[i..i + run];
            for (l, ret) in self.cast_singles(group, frame, max_range).enumerate() {
                f(i + l, ret);
            }
            i += run;
        }
    }

    /// The returns of up to [`LANES`] single-ray sensors on one link (its pose `frame`), one
    /// sensor per lane: each lane's origin and direction, the shapes culled by whether some
    /// lane's ray can meet their bounding sphere, the survivors tested lane by lane. A padding
    /// lane repeats the last sensor and is not returned.
    #[inline(always)]
    fn cast_singles<'a>(
        &'a self,
        group: &'a [Sensor],
        frame: &Frame,
        max_range: f32,
    ) -> impl Iterator<Item = Option<Return>> + 'a {
        let lane = |k: usize| &group[k.min(group.len() - 1)];
        let local = |v: fn(&Sensor) -> Vector| lanes3(&std::array::from_fn(|k| v(lane(k))));
        let dirs = frame.packet(&local(|s| s.rays[0]));
        let origin = frame.points(&local(|s| s.origin));
        let allowed = self.not_on_link[group[0].link.min(NUM_JOINTS + 1)];
        let (t, id) = self.fold_shapes(&origin, &[dirs], allowed, |i| {
            self.spheres.reached_by(i, &origin, &dirs, max_range).any()
        });
        let (t, id) = (t[0].to_array(), id[0].to_array());
        (0..group.len()).map(move |l| {
            (t[l] <= max_range).then(|| Return {
                distance: t[l],
                label: self.labels[id[l] as usize],
                ray: 0,
            })
        })
    }

    /// [`AnalyticCaster::cast`] with the link's pose as a matrix.
    #[inline(always)]
    fn cast_in(&self, sensor: &Sensor, frame: &Frame, max_range: f32) -> Option<Return> {
        let origin = frame.point(sensor.origin);
        let cone = Cone {
            origin,
            axis: frame.vector(sensor.rays[0]),
            cos: sensor.cos_half,
            sin: sensor.sin_half,
            range: max_range,
        };
        let mut mask =
            self.not_on_link[sensor.link.min(NUM_JOINTS + 1)] & self.spheres.cone_mask(&cone);
        // A box's bounding sphere (the floor's is 11 m wide) culls nothing: test its slabs.
        let mut m = mask & self.of_kind[2];
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            if !cone.reaches_box(&self.cuboids[self.slots[i].index as usize]) {
                mask &= !(1 << i);
            }
        }
        if mask == 0 {
            return None;
        }
        let n = sensor.rays.len();
        let mut best = (f32::INFINITY, 0usize, 0usize);
        for (c, chunk) in sensor.packets.chunks(CHUNK).enumerate() {
            let hit = match chunk.len() {
                1 => self.cast_chunk::<1>(origin, frame, mask, chunk),
                2 => self.cast_chunk::<2>(origin, frame, mask, chunk),
                3 => self.cast_chunk::<3>(origin, frame, mask, chunk),
                _ => self.cast_chunk::<CHUNK>(origin, frame, mask, chunk),
            };
            if let Some((t, packet, lane, shape)) = hit
                && t < best.0
            {
                // A padding lane copies the last ray and never comes first, but stay in range.
                best = (t, ((c * CHUNK + packet) * LANES + lane).min(n - 1), shape);
            }
        }
        (best.0 <= max_range).then(|| Return {
            distance: best.0,
            label: self.labels[best.2],
            ray: best.1 as u16,
        })
    }

    /// Every lane's nearest distance and its shape, over the shapes in `mask` that `keep`
    /// (a last cull, asked shape by shape), for `P` packets of rays from the lanes' `origin`.
    /// One kind after the other, in rapier's collider order within a kind: on an exact tie the
    /// earlier shape keeps the ray, as in the single-ray test. Each shape's origin terms are
    /// worked out once for all `P` packets.
    #[inline(always)]
    fn fold_shapes<const P: usize>(
        &self,
        origin: &[F; 3],
        dirs: &[Packet; P],
        mask: u32,
        keep: impl Fn(usize) -> bool,
    ) -> ([F; P], [F; P]) {
        let mut t = [F::splat(f32::INFINITY); P];
        let mut id = [F::splat(0.0); P];
        let mut m = mask & self.of_kind[0];
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            if !keep(i) {
                continue;
            }
            let s = CapsuleFrom::new(origin, &self.capsules[self.slots[i].index as usize]);
            fold_in(&mut t, &mut id, dirs, i, |d| s.cast(d));
        }
        let mut m = mask & self.of_kind[1];
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            if !keep(i) {
                continue;
            }
            let s = CylinderFrom::new(origin, &self.cylinders[self.slots[i].index as usize]);
            fold_in(&mut t, &mut id, dirs, i, |d| s.cast(d));
        }
        let mut m = mask & self.of_kind[2];
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            if !keep(i) {
                continue;
            }
            let s = CuboidFrom::new(origin, &self.cuboids[self.slots[i].index as usize]);
            fold_in(&mut t, &mut id, dirs, i, |d| s.cast(d));
        }
        (t, id)
    }

    /// The nearest hit among `P` packets of rays from `origin` against the shapes in `mask`:
    /// its distance, packet, lane and shape; `None` when every ray misses.
    #[inline(always)]
    fn cast_chunk<const P: usize>(
        &self,
        origin: Vector,
        frame: &Frame,
        mask: u32,
        packets: &[[F; 3]],
    ) -> Option<(f32, usize, usize, usize)> {
        let dirs: [Packet; P] = std::array::from_fn(|p| frame.packet(&packets[p]));
        // Each shape is seen from the origin once per chunk (once for up to 16 rays).
        let (t, id) = self.fold_shapes(&splat3(origin), &dirs, mask, |_| true);
        // The chunk's minimum, then the first lane that holds it (the earlier ray on a tie).
        let mut low = t[0];
        for tp in &t[1..] {
            low = low.fast_min(*tp);
        }
        let [a, b, c, d] = low.to_array();
        let nearest = a.min(b).min(c.min(d));
        if nearest == f32::INFINITY {
            return None;
        }
        let at = F::splat(nearest);
        (0..P).find_map(|p| {
            let lanes = t[p].simd_eq(at).to_bitmask();
            (lanes != 0).then(|| {
                let l = lanes.trailing_zeros() as usize;
                (nearest, p, l, id[p].to_array()[l] as usize)
            })
        })
    }

    /// The nearest hit of one world-frame ray (unit `dir`) up to `max_range`, ignoring the
    /// colliders of link `exclude_link` (0..=6; any other value excludes nothing), as
    /// [`World::cast_ray`] computes it. Falls back to `world`'s rapier cast if the scene holds
    /// a shape this caster does not know.
    pub fn cast_ray(
        &self,
        world: &World,
        origin: Vector,
        dir: Vector,
        exclude_link: usize,
        max_range: f32,
    ) -> Option<Return> {
        if self.unsupported {
            return world.cast_ray(origin, dir, exclude_link, max_range);
        }
        let allowed = self.not_on_link[exclude_link.min(NUM_JOINTS + 1)];
        self.nearest(origin, dir, max_range, allowed)
    }

    /// The nearest hit within `limit` of one ray among the shapes in `allowed` whose bounding
    /// sphere it meets, by the scalar tests.
    #[inline(always)]
    fn nearest(&self, origin: Vector, dir: Vector, limit: f32, allowed: u32) -> Option<Return> {
        let ray = Cone {
            origin,
            axis: dir,
            cos: 1.0,
            sin: 0.0,
            range: limit,
        };
        let mask = self.spheres.cone_mask(&ray) & allowed;
        let mut best_t = f32::INFINITY;
        let mut best = 0;
        // One loop per shape kind: no dispatch inside, so the branches stay predictable.
        let mut m = mask & self.of_kind[0];
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            let t = ray_capsule(origin, dir, &self.capsules[self.slots[i].index as usize]);
            if t < best_t {
                best_t = t;
                best = i;
            }
        }
        let mut m = mask & self.of_kind[1];
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            let t = ray_cylinder(origin, dir, &self.cylinders[self.slots[i].index as usize]);
            if t < best_t {
                best_t = t;
                best = i;
            }
        }
        let mut m = mask & self.of_kind[2];
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            let t = ray_cuboid(origin, dir, &self.cuboids[self.slots[i].index as usize]);
            if t < best_t {
                best_t = t;
                best = i;
            }
        }
        (best_t <= limit).then(|| Return {
            distance: best_t,
            label: self.labels[best],
            ray: 0,
        })
    }
}

impl Cone {
    /// Whether some ray of the cone can reach the box within `range`: along each box axis `u`,
    /// the rays' direction cosines lie in `[cos(α + half), cos(max(α − half, 0))]` (`α` the
    /// cone axis's angle from `u`), so the coordinates they reach lie in one interval, which
    /// must meet the box's slab. Conservative: a miss here is a miss of every ray.
    #[inline]
    fn reaches_box(&self, cub: &Cuboid) -> bool {
        let rel = self.origin - cub.centre;
        (0..3).all(|k| {
            let u = cub.rows[k];
            let ca = self.axis.dot(u).clamp(-1.0, 1.0);
            let sa = (1.0 - ca * ca).max(0.0).sqrt();
            let lo = ca * self.cos - sa * self.sin;
            // α < half: the cone holds u itself.
            let hi = if ca >= self.cos {
                1.0
            } else {
                ca * self.cos + sa * self.sin
            };
            let o = rel.dot(u);
            let reach_lo = o + self.range * lo.min(0.0) - MARGIN;
            let reach_hi = o + self.range * hi.max(0.0) + MARGIN;
            reach_lo <= cub.half[k] && reach_hi >= -cub.half[k]
        })
    }
}

/// Folds shape `i`'s distances along `dirs` (by `cast`) into the per-lane nearest distances
/// `t` and their shapes `id`.
#[inline(always)]
fn fold_in<const P: usize>(
    t: &mut [F; P],
    id: &mut [F; P],
    dirs: &[Packet; P],
    i: usize,
    cast: impl Fn(&Packet) -> F,
) {
    let shape = F::splat(i as f32);
    for p in 0..P {
        let ti = cast(&dirs[p]);
        let nearer = ti.simd_lt(t[p]);
        t[p] = nearer.bitselect(ti, t[p]);
        id[p] = nearer.bitselect(shape, id[p]);
    }
}

/// A sensor's cone: unit centre `axis` and the cosine and sine of its half-angle (the widest
/// ray's angle from the axis), out to `range`.
#[derive(Clone, Copy, Debug)]
struct Cone {
    origin: Vector,
    axis: Vector,
    cos: f32,
    sin: f32,
    range: f32,
}

/// Distance along the ray `origin + t·dir` (unit `dir`) to a capsule; 0 when the origin is
/// inside; `INFINITY` on a miss. The side is solved on the plane perpendicular to the axis with
/// cross products (less cancellation than differences of dot products; parry does the same).
/// The common case, a ray that misses the infinite cylinder around the axis, is rejected before
/// anything else: an origin inside the capsule is inside that cylinder, so its ray cannot miss it.
#[inline]
pub(crate) fn ray_capsule(origin: Vector, dir: Vector, c: &Capsule) -> f32 {
    let (ba, baba, rr) = (c.ba, c.baba, c.rr);
    let oa = origin - c.a;
    let dp = dir.cross(ba);
    let op = oa.cross(ba);
    let k2 = dp.dot(dp);
    let k1 = op.dot(dp);
    let k0 = op.dot(op) - rr * baba;
    let h = k1 * k1 - k2 * k0;
    if h < 0.0 {
        return f32::INFINITY;
    }
    let baoa = ba.dot(oa);
    // Inside: the closest segment point is within r.
    let s = (baoa * c.inv_baba).clamp(0.0, 1.0);
    let q = oa - ba * s;
    if q.dot(q) <= rr {
        return 0.0;
    }
    let bard = ba.dot(dir);
    if k2 > 0.0 {
        let t = (-k1 - h.sqrt()) / k2;
        let y = baoa + t * bard;
        if y > 0.0 && y < baba {
            return if t >= 0.0 { t } else { f32::INFINITY };
        }
        // Off the side's span: the nearer end's sphere.
        let oc = if y <= 0.0 { oa } else { oa - ba };
        return ray_sphere(oc, dir, rr);
    }
    // Parallel to the axis: only the end it runs into.
    let oc = if bard > 0.0 { oa } else { oa - ba };
    ray_sphere(oc, dir, rr)
}

/// Entry distance of a ray from outside into a sphere, given `oc` = origin − centre and the
/// squared radius `rr`. `dir·dir` is not taken as 1: a direction rotated into the world frame
/// is unit only to about 1e-6, and near a grazing hit that error is amplified by `1/√h`
/// (measured: 0.34 mm at 1.97 m against rapier, which solves the general quadratic too).
#[inline]
fn ray_sphere(oc: Vector, dir: Vector, rr: f32) -> f32 {
    let b = oc.dot(dir);
    let dd = dir.dot(dir);
    let h = b * b - dd * (oc.dot(oc) - rr);
    if h < 0.0 {
        return f32::INFINITY;
    }
    let t = (-b - h.sqrt()) / dd;
    if t >= 0.0 { t } else { f32::INFINITY }
}

/// Distance to a finite cylinder; 0 inside; `INFINITY` on a miss.
pub(crate) fn ray_cylinder(origin: Vector, dir: Vector, cyl: &Cylinder) -> f32 {
    let o = origin - cyl.centre;
    let oz = o.dot(cyl.axis);
    let dz = dir.dot(cyl.axis);
    let op = o - cyl.axis * oz;
    let dp = dir - cyl.axis * dz;
    let rr = cyl.radius * cyl.radius;
    let h = cyl.half_height;
    if op.dot(op) <= rr && oz.abs() <= h {
        return 0.0;
    }
    let mut best = f32::INFINITY;
    let a = dp.dot(dp);
    if a > 0.0 {
        let b = op.dot(dp);
        let c = op.dot(op) - rr;
        let disc = b * b - a * c;
        if disc >= 0.0 {
            let t = (-b - disc.sqrt()) / a;
            if t >= 0.0 && (oz + t * dz).abs() <= h {
                best = t;
            }
        }
    }
    if dz != 0.0 {
        for cap in [-h, h] {
            let t = (cap - oz) / dz;
            if t >= 0.0 && t < best {
                let p = op + dp * t;
                if p.dot(p) <= rr {
                    best = t;
                }
            }
        }
    }
    best
}

/// Distance to an oriented box (slab test in its frame); 0 inside; `INFINITY` on a miss.
pub(crate) fn ray_cuboid(origin: Vector, dir: Vector, cub: &Cuboid) -> f32 {
    let rel = origin - cub.centre;
    let (mut t0, mut t1) = (0.0f32, f32::INFINITY);
    for k in 0..3 {
        let (ok, dk, hk) = (rel.dot(cub.rows[k]), dir.dot(cub.rows[k]), cub.half[k]);
        if dk == 0.0 {
            if ok.abs() > hk {
                return f32::INFINITY;
            }
        } else {
            let inv_d = 1.0 / dk;
            let (a, b) = ((-hk - ok) * inv_d, (hk - ok) * inv_d);
            t0 = t0.max(a.min(b));
            t1 = t1.min(a.max(b));
        }
    }
    if t0 <= t1 { t0 } else { f32::INFINITY }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng, rngs::StdRng};

    fn capsule(o: Vector, d: Vector, a: Vector, b: Vector, r: f32) -> f32 {
        ray_capsule(o, d, &Capsule::new(a, b, r))
    }

    #[test]
    fn capsule_side_cap_inside_and_miss() {
        let (a, b) = (Vector::new(0.0, 0.0, 0.2), Vector::new(0.0, 0.0, 1.55));
        let t = capsule(Vector::new(-2.0, 0.0, 1.0), Vector::X, a, b, 0.2);
        assert!((t - 1.8).abs() < 1e-6, "{t}");
        // Straight down the axis onto the top cap, and slanted onto the bottom one.
        let t = capsule(Vector::new(0.0, 0.0, 3.0), -Vector::Z, a, b, 0.2);
        assert!((t - 1.25).abs() < 1e-6, "{t}");
        let d = Vector::new(1.0, 0.0, 1.0).normalize();
        let t = capsule(Vector::new(-1.0, 0.0, -1.0), d, a, b, 0.2);
        let hit = Vector::new(-1.0, 0.0, -1.0) + d * t;
        assert!(((hit - a).length() - 0.2).abs() < 1e-5, "{t} {hit:?}");
        let t = capsule(Vector::new(-2.0, 0.0, 1.0), -Vector::X, a, b, 0.2);
        assert_eq!(t, f32::INFINITY);
        let t = capsule(Vector::new(0.1, 0.0, 1.0), Vector::X, a, b, 0.2);
        assert_eq!(t, 0.0);
    }

    #[test]
    fn a_grazing_end_cap_takes_the_direction_as_given() {
        // A ray from a sensor on the arm to the person's bottom cap, 1.97 m away and 20 mm
        // inside its rim, with the direction as the link's rotation left it: unit only to
        // 8.8e-7. The general quadratic, in f64, puts the hit at t = 1.974098 (in units of
        // the ray's own parameter, as rapier reports it); taking d·d as 1 put it 0.18 mm
        // further (0.34 mm in the caster test that found it).
        let o = Vector::new(0.276_768_24, -0.041_467_16, 1.249_925_1);
        let d = Vector::new(-0.725_633_26, 0.400_591_58, -0.559_447_05);
        let (a, b) = (
            Vector::new(-1.297_457_3, 0.619_194_57, 0.199_999_99),
            Vector::new(-1.297_457_3, 0.619_194_57, 1.55),
        );
        let want = {
            let f = |v: Vector| [v.x as f64, v.y as f64, v.z as f64];
            let (o, d, c) = (f(o), f(d), f(a));
            let oc: Vec<f64> = (0..3).map(|i| o[i] - c[i]).collect();
            let dot = |u: &[f64], v: &[f64]| u.iter().zip(v).map(|(x, y)| x * y).sum::<f64>();
            let (bb, dd, cc) = (dot(&oc, &d), dot(&d, &d), dot(&oc, &oc) - 0.04);
            (-bb - (bb * bb - dd * cc).sqrt()) / dd
        };
        let t = capsule(o, d, a, b, 0.2);
        assert!((t as f64 - want).abs() < 2e-5, "{t} against {want}");
    }

    #[test]
    fn cylinder_side_and_cap() {
        let cyl = Cylinder {
            centre: Vector::new(0.0, 0.0, 0.5),
            axis: Vector::Z,
            half_height: 0.5,
            radius: 0.1,
        };
        let t = ray_cylinder(Vector::new(1.0, 0.0, 0.5), -Vector::X, &cyl);
        assert!((t - 0.9).abs() < 1e-6, "{t}");
        let t = ray_cylinder(Vector::new(0.05, 0.0, 2.0), -Vector::Z, &cyl);
        assert!((t - 1.0).abs() < 1e-6, "{t}");
        let t = ray_cylinder(Vector::new(0.2, 0.0, 2.0), -Vector::Z, &cyl);
        assert_eq!(t, f32::INFINITY);
    }

    #[test]
    fn cuboid_slabs_with_rays_parallel_to_a_face() {
        // A ray with a zero direction component never crosses that slab: it misses when it
        // runs outside it, hits when inside, and grazes (hits) when it runs along the face.
        let cub = Cuboid {
            centre: Vector::new(0.0, 0.0, 0.5),
            rows: [Vector::X, Vector::Y, Vector::Z],
            half: Vector::new(1.0, 0.5, 0.5),
        };
        let along = |y: f32, z: f32| ray_cuboid(Vector::new(-3.0, y, z), Vector::X, &cub);
        assert_eq!(along(0.0, 0.5), 2.0);
        assert_eq!(along(0.7, 0.5), f32::INFINITY);
        assert_eq!(along(-0.7, 0.5), f32::INFINITY);
        assert_eq!(along(0.0, 1.2), f32::INFINITY);
        assert_eq!(along(0.5, 0.5), 2.0);
        assert_eq!(along(0.0, 0.0), 2.0);
        assert_eq!(
            ray_cuboid(Vector::new(-3.0, 0.0, 0.5), -Vector::X, &cub),
            f32::INFINITY
        );
        assert_eq!(ray_cuboid(Vector::new(0.2, 0.1, 0.4), Vector::X, &cub), 0.0);
    }

    #[test]
    fn cone_cull_keeps_what_the_cone_reaches() {
        let (c, r) = (Vector::new(1.0, 0.3, 0.0), 0.1);
        let half = 12.5_f32.to_radians();
        let reaches = |axis: Vector, half: f32, range: f32, c: Vector, r: f32| {
            let mut spheres = Spheres::default();
            spheres.set(5, c, r);
            let cone = Cone {
                origin: Vector::ZERO,
                axis,
                cos: half.cos(),
                sin: half.sin(),
                range,
            };
            let m = spheres.cone_mask(&cone);
            assert_eq!(m & !(1 << 5), 0, "an unused lane was reached");
            m != 0
        };
        // 16.7° off the axis at 1.04 m, 5.5° of angular radius: a 12.5° cone reaches it, a ray does not.
        assert!(reaches(Vector::X, half, 2.0, c, r));
        assert!(!reaches(Vector::X, 0.0, 2.0, c, r));
        assert!(!reaches(-Vector::X, half, 2.0, c, r));
        assert!(!reaches(Vector::X, half, 0.5, c, r));
        // A sphere around the origin is always reached.
        assert!(reaches(
            -Vector::X,
            0.0,
            2.0,
            Vector::new(0.05, 0.0, 0.0),
            0.1
        ));
    }

    #[test]
    fn box_cull_keeps_every_box_a_ray_reaches_and_drops_those_an_axis_separates() {
        // Random cones (half-angles 0-30°) and turned boxes. Each cone is sampled every 1°: a
        // box some sampled ray hits within range (`ray_cuboid`) must be kept; a box that the sampled
        // rays' reach along one of its axes misses by more than 3 mm (the cull's 1 mm margin,
        // plus the sampling's shortfall) must be dropped.
        use rapier3d::prelude::Rotation;
        type V = [f64; 3];
        let dot = |a: V, b: V| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let v64 = |v: Vector| [v.x as f64, v.y as f64, v.z as f64];
        let mut rng = StdRng::seed_from_u64(17);
        let mut uniform = move |lo: f32, hi: f32| rng.random_range(lo..hi);
        let (mut kept, mut dropped) = (0, 0);
        for case in 0..600 {
            let axis = Vector::new(uniform(-1.0, 1.0), uniform(-1.0, 1.0), uniform(-1.0, 1.0));
            if axis.length() < 0.1 {
                continue;
            }
            let axis = axis.normalize();
            let half = [0.0f32, 5.0, 12.5, 30.0][case % 4].to_radians();
            let cone = Cone {
                origin: Vector::new(uniform(-1.0, 1.0), uniform(-1.0, 1.0), uniform(-1.0, 1.0)),
                axis,
                cos: half.cos(),
                sin: half.sin(),
                range: uniform(0.5, 3.0),
            };
            let turn = Rotation::from_scaled_axis(Vector::new(
                uniform(-2.0, 2.0),
                uniform(-2.0, 2.0),
                uniform(-2.0, 2.0),
            ));
            let cub = Cuboid {
                centre: cone.origin
                    + axis * uniform(-1.0, 3.5)
                    + Vector::new(uniform(-1.5, 1.5), uniform(-1.5, 1.5), uniform(-1.5, 1.5)),
                rows: [turn * Vector::X, turn * Vector::Y, turn * Vector::Z],
                half: Vector::new(uniform(0.05, 0.8), uniform(0.05, 0.8), uniform(0.05, 0.8)),
            };
            // The cone's rays, every 1° off the axis and every 1° round it.
            let e1 = v64(axis.any_orthonormal_vector());
            let a = v64(axis);
            let e2 = [
                a[1] * e1[2] - a[2] * e1[1],
                a[2] * e1[0] - a[0] * e1[2],
                a[0] * e1[1] - a[1] * e1[0],
            ];
            let steps = (half.to_degrees().ceil() as usize).max(1);
            let mut dirs = vec![a];
            for i in 1..=steps {
                let th = half as f64 * i as f64 / steps as f64;
                for j in 0..360 {
                    let ph = (j as f64).to_radians();
                    dirs.push(std::array::from_fn(|k| {
                        a[k] * th.cos() + (e1[k] * ph.cos() + e2[k] * ph.sin()) * th.sin()
                    }));
                }
            }
            let rel = v64(cone.origin - cub.centre);
            let rows = cub.rows.map(v64);
            let h = v64(cub.half);
            let r = cone.range as f64;
            // The exact ray test (checked against rapier in tests/caster.rs) on each sample.
            let hits = dirs.iter().any(|d| {
                let d = Vector::new(d[0] as f32, d[1] as f32, d[2] as f32);
                ray_cuboid(cone.origin, d, &cub) <= cone.range
            });
            let separated = (0..3).any(|k| {
                let o = dot(rel, rows[k]);
                let (lo, hi) = dirs.iter().fold((o, o), |(lo, hi), d| {
                    let c = dot(*d, rows[k]);
                    (lo.min(o + r * c.min(0.0)), hi.max(o + r * c.max(0.0)))
                });
                lo > h[k] + 3e-3 || hi < -h[k] - 3e-3
            });
            assert!(
                !(hits && separated),
                "case {case}: the reference contradicts itself"
            );
            let got = cone.reaches_box(&cub);
            if hits {
                assert!(got, "case {case}: a ray reaches the box, the cull drops it");
                kept += 1;
            }
            if separated {
                assert!(
                    !got,
                    "case {case}: an axis separates the box, the cull keeps it"
                );
                dropped += 1;
            }
        }
        assert!(kept > 60 && dropped > 60, "kept {kept}, dropped {dropped}");
        // A single ray along each box axis, from either side, whose end is 0.5 mm inside a face:
        // it hits, so the cull keeps the box however close the call.
        let turn = Rotation::from_scaled_axis(Vector::new(0.4, -0.9, 0.2));
        let cub = Cuboid {
            centre: Vector::new(0.3, -0.2, 0.9),
            rows: [turn * Vector::X, turn * Vector::Y, turn * Vector::Z],
            half: Vector::new(0.2, 0.35, 0.6),
        };
        for k in 0..3 {
            for side in [-1.0f32, 1.0] {
                let u = cub.rows[k] * side;
                let range = 1.7;
                let cone = Cone {
                    origin: cub.centre - u * (cub.half[k] + range - 5e-4),
                    axis: u,
                    cos: 1.0,
                    sin: 0.0,
                    range,
                };
                assert!(
                    cone.reaches_box(&cub),
                    "axis {k}, side {side}: a grazing end was culled"
                );
            }
        }
    }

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

    #[test]
    fn cone_cull_switches_off_where_the_rim_stops_reaching_the_sphere() {
        // A sphere of angular radius β = asin(ρ/l) seen θ off the cone's axis is reached iff
        // θ ≤ half + β (written out with trigonometry here, in f64). Swept in 0.1° steps of θ
        // round a half-circle, for spheres from small to ones whose surface passes 20 µm from
        // the origin (β = 89.6°: the reach then runs to 102.1° on a 12.5° cone, past the
        // axis's perpendicular, where the test that the sphere is ahead of the rim decides).
        let l = 1.0f32;
        let turn = rapier3d::prelude::Rotation::from_scaled_axis(Vector::new(0.5, 0.8, -0.3));
        for half in [0.0f32, 12.5, 20.0] {
            let h = half.to_radians();
            for ratio in [0.05f32, 0.3, 0.7, 0.99998] {
                let rho = l * ratio;
                let beta = (ratio as f64).asin();
                let mut spheres = Spheres::default();
                spheres.set(3, Vector::ZERO, rho - MARGIN);
                for k in 0..=1800 {
                    let theta = (k as f64 * 0.1).to_radians();
                    let edge = h as f64 + beta;
                    if (theta - edge).abs() < 2e-4 {
                        continue;
                    }
                    // The sphere at the origin, the cone's apex l away from it, the plane of
                    // the sweep turned off the coordinate planes so every component counts.
                    let axis = turn * Vector::new(theta.cos() as f32, theta.sin() as f32, 0.0);
                    let cone = Cone {
                        origin: turn * Vector::new(-l, 0.0, 0.0),
                        axis,
                        cos: h.cos(),
                        sin: h.sin(),
                        range: 2.0,
                    };
                    let m = spheres.cone_mask(&cone);
                    assert_eq!(
                        m != 0,
                        theta <= edge,
                        "half {half}°, ρ/l {ratio}, θ {:.1}°: mask {m:#x}",
                        theta.to_degrees()
                    );
                }
            }
        }
    }
}
