//! The scalar ray–shape tests: one ray (unit direction) against one [`Capsule`],
//! [`Cylinder`] or [`Cuboid`], the distance to its surface, 0 from inside, `INFINITY` on a
//! miss. They serve single rays ([`AnalyticCaster::cast_ray`](super::AnalyticCaster::cast_ray))
//! and are the reference the packet tests (`packet.rs`) are checked against, lane by lane.

use rapier3d::prelude::Vector;

use super::shapes::{Capsule, Cuboid, Cylinder};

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
}
