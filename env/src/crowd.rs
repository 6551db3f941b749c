//! [`Crowd`]: what moves that a walker keeps clear of — the other people, and the arm's links
//! for a person who watches the arm. The env brings it up to date every physics step from
//! where the people and the links are then; the fixtures, which never move, are
//! [`crate::Footprints`].
//!
//! People are vertical capsules on the floor, so two of them keep their floor centres the sum
//! of their radii apart. A link is a capsule anywhere in space: a person keeps their own
//! capsule [`ARM_MARGIN`] clear of it, in the way a pillar is kept clear of, and steps back when
//! the arm comes at them.

use rapier3d::prelude::Vector;

use crate::body::Body;
use crate::footprint::{away_along, post_gap};

/// The clearance (m) a person who watches the arm keeps from its links' capsules: the margin
/// at which they turn away and step back. A person walking at the band's top speed covers
/// 3 mm in a 2 ms physics step, well inside it.
pub const ARM_MARGIN: f32 = 0.05;

/// The people and the arm's links as a walker sees them at one physics step.
#[derive(Clone, Debug, Default)]
pub(crate) struct Crowd {
    /// Every person, in id order: floor centre and radius (m).
    pub people: Vec<([f32; 2], f32)>,
    /// The arm's link capsules, world frame ([`Crowd::set_links`]). Empty unless some person
    /// watches the arm.
    links: Vec<Link>,
    /// The floor rectangle (x min, y min, x max, y max) that holds every link's bounding
    /// sphere: a person farther than the margin from it is near no link.
    links_box: [f32; 4],
    /// The joint angles (their bits) the links were set at, when the caller said so
    /// ([`Crowd::note_links_at`]); empty otherwise.
    links_at: Vec<u32>,
    /// Counts the times the links were set: a clearance measured from them holds while it
    /// stands ([`Crowd::link_clearance`]).
    links_set: u64,
}

/// One link capsule as [`Crowd::nearest_link`] reads it: its segment ends and radius, and its
/// bounding sphere (floor position of the centre, radius), worked out once per physics step
/// rather than once per query (a walker asks four times or more per step).
#[derive(Clone, Copy, Debug)]
struct Link {
    a: Vector,
    b: Vector,
    radius: f32,
    centre: [f32; 2],
    sphere: f32,
    /// The segment's bounding box, lowest and highest corner.
    low: Vector,
    high: Vector,
}

/// What the squared-distance rejections below add to a bound (m): they compare squares where
/// the exact tests compare `hypot` differences, and a rounding of either must never reject a
/// person or link that the exact test would report. Squares of room-sized distances round at
/// about 1e-7 m; anything nearer than this to a bound is left to the exact test.
const SLACK: f32 = 1e-4;

impl Crowd {
    /// The person other than `me` nearest to overlapping a body of radius `radius` standing at
    /// `p`: the clearance between the two (m, negative when they overlap) and the unit floor
    /// direction away from them. `None` when nobody else is in the cell.
    pub fn nearest_person(&self, me: usize, p: [f32; 2], radius: f32) -> Option<(f32, [f32; 2])> {
        let mut best: Option<(f32, [f32; 2])> = None;
        for (k, &(c, r)) in self.people.iter().enumerate() {
            if k == me {
                continue;
            }
            let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
            let d = dx.hypot(dy);
            let clear = d - r - radius;
            if best.is_none_or(|(b, _)| clear < b) {
                // Two centres on one spot: any direction leads apart; split them by id.
                let away = if d > 1e-6 {
                    [dx / d, dy / d]
                } else if me < k {
                    [-1.0, 0.0]
                } else {
                    [1.0, 0.0]
                };
                best = Some((clear, away));
            }
        }
        best
    }

    /// [`Crowd::nearest_person`] when they overlap (clearance below 0), else `None`: the same
    /// person and figures, found without the square root of anyone who is clear by more than
    /// [`SLACK`] (most of them, most of the time; the walk asks this several times a step).
    pub fn overlapping_person(
        &self,
        me: usize,
        p: [f32; 2],
        radius: f32,
    ) -> Option<(f32, [f32; 2])> {
        let mut best: Option<(f32, [f32; 2])> = None;
        for (k, &(c, r)) in self.people.iter().enumerate() {
            let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
            let touch = r + radius + SLACK;
            if k == me || dx * dx + dy * dy >= touch * touch {
                continue;
            }
            // The figures of `nearest_person`, by the same expressions: the first person of
            // the least clearance wins, and none that is clear.
            let d = dx.hypot(dy);
            let clear = d - r - radius;
            if clear < best.map_or(0.0, |(b, _)| b) {
                let away = if d > 1e-6 {
                    [dx / d, dy / d]
                } else if me < k {
                    [-1.0, 0.0]
                } else {
                    [1.0, 0.0]
                };
                best = Some((clear, away));
            }
        }
        best
    }

    /// Sets the arm's link capsules (world frame: segment ends, radius) and their bounds.
    pub fn set_links(&mut self, links: impl IntoIterator<Item = (Vector, Vector, f32)>) {
        self.links.clear();
        self.links_at.clear();
        self.links_set = self.links_set.wrapping_add(1);
        let mut bounds = [f32::INFINITY, f32::INFINITY, -f32::INFINITY, -f32::INFINITY];
        for (a, b, radius) in links {
            let m = (a + b) * 0.5;
            let sphere = (b - a).length() * 0.5 + radius;
            bounds = [
                bounds[0].min(m.x - sphere),
                bounds[1].min(m.y - sphere),
                bounds[2].max(m.x + sphere),
                bounds[3].max(m.y + sphere),
            ];
            self.links.push(Link {
                a,
                b,
                radius,
                centre: [m.x, m.y],
                sphere,
                low: a.min(b),
                high: a.max(b),
            });
        }
        self.links_box = bounds;
    }

    /// Removes the links (nobody watches the arm).
    pub fn clear_links(&mut self) {
        self.links.clear();
        self.links_at.clear();
        self.links_set = self.links_set.wrapping_add(1);
    }

    /// Which setting of the links is current: a clearance measured under another is stale.
    pub fn links_set(&self) -> u64 {
        self.links_set
    }

    /// A bound from below on the clearance (m) between the capsule of a person of `body`
    /// standing at `p` and every link (infinite without links). A link's clearance changes no
    /// faster than the person moves (the distance between a vertical axis and a segment), so
    /// within this of `p`, less [`ARM_MARGIN`], [`Crowd::nearest_link`] finds nothing.
    pub fn link_clearance(&self, p: [f32; 2], body: &Body) -> f32 {
        if self.links.is_empty() {
            return f32::INFINITY;
        }
        let [x0, y0, x1, y1] = self.links_box;
        let (gx, gy) = (
            (x0 - p[0]).max(p[0] - x1).max(0.0),
            (y0 - p[1]).max(p[1] - y1).max(0.0),
        );
        let g = gx * gx + gy * gy;
        if g > 0.0 {
            // Outside the box round the links' spheres: no link is nearer than the box.
            return g.sqrt() - body.radius - SLACK;
        }
        let (bottom, top) = body.axis_ends();
        let (lo, hi) = (
            Vector::new(p[0], p[1], bottom),
            Vector::new(p[0], p[1], top),
        );
        self.links
            .iter()
            .map(|l| post_gap(l.a, l.b, l.radius + body.radius, lo, hi).0)
            .fold(f32::INFINITY, f32::min)
            - SLACK
    }

    /// Records that the links just set are the arm's at joint angles `q`.
    pub fn note_links_at(&mut self, q: &[f32]) {
        self.links_at.clear();
        self.links_at.extend(q.iter().map(|a| a.to_bits()));
    }

    /// Whether the links are the arm's at joint angles `q`, bit for bit, as last noted: then
    /// setting them again from the same forward kinematics would change nothing.
    pub fn links_are_at(&self, q: &[f32]) -> bool {
        !self.links_at.is_empty()
            && self
                .links_at
                .iter()
                .copied()
                .eq(q.iter().map(|a| a.to_bits()))
    }

    /// The link nearest to a person of `body` standing at `p`, when one is within
    /// [`ARM_MARGIN`] of them: the clearance between their capsules (m, negative when they
    /// overlap) and the unit floor direction away from it. `None` when no link is that close
    /// (every caller acts within the margin only), or without links.
    pub fn nearest_link(&self, p: [f32; 2], body: &Body) -> Option<(f32, [f32; 2])> {
        self.nearest_link_above(p, body, f32::NEG_INFINITY)
            .ok()
            .flatten()
            .map(|(clear, d)| (clear, away_along(d)))
    }

    /// [`Crowd::nearest_link`]'s clearance, or `Err` as soon as some link within the margin
    /// leaves at most `floor` (a pinned person's slip asks whether it beats the best so far:
    /// such a slip is out, and the other links need no look).
    pub fn nearest_link_clearance_above(
        &self,
        p: [f32; 2],
        body: &Body,
        floor: f32,
    ) -> Result<Option<f32>, ()> {
        Ok(self
            .nearest_link_above(p, body, floor)?
            .map(|(clear, _)| clear))
    }

    /// The nearest link within the margin: its clearance and the vector between the closest
    /// points; `Err` as soon as one within the margin leaves at most `floor`.
    #[allow(clippy::result_unit_err)]
    fn nearest_link_above(
        &self,
        p: [f32; 2],
        body: &Body,
        floor: f32,
    ) -> Result<Option<(f32, Vector)>, ()> {
        // Beyond the margin from the rectangle round every link's bounding sphere: each
        // sphere's floor disc lies in it, so no link is within the margin (most queries of a
        // person away from the arm end here).
        let [x0, y0, x1, y1] = self.links_box;
        let (gx, gy) = (
            (x0 - p[0]).max(p[0] - x1).max(0.0),
            (y0 - p[1]).max(p[1] - y1).max(0.0),
        );
        let out = ARM_MARGIN + body.radius + SLACK;
        if self.links.is_empty() || gx * gx + gy * gy >= out * out {
            return Ok(None);
        }
        let (bottom, top) = body.axis_ends();
        let (lo, hi) = (
            Vector::new(p[0], p[1], bottom),
            Vector::new(p[0], p[1], top),
        );
        // The nearest so far: its clearance and the vector its direction comes from.
        let mut best: Option<(f32, Vector)> = None;
        for l in &self.links {
            // Bounds from below, by the link's bounding sphere (the person's axis is vertical,
            // so every point of it is as far from the sphere's centre as `p` is on the floor)
            // and by the gap between the boxes round the link's segment and the person's axis
            // (a link above the head). Squared, and a hair conservative: a link they skip could
            // not come nearer than the margin or the best so far.
            let beat = best.map_or(ARM_MARGIN, |(c, _)| c.min(ARM_MARGIN));
            let reach = beat + l.sphere + body.radius + SLACK;
            let (dx, dy) = (p[0] - l.centre[0], p[1] - l.centre[1]);
            if reach <= 0.0 || dx * dx + dy * dy >= reach * reach {
                continue;
            }
            let gap = |lo: f32, hi: f32, s: f32, t: f32| (s - hi).max(lo - t).max(0.0);
            let (gx, gy, gz) = (
                gap(p[0], p[0], l.low.x, l.high.x),
                gap(p[1], p[1], l.low.y, l.high.y),
                gap(bottom, top, l.low.z, l.high.z),
            );
            let touch = beat + l.radius + body.radius + SLACK;
            if touch <= 0.0 || gx * gx + gy * gy + gz * gz >= touch * touch {
                continue;
            }
            let (clear, d) = post_gap(l.a, l.b, l.radius + body.radius, lo, hi);
            if clear >= ARM_MARGIN {
                continue;
            }
            if clear <= floor {
                return Err(());
            }
            if best.is_none_or(|(c, _)| clear < c) {
                best = Some((clear, d));
            }
        }
        Ok(best)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::footprint::post_clearance;

    #[test]
    fn clearances_and_directions_of_people_and_links() {
        let mut crowd = Crowd {
            people: vec![([0.0, 0.0], 0.2), ([1.0, 0.0], 0.25)],
            ..Crowd::default()
        };
        crowd.set_links([(Vector::new(0.0, 1.0, 1.0), Vector::new(2.0, 1.0, 1.0), 0.05)]);
        // Person 0 at 0.5 m from person 1: 0.5 - 0.45 = 0.05 clear, pushed toward -x.
        let (clear, away) = crowd.nearest_person(0, [0.5, 0.0], 0.2).unwrap();
        assert!(
            (clear - 0.05).abs() < 1e-6 && away == [-1.0, 0.0],
            "{clear} {away:?}"
        );
        // Person 1 never sees itself.
        let (clear, _) = crowd.nearest_person(1, [1.0, 0.0], 0.25).unwrap();
        assert!((clear - 0.55).abs() < 1e-6, "{clear}");
        assert!(
            Crowd {
                people: vec![([0.0, 0.0], 0.2)],
                ..Crowd::default()
            }
            .nearest_person(0, [0.0, 0.0], 0.2)
            .is_none()
        );
        // A horizontal link 1 m up, along y = 1: a body at y = 0.72 keeps 0.28 - 0.25 = 0.03,
        // and leads away toward -y.
        let body = Body::default();
        let (clear, away) = crowd.nearest_link([1.0, 0.72], &body).unwrap();
        assert!(
            (clear - 0.03).abs() < 1e-5 && (away[1] + 1.0).abs() < 1e-6,
            "{clear} {away:?}"
        );
        // Beyond the margin a link is not reported: 0.06 m clear.
        assert!(crowd.nearest_link([1.0, 0.69], &body).is_none());
    }

    /// Six link-like capsules (up to 0.6 m a side, radius 3–8 cm) starting within `spread`
    /// of the origin, up to 2 m high.
    fn random_links(
        u: &mut impl FnMut(f32, f32) -> f32,
        spread: f32,
    ) -> Vec<(Vector, Vector, f32)> {
        (0..6)
            .map(|_| {
                let a = Vector::new(u(-spread, spread), u(-spread, spread), u(0.0, 2.0));
                let b = a + Vector::new(u(-0.6, 0.6), u(-0.6, 0.6), u(-0.6, 0.6));
                (a, b, u(0.03, 0.08))
            })
            .collect()
    }

    #[test]
    fn the_quick_queries_answer_as_the_exhaustive_ones() {
        // Random people and links round a random point: `overlapping_person` must give what
        // `nearest_person` gives when it overlaps, and `nearest_link` what testing every link
        // gives (the nearest within the margin), to the bit.
        use rand::{RngExt, SeedableRng, rngs::StdRng};
        let mut rng = StdRng::seed_from_u64(5);
        let mut u = move |lo: f32, hi: f32| rng.random_range(lo..hi);
        let body = Body::default();
        let (bottom, top) = body.axis_ends();
        let (mut overlaps, mut near_links) = (0, 0);
        for _ in 0..20_000 {
            let people: Vec<([f32; 2], f32)> = (0..3)
                .map(|_| ([u(-0.8, 0.8), u(-0.8, 0.8)], u(0.1, 0.3)))
                .collect();
            let links = random_links(&mut u, 1.5);
            let mut crowd = Crowd {
                people,
                ..Crowd::default()
            };
            crowd.set_links(links.iter().copied());
            let p = [u(-1.0, 1.0), u(-1.0, 1.0)];
            let me = 3;
            let want = crowd.nearest_person(me, p, 0.2).filter(|o| o.0 < 0.0);
            assert_eq!(crowd.overlapping_person(me, p, 0.2), want, "at {p:?}");
            overlaps += usize::from(want.is_some());
            let (lo, hi) = (
                Vector::new(p[0], p[1], bottom),
                Vector::new(p[0], p[1], top),
            );
            let mut want: Option<(f32, [f32; 2])> = None;
            for &(a, b, r) in &links {
                let (clear, away) = post_clearance(a, b, r + body.radius, lo, hi);
                if clear < ARM_MARGIN && want.is_none_or(|(c, _)| clear < c) {
                    want = Some((clear, away));
                }
            }
            assert_eq!(crowd.nearest_link(p, &body), want, "at {p:?}");
            near_links += usize::from(want.is_some());
        }
        // Both outcomes are exercised.
        assert!(overlaps > 2_000 && overlaps < 18_000, "{overlaps} overlaps");
        assert!(
            near_links > 2_000 && near_links < 18_000,
            "{near_links} near links"
        );
    }

    #[test]
    fn near_a_measured_link_clearance_no_link_is_within_the_margin() {
        // Random links, a link clearance measured at a random point, random points round it:
        // the measure never exceeds the exact nearest clearance, and wherever the clearing
        // (less the margin) holds, nearest_link finds nothing.
        use crate::footprint::Clearing;
        use rand::{RngExt, SeedableRng, rngs::StdRng};
        let mut rng = StdRng::seed_from_u64(12);
        let mut u = move |lo: f32, hi: f32| rng.random_range(lo..hi);
        let body = Body::default();
        let (bottom, top) = body.axis_ends();
        let (mut held, mut checked) = (0, 0);
        for _ in 0..2_000 {
            let links = random_links(&mut u, 1.0);
            let mut crowd = Crowd::default();
            crowd.set_links(links.iter().copied());
            let a = [u(-2.0, 2.0), u(-2.0, 2.0)];
            let measured = crowd.link_clearance(a, &body);
            let (lo, hi) = (
                Vector::new(a[0], a[1], bottom),
                Vector::new(a[0], a[1], top),
            );
            let exact = links
                .iter()
                .map(|&(s, e, r)| post_clearance(s, e, r + body.radius, lo, hi).0)
                .fold(f32::INFINITY, f32::min);
            assert!(
                measured <= exact,
                "measured {measured} > exact {exact} at {a:?}"
            );
            let seen = Clearing::at(a, measured - ARM_MARGIN);
            for _ in 0..20 {
                let p = [a[0] + u(-0.6, 0.6), a[1] + u(-0.6, 0.6)];
                if seen.holds(p) {
                    assert_eq!(crowd.nearest_link(p, &body), None, "at {p:?}");
                    held += 1;
                }
                checked += 1;
            }
        }
        assert!(
            held > checked / 10 && held < checked,
            "held at {held} of {checked}"
        );
    }
}
