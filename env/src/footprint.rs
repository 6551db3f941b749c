//! [`Footprints`]: where the cell's fixtures leave no room for the person, on the floor — what
//! the walker keeps out of. Built from the same [`CellMap`] the world builds its fixtures from
//! and the person's [`Body`], so the walls a ray hits are the walls the person turns at.
//!
//! - A wall (a vertical plane of the map) keeps the person's axis a body radius on its free
//!   side.
//! - A capsule keeps the person's capsule clear of it: the distance between the two segments
//!   (the person's axis from one radius above the floor to one radius below its top) stays
//!   above the sum of the radii. A pipe overhead, above the person's height, keeps nothing.
//! - The floor itself keeps nothing.
//!
//! The room's square and keep-out disc are the [`crate::Room`]'s, not these.

use rapier3d::prelude::Vector;

use crate::body::Body;
use crate::capsule::segment_closest;
use crate::cell::{CellMap, CellShape};

/// The fixtures' keep-out regions for one body; see the module docs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Footprints {
    /// Walls: the unit floor normal into free space and the offset the person's axis must
    /// exceed along it (the wall's own offset plus the body radius).
    walls: Vec<([f32; 2], f32)>,
    /// Capsules: segment ends and the least distance the person's axis keeps from the
    /// segment (the two radii).
    posts: Vec<(Vector, Vector, f32)>,
    /// The person's axis, bottom and top heights (m).
    axis: (f32, f32),
}

impl Footprints {
    /// The footprints of `cell`'s fixtures for a person of `body`. A plane with a vertical
    /// normal is the floor and keeps nothing; [`crate::EnvConfig::validate`] rejects tilted ones.
    pub fn new(cell: &CellMap, body: &Body) -> Footprints {
        let (mut walls, mut posts) = (Vec::new(), Vec::new());
        for shape in &cell.shapes {
            match *shape {
                CellShape::Plane { normal, offset } => {
                    let h = normal[0].hypot(normal[1]);
                    if h > 1e-6 {
                        walls.push(([normal[0] / h, normal[1] / h], offset / h + body.radius));
                    }
                }
                CellShape::Capsule { a, b, radius } => {
                    posts.push((Vector::from(a), Vector::from(b), radius + body.radius));
                }
            }
        }
        let (bottom, top) = body.axis_ends();
        Footprints {
            walls,
            posts,
            axis: (bottom, top),
        }
    }

    /// Whether no fixture keeps the person anywhere.
    pub fn is_empty(&self) -> bool {
        self.walls.is_empty() && self.posts.is_empty()
    }

    /// Whether a person standing at `p` (floor position, m) overlaps no fixture.
    pub fn contains(&self, p: [f32; 2]) -> bool {
        self.nearest(p).is_none_or(|(clear, _)| clear >= 0.0)
    }

    /// The fixture nearest to overlapping a person standing at `p`: its clearance (m, negative
    /// when they overlap) and the unit floor direction away from it. `None` without fixtures.
    pub fn nearest(&self, p: [f32; 2]) -> Option<(f32, [f32; 2])> {
        let mut best: Option<(f32, [f32; 2])> = None;
        let mut keep = |clear: f32, away: [f32; 2]| {
            if best.is_none_or(|(c, _)| clear < c) {
                best = Some((clear, away));
            }
        };
        for &(n, offset) in &self.walls {
            keep(n[0] * p[0] + n[1] * p[1] - offset, n);
        }
        let (bottom, top) = self.axis;
        let (lo, hi) = (
            Vector::new(p[0], p[1], bottom),
            Vector::new(p[0], p[1], top),
        );
        for &(a, b, reach) in &self.posts {
            let (on_post, on_person) = segment_closest(a, b, lo, hi);
            let d = on_person - on_post;
            let away = d.x.hypot(d.y);
            // Straight above or below the person's axis: any direction leads away.
            let dir = if away > 1e-6 {
                [d.x / away, d.y / away]
            } else {
                [1.0, 0.0]
            };
            keep(d.length() - reach, dir);
        }
        best
    }

    /// `p` moved out of every fixture it overlaps, along the way out of the nearest, a few
    /// times over (two fixtures can push it into each other). Unchanged where it is clear.
    pub fn project(&self, mut p: [f32; 2]) -> [f32; 2] {
        for _ in 0..4 {
            match self.nearest(p) {
                Some((clear, away)) if clear < 0.0 => {
                    // A hair past the boundary, so that `contains` holds after rounding.
                    let push = -clear + 1e-5;
                    p = [p[0] + away[0] * push, p[1] + away[1] * push];
                }
                _ => break,
            }
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(shapes: Vec<CellShape>) -> CellMap {
        let mut all = vec![CellShape::FLOOR];
        all.extend(shapes);
        CellMap { shapes: all }
    }

    #[test]
    fn a_wall_keeps_the_body_radius_and_the_floor_keeps_nothing() {
        let body = Body::default();
        let wall = CellShape::Plane {
            normal: [-1.0, 0.0, 0.0],
            offset: -1.2,
        };
        let f = Footprints::new(&cell(vec![wall]), &body);
        // Free side x < 1.2; the axis stays at x <= 1.0.
        assert!(f.contains([0.99, 0.0]) && !f.contains([1.01, 0.0]));
        let (clear, away) = f.nearest([1.1, 0.5]).unwrap();
        assert!(
            (clear + 0.1).abs() < 1e-6 && away == [-1.0, 0.0],
            "{clear} {away:?}"
        );
        let p = f.project([1.1, 0.5]);
        assert!(f.contains(p) && (p[0] - 1.0).abs() < 1e-4, "{p:?}");
        assert!(Footprints::new(&CellMap::default(), &body).is_empty());
    }

    #[test]
    fn a_pillar_keeps_both_radii_and_a_pipe_overhead_keeps_nothing() {
        let body = Body::default();
        let pillar = CellShape::Capsule {
            a: [1.0, 1.0, 0.0],
            b: [1.0, 1.0, 2.5],
            radius: 0.15,
        };
        let pipe = CellShape::Capsule {
            a: [-2.0, 0.0, 2.2],
            b: [2.0, 0.0, 2.2],
            radius: 0.1,
        };
        let f = Footprints::new(&cell(vec![pillar, pipe]), &body);
        assert!(!f.contains([1.3, 1.0]) && f.contains([1.36, 1.0]));
        // The pipe runs 2.2 m up, the person's axis tops out at 1.55 m: 0.65 m, beyond 0.3.
        assert!(f.contains([0.0, 0.0]));
        let (clear, away) = f.nearest([1.2, 1.0]).unwrap();
        assert!((clear + 0.15).abs() < 1e-5 && (away[0] - 1.0).abs() < 1e-6);
        let p = f.project([1.2, 1.0]);
        assert!(f.contains(p) && (p[0] - 1.35).abs() < 1e-4, "{p:?}");
    }
}
