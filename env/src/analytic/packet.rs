//! Packet ray casting: four rays tested together against one shape, one ray per SIMD lane
//! ([`wide::f32x4`]: SSE2 on x86-64, NEON on aarch64, plain arrays elsewhere).
//!
//! Everything that depends on the rays' origins and the shape alone (the capsule's axis seen
//! from the origin, whether the origin is inside) is worked out once per shape
//! ([`CapsuleFrom`], [`CylinderFrom`], [`CuboidFrom`]), and only the direction-dependent part
//! runs per packet. The origins are lanes too: the rays of a sensor's cone share one (splatted,
//! and the set-up then serves every packet of the cone), while single-ray sensors go four to a
//! packet, each lane with its own. Every branch of the scalar ray tests (`scalar.rs`)
//! becomes a lane select, so a packet returns, lane by lane, exactly what the scalar test
//! returns for that ray (the tests below check it), and the casters' agreement with rapier
//! carries over.

use super::shapes::{Capsule, Cuboid, Cylinder};
use crate::simd::{F, Packet, splat3};

const INF: F = F::splat(f32::INFINITY);
const ZERO: F = F::splat(0.0);

/// `m ? a : b`, lane by lane, for a comparison mask `m` (all bits set or clear per lane).
#[inline(always)]
fn sel(m: F, a: F, b: F) -> F {
    m.bitselect(a, b)
}

/// `a − b`, lane by lane.
#[inline(always)]
fn sub3(a: &[F; 3], b: &[F; 3]) -> [F; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a·b`, lane by lane, summed in `Vector::dot`'s order (the scalar tests' rounding).
#[inline(always)]
fn dot3(a: &[F; 3], b: &[F; 3]) -> F {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a × b`, lane by lane, in `Vector::cross`'s order.
#[inline(always)]
fn cross3(a: &[F; 3], b: &[F; 3]) -> [F; 3] {
    [
        a[1] * b[2] - b[1] * a[2],
        a[2] * b[0] - b[2] * a[0],
        a[0] * b[1] - b[0] * a[1],
    ]
}

/// `a − b·s`, lane by lane.
#[inline(always)]
fn sub_scaled3(a: &[F; 3], b: &[F; 3], s: F) -> [F; 3] {
    [a[0] - b[0] * s, a[1] - b[1] * s, a[2] - b[2] * s]
}

/// A capsule (segment start `a`, axis `ba`, squared radius `rr`) seen from the lanes' origins:
/// the origin-only terms of `scalar::ray_capsule`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CapsuleFrom {
    /// Lane mask: the origin is inside the capsule.
    inside: F,
    ba: [F; 3],
    op: [F; 3],
    oa: [F; 3],
    k0: F,
    baoa: F,
    baba: F,
    /// `|oa|² − r²` and `|oa − ba|² − r²`: the end spheres' constant terms.
    c_a: F,
    c_b: F,
}

impl CapsuleFrom {
    #[inline(always)]
    pub fn new(o: &[F; 3], c: &Capsule) -> Self {
        let (ba, baba, rr) = (splat3(c.ba), F::splat(c.baba), F::splat(c.rr));
        let oa = sub3(o, &splat3(c.a));
        let op = cross3(&oa, &ba);
        let baoa = dot3(&ba, &oa);
        let s = (baoa * F::splat(c.inv_baba))
            .fast_max(ZERO)
            .fast_min(F::splat(1.0));
        let q = sub_scaled3(&oa, &ba, s);
        let ob = sub3(&oa, &ba);
        CapsuleFrom {
            inside: dot3(&q, &q).simd_le(rr),
            ba,
            op,
            oa,
            k0: dot3(&op, &op) - rr * baba,
            baoa,
            baba,
            c_a: dot3(&oa, &oa) - rr,
            c_b: dot3(&ob, &ob) - rr,
        }
    }

    /// Distances along the four rays (0 inside, `INFINITY` on a miss).
    #[inline(always)]
    pub fn cast(&self, d: &Packet) -> F {
        if self.inside.all() {
            return ZERO;
        }
        let [bx, by, bz] = self.ba;
        // dp = d × ba.
        let dpx = d.y * bz - d.z * by;
        let dpy = d.z * bx - d.x * bz;
        let dpz = d.x * by - d.y * bx;
        let k2 = dpx * dpx + dpy * dpy + dpz * dpz;
        let k1 = self.op[0] * dpx + self.op[1] * dpy + self.op[2] * dpz;
        let h = k1 * k1 - k2 * self.k0;
        // Every ray misses the infinite cylinder around the axis: the common case.
        let meets = h.simd_ge(ZERO);
        if !meets.any() {
            return sel(self.inside, ZERO, INF);
        }
        let bard = d.dot(&self.ba);
        let t = (-k1 - h.fast_max(ZERO).sqrt()) / k2;
        let y = self.baoa + t * bard;
        let oblique = k2.simd_gt(ZERO);
        let side = oblique & y.simd_gt(ZERO) & y.simd_lt(self.baba);
        let t_side = sel(t.simd_ge(ZERO), t, INF);
        // Off the side's span: the nearer end's sphere; parallel to the axis: the end it runs into.
        let use_a = sel(oblique, y.simd_le(ZERO), bard.simd_gt(ZERO));
        let oad = d.dot(&self.oa);
        let b = sel(use_a, oad, oad - bard);
        let c = sel(use_a, self.c_a, self.c_b);
        // As `scalar::ray_sphere`, without taking `d·d` as 1.
        let dd = d.x * d.x + d.y * d.y + d.z * d.z;
        let hs = b * b - dd * c;
        let ts = (-b - hs.fast_max(ZERO).sqrt()) / dd;
        let t_end = sel(hs.simd_ge(ZERO) & ts.simd_ge(ZERO), ts, INF);
        sel(self.inside, ZERO, sel(meets, sel(side, t_side, t_end), INF))
    }
}

/// A finite cylinder seen from the lanes' origins: the origin-only terms of
/// `scalar::ray_cylinder`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CylinderFrom {
    /// Lane mask: the origin is inside the cylinder.
    inside: F,
    axis: [F; 3],
    op: [F; 3],
    oz: F,
    c: F,
    h: F,
    rr: F,
}

impl CylinderFrom {
    #[inline(always)]
    pub fn new(o: &[F; 3], cyl: &Cylinder) -> Self {
        let axis = splat3(cyl.axis);
        let rel = sub3(o, &splat3(cyl.centre));
        let oz = dot3(&rel, &axis);
        let op = sub_scaled3(&rel, &axis, oz);
        let rr = F::splat(cyl.radius * cyl.radius);
        let h = F::splat(cyl.half_height);
        let opop = dot3(&op, &op);
        CylinderFrom {
            inside: opop.simd_le(rr) & oz.abs().simd_le(h),
            axis,
            op,
            oz,
            c: opop - rr,
            h,
            rr,
        }
    }

    /// Distances along the four rays (0 inside, `INFINITY` on a miss).
    #[inline(always)]
    pub fn cast(&self, d: &Packet) -> F {
        if self.inside.all() {
            return ZERO;
        }
        let dz = d.dot(&self.axis);
        let dp = [
            d.x - self.axis[0] * dz,
            d.y - self.axis[1] * dz,
            d.z - self.axis[2] * dz,
        ];
        let a = dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2];
        let b = self.op[0] * dp[0] + self.op[1] * dp[1] + self.op[2] * dp[2];
        let disc = b * b - a * self.c;
        let t = (-b - disc.fast_max(ZERO).sqrt()) / a;
        let on_side = a.simd_gt(ZERO)
            & disc.simd_ge(ZERO)
            & t.simd_ge(ZERO)
            & (self.oz + t * dz).abs().simd_le(self.h);
        let mut best = sel(on_side, t, INF);
        let moves = dz.simd_ne(ZERO);
        for cap in [-self.h, self.h] {
            let t = (cap - self.oz) / dz;
            let px = self.op[0] + dp[0] * t;
            let py = self.op[1] + dp[1] * t;
            let pz = self.op[2] + dp[2] * t;
            let pp = px * px + py * py + pz * pz;
            let cap_hit = moves & t.simd_ge(ZERO) & t.simd_lt(best) & pp.simd_le(self.rr);
            best = sel(cap_hit, t, best);
        }
        sel(self.inside, ZERO, best)
    }
}

/// An oriented box seen from the lanes' origins: the origin-only terms of `scalar::ray_cuboid`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CuboidFrom {
    rows: [[F; 3]; 3],
    /// Per axis: `−h − ok` and `h − ok` (`ok` the origin's coordinate), and the lane mask
    /// `|ok| > h` (then a ray parallel to that slab misses).
    lo: [F; 3],
    hi: [F; 3],
    out: [F; 3],
    /// The axes tested, the first `axes` of the arrays above.
    axes: usize,
}

impl CuboidFrom {
    /// The box for rays no longer than `range` (m), whose distances matter only up to it:
    /// an axis along which every lane's origin lies deeper than `range` inside the box's
    /// slab is left out (the floor's and a wall's two long axes). Along it a ray enters the
    /// slab behind its origin and leaves it beyond `range`, so the axis can only turn a
    /// distance beyond `range` into a miss; every distance up to `range`, and every miss
    /// there, is what all three axes give, to the bit.
    #[inline(always)]
    pub fn within(o: &[F; 3], cub: &Cuboid, range: f32) -> Self {
        let rel = sub3(o, &splat3(cub.centre));
        let mut rows = [[ZERO; 3]; 3];
        let mut lo = [ZERO; 3];
        let mut hi = [ZERO; 3];
        let mut out = [ZERO; 3];
        // A direction is unit to about 1e-6 (as rotated): a thousandth more than `range` along
        // the axis is more than `range` along the ray.
        let deep = F::splat(range * 1.001);
        let mut axes = 0;
        for (row, h) in cub.rows.iter().zip(cub.half.to_array()) {
            let row = splat3(*row);
            let ok = dot3(&rel, &row);
            let hk = F::splat(h);
            if (ok.abs() + deep).simd_lt(hk).all() {
                continue;
            }
            rows[axes] = row;
            lo[axes] = -hk - ok;
            hi[axes] = hk - ok;
            out[axes] = ok.abs().simd_gt(hk);
            axes += 1;
        }
        CuboidFrom {
            rows,
            lo,
            hi,
            out,
            axes,
        }
    }

    /// Distances along the four rays (0 inside, `INFINITY` on a miss).
    #[inline(always)]
    pub fn cast(&self, d: &Packet) -> F {
        let mut t0 = ZERO;
        let mut t1 = INF;
        // A lane mask, all clear: no lane has missed yet.
        let mut miss = ZERO;
        for k in 0..self.axes {
            let dk = d.dot(&self.rows[k]);
            let parallel = dk.simd_eq(ZERO);
            miss |= parallel & self.out[k];
            let inv = F::splat(1.0) / dk;
            let a = self.lo[k] * inv;
            let b = self.hi[k] * inv;
            // `maxps(x, t0)` gives t0 where x is NaN (only for a denormal dk), as f32::max does.
            t0 = sel(parallel, t0, a.fast_min(b).fast_max(t0));
            t1 = sel(parallel, t1, a.fast_max(b).fast_min(t1));
        }
        sel(miss, INF, sel(t0.simd_le(t1), t0, INF))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analytic::scalar::{ray_capsule, ray_cuboid, ray_cylinder};
    use crate::simd::lanes3;
    use crate::testing::random_unit;
    use rand::{RngExt, SeedableRng, rngs::StdRng};
    use rapier3d::prelude::{Rotation, Vector};

    fn packet(d: &[Vector; 4]) -> Packet {
        Packet {
            x: F::from(d.map(|v| v.x)),
            y: F::from(d.map(|v| v.y)),
            z: F::from(d.map(|v| v.z)),
        }
    }

    fn same(a: f32, b: f32) -> bool {
        a == b || (a - b).abs() <= 1e-5 * (1.0 + a.abs())
    }

    /// Random origins in and around each shape, four random directions each, some of them
    /// along the axes (parallel cases): every lane equals the scalar test. Every other case
    /// gives each lane its own origin (single-ray sensors four to a packet); the rest share one
    /// (a cone).
    #[test]
    fn packets_equal_the_scalar_tests_lane_by_lane() {
        let mut rng = StdRng::seed_from_u64(3);
        let (mut hits, mut insides) = (0, 0);
        for case in 0..20_000 {
            let mut point = || {
                Vector::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                )
            };
            let shared = point();
            let origins: [Vector; 4] = if case % 2 == 0 {
                [shared; 4]
            } else {
                std::array::from_fn(|_| point())
            };
            let lanes = lanes3(&origins);
            let mut d = [
                random_unit(&mut rng),
                random_unit(&mut rng),
                random_unit(&mut rng),
                random_unit(&mut rng),
            ];
            if case % 7 == 0 {
                d[1] = Vector::Z;
                d[2] = -Vector::X;
            }
            let p = packet(&d);
            // A capsule of random axis (sometimes a point), a cylinder and a box of random pose.
            let a = Vector::new(
                rng.random_range(-0.5..0.5),
                0.1,
                rng.random_range(-0.5..0.5),
            );
            let b = if case % 11 == 0 {
                a
            } else if case % 5 == 0 {
                a + Vector::Z * 0.6
            } else {
                a + random_unit(&mut rng) * rng.random_range(0.0..0.8)
            };
            let r = rng.random_range(0.02..0.4);
            let cap = Capsule::new(a, b, r);
            let pc = CapsuleFrom::new(&lanes, &cap).cast(&p);
            let cyl = Cylinder {
                centre: Vector::new(0.1, -0.2, 0.05),
                axis: if case % 3 == 0 {
                    Vector::Z
                } else {
                    random_unit(&mut rng)
                },
                half_height: rng.random_range(0.02..0.5),
                radius: rng.random_range(0.02..0.5),
            };
            let py = CylinderFrom::new(&lanes, &cyl).cast(&p);
            let rot = if case % 3 == 0 {
                Rotation::IDENTITY
            } else {
                Rotation::from_scaled_axis(random_unit(&mut rng) * 1.3)
            };
            let cub = Cuboid {
                centre: Vector::new(-0.1, 0.2, 0.0),
                rows: [rot * Vector::X, rot * Vector::Y, rot * Vector::Z],
                half: Vector::new(0.4, 0.3, rng.random_range(0.01..0.5)),
            };
            let pb = CuboidFrom::within(&lanes, &cub, f32::INFINITY).cast(&p);
            for (l, (&dir, &o)) in d.iter().zip(&origins).enumerate() {
                let scalar = [
                    ray_capsule(o, dir, &cap),
                    ray_cylinder(o, dir, &cyl),
                    ray_cuboid(o, dir, &cub),
                ];
                for (k, (lanes, s)) in [pc, py, pb].iter().zip(scalar).enumerate() {
                    let got = lanes.to_array()[l];
                    assert!(same(got, s), "case {case} shape {k} lane {l}: {got} vs {s}");
                    hits += s.is_finite() as usize;
                    insides += (s == 0.0) as usize;
                }
            }
        }
        assert!(
            hits > 10_000 && insides > 2_000,
            "{hits} hits, {insides} inside"
        );
    }

    #[test]
    fn a_box_within_a_range_gives_every_distance_up_to_it() {
        // Slabs like the floor and a wall (8 m half extents, thin), and small boxes, seen from
        // origins near the world origin, rays of 2 m: where `within` leaves an axis out, each
        // lane's distance up to 2 m (or its miss there) must be the full test's, to the bit.
        let mut rng = StdRng::seed_from_u64(8);
        let (range, mut left_out, mut hits) = (2.0f32, 0, 0);
        for case in 0..20_000 {
            let rot = if case % 2 == 0 {
                Rotation::IDENTITY
            } else {
                Rotation::from_scaled_axis(random_unit(&mut rng) * 1.3)
            };
            let half = if case % 3 == 0 {
                Vector::new(0.4, 0.3, 0.2)
            } else {
                Vector::new(8.0, 8.0, 0.05)
            };
            let cub = Cuboid {
                centre: random_unit(&mut rng) * rng.random_range(0.0..1.5),
                rows: [rot * Vector::X, rot * Vector::Y, rot * Vector::Z],
                half,
            };
            let o = random_unit(&mut rng) * rng.random_range(0.0..1.5);
            let d: [Vector; 4] = std::array::from_fn(|_| random_unit(&mut rng));
            let lanes = splat3(o);
            let full = CuboidFrom::within(&lanes, &cub, f32::INFINITY);
            let near = CuboidFrom::within(&lanes, &cub, range);
            left_out += usize::from(near.axes < full.axes);
            let (a, b) = (full.cast(&packet(&d)), near.cast(&packet(&d)));
            for (l, (a, b)) in a.to_array().into_iter().zip(b.to_array()).enumerate() {
                if a <= range || b <= range {
                    assert_eq!(a.to_bits(), b.to_bits(), "case {case} lane {l}: {a} vs {b}");
                    hits += 1;
                }
            }
        }
        assert!(
            left_out > 10_000 && hits > 10_000,
            "{left_out} left out, {hits} hits"
        );
    }
}
