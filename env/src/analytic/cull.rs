//! The cull: which shapes a sensor's rays can reach at all, before any ray is tested. Every
//! shape's bounding sphere sits in SIMD registers ([`Spheres`]), so one branch-free pass over
//! them gives a sensor's cone ([`Cone`]) or a packet of single rays a bit mask of candidates;
//! a box, whose sphere (the floor's is 11 m wide) culls nothing, is tested against the cone's
//! reach along its own axes ([`Cone::reaches_box`]), and a long capsule (a person, a pillar,
//! an upper arm), whose one sphere keeps many cones that pass it by, against the four spheres
//! of its quarters ([`Quarters`]). Conservative by a margin: a shape culled here is missed by
//! every ray.

use rapier3d::prelude::Vector;

use super::shapes::Cuboid;
use crate::simd::{F, LANES, Packet};

/// At most this many colliders (the paper's scene has nine; the shipped scenes up to 13): the
/// sphere cull runs over the lanes in use of up to four SIMD registers and a candidate set is
/// one bit each. A bigger scene falls back to rapier.
pub(super) const MAX_SHAPES: usize = 16;
pub(super) const SPHERE_REGS: usize = MAX_SHAPES / LANES;

/// The bounding spheres of every gathered shape, structure-of-arrays in SIMD registers, so
/// that a cull over all shapes is one branch-free pass that ends in a bit mask. Unused lanes
/// hold a point far beyond any range.
#[derive(Clone, Debug)]
pub(super) struct Spheres {
    pub(super) x: [F; SPHERE_REGS],
    pub(super) y: [F; SPHERE_REGS],
    pub(super) z: [F; SPHERE_REGS],
    /// Radius, padded by [`MARGIN`] so grazing hits are never culled.
    pub(super) rho: [F; SPHERE_REGS],
    /// The registers that hold a sphere: the cull passes over these only.
    regs: usize,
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
            regs: 0,
        }
    }
}

/// Padding of the bounding spheres (m).
pub(super) const MARGIN: f32 = 1e-3;

impl Spheres {
    pub(super) fn set(&mut self, i: usize, c: Vector, radius: f32) {
        let (r, l) = (i / LANES, i % LANES);
        self.x[r].as_mut_array()[l] = c.x;
        self.y[r].as_mut_array()[l] = c.y;
        self.z[r].as_mut_array()[l] = c.z;
        self.rho[r].as_mut_array()[l] = radius + MARGIN;
        self.regs = self.regs.max(r + 1);
    }

    /// Bit `i` set when some ray of `cone` can meet sphere `i`. Without trigonometry: with `p`
    /// and `q` the centre's distances along and off the axis, and `θ` its angle off the axis,
    /// the sphere (angular radius `β`, `sin β = ρ/l`) is reached iff `θ − half ≤ β`, i.e.
    /// `l·sin(θ − half) = q·cos − p·sin ≤ ρ` while `l·cos(θ − half) = p·cos + q·sin ≥ 0`; or
    /// when the origin is inside it. A single ray is the cone of half-angle 0.
    #[inline(always)]
    pub(super) fn cone_mask(&self, cone: &Cone) -> u32 {
        let lanes = ConeLanes::of(cone);
        let mut mask = 0u32;
        for r in 0..self.regs {
            let m = lanes.reach(self.x[r], self.y[r], self.z[r], self.rho[r]);
            mask |= m.to_bitmask() << (LANES * r);
        }
        mask
    }

    /// Lane mask: the ray of each lane (origin `o`, direction `d`, out to `range`) can meet
    /// sphere `i`. [`Spheres::cone_mask`] for single rays (half-angle 0: `q ≤ ρ` and `p ≥ 0`),
    /// with lanes over rays instead of shapes, and squared to save the root.
    #[inline(always)]
    pub(super) fn reached_by(&self, i: usize, o: &[F; 3], d: &Packet, range: f32) -> F {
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

/// A cone splatted across the lanes, for testing four spheres at once.
struct ConeLanes {
    o: [F; 3],
    axis: [F; 3],
    cos: F,
    sin: F,
    range: F,
}

impl ConeLanes {
    #[inline(always)]
    fn of(cone: &Cone) -> Self {
        let s = F::splat;
        ConeLanes {
            o: [s(cone.origin.x), s(cone.origin.y), s(cone.origin.z)],
            axis: [s(cone.axis.x), s(cone.axis.y), s(cone.axis.z)],
            cos: s(cone.cos),
            sin: s(cone.sin),
            range: s(cone.range),
        }
    }

    /// Lane mask: the cone reaches the sphere of the lane (centre `x`, `y`, `z`, padded radius
    /// `rho`); see [`Spheres::cone_mask`].
    #[inline(always)]
    fn reach(&self, x: F, y: F, z: F, rho: F) -> F {
        let zero = F::splat(0.0);
        let [ax, ay, az] = self.axis;
        let (cos, sin) = (self.cos, self.sin);
        let (vx, vy, vz) = (x - self.o[0], y - self.o[1], z - self.o[2]);
        let l2 = vx * vx + vy * vy + vz * vz;
        let p = vx * ax + vy * ay + vz * az;
        let q = (l2 - p * p).fast_max(zero).sqrt();
        let reach = self.range + rho;
        let inside = l2.simd_le(rho * rho);
        let in_cone = (p * cos + q * sin).simd_ge(zero) & (q * cos - p * sin).simd_le(rho);
        inside | (l2.simd_le(reach * reach) & in_cone)
    }
}

/// Four spheres that together hold a capsule cut in four along its axis: the second cull of a
/// long capsule, whose one bounding sphere (a person's is about 0.9 m in radius, five times
/// the body's) keeps many cones that pass well clear of it.
#[derive(Clone, Copy, Debug)]
pub(super) struct Quarters {
    x: F,
    y: F,
    z: F,
    rho: F,
}

impl Default for Quarters {
    fn default() -> Self {
        Quarters {
            x: F::splat(FAR),
            y: F::splat(FAR),
            z: F::splat(FAR),
            rho: F::splat(0.0),
        }
    }
}

impl Quarters {
    /// The quarters of the capsule `[a, b]` of radius `radius`: each piece's centre, and half
    /// its length plus the radius, padded by [`MARGIN`] as the bounding spheres are.
    pub(super) fn of_capsule(a: Vector, b: Vector, radius: f32) -> Self {
        let at = |k: f32| a + (b - a) * ((k + 0.5) / 4.0);
        let c = [at(0.0), at(1.0), at(2.0), at(3.0)];
        Quarters {
            x: F::from(c.map(|v| v.x)),
            y: F::from(c.map(|v| v.y)),
            z: F::from(c.map(|v| v.z)),
            rho: F::splat((b - a).length() / 8.0 + radius + MARGIN),
        }
    }

    /// Whether some ray of `cone` can meet one of the quarters.
    #[inline(always)]
    pub(super) fn reached_by(&self, cone: &Cone) -> bool {
        ConeLanes::of(cone)
            .reach(self.x, self.y, self.z, self.rho)
            .any()
    }
}

/// A sensor's cone: unit centre `axis` and the cosine and sine of its half-angle (the widest
/// ray's angle from the axis), out to `range`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Cone {
    pub(super) origin: Vector,
    pub(super) axis: Vector,
    pub(super) cos: f32,
    pub(super) sin: f32,
    pub(super) range: f32,
}

impl Cone {
    /// Whether some ray of the cone can reach the box within `range`: along each box axis `u`,
    /// the rays' direction cosines lie in `[cos(α + half), cos(max(α − half, 0))]` (`α` the
    /// cone axis's angle from `u`), so the coordinates they reach lie in one interval, which
    /// must meet the box's slab. Conservative: a miss here is a miss of every ray.
    #[inline]
    pub(super) fn reaches_box(&self, cub: &Cuboid) -> bool {
        let rel = self.origin - cub.centre;
        (0..3).all(|k| {
            let u = cub.rows[k];
            let o = rel.dot(u);
            // The origin within the box's slab (the floor's and a wall's two long axes, for
            // every sensor): the interval below holds `o`, so it meets the slab.
            if o.abs() <= cub.half[k] {
                return true;
            }
            let ca = self.axis.dot(u).clamp(-1.0, 1.0);
            let sa = (1.0 - ca * ca).max(0.0).sqrt();
            // α > π − half: the cone holds −u itself (cos(α + half) would turn back up past
            // π, and a face straight ahead at nearly the full range would be culled).
            let lo = if ca <= -self.cos {
                -1.0
            } else {
                ca * self.cos - sa * self.sin
            };
            // α < half: the cone holds u itself.
            let hi = if ca >= self.cos {
                1.0
            } else {
                ca * self.cos + sa * self.sin
            };
            let reach_lo = o + self.range * lo.min(0.0) - MARGIN;
            let reach_hi = o + self.range * hi.max(0.0) + MARGIN;
            reach_lo <= cub.half[k] && reach_hi >= -cub.half[k]
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analytic::scalar::ray_cuboid;
    use rand::{RngExt, SeedableRng, rngs::StdRng};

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
        // A cone straight at a face 1.99 m away, range 2 m: its axis ray hits (the cull once
        // reached only range · cos(half) = 1.953 m along the face's normal, and dropped it).
        let flat = Cuboid {
            centre: Vector::ZERO,
            rows: [Vector::X, Vector::Y, Vector::Z],
            half: Vector::new(1.0, 1.0, 0.05),
        };
        for half in [5.0f32, 12.5, 30.0] {
            let h = half.to_radians();
            let cone = Cone {
                origin: Vector::new(0.2, -0.1, 0.05 + 1.99),
                axis: -Vector::Z,
                cos: h.cos(),
                sin: h.sin(),
                range: 2.0,
            };
            assert!(ray_cuboid(cone.origin, cone.axis, &flat) <= cone.range);
            assert!(
                cone.reaches_box(&flat),
                "half {half}°: a face straight ahead was culled"
            );
        }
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

    #[test]
    fn quarters_keep_every_capsule_a_ray_reaches() {
        // Random capsules (people-like and link-like) and random cones of 0-20° sampled every
        // 1°: a capsule that some sampled ray hits within range must be kept by its quarters,
        // and the quarters must drop a fair share of what the one bounding sphere keeps.
        use crate::analytic::scalar::ray_capsule;
        use crate::analytic::shapes::Capsule;
        let mut rng = StdRng::seed_from_u64(23);
        let mut u = move |lo: f32, hi: f32| rng.random_range(lo..hi);
        let (mut hit, mut sphere_kept, mut dropped) = (0, 0, 0);
        for case in 0..3_000 {
            let a = Vector::new(u(-1.5, 1.5), u(-1.5, 1.5), u(0.0, 1.0));
            let b = a + Vector::new(u(-0.7, 0.7), u(-0.7, 0.7), u(0.0, 1.5));
            let r = u(0.03, 0.25);
            let axis = Vector::new(u(-1.0, 1.0), u(-1.0, 1.0), u(-1.0, 1.0));
            if axis.length() < 0.1 {
                continue;
            }
            let axis = axis.normalize();
            let half = [0.0f32, 5.0, 12.5, 20.0][case % 4].to_radians();
            let cone = Cone {
                origin: Vector::new(u(-1.0, 1.0), u(-1.0, 1.0), u(0.0, 2.0)),
                axis,
                cos: half.cos(),
                sin: half.sin(),
                range: 2.0,
            };
            let e1 = axis.any_orthonormal_vector();
            let e2 = axis.cross(e1);
            let steps = (half.to_degrees().ceil() as usize).max(1);
            let capsule = Capsule::new(a, b, r);
            let reached = (0..=steps).any(|i| {
                let th = half * i as f32 / steps as f32;
                (0..360).any(|j| {
                    let ph = (j as f32).to_radians();
                    let d =
                        (axis * th.cos() + (e1 * ph.cos() + e2 * ph.sin()) * th.sin()).normalize();
                    ray_capsule(cone.origin, d, &capsule) <= cone.range
                })
            });
            let quarters = Quarters::of_capsule(a, b, r).reached_by(&cone);
            let mut spheres = Spheres::default();
            spheres.set(0, (a + b) * 0.5, (b - a).length() * 0.5 + r);
            let sphere = spheres.cone_mask(&cone) != 0;
            if reached {
                assert!(
                    quarters,
                    "case {case}: a ray reaches the capsule, its quarters do not"
                );
                hit += 1;
            }
            // The quarters lie inside the bounding sphere: they keep nothing it drops.
            assert!(
                sphere || !quarters,
                "case {case}: kept by the quarters only"
            );
            sphere_kept += usize::from(sphere);
            dropped += usize::from(sphere && !quarters);
        }
        assert!(hit > 100, "{hit} hits");
        assert!(
            dropped * 5 > sphere_kept,
            "dropped {dropped} of {sphere_kept}"
        );
    }
}
