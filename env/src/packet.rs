//! Packet ray casting: four rays from one origin tested together against one shape, one ray
//! per SIMD lane ([`wide::f32x4`]: SSE2 on x86-64, NEON on aarch64, plain arrays elsewhere).
//!
//! A sensor's cone rays share their origin and differ only in direction, so everything that
//! depends on the origin and the shape alone (the capsule's axis seen from the origin, whether
//! the origin is inside) is worked out once per shape in scalar code ([`CapsuleFrom`],
//! [`CylinderFrom`], [`CuboidFrom`]) and only the direction-dependent part runs in the lanes.
//! Every branch of the scalar ray tests in `analytic.rs` becomes a lane select, so a packet
//! returns, lane by lane, exactly what the scalar test returns for that ray (the tests below
//! check it), and the casters' agreement with rapier carries over.

use rapier3d::prelude::Vector;
use wide::f32x4;

use crate::analytic::{Capsule, Cuboid, Cylinder};

/// One SIMD register of four `f32` lanes.
pub(crate) type F = f32x4;

/// Rays per packet.
pub(crate) const LANES: usize = 4;

const INF: F = F::splat(f32::INFINITY);
const ZERO: F = F::splat(0.0);

/// `m ? a : b`, lane by lane, for a comparison mask `m` (all bits set or clear per lane).
#[inline(always)]
fn sel(m: F, a: F, b: F) -> F {
    m.bitselect(a, b)
}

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
    fn dot(&self, v: &[F; 3]) -> F {
        self.x * v[0] + self.y * v[1] + self.z * v[2]
    }
}

/// Splats a vector into three lanes-wide registers.
#[inline(always)]
fn splat3(v: Vector) -> [F; 3] {
    [F::splat(v.x), F::splat(v.y), F::splat(v.z)]
}

/// A capsule (segment start `a`, axis `ba`, squared radius `rr`) seen from one origin: the
/// origin-only terms of `analytic::ray_capsule`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CapsuleFrom {
    inside: bool,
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
    pub fn new(o: Vector, c: &Capsule) -> Self {
        let (ba, baba, rr) = (c.ba, c.baba, c.rr);
        let oa = o - c.a;
        let op = oa.cross(ba);
        let baoa = ba.dot(oa);
        let s = (baoa * c.inv_baba).clamp(0.0, 1.0);
        let q = oa - ba * s;
        let ob = oa - ba;
        CapsuleFrom {
            inside: q.dot(q) <= rr,
            ba: splat3(ba),
            op: splat3(op),
            oa: splat3(oa),
            k0: F::splat(op.dot(op) - rr * baba),
            baoa: F::splat(baoa),
            baba: F::splat(baba),
            c_a: F::splat(oa.dot(oa) - rr),
            c_b: F::splat(ob.dot(ob) - rr),
        }
    }

    /// Distances along the four rays (0 inside, `INFINITY` on a miss).
    #[inline(always)]
    pub fn cast(&self, d: &Packet) -> F {
        if self.inside {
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
            return INF;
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
        // As `analytic::ray_sphere`, without taking `d·d` as 1.
        let dd = d.x * d.x + d.y * d.y + d.z * d.z;
        let hs = b * b - dd * c;
        let ts = (-b - hs.fast_max(ZERO).sqrt()) / dd;
        let t_end = sel(hs.simd_ge(ZERO) & ts.simd_ge(ZERO), ts, INF);
        sel(meets, sel(side, t_side, t_end), INF)
    }
}

/// A finite cylinder seen from one origin: the origin-only terms of `analytic::ray_cylinder`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CylinderFrom {
    inside: bool,
    axis: [F; 3],
    op: [F; 3],
    oz: F,
    c: F,
    h: F,
    rr: F,
}

impl CylinderFrom {
    #[inline(always)]
    pub fn new(o: Vector, cyl: &Cylinder) -> Self {
        let rel = o - cyl.centre;
        let oz = rel.dot(cyl.axis);
        let op = rel - cyl.axis * oz;
        let rr = cyl.radius * cyl.radius;
        let opop = op.dot(op);
        CylinderFrom {
            inside: opop <= rr && oz.abs() <= cyl.half_height,
            axis: splat3(cyl.axis),
            op: splat3(op),
            oz: F::splat(oz),
            c: F::splat(opop - rr),
            h: F::splat(cyl.half_height),
            rr: F::splat(rr),
        }
    }

    /// Distances along the four rays (0 inside, `INFINITY` on a miss).
    #[inline(always)]
    pub fn cast(&self, d: &Packet) -> F {
        if self.inside {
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
        best
    }
}

/// An oriented box seen from one origin: the origin-only terms of `analytic::ray_cuboid`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CuboidFrom {
    rows: [[F; 3]; 3],
    /// Per axis: `−h − ok` and `h − ok` (`ok` the origin's coordinate), and whether `|ok| > h`
    /// (then a ray parallel to that slab misses).
    lo: [F; 3],
    hi: [F; 3],
    out: [bool; 3],
}

impl CuboidFrom {
    #[inline(always)]
    pub fn new(o: Vector, cub: &Cuboid) -> Self {
        let rel = o - cub.centre;
        let mut lo = [ZERO; 3];
        let mut hi = [ZERO; 3];
        let mut out = [false; 3];
        for k in 0..3 {
            let ok = rel.dot(cub.rows[k]);
            let hk = cub.half[k];
            lo[k] = F::splat(-hk - ok);
            hi[k] = F::splat(hk - ok);
            out[k] = ok.abs() > hk;
        }
        CuboidFrom {
            rows: cub.rows.map(splat3),
            lo,
            hi,
            out,
        }
    }

    /// Distances along the four rays (0 inside, `INFINITY` on a miss).
    #[inline(always)]
    pub fn cast(&self, d: &Packet) -> F {
        let mut t0 = ZERO;
        let mut t1 = INF;
        // A lane mask, all clear: no lane has missed yet.
        let mut miss = ZERO;
        for k in 0..3 {
            let dk = d.dot(&self.rows[k]);
            let parallel = dk.simd_eq(ZERO);
            if self.out[k] {
                miss |= parallel;
            }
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
    use crate::analytic::{ray_capsule, ray_cuboid, ray_cylinder};
    use rand::{RngExt, SeedableRng, rngs::StdRng};
    use rapier3d::prelude::Rotation;

    fn unit(rng: &mut StdRng) -> Vector {
        loop {
            let v = Vector::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            if v.length() > 0.1 {
                return v.normalize();
            }
        }
    }

    fn packet(d: &[Vector; 4]) -> Packet {
        Packet {
            x: F::new(d.map(|v| v.x)),
            y: F::new(d.map(|v| v.y)),
            z: F::new(d.map(|v| v.z)),
        }
    }

    fn same(a: f32, b: f32) -> bool {
        a == b || (a - b).abs() <= 1e-5 * (1.0 + a.abs())
    }

    /// Random origins in and around each shape, four random directions each, some of them
    /// along the axes (parallel cases): every lane equals the scalar test.
    #[test]
    fn packets_equal_the_scalar_tests_lane_by_lane() {
        let mut rng = StdRng::seed_from_u64(3);
        let (mut hits, mut insides) = (0, 0);
        for case in 0..20_000 {
            let o = Vector::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let mut d = [
                unit(&mut rng),
                unit(&mut rng),
                unit(&mut rng),
                unit(&mut rng),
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
                a + unit(&mut rng) * rng.random_range(0.0..0.8)
            };
            let r = rng.random_range(0.02..0.4);
            let cap = Capsule::new(a, b, r);
            let pc = CapsuleFrom::new(o, &cap).cast(&p);
            let cyl = Cylinder {
                centre: Vector::new(0.1, -0.2, 0.05),
                axis: if case % 3 == 0 {
                    Vector::Z
                } else {
                    unit(&mut rng)
                },
                half_height: rng.random_range(0.02..0.5),
                radius: rng.random_range(0.02..0.5),
            };
            let py = CylinderFrom::new(o, &cyl).cast(&p);
            let rot = if case % 3 == 0 {
                Rotation::IDENTITY
            } else {
                Rotation::from_scaled_axis(unit(&mut rng) * 1.3)
            };
            let cub = Cuboid {
                centre: Vector::new(-0.1, 0.2, 0.0),
                rows: [rot * Vector::X, rot * Vector::Y, rot * Vector::Z],
                half: Vector::new(0.4, 0.3, rng.random_range(0.01..0.5)),
            };
            let pb = CuboidFrom::new(o, &cub).cast(&p);
            for (l, &dir) in d.iter().enumerate() {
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
}
