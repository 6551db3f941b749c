//! [`Footprints`]: where the cell's fixtures leave no room for the person, on the floor — what
//! the walker keeps out of. Built from the same [`CellMap`] the world builds its fixtures from
//! and the person's [`Body`], so the walls a ray hits are the walls the person turns at.
//!
//! - A wall (a vertical plane of the map) keeps the person's axis a body radius on its free
//!   side.
//! - A capsule keeps the person's capsule clear of it: the distance between the two segments
//!   (the person's axis from one radius above the floor to one radius below its top) stays
//!   above the sum of the radii. A pipe overhead, above the person's height, keeps nothing.
//! - A box that reaches into the person's height keeps the person's axis a body radius from
//!   its footprint on the floor (a low step is kept clear of by the full radius too).
//! - The floor itself keeps nothing.
//!
//! The room's square and keep-out disc are the [`crate::Room`]'s, not these.

use rapier3d::prelude::Vector;

use crate::body::Body;
use crate::capsule::segment_closest;
use crate::cell::{CellMap, CellShape};
use crate::room::Room;

/// The fixtures' keep-out regions for one body; see the module docs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Footprints {
    /// Walls: the unit floor normal into free space and the offset the person's axis must
    /// exceed along it (the wall's own offset plus the body radius).
    walls: Vec<([f32; 2], f32)>,
    /// Capsules: segment ends and the least distance the person's axis keeps from the
    /// segment (the two radii).
    posts: Vec<(Vector, Vector, f32)>,
    /// Boxes that reach into the person's height: centre, unit x axis and half extents on the
    /// floor.
    boxes: Vec<([f32; 2], [f32; 2], [f32; 2])>,
    /// The body radius (m).
    radius: f32,
    /// The person's axis, bottom and top heights (m).
    axis: (f32, f32),
}

impl Footprints {
    /// The footprints of `cell`'s fixtures for a person of `body`. A plane with a vertical
    /// normal is the floor and keeps nothing; [`crate::EnvConfig::validate`] rejects tilted ones.
    pub fn new(cell: &CellMap, body: &Body) -> Footprints {
        let (mut walls, mut posts, mut boxes) = (Vec::new(), Vec::new(), Vec::new());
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
                CellShape::Box {
                    center,
                    half_extents: h,
                    yaw,
                } => {
                    if center[2] - h[2] < body.height && center[2] + h[2] > 0.0 {
                        let (s, c) = yaw.sin_cos();
                        boxes.push(([center[0], center[1]], [c, s], [h[0], h[1]]));
                    }
                }
            }
        }
        let (bottom, top) = body.axis_ends();
        Footprints {
            walls,
            posts,
            boxes,
            radius: body.radius,
            axis: (bottom, top),
        }
    }

    /// Whether no fixture keeps the person anywhere.
    pub fn is_empty(&self) -> bool {
        self.walls.is_empty() && self.posts.is_empty() && self.boxes.is_empty()
    }

    /// Whether a person standing at `p` (floor position, m) overlaps no fixture.
    pub fn contains(&self, p: [f32; 2]) -> bool {
        self.overlap(p).is_none()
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
            let (clear, dir) = post_clearance(a, b, reach, lo, hi);
            keep(clear, dir);
        }
        for &(c, [ux, uy], h) in &self.boxes {
            let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
            let (lx, ly) = (dx * ux + dy * uy, -dx * uy + dy * ux);
            let (ex, ey) = (lx.abs() - h[0], ly.abs() - h[1]);
            let to_world = |x: f32, y: f32| [x * ux - y * uy, x * uy + y * ux];
            if ex > 0.0 || ey > 0.0 {
                // Outside the box's footprint: from its nearest point.
                let (ox, oy) = (ex.max(0.0) * lx.signum(), ey.max(0.0) * ly.signum());
                let d = ox.hypot(oy);
                keep(d - self.radius, to_world(ox / d, oy / d));
            } else if ex > ey {
                // Inside: out through the nearer side.
                keep(ex - self.radius, to_world(lx.signum(), 0.0));
            } else {
                keep(ey - self.radius, to_world(0.0, ly.signum()));
            }
        }
        best
    }

    /// [`Footprints::nearest`] when the person overlaps it (clearance below 0), else `None`:
    /// the same fixture and figures, found without the exact clearance of the fixtures that are
    /// plainly clear (a walker asks at least twice a physics step).
    pub fn overlap(&self, p: [f32; 2]) -> Option<(f32, [f32; 2])> {
        // The first fixture of the least clearance below 0, as `nearest` finds it among all.
        let mut best: Option<(f32, [f32; 2])> = None;
        let below = |best: &Option<(f32, [f32; 2])>| best.map_or(0.0, |(c, _)| c);
        let keep = |best: &mut Option<(f32, [f32; 2])>, clear: f32, away: [f32; 2]| {
            if clear < below(best) {
                *best = Some((clear, away));
            }
        };
        for &(n, offset) in &self.walls {
            keep(&mut best, n[0] * p[0] + n[1] * p[1] - offset, n);
        }
        let (bottom, top) = self.axis;
        let (lo, hi) = (
            Vector::new(p[0], p[1], bottom),
            Vector::new(p[0], p[1], top),
        );
        for &(a, b, reach) in &self.posts {
            // The gap between the boxes round the post's segment and the person's axis bounds
            // their distance from below; squared, with a hair to spare for its rounding.
            let gap = |lo: f32, hi: f32, s: f32, t: f32| (s.min(t) - hi).max(lo - s.max(t));
            let (gx, gy, gz) = (
                gap(p[0], p[0], a.x, b.x).max(0.0),
                gap(p[1], p[1], a.y, b.y).max(0.0),
                gap(bottom, top, a.z, b.z).max(0.0),
            );
            let clear_by = reach + 1e-4;
            if gx * gx + gy * gy + gz * gz >= clear_by * clear_by {
                continue;
            }
            // The direction only for a post that is kept.
            let (clear, d) = post_gap(a, b, reach, lo, hi);
            if clear < below(&best) {
                best = Some((clear, away_along(d)));
            }
        }
        for &(c, [ux, uy], h) in &self.boxes {
            let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
            let (lx, ly) = (dx * ux + dy * uy, -dx * uy + dy * ux);
            let (ex, ey) = (lx.abs() - h[0], ly.abs() - h[1]);
            // Outside the footprint by a radius along one axis: `nearest`'s distance (a hypot
            // of the two, at least the larger) leaves a clearance of at least 0.
            if ex.max(ey) >= self.radius {
                continue;
            }
            let to_world = |x: f32, y: f32| [x * ux - y * uy, x * uy + y * ux];
            if ex > 0.0 || ey > 0.0 {
                let (ox, oy) = (ex.max(0.0) * lx.signum(), ey.max(0.0) * ly.signum());
                let d = ox.hypot(oy);
                keep(&mut best, d - self.radius, to_world(ox / d, oy / d));
            } else if ex > ey {
                keep(&mut best, ex - self.radius, to_world(lx.signum(), 0.0));
            } else {
                keep(&mut best, ey - self.radius, to_world(0.0, ly.signum()));
            }
        }
        best
    }

    /// The first point, row by row, of a grid over `room` (2 cm, or 401 points a side at the
    /// most) where a person fits: inside the room and clear of every fixture. `None` when the
    /// fixtures leave no such point.
    pub fn free_point(&self, room: &Room) -> Option<[f32; 2]> {
        let step = (room.half / 200.0).max(0.02);
        let n = (room.half / step).ceil() as i32;
        (-n..=n)
            .flat_map(|i| (-n..=n).map(move |j| [i as f32 * step, j as f32 * step]))
            .find(|p| room.contains(*p) && self.contains(*p))
    }

    /// `p` moved out of every fixture it overlaps, along the way out of the nearest, a few
    /// times over (two fixtures can push it into each other). Unchanged where it is clear.
    pub fn project(&self, p: [f32; 2]) -> [f32; 2] {
        self.project_near(p, &Clearing::UNKNOWN)
    }

    /// [`Footprints::overlap`], answered `None` without a look where `seen` says `p` is clear.
    pub(crate) fn overlap_near(&self, p: [f32; 2], seen: &Clearing) -> Option<(f32, [f32; 2])> {
        if seen.holds(p) { None } else { self.overlap(p) }
    }

    /// [`Footprints::project`], its first look skipped where `seen` says `p` is clear.
    pub(crate) fn project_near(&self, mut p: [f32; 2], seen: &Clearing) -> [f32; 2] {
        for _ in 0..4 {
            match self.overlap_near(p, seen) {
                Some((clear, away)) => {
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

/// A point's clearance from the fixtures, measured once and kept to answer later queries near
/// it without a look: every fixture's clearance (a wall's signed distance, a post's segment
/// distance, a box footprint's signed distance, each less a constant) changes no faster than
/// the point moves, so within the clearance of the point measured, a person overlaps no
/// fixture. A walker keeps one and measures anew once it has walked half of it; it keeps
/// another for the arm's links while they stand still ([`crate::crowd::Crowd`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Clearing {
    at: [f32; 2],
    room: f32,
}

impl Clearing {
    /// Nothing measured: every query looks.
    pub const UNKNOWN: Clearing = Clearing {
        at: [0.0, 0.0],
        room: f32::NEG_INFINITY,
    };

    /// The clearance of a person at `p` from `fixtures` (infinite without fixtures).
    pub fn measure(fixtures: &Footprints, p: [f32; 2]) -> Clearing {
        let room = fixtures
            .nearest(p)
            .map_or(f32::INFINITY, |(clear, _)| clear);
        Clearing::at(p, room)
    }

    /// A clearance `room` (m; at most the true one) of a person at `p` from shapes whose
    /// clearances change no faster than the person moves.
    pub fn at(p: [f32; 2], room: f32) -> Clearing {
        Clearing { at: p, room }
    }

    /// Whether `p` lies within `share` of the clearance measured (less 0.1 mm for rounding):
    /// with `share` 1, a person at `p` is certainly clear of every fixture.
    pub fn holds_within(&self, p: [f32; 2], share: f32) -> bool {
        let reach = share * (self.room - 1e-4);
        let (dx, dy) = (p[0] - self.at[0], p[1] - self.at[1]);
        reach > 0.0 && dx * dx + dy * dy < reach * reach
    }

    /// Whether a person at `p` is certainly clear of every fixture.
    pub fn holds(&self, p: [f32; 2]) -> bool {
        self.holds_within(p, 1.0)
    }
}

/// How far a person's axis `[lo, hi]` is from overlapping a capsule `[a, b]` (m, negative
/// when closer than `reach`, the sum of the two radii), and the unit floor direction that
/// leads away from it: shared by the fixtures' pillars and the arm's links ([`crate::Env`]'s
/// walkers keep clear of both the same way).
pub(crate) fn post_clearance(
    a: Vector,
    b: Vector,
    reach: f32,
    lo: Vector,
    hi: Vector,
) -> (f32, [f32; 2]) {
    let (clear, d) = post_gap(a, b, reach, lo, hi);
    (clear, away_along(d))
}

/// [`post_clearance`]'s clearance, and the vector between the closest points from which
/// [`away_along`] gives its direction: a caller that keeps only the nearest of several posts
/// or links works out the one direction it keeps.
pub(crate) fn post_gap(a: Vector, b: Vector, reach: f32, lo: Vector, hi: Vector) -> (f32, Vector) {
    let (on_post, on_person) = segment_closest(a, b, lo, hi);
    let d = on_person - on_post;
    (d.length() - reach, d)
}

/// The unit floor direction of `d` (from a post's closest point to the person's).
pub(crate) fn away_along(d: Vector) -> [f32; 2] {
    let away = d.x.hypot(d.y);
    // Straight above or below the person's axis: any direction leads away.
    if away > 1e-6 {
        [d.x / away, d.y / away]
    } else {
        [1.0, 0.0]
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

    #[test]
    fn a_table_keeps_the_body_radius_from_its_footprint_and_a_shelf_overhead_nothing() {
        let body = Body::default();
        let table = CellShape::Box {
            center: [0.0, -1.3, 0.375],
            half_extents: [0.6, 0.3, 0.375],
            yaw: 0.0,
        };
        let shelf = CellShape::Box {
            center: [0.0, 1.5, 2.1],
            half_extents: [1.0, 0.2, 0.1],
            yaw: 0.4,
        };
        let f = Footprints::new(&cell(vec![table, shelf]), &body);
        assert!(f.contains([0.0, -0.79]) && !f.contains([0.0, -0.81]));
        // Off a corner: the distance to the corner, along the diagonal.
        let (clear, away) = f.nearest([0.75, -0.85]).unwrap();
        let want = 0.15f32.hypot(0.15) - 0.2;
        assert!((clear - want).abs() < 1e-5 && (away[0] - away[1]).abs() < 1e-5);
        // From its middle, out through the nearer long side.
        let p = f.project([0.0, -1.25]);
        assert!(f.contains(p) && (p[1] + 0.8).abs() < 1e-4, "{p:?}");
        assert!(f.contains([0.0, 1.5]));
    }

    /// A random wall, post and turned box round the origin.
    fn random_fixtures(u: &mut impl FnMut(f32, f32) -> f32) -> Vec<CellShape> {
        let t = u(-3.1, 3.1);
        vec![
            CellShape::Plane {
                normal: [t.cos(), t.sin(), 0.0],
                offset: u(-2.0, -0.5),
            },
            CellShape::Capsule {
                a: [u(-1.5, 1.5), u(-1.5, 1.5), u(0.0, 0.5)],
                b: [u(-1.5, 1.5), u(-1.5, 1.5), u(0.5, 2.5)],
                radius: u(0.05, 0.3),
            },
            CellShape::Box {
                center: [u(-1.5, 1.5), u(-1.5, 1.5), u(0.2, 1.0)],
                half_extents: [u(0.1, 0.6), u(0.1, 0.6), u(0.1, 0.5)],
                yaw: u(-1.5, 1.5),
            },
        ]
    }

    #[test]
    fn overlap_is_nearest_when_it_overlaps() {
        // Random walls, posts and turned boxes: `overlap` must answer as `nearest` filtered to
        // overlaps, to the bit, and `contains` accordingly.
        use rand::{RngExt, SeedableRng, rngs::StdRng};
        let mut rng = StdRng::seed_from_u64(9);
        let mut u = move |lo: f32, hi: f32| rng.random_range(lo..hi);
        let body = Body::default();
        let mut overlaps = 0;
        for _ in 0..2_000 {
            let shapes = random_fixtures(&mut u);
            let f = Footprints::new(&cell(shapes), &body);
            for _ in 0..20 {
                let p = [u(-2.0, 2.0), u(-2.0, 2.0)];
                let want = f.nearest(p).filter(|o| o.0 < 0.0);
                assert_eq!(f.overlap(p), want, "at {p:?} in {f:?}");
                assert_eq!(f.contains(p), want.is_none());
                overlaps += usize::from(want.is_some());
            }
        }
        assert!(overlaps > 4_000 && overlaps < 36_000, "{overlaps} overlaps");
    }

    #[test]
    fn a_clearing_holds_only_where_no_fixture_is_overlapped() {
        // Random walls, posts and turned boxes, a clearance measured at a random point, then
        // random points round it: wherever the clearing holds, a person overlaps nothing.
        use rand::{RngExt, SeedableRng, rngs::StdRng};
        let mut rng = StdRng::seed_from_u64(4);
        let mut u = move |lo: f32, hi: f32| rng.random_range(lo..hi);
        let body = Body::default();
        let (mut held, mut checked) = (0, 0);
        for _ in 0..2_000 {
            let shapes = random_fixtures(&mut u);
            let f = Footprints::new(&cell(shapes), &body);
            let a = [u(-2.0, 2.0), u(-2.0, 2.0)];
            let seen = Clearing::measure(&f, a);
            for _ in 0..50 {
                let p = [a[0] + u(-0.5, 0.5), a[1] + u(-0.5, 0.5)];
                if seen.holds(p) {
                    assert_eq!(f.overlap(p), None, "at {p:?}, measured at {a:?} in {f:?}");
                    assert_eq!(f.overlap_near(p, &seen), None);
                    held += 1;
                } else {
                    assert_eq!(f.overlap_near(p, &seen), f.overlap(p));
                }
                checked += 1;
            }
        }
        assert!(
            held > checked / 10 && held < checked,
            "held at {held} of {checked}"
        );
        // Without fixtures it holds everywhere; unmeasured, nowhere.
        let free = Clearing::measure(&Footprints::default(), [0.0, 0.0]);
        assert!(free.holds([1.9, -1.9]) && !Clearing::UNKNOWN.holds([0.0, 0.0]));
    }
}
