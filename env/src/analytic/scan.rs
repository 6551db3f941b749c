//! The scan drivers: a sensor's cone cast against the gathered scene in chunks of packets, runs
//! of single-ray sensors four to a packet, one ray alone by the scalar tests; and the AVX
//! dispatch of a whole scan ([`AnalyticCaster::scan`]). Each culls first (`cull.rs`), then
//! folds the survivors' distances lane by lane (`packet.rs`), the nearest return winning, the
//! earlier ray and shape on a tie.

use rapier3d::prelude::{Pose, Vector};

use super::cull::Cone;
use super::packet::{CapsuleFrom, CuboidFrom, CylinderFrom};
use super::scalar::{ray_capsule, ray_cuboid, ray_cylinder};
use super::scene::AnalyticCaster;
use crate::frame::Frame;
use crate::robot::NUM_JOINTS;
use crate::sensor::{Return, Sensor};
use crate::simd::{F, LANES, Packet, lanes3, splat3};
use crate::world::World;

/// A sensor's rays are cast in chunks of at most this many packets (16 rays): the world-frame
/// directions of one chunk live on the stack.
const CHUNK: usize = 4;

impl AnalyticCaster {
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
        let (t, id) = self.fold_shapes(&origin, &[dirs], allowed, max_range, |i| {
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
        // A long capsule's sphere keeps many cones that pass it by: test its quarters.
        let mut m = mask & self.long;
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            if !self.quarters[self.slots[i].index as usize].reached_by(&cone) {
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
                1 => self.cast_chunk::<1>(origin, frame, mask, max_range, chunk),
                2 => self.cast_chunk::<2>(origin, frame, mask, max_range, chunk),
                3 => self.cast_chunk::<3>(origin, frame, mask, max_range, chunk),
                _ => self.cast_chunk::<CHUNK>(origin, frame, mask, max_range, chunk),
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
    /// (a last cull, asked shape by shape), for `P` packets of rays from the lanes' `origin`,
    /// exact up to `range` (beyond it a distance may read as a miss, `INFINITY`).
    /// One kind after the other, in rapier's collider order within a kind: on an exact tie the
    /// earlier shape keeps the ray, as in the single-ray test. Each shape's origin terms are
    /// worked out once for all `P` packets.
    #[inline(always)]
    fn fold_shapes<const P: usize>(
        &self,
        origin: &[F; 3],
        dirs: &[Packet; P],
        mask: u32,
        range: f32,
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
            let cub = &self.cuboids[self.slots[i].index as usize];
            let s = CuboidFrom::within(origin, cub, range);
            fold_in(&mut t, &mut id, dirs, i, |d| s.cast(d));
        }
        (t, id)
    }

    /// The nearest hit among `P` packets of rays from `origin` against the shapes in `mask`:
    /// its distance, packet, lane and shape; `None` when every ray misses. Exact when the
    /// distance is at most `range`, which is all the caller keeps.
    #[inline(always)]
    fn cast_chunk<const P: usize>(
        &self,
        origin: Vector,
        frame: &Frame,
        mask: u32,
        range: f32,
        packets: &[[F; 3]],
    ) -> Option<(f32, usize, usize, usize)> {
        let dirs: [Packet; P] = std::array::from_fn(|p| frame.packet(&packets[p]));
        // Each shape is seen from the origin once per chunk (once for up to 16 rays).
        let (t, id) = self.fold_shapes(&splat3(origin), &dirs, mask, range, |_| true);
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
