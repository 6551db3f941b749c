//! [`Field`]: the continuous field of view of one reading (a single-zone sensor's round cone,
//! or one zone's square pyramid) and the direction in it where a plane comes nearest.
//!
//! Why: a ranger reports the nearest return inside its whole field of view, but the casters
//! sample it with a few fixed rays. Against a person or a link that costs little; against the
//! floor seen at a slant it costs a lot, because the floor comes nearest at the field's
//! steepest edge, between the sampled rays. There the sampled rays found the floor up to tens
//! of centimetres beyond its nearest point, and a leg a ray met beyond that point was reported
//! where a real sensor would have ranged the floor (the association issue measured 1,076 such
//! person returns in 6 episodes). So the env casts one more ray per reading, along the field's
//! steepest direction into the floor ([`Field::nearest_on_plane`]), and the reading is the
//! nearest of all its rays: exact for the floor, with whatever stands in front of it.
//!
//! Frames: a field is given in its sensor's link frame and moved to the world frame with the
//! link's pose ([`Field::moved`]).

use rapier3d::prelude::{Pose, Vector};

/// A reading's continuous field of view, in some frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Field {
    /// A round cone: unit axis, and the cosine and sine of its half-angle.
    Round {
        /// Unit axis.
        axis: Vector,
        /// Cosine of the half-angle.
        cos: f32,
        /// Sine of the half-angle.
        sin: f32,
    },
    /// A convex pyramid with four unit edge directions in order around it (a zone: the
    /// corners of its square in the sensor's tangent plane).
    Square {
        /// Unit corner directions, in order around the square.
        corners: [Vector; 4],
    },
}

impl Field {
    /// The round cone of unit `axis` and half-angle `half` (rad).
    pub fn round(axis: Vector, half: f32) -> Field {
        Field::Round {
            axis,
            cos: half.cos(),
            sin: half.sin(),
        }
    }

    /// The field moved by `pose` (its directions rotated).
    pub fn moved(&self, pose: &Pose) -> Field {
        match *self {
            Field::Round { axis, cos, sin } => Field::Round {
                axis: pose.transform_vector(axis),
                cos,
                sin,
            },
            Field::Square { corners } => Field::Square {
                corners: corners.map(|c| pose.transform_vector(c)),
            },
        }
    }

    /// The range (m) and unit direction of the plane `normal · p = offset`'s nearest point in
    /// the field seen from `origin` (same frame; unit `normal`, free side `normal · p >
    /// offset`). `None` when the origin is on or behind the plane, or no direction of the
    /// field meets it within `max_range` (m).
    pub fn nearest_on_plane(
        &self,
        origin: Vector,
        normal: Vector,
        offset: f32,
        max_range: f32,
    ) -> Option<(f32, Vector)> {
        let h = normal.dot(origin) - offset;
        if h <= 0.0 || h > max_range {
            return None;
        }
        let into = -normal;
        match *self {
            Field::Round { axis, cos, sin } => {
                // The range first (most fields of a ring miss the floor within range), the
                // direction only for those that meet it.
                let cos_phi = into.dot(axis);
                let cos_psi = round_steepest_cos(cos_phi, cos, sin);
                if cos_psi <= 1e-6 || h > max_range * cos_psi {
                    return None;
                }
                let dir = if cos_phi >= cos {
                    into
                } else {
                    // The steepest ray leans from the axis toward the plane by the half-angle.
                    let side = (into - axis * cos_phi).normalize_or_zero();
                    (axis * cos + side * sin).normalize()
                };
                Some((h / cos_psi, dir))
            }
            Field::Square { corners } => {
                let dir = steepest_in_square(&corners, into);
                let cos_psi = into.dot(dir);
                (cos_psi > 1e-6 && h <= max_range * cos_psi).then(|| (h / cos_psi, dir))
            }
        }
    }
}

/// The cosine of the steepest ray of a round cone toward a plane: `cos_phi` the cosine of the
/// angle between the cone's axis and the way into the plane, `cos_a`/`sin_a` the half-angle's.
/// The one formula of [`Field::Round`]'s nearest point; the association twin computes it four
/// readings at a time and is tested against it bit for bit.
pub(crate) fn round_steepest_cos(cos_phi: f32, cos_a: f32, sin_a: f32) -> f32 {
    if cos_phi >= cos_a {
        1.0
    } else {
        let sin_phi = (1.0 - cos_phi * cos_phi).max(0.0).sqrt();
        cos_phi * cos_a + sin_phi * sin_a
    }
}

/// The unit direction of the pyramid spanned by `corners` closest in angle to unit `w`: `w`
/// itself when it lies inside, else the closest point of an edge (each edge is an arc of a
/// great circle, on which the angle to `w` has one minimum).
fn steepest_in_square(corners: &[Vector; 4], w: Vector) -> Vector {
    // Inside when `w` lies on the inner side of every edge's plane (corners in order).
    let turn = corners[0].cross(corners[1]).dot(corners[2]).signum();
    let inside = (0..4).all(|k| corners[k].cross(corners[(k + 1) % 4]).dot(w) * turn >= 0.0);
    if inside {
        return w;
    }
    let mut best = corners[0];
    let mut best_cos = corners[0].dot(w);
    for k in 0..4 {
        let (a, b) = (corners[k], corners[(k + 1) % 4]);
        if b.dot(w) > best_cos {
            best = b;
            best_cos = b.dot(w);
        }
        let m = a.cross(b).normalize_or_zero();
        let p = (w - m * w.dot(m)).normalize_or_zero();
        // On the arc from a to b: p turns from a toward b and from p on toward b.
        if p != Vector::ZERO && a.cross(p).dot(m) >= 0.0 && p.cross(b).dot(m) >= 0.0 {
            let c = p.dot(w);
            if c > best_cos {
                best = p;
                best_cos = c;
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::random_unit;
    use rand::{RngExt, SeedableRng, rngs::StdRng};

    /// The nearest range over `n`² directions spread over the field (and its edges).
    fn sampled(field: &Field, o: Vector, n: usize) -> f32 {
        let h = o.z;
        let mut best = f32::INFINITY;
        let mut try_dir = |d: Vector| {
            if -d.z > 1e-6 {
                best = best.min(h / -d.z);
            }
        };
        match *field {
            Field::Round { axis, cos, sin } => {
                let e1 = axis.any_orthonormal_vector();
                let e2 = axis.cross(e1);
                let half = sin.atan2(cos);
                for i in 0..=n {
                    let t = half * i as f32 / n as f32;
                    for k in 0..4 * n {
                        let ph = std::f32::consts::TAU * k as f32 / (4 * n) as f32;
                        try_dir(axis * t.cos() + (e1 * ph.cos() + e2 * ph.sin()) * t.sin());
                    }
                }
            }
            Field::Square { corners } => {
                for i in 0..=n {
                    for j in 0..=n {
                        let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
                        let d = corners[0] * (1.0 - u) * (1.0 - v)
                            + corners[1] * u * (1.0 - v)
                            + corners[2] * u * v
                            + corners[3] * (1.0 - u) * v;
                        try_dir(d.normalize());
                    }
                }
            }
        }
        best
    }

    fn square(ez: Vector, half: [f32; 2], rng: &mut StdRng) -> [Vector; 4] {
        let ex = ez.any_orthonormal_vector();
        let ey = ez.cross(ex);
        // An off-centre cell of the tangent plane, as a zone of an 8×8 grid is.
        let cx = rng.random_range(-0.3..0.3);
        let cy = rng.random_range(-0.3..0.3);
        let (tx, ty) = (half[0].tan(), half[1].tan());
        [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .map(|(sx, sy)| (ez + ex * (cx + sx * tx) + ey * (cy + sy * ty)).normalize())
    }

    #[test]
    fn the_nearest_floor_point_of_a_field_is_no_farther_than_any_sampled_direction() {
        let mut rng = StdRng::seed_from_u64(7);
        let up = Vector::Z;
        let mut met = 0;
        for case in 0..400 {
            let o = Vector::new(0.0, 0.0, rng.random_range(0.05..1.5));
            let axis = random_unit(&mut rng);
            let field = if case % 2 == 0 {
                Field::round(axis, 12.5f32.to_radians())
            } else {
                Field::Square {
                    corners: square(axis, [3.0f32.to_radians(), 2.5f32.to_radians()], &mut rng),
                }
            };
            let dense = sampled(&field, o, 60);
            match field.nearest_on_plane(o, up, 0.0, f32::INFINITY) {
                Some((r, d)) => {
                    met += 1;
                    // Exact: never beyond a sampled direction, and the dense sampling comes
                    // within 0.5 % of it; the direction reaches the plane at that range.
                    assert!(r <= dense * (1.0 + 1e-5), "case {case}: {r} > {dense}");
                    assert!(dense <= r * 1.005 + 1e-4, "case {case}: {dense} vs {r}");
                    assert!((o + d * r).z.abs() < 1e-4, "case {case}");
                    assert!((d.length() - 1.0).abs() < 1e-5);
                }
                None => assert!(dense.is_infinite(), "case {case}: missed {dense}"),
            }
        }
        assert!(met > 150, "{met} fields met the floor");
    }

    #[test]
    fn a_cone_looking_straight_down_meets_the_floor_at_the_height_and_one_level_at_its_edge() {
        let o = Vector::new(0.3, -0.2, 0.8);
        let half = 12.5f32.to_radians();
        let down = Field::round(-Vector::Z, half);
        let (r, d) = down
            .nearest_on_plane(o, Vector::Z, 0.0, f32::INFINITY)
            .unwrap();
        assert!((r - 0.8).abs() < 1e-6 && (d + Vector::Z).length() < 1e-6);
        // Axis level: the steepest ray is 12.5° below it, at h / sin(12.5°).
        let level = Field::round(Vector::X, half);
        let (r, _) = level
            .nearest_on_plane(o, Vector::Z, 0.0, f32::INFINITY)
            .unwrap();
        assert!((r - 0.8 / half.sin()).abs() < 1e-4, "{r}");
        // That point is 3.7 m away: beyond a 2 m range, nothing.
        assert!(level.nearest_on_plane(o, Vector::Z, 0.0, 2.0).is_none());
        assert!(level.nearest_on_plane(o, Vector::Z, 0.0, 3.8).is_some());
        // Pointing up by more than the half-angle: no direction meets the floor.
        let up = Field::round((Vector::X + Vector::Z * 0.3).normalize(), half);
        assert!(
            up.nearest_on_plane(o, Vector::Z, 0.0, f32::INFINITY)
                .is_none()
        );
        // Below the floor: nothing to find.
        assert!(
            down.nearest_on_plane(-o, Vector::Z, 0.0, f32::INFINITY)
                .is_none()
        );
    }

    #[test]
    fn the_shared_round_formula_gives_the_fields_range() {
        let mut rng = StdRng::seed_from_u64(3);
        let half = 12.5f32.to_radians();
        for _ in 0..200 {
            let axis = random_unit(&mut rng);
            let o = Vector::new(0.0, 0.0, 1.0);
            let c = round_steepest_cos(-axis.z, half.cos(), half.sin());
            let f = Field::round(axis, half).nearest_on_plane(o, Vector::Z, 0.0, f32::INFINITY);
            match f {
                Some((r, _)) => assert!((r - 1.0 / c).abs() < 1e-3 * r, "{r} vs {}", 1.0 / c),
                None => assert!(c <= 1e-5, "{c}"),
            }
        }
    }
}
