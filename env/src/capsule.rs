//! Capsule geometry: segment distances (the human–robot separation the env reports as its
//! reward, which ISO/TS 15066 speed-and-separation monitoring is about) and the analytic ray
//! cast against the person's vertical capsule (the reference the casters and the trackers'
//! synthetic readings are checked against in tests).

use rapier3d::prelude::Vector;

/// Closest distance between segments `[p1, q1]` and `[p2, q2]` (Ericson, *Real-Time Collision
/// Detection*, 5.1.9), robust to degenerate (point) segments.
pub fn segment_distance(p1: Vector, q1: Vector, p2: Vector, q2: Vector) -> f32 {
    let (c1, c2) = segment_closest(p1, q1, p2, q2);
    (c1 - c2).length()
}

/// The closest points of segments `[p1, q1]` and `[p2, q2]`, one on each (see
/// [`segment_distance`]).
pub(crate) fn segment_closest(p1: Vector, q1: Vector, p2: Vector, q2: Vector) -> (Vector, Vector) {
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.dot(d1);
    let e = d2.dot(d2);
    let f = d2.dot(r);
    const EPS: f32 = 1e-12;
    let (s, t) = if a <= EPS && e <= EPS {
        (0.0, 0.0)
    } else if a <= EPS {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(r);
        if e <= EPS {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            let mut s = if denom > EPS {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    (p1 + d1 * s, p2 + d2 * t)
}

/// Distance along the ray `origin + t·dir` (`dir` a unit vector, `t ≥ 0`) to the first point of
/// a vertical capsule whose axis runs from `(x, y, z0)` to `(x, y, z1)` (`z0 ≤ z1`) with radius `r`;
/// 0 when the origin is inside, `None` when the ray misses.
pub fn ray_vertical_capsule(
    origin: Vector,
    dir: Vector,
    x: f32,
    y: f32,
    z0: f32,
    z1: f32,
    r: f32,
) -> Option<f32> {
    let mut best: Option<f32> = None;
    let mut keep = |t: f32| {
        if t >= 0.0 && best.is_none_or(|b| t < b) {
            best = Some(t);
        }
    };
    let (ox, oy) = (origin.x - x, origin.y - y);
    // Inside: the closest axis point is within r.
    let zc = origin.z.clamp(z0, z1);
    if ox * ox + oy * oy + (origin.z - zc) * (origin.z - zc) <= r * r {
        return Some(0.0);
    }
    // The cylinder's side: |(o + t d)_xy|² = r².
    let a = dir.x * dir.x + dir.y * dir.y;
    if a > 1e-12 {
        let b = ox * dir.x + oy * dir.y;
        let c = ox * ox + oy * oy - r * r;
        let disc = b * b - a * c;
        if disc >= 0.0 {
            let t = (-b - disc.sqrt()) / a;
            let z = origin.z + t * dir.z;
            if z >= z0 && z <= z1 {
                keep(t);
            }
        }
    }
    // The two end spheres.
    for zc in [z0, z1] {
        let oc = origin - Vector::new(x, y, zc);
        let b = oc.dot(dir);
        let c = oc.dot(oc) - r * r;
        let disc = b * b - c;
        if disc >= 0.0 {
            keep(-b - disc.sqrt());
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator for the reference checks (no test dependency).
    struct Lcg(u64);
    impl Lcg {
        fn unit(&mut self) -> f32 {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (self.0 >> 40) as f32 / (1u64 << 24) as f32
        }
        fn range(&mut self, lo: f32, hi: f32) -> f32 {
            lo + (hi - lo) * self.unit()
        }
        fn point(&mut self, h: f32) -> Vector {
            Vector::new(self.range(-h, h), self.range(-h, h), self.range(-h, h))
        }
    }

    /// Against brute force over a 201 × 201 grid of segment parameters, on random segments
    /// (some degenerate to points, some parallel): the closed form is never above the grid's
    /// minimum and at most its spacing below it.
    #[test]
    fn segment_distance_matches_brute_force() {
        let mut g = Lcg(7);
        const N: usize = 200;
        for case in 0..300 {
            let (p1, mut q1, p2, mut q2) = (g.point(1.0), g.point(1.0), g.point(1.0), g.point(1.0));
            match case % 5 {
                0 => q1 = p1,
                1 => q2 = p2,
                2 => q2 = p2 + (q1 - p1) * g.range(-1.5, 1.5),
                _ => {}
            }
            let exact = segment_distance(p1, q1, p2, q2) as f64;
            let at = |a: Vector, b: Vector, s: f64| {
                [
                    a.x as f64 + (b.x - a.x) as f64 * s,
                    a.y as f64 + (b.y - a.y) as f64 * s,
                    a.z as f64 + (b.z - a.z) as f64 * s,
                ]
            };
            let mut brute = f64::MAX;
            for i in 0..=N {
                let u = at(p1, q1, i as f64 / N as f64);
                for j in 0..=N {
                    let v = at(p2, q2, j as f64 / N as f64);
                    let d = ((u[0] - v[0]).powi(2) + (u[1] - v[1]).powi(2) + (u[2] - v[2]).powi(2))
                        .sqrt();
                    brute = brute.min(d);
                }
            }
            let spacing = ((q1 - p1).length() + (q2 - p2).length()) as f64 / N as f64;
            assert!(
                exact <= brute + 1e-5 && brute - exact <= spacing + 1e-5,
                "case {case}: closed form {exact}, brute force {brute} (spacing {spacing})"
            );
        }
    }

    /// Against sphere tracing of the capsule's distance field (in f64), from random origins
    /// outside and inside and random directions (some vertical, some horizontal): the same
    /// hit or miss and the same distance, and the hit point lies on the surface.
    #[test]
    fn ray_vertical_capsule_matches_sphere_tracing() {
        let (x, y, z0, z1, r) = (0.3f32, -0.2f32, 0.2f32, 1.55f32, 0.2f32);
        let sdf = |p: [f64; 3]| {
            let zc = p[2].clamp(z0 as f64, z1 as f64);
            ((p[0] - x as f64).powi(2) + (p[1] - y as f64).powi(2) + (p[2] - zc).powi(2)).sqrt()
                - r as f64
        };
        let mut g = Lcg(11);
        let (mut hits, mut misses, mut inside) = (0, 0, 0);
        for case in 0..2000 {
            let o = Vector::new(g.range(-1.5, 2.0), g.range(-1.8, 1.5), g.range(-0.5, 2.5));
            let mut d = Vector::new(g.range(-1.0, 1.0), g.range(-1.0, 1.0), g.range(-1.0, 1.0));
            match case % 7 {
                0 => d = Vector::new(0.0, 0.0, if d.z < 0.0 { -1.0 } else { 1.0 }),
                1 => d.z = 0.0,
                // Aimed near the capsule, so that about half the rays hit.
                2..=4 => {
                    let aim = Vector::new(
                        x + g.range(-0.3, 0.3),
                        y + g.range(-0.3, 0.3),
                        g.range(z0 - 0.3, z1 + 0.3),
                    );
                    d = aim - o;
                }
                _ => {}
            }
            if d.length() < 0.1 {
                continue;
            }
            let d = d.normalize();
            let got = ray_vertical_capsule(o, d, x, y, z0, z1, r);
            let (o64, d64) = (
                [o.x as f64, o.y as f64, o.z as f64],
                [d.x as f64, d.y as f64, d.z as f64],
            );
            let p = |t: f64| {
                [
                    o64[0] + t * d64[0],
                    o64[1] + t * d64[1],
                    o64[2] + t * d64[2],
                ]
            };
            if sdf(o64) <= 0.0 {
                assert_eq!(got, Some(0.0), "case {case}: origin inside");
                inside += 1;
                continue;
            }
            // Sphere tracing: each step is the distance to the surface, so it never passes it.
            let (mut t, mut want, mut closest) = (0.0f64, None, f64::MAX);
            for _ in 0..100_000 {
                let s = sdf(p(t));
                closest = closest.min(s);
                if s < 1e-7 {
                    want = Some(t);
                    break;
                }
                t += s;
                if t > 10.0 {
                    break;
                }
            }
            match (got, want) {
                (Some(a), Some(b)) => {
                    assert!(
                        (a as f64 - b).abs() < 1e-3,
                        "case {case}: {a} vs traced {b}"
                    );
                    assert!(
                        sdf(p(a as f64)).abs() < 1e-4,
                        "case {case}: {a} off the surface"
                    );
                    hits += 1;
                }
                (None, None) => misses += 1,
                // A ray that grazes the surface within float error may go either way.
                _ => assert!(closest < 1e-4, "case {case}: {got:?} vs traced {want:?}"),
            }
        }
        assert!(
            hits > 500 && misses > 500 && inside > 5,
            "{hits} {misses} {inside}"
        );
    }

    #[test]
    fn crossing_and_parallel_segments() {
        let d = segment_distance(
            Vector::new(-1.0, 0.0, 0.0),
            Vector::new(1.0, 0.0, 0.0),
            Vector::new(0.0, -1.0, 2.0),
            Vector::new(0.0, 1.0, 2.0),
        );
        assert!((d - 2.0).abs() < 1e-6);
        let d = segment_distance(
            Vector::ZERO,
            Vector::X,
            Vector::new(3.0, 1.0, 0.0),
            Vector::new(4.0, 1.0, 0.0),
        );
        assert!((d - 5.0_f32.sqrt()).abs() < 1e-6, "{d}");
        let d = segment_distance(
            Vector::ZERO,
            Vector::ZERO,
            Vector::new(0.5, 1.0, 0.0),
            Vector::new(0.5, -1.0, 0.0),
        );
        assert!((d - 0.5).abs() < 1e-6);
    }

    #[test]
    fn ray_hits_side_cap_and_misses() {
        let t = ray_vertical_capsule(
            Vector::new(-2.0, 0.0, 1.0),
            Vector::X,
            0.0,
            0.0,
            0.2,
            1.55,
            0.2,
        )
        .unwrap();
        assert!((t - 1.8).abs() < 1e-6);
        // Straight down onto the top cap.
        let t = ray_vertical_capsule(
            Vector::new(0.0, 0.0, 3.0),
            -Vector::Z,
            0.0,
            0.0,
            0.2,
            1.55,
            0.2,
        )
        .unwrap();
        assert!((t - (3.0 - 1.75)).abs() < 1e-6);
        assert!(
            ray_vertical_capsule(
                Vector::new(-2.0, 0.5, 1.0),
                Vector::X,
                0.0,
                0.0,
                0.2,
                1.55,
                0.2
            )
            .is_none()
        );
        assert_eq!(
            ray_vertical_capsule(
                Vector::new(0.1, 0.0, 1.0),
                Vector::X,
                0.0,
                0.0,
                0.2,
                1.55,
                0.2
            ),
            Some(0.0)
        );
    }
}
