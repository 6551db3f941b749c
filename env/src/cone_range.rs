//! The nearest range inside a round cone of a segment and of a box: the closed forms the
//! [`crate::Twin`] ranges box fixtures with (a table, a cart, a cabinet). World frame, metres;
//! the cone is an apex `o`, a unit axis `u` and the cosine of its half-angle (its sine where a
//! direction on its surface is needed).
//!
//! A box's nearest point in the cone lies on its surface (a nearer point inside it would have
//! a still nearer one toward the apex, in the cone and in the box), so on one of its faces:
//! either where the face's plane comes nearest in the cone, when that point is on the face, or
//! on the face's edges. An edge's nearest point in the cone is the point of the segment nearest
//! the apex, clamped to the interval of the segment inside the cone: that interval is where
//! `w·u − cos a |w|` (concave along the segment) is not negative, bounded by the roots of
//! `(w·u)² − cos²a |w|²`, a quadratic.

/// `a · b`.
fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a + s · b`.
fn axpy(a: [f32; 3], s: f32, b: [f32; 3]) -> [f32; 3] {
    [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
}

/// The nearest range from `o` of the segment `[a, b]` inside the cone (apex `o`, unit axis
/// `u`, half-angle of cosine `cos_a`); `None` when the segment misses the cone.
pub(crate) fn segment_range(
    o: [f32; 3],
    u: [f32; 3],
    cos_a: f32,
    a: [f32; 3],
    b: [f32; 3],
) -> Option<f32> {
    let w0 = axpy(a, -1.0, o);
    let ab = axpy(b, -1.0, a);
    let inside = |t: f32| {
        let w = axpy(w0, t, ab);
        dot(w, u) >= cos_a * dot(w, w).sqrt()
    };
    // The roots of (w·u)² − cos²a |w|² = qa t² + qb t + qc in (0, 1) split [0, 1] into pieces
    // that lie wholly in the cone or wholly out of it.
    let (wu, abu, c2) = (dot(w0, u), dot(ab, u), cos_a * cos_a);
    let qa = abu * abu - c2 * dot(ab, ab);
    let qb = 2.0 * (wu * abu - c2 * dot(w0, ab));
    let qc = wu * wu - c2 * dot(w0, w0);
    let mut cuts = [0.0f32, 1.0, 1.0, 1.0];
    let mut n = 1;
    let mut cut = |t: f32| {
        if t > 0.0 && t < 1.0 {
            cuts[n] = t;
            n += 1;
        }
    };
    if qa.abs() > 1e-12 {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let s = disc.sqrt();
            cut((-qb - s) / (2.0 * qa));
            cut((-qb + s) / (2.0 * qa));
        }
    } else if qb.abs() > 1e-12 {
        cut(-qc / qb);
    }
    cuts[n] = 1.0;
    let cuts = &mut cuts[..=n];
    cuts.sort_by(f32::total_cmp);
    // The pieces in the cone form one interval (the cone is convex).
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    for w in cuts.windows(2) {
        let (t0, t1) = (w[0], w[1]);
        if inside(0.5 * (t0 + t1)) || (t1 - t0 < 1e-6 && inside(t0)) {
            lo = lo.min(t0);
            hi = hi.max(t1);
        }
    }
    if lo > hi {
        // A segment that only touches the cone at an end.
        return [0.0f32, 1.0]
            .into_iter()
            .filter(|t| inside(*t))
            .map(|t| dot(axpy(w0, t, ab), axpy(w0, t, ab)).sqrt())
            .reduce(f32::min);
    }
    let len2 = dot(ab, ab);
    let t = if len2 > 0.0 {
        (-dot(w0, ab) / len2).clamp(lo, hi)
    } else {
        lo
    };
    let w = axpy(w0, t, ab);
    Some(dot(w, w).sqrt())
}

/// An oriented box: centre, unit axes (world frame) and half extents along them (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct OrientedBox {
    pub centre: [f32; 3],
    pub axes: [[f32; 3]; 3],
    pub half: [f32; 3],
}

impl OrientedBox {
    /// A box of half extents `half` about `centre`, turned by `yaw` (rad) about the vertical.
    pub(crate) fn upright(centre: [f32; 3], half: [f32; 3], yaw: f32) -> OrientedBox {
        let (s, c) = yaw.sin_cos();
        OrientedBox {
            centre,
            axes: [[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]],
            half,
        }
    }

    /// The radius of the sphere about the centre that holds the box (m).
    pub(crate) fn bounding_radius(&self) -> f32 {
        dot(self.half, self.half).sqrt()
    }

    /// `p` in the box's frame, relative to its centre.
    fn local(&self, p: [f32; 3]) -> [f32; 3] {
        let d = axpy(p, -1.0, self.centre);
        self.axes.map(|ax| dot(d, ax))
    }

    /// The nearest range from `o` of the box inside the cone (apex `o`, unit axis `u`,
    /// half-angle of cosine `cos_a` and sine `sin_a`): 0 when `o` is in the box, `None` when
    /// the cone misses it.
    pub(crate) fn range_in_cone(
        &self,
        o: [f32; 3],
        u: [f32; 3],
        cos_a: f32,
        sin_a: f32,
    ) -> Option<f32> {
        let lo = self.local(o);
        if (0..3).all(|k| lo[k].abs() <= self.half[k]) {
            return Some(0.0);
        }
        let mut best: Option<f32> = None;
        let mut keep = |r: f32| best = Some(best.map_or(r, |b: f32| b.min(r)));
        for (k, (axis, (&l, &half))) in self.axes.iter().zip(lo.iter().zip(&self.half)).enumerate()
        {
            for s in [-1.0f32, 1.0] {
                let n = axis.map(|x| s * x);
                // The apex's height above the face's plane; a face it is behind faces away.
                let h = s * l - half;
                if h <= 0.0 {
                    continue;
                }
                // Where the plane comes nearest in the cone: the foot of the perpendicular if
                // the cone holds it, else along the cone's ray steepest toward the plane.
                let cos_phi = -dot(n, u);
                let (range, dir) = if cos_phi >= cos_a {
                    (h, n.map(|x| -x))
                } else {
                    let perp = axpy(n.map(|x| -x), -cos_phi, u);
                    let len = dot(perp, perp).sqrt();
                    if len < 1e-9 {
                        continue;
                    }
                    let d = axpy(u.map(|x| x * cos_a), sin_a / len, perp);
                    let down = -dot(n, d);
                    if down <= 1e-6 {
                        continue;
                    }
                    (h / down, d)
                };
                let p = self.local(axpy(o, range, dir));
                if (0..3).all(|j| j == k || p[j].abs() <= self.half[j] + 1e-5) {
                    keep(range);
                }
            }
        }
        // The twelve edges: along axis k, at the corners ± the other two half extents.
        for k in 0..3 {
            let (i, j) = ((k + 1) % 3, (k + 2) % 3);
            for (si, sj) in [(-1.0f32, -1.0f32), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
                let mid = axpy(
                    axpy(self.centre, si * self.half[i], self.axes[i]),
                    sj * self.half[j],
                    self.axes[j],
                );
                let a = axpy(mid, -self.half[k], self.axes[k]);
                let b = axpy(mid, self.half[k], self.axes[k]);
                if let Some(r) = segment_range(o, u, cos_a, a, b) {
                    keep(r);
                }
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::random_unit;
    use rand::{RngExt, SeedableRng, rngs::StdRng};

    /// The nearest of a dense grid of points on the box's surface (80 × 80 on each face)
    /// that lie in the cone: a brute-force upper bound of the exact range.
    fn sampled(bx: &OrientedBox, o: [f32; 3], u: [f32; 3], cos_a: f32) -> Option<f32> {
        let mut best: Option<f32> = None;
        let n = 80;
        for k in 0..3 {
            let (i, j) = ((k + 1) % 3, (k + 2) % 3);
            for s in [-1.0f32, 1.0] {
                for a in 0..=n {
                    for b in 0..=n {
                        let (x, y) = (
                            2.0 * a as f32 / n as f32 - 1.0,
                            2.0 * b as f32 / n as f32 - 1.0,
                        );
                        let p = axpy(
                            axpy(
                                axpy(bx.centre, s * bx.half[k], bx.axes[k]),
                                x * bx.half[i],
                                bx.axes[i],
                            ),
                            y * bx.half[j],
                            bx.axes[j],
                        );
                        let w = axpy(p, -1.0, o);
                        let l = dot(w, w).sqrt();
                        if dot(w, u) >= cos_a * l {
                            best = Some(best.map_or(l, |b: f32| b.min(l)));
                        }
                    }
                }
            }
        }
        best
    }

    #[test]
    fn a_box_in_a_cone_is_ranged_at_its_nearest_point() {
        let mut rng = StdRng::seed_from_u64(17);
        let v = |x: rapier3d::prelude::Vector| x.to_array();
        let (mut met, mut missed) = (0, 0);
        for _ in 0..400 {
            let half = rng.random_range(5.0f32..30.0).to_radians();
            let o = [0.0, 0.0, 0.8];
            let bx = OrientedBox::upright(
                [
                    rng.random_range(-1.5..1.5),
                    rng.random_range(-1.5..1.5),
                    rng.random_range(0.0..1.5),
                ],
                [
                    rng.random_range(0.05..0.8),
                    rng.random_range(0.05..0.8),
                    rng.random_range(0.05..0.5),
                ],
                rng.random_range(-3.0..3.0),
            );
            // Aimed near the box, so that most cones meet it, many at a graze.
            let w = axpy(axpy(bx.centre, -1.0, o), 0.6, v(random_unit(&mut rng)));
            let l = dot(w, w).sqrt();
            let u = w.map(|x| x / l);
            let exact = bx.range_in_cone(o, u, half.cos(), half.sin());
            if bx.local(o).iter().zip(bx.half).all(|(l, h)| l.abs() <= h) {
                // A sensor inside a fixture touches it.
                assert_eq!(exact, Some(0.0));
                continue;
            }
            let dense = sampled(&bx, o, u, half.cos());
            match (exact, dense) {
                (Some(e), Some(d)) => {
                    met += 1;
                    // Never farther than a point of the surface in the cone; nearer only by
                    // what the grid's spacing (at most 2 cm here) can miss, where the cone is
                    // wider than the spacing.
                    assert!(e <= d + 1e-4, "exact {e} beyond sampled {d}");
                    assert!(e < 0.2 || d - e < 0.015, "exact {e} vs sampled {d}");
                }
                (None, Some(d)) => panic!("exact missed a box the grid meets at {d}"),
                (Some(_), None) => {
                    // The cone grazes the box between the grid's points.
                    missed += 1;
                }
                (None, None) => {}
            }
        }
        println!("{met} boxes in view, {missed} grazes between the grid's points");
        assert!(met > 250, "{met} boxes in view");
        assert!(missed < 20, "{missed} grazes between the grid's points");
        // The apex inside: touching.
        let bx = OrientedBox::upright([0.0, 0.0, 0.8], [0.2, 0.2, 0.2], 0.3);
        assert_eq!(
            bx.range_in_cone([0.0, 0.0, 0.8], [1.0, 0.0, 0.0], 0.9, 0.43),
            Some(0.0)
        );
    }

    #[test]
    fn a_segment_is_ranged_where_it_enters_the_cone() {
        // A vertical segment at x = 1 beside a cone along +x of half-angle 10°: nearest point
        // on the axis, 1 m; offset 0.3 m sideways it is out of the cone (tan 10° = 0.176).
        let c = 10f32.to_radians().cos();
        let r = segment_range(
            [0.0; 3],
            [1.0, 0.0, 0.0],
            c,
            [1.0, 0.0, -1.0],
            [1.0, 0.0, 1.0],
        );
        assert!((r.unwrap() - 1.0).abs() < 1e-6);
        let off = segment_range(
            [0.0; 3],
            [1.0, 0.0, 0.0],
            c,
            [1.0, 0.3, -1.0],
            [1.0, 0.3, 1.0],
        );
        assert!(off.is_none());
        // A segment along the axis beyond the apex: its near end.
        let along = segment_range(
            [0.0; 3],
            [1.0, 0.0, 0.0],
            c,
            [2.0, 0.0, 0.0],
            [0.5, 0.0, 0.0],
        );
        assert!((along.unwrap() - 0.5).abs() < 1e-6);
        // Parallel to the axis 0.1 m aside: where it enters the cone, 0.1 / sin 10° away.
        let (o, u) = ([0.0; 3], [1.0, 0.0, 0.0]);
        let r = segment_range(o, u, c, [0.2, 0.1, 0.0], [2.0, 0.1, 0.0]);
        let want = 0.1 / 10f32.to_radians().sin();
        assert!((r.unwrap() - want).abs() < 1e-4, "{r:?} vs {want}");
        // Across the cone: its part inside nearest the apex, the end at y = 0.1.
        let r = segment_range(o, u, c, [1.0, 1.0, 0.0], [1.0, 0.1, 0.0]);
        assert!((r.unwrap() - 1.01f32.sqrt()).abs() < 1e-5, "{r:?}");
    }
}
