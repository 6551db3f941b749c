//! The simulated people: each a [`Body`] with a [`Behaviour`] (the paper's person wanders on a
//! random-turn walk, [`WalkStats`]), confined to the [`Room`]. At the room's walls the velocity
//! component pointing out is reflected; at the keep-out disc the radial component pointing in is
//! reflected (the MuJoCo anchor's rule), so a person turns back smoothly and never enters
//! either region. Fixtures, the other people and (for a person who watches it) the arm are
//! kept clear of the same way, except that a person walking to a goal (an operator's station,
//! a passer-by's far side) slides along what is in the way instead of bouncing off it; a step
//! that still ends inside another person or a link is pushed back out.

use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::behaviour::{Activity, Behaviour};
use crate::body::Body;
use crate::crowd::{ARM_MARGIN, Crowd};
use crate::error::ConfigError;
use crate::footprint::{Clearing, Footprints};
use crate::population::ADULTS;
use crate::robot::uniform;
use crate::room::Room;
use crate::walk::{WalkStats, WalkStep};

/// A simulated person: their shape, how they walk and what they do. `Default`: the paper's
/// person.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HumanConfig {
    /// The capsule. With `draw_body`, the proportions the drawn bodies keep.
    pub body: Body,
    /// Draw the body anew each episode from the adult population ([`crate::population`]): a
    /// stature from the ANSUR II survey, `body`'s radius scaled with it. Default false.
    pub draw_body: bool,
    /// The walk's statistics.
    pub walk: WalkStats,
    /// What the person does. Default: wander (the paper's person).
    pub behaviour: Behaviour,
    /// Keep clear of the arm's links, moving or stopped: turn away within
    /// [`crate::ARM_MARGIN`] of a link and step back when it comes closer. Default
    /// false: the paper's person walks blind through the arm's reach (its figures count the
    /// contacts).
    pub avoid_arm: bool,
}

impl HumanConfig {
    /// Checks every field; `prefix` is this person's dotted path (`human`, `people[2]`).
    pub fn validate(&self, prefix: &str) -> Result<(), ConfigError> {
        self.body.validate(&format!("{prefix}.body"))?;
        self.walk.validate(&format!("{prefix}.walk"))?;
        self.behaviour.validate(&format!("{prefix}.behaviour"))
    }

    /// The largest body this person can have: `body`, or the widest draw.
    pub fn widest_body(&self) -> Body {
        if self.draw_body {
            ADULTS.widest(&self.body)
        } else {
            self.body
        }
    }

    /// This episode's body: `body`, or a draw from the population.
    pub(crate) fn episode_body(&self, rng: &mut StdRng) -> Body {
        if self.draw_body {
            ADULTS.draw(&self.body, rng)
        } else {
            self.body
        }
    }
}

/// A person's ground-truth floor pose, in the world frame (the paper's ^World T_Human, z dropped).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct HumanPose {
    /// Floor position x (m).
    pub x: f32,
    /// Floor position y (m).
    pub y: f32,
    /// Walking direction (rad, from +x toward +y).
    pub heading: f32,
    /// Velocity x (m/s).
    pub vx: f32,
    /// Velocity y (m/s).
    pub vy: f32,
}

/// Where a behaviour stands: the state of its machine.
#[derive(Clone, Copy, Debug)]
enum Plan {
    /// The random-turn walk, for `left` more seconds (a wanderer: for ever).
    Wander { left: f32 },
    /// An operator walking to the station; `blocked`: how long the way has been barred (s).
    Approach { blocked: f32 },
    /// An operator at the station, for `left` more seconds.
    Work { left: f32 },
    /// A passer-by walking to `target` at `speed`.
    Cross {
        target: [f32; 2],
        speed: f32,
        blocked: f32,
    },
}

/// How long (s) a straight walk may be barred (by a fixture, the keep-out disc, another person
/// or the arm) before the person gives up on it: an operator wanders off for [`DETOUR`], a
/// passer-by heads for another side.
const GIVE_UP: f32 = 1.0;

/// How long (s) an operator whose way is barred wanders before trying again.
const DETOUR: f32 = 2.0;

/// The clearance (m) an overlapping person is pushed out to: 5 mm, about what a link of the
/// paper's arm at its speed limits moves in one 2 ms physics step.
const PUSH_SLACK: f32 = 0.005;

/// How close (m) to the station counts as there, and to a crossing's target as arrived.
const ARRIVED: f32 = 0.05;

/// The sixteen ways a pinned person may slip (sine and cosine of `k · 2π / 16`), worked out
/// once rather than at every slip.
static SLIPS: std::sync::LazyLock<[(f32, f32); 16]> = std::sync::LazyLock::new(|| {
    std::array::from_fn(|k| (k as f32 * std::f32::consts::TAU / 16.0).sin_cos())
});

/// The walk's state.
#[derive(Clone, Debug)]
pub(crate) struct Walker {
    /// Current pose.
    pub pose: HumanPose,
    /// Current speed (m/s).
    pub speed: f32,
    /// This episode's body.
    pub body: Body,
    behaviour: Behaviour,
    avoid_arm: bool,
    plan: Plan,
    /// The fixtures' clearance where it was last measured: the walk's fixture checks near
    /// that point need no look (a look costs more than the rest of a step's walk).
    clearing: Clearing,
    /// Likewise for the arm's links, less [`ARM_MARGIN`], and the setting of the links it
    /// was measured under ([`Crowd::links_set`]): the kinematic arm's stand still for a
    /// sensor period.
    link_clearing: (u64, Clearing),
    /// The velocity whose direction `pose.heading` is, while not yet worked out: a walk to a
    /// goal steers by positions, so its heading (an `atan2` a step) is worked out only when
    /// read ([`Walker::resolve_heading`]).
    heading_of: Option<(f32, f32)>,
}

impl Walker {
    /// A random legal start: uniform over the room's floor clear of the cell's fixtures, of
    /// the people already placed (`crowd.people`, all of them) and, for a person who watches the
    /// arm, of the arm (`crowd.links`); random heading, mean speed. `body`: this episode's.
    pub fn start(
        cfg: &HumanConfig,
        body: Body,
        room: &Room,
        fixtures: &Footprints,
        crowd: &Crowd,
        rng: &mut StdRng,
    ) -> Self {
        let walk = &cfg.walk;
        let h = room.half;
        let (mut x, mut y) = (h, h);
        let me = crowd.people.len();
        let legal = |p: [f32; 2]| {
            room.contains(p)
                && fixtures.contains(p)
                && crowd.overlapping_person(me, p, body.radius).is_none()
                && (!cfg.avoid_arm
                    || crowd
                        .nearest_link(p, &body)
                        .is_none_or(|(c, _)| c >= ARM_MARGIN))
        };
        // Rejection sampling. A valid room is never empty and its square's corners are legal
        // without fixtures, so fall back there; with fixtures, to the first legal point of a
        // grid (a valid cell config has one, `EnvConfig::validate`).
        for _ in 0..1000 {
            x = uniform(rng, -h, h);
            y = uniform(rng, -h, h);
            if legal([x, y]) {
                break;
            }
        }
        if !legal([x, y]) {
            (x, y) = (h, h);
        }
        if !legal([x, y])
            && let Some(p) = fixtures.free_point(room)
        {
            [x, y] = p;
        }
        let heading = uniform(rng, -std::f32::consts::PI, std::f32::consts::PI);
        let speed = walk.speed_mean.clamp(walk.speed_min, walk.speed_max);
        let pose = HumanPose {
            x,
            y,
            heading,
            vx: speed * heading.cos(),
            vy: speed * heading.sin(),
        };
        let mut walker = Walker {
            pose,
            speed,
            body,
            behaviour: cfg.behaviour,
            avoid_arm: cfg.avoid_arm,
            plan: Plan::Wander {
                left: f32::INFINITY,
            },
            clearing: Clearing::UNKNOWN,
            link_clearing: (0, Clearing::UNKNOWN),
            heading_of: None,
        };
        match cfg.behaviour {
            Behaviour::Wander => {}
            Behaviour::Operator { .. } => walker.plan = Plan::Approach { blocked: 0.0 },
            Behaviour::PasserBy { .. } => walker.cross(room, fixtures, rng),
        }
        walker
    }

    /// Brings `pose.heading` up to date: call before reading it.
    pub fn resolve_heading(&mut self) {
        if let Some((vx, vy)) = self.heading_of.take() {
            self.pose.heading = vy.atan2(vx);
        }
    }

    /// What the person is doing.
    pub fn activity(&self) -> Activity {
        match self.plan {
            Plan::Wander { .. } => Activity::Wandering,
            Plan::Approach { .. } => Activity::Approaching,
            Plan::Work { .. } => Activity::Working,
            Plan::Cross { .. } => Activity::Crossing,
        }
    }

    /// A passer-by's next crossing: a target on a side of the room other than the one nearest
    /// to them (inset by the body radius and clear of the fixtures), and a speed.
    fn cross(&mut self, room: &Room, fixtures: &Footprints, rng: &mut StdRng) {
        let Behaviour::PasserBy { speed } = self.behaviour else {
            return;
        };
        let inset = room.half - self.body.radius - 0.01;
        let here = nearest_side([self.pose.x, self.pose.y]);
        let mut target = [self.pose.x, self.pose.y];
        for _ in 0..100 {
            let side = (here + 1 + (uniform(rng, 0.0, 2.999) as usize)) % 4;
            let along = uniform(rng, -inset, inset);
            let p = match side {
                0 => [inset, along],
                1 => [along, inset],
                2 => [-inset, along],
                _ => [along, -inset],
            };
            if room.contains(p) && fixtures.contains(p) {
                target = p;
                break;
            }
        }
        self.plan = Plan::Cross {
            target,
            speed: uniform(rng, speed[0], speed[1]),
            blocked: 0.0,
        };
    }

    /// The behaviour's state machine over one step of `dt` seconds: the timers run, arrivals
    /// and give-ups change the plan.
    fn plan_step(&mut self, room: &Room, fixtures: &Footprints, dt: f32, rng: &mut StdRng) {
        let at = [self.pose.x, self.pose.y];
        match (&mut self.plan, self.behaviour) {
            (Plan::Wander { left }, Behaviour::Operator { .. }) => {
                *left -= dt;
                if *left <= 0.0 {
                    self.plan = Plan::Approach { blocked: 0.0 };
                }
            }
            (Plan::Approach { blocked }, Behaviour::Operator { station, dwell, .. }) => {
                if arrived(at, station) {
                    self.plan = Plan::Work {
                        left: uniform(rng, dwell[0], dwell[1]),
                    };
                } else if *blocked > GIVE_UP {
                    self.plan = Plan::Wander { left: DETOUR };
                }
            }
            (Plan::Work { left }, Behaviour::Operator { away, .. }) => {
                *left -= dt;
                if *left <= 0.0 {
                    self.plan = Plan::Wander {
                        left: uniform(rng, away[0], away[1]),
                    };
                }
            }
            (
                Plan::Cross {
                    target, blocked, ..
                },
                _,
            ) if arrived(at, *target) || *blocked > GIVE_UP => {
                self.cross(room, fixtures, rng);
            }
            _ => {}
        }
    }

    /// Advances the walk by one step of `dt` seconds of the law `step` (see [`WalkStats::step`])
    /// or of the behaviour's straight walk. At a fixture the velocity component pointing into it
    /// is reflected, as at the walls; with a `crowd` (and this person's index in it), likewise
    /// at the other people and, for a person who watches the arm, within [`ARM_MARGIN`] of a
    /// link, from which the person also steps back.
    pub fn advance(
        &mut self,
        step: &WalkStep,
        room: &Room,
        fixtures: &Footprints,
        crowd: Option<(&Crowd, usize)>,
        dt: f32,
        rng: &mut StdRng,
    ) {
        self.plan_step(room, fixtures, dt, rng);
        let at = [self.pose.x, self.pose.y];
        // Measured anew once half of it has been walked: a step (a few millimetres, or a push
        // out of someone) rarely leaves the other half.
        if !self.clearing.holds_within(at, 0.5) {
            self.clearing = Clearing::measure(fixtures, at);
        }
        if let Some((crowd, _)) = crowd
            && self.avoid_arm
        {
            let (set, seen) = self.link_clearing;
            if set != crowd.links_set() || !seen.holds_within(at, 0.5) {
                let room = crowd.link_clearance(at, &self.body) - ARM_MARGIN;
                self.link_clearing = (crowd.links_set(), Clearing::at(at, room));
            }
        }
        let goal = match (self.plan, self.behaviour) {
            (Plan::Approach { .. } | Plan::Work { .. }, Behaviour::Operator { station, .. }) => {
                Some((station, step.speed_mean))
            }
            (Plan::Cross { target, speed, .. }, _) => Some((target, speed)),
            _ => None,
        };
        if goal.is_none() {
            // The random-turn walk turns from the heading.
            self.resolve_heading();
        }
        let [mut vx, mut vy] = match goal {
            None => {
                let n1: f32 = StandardNormal.sample(rng);
                let n2: f32 = StandardNormal.sample(rng);
                let (uy, ux) = self.pose.heading.sin_cos();
                step.advance(ux, uy, self.speed, (step.turn_sd * n1).sin_cos(), n2)
            }
            Some((to, speed)) => toward(at, to, speed, dt),
        };
        let intended = [vx, vy];
        // A wanderer bounces off what is in the way (its velocity's component into it is
        // reflected); a person walking to a goal slides along it (the component is removed),
        // so that a table between them and the goal is walked around, not bounced from.
        let bounce = if goal.is_some() { 1.0 } else { 2.0 };
        self.speed = vx.hypot(vy);
        let (nx, ny) = (self.pose.x + vx * dt, self.pose.y + vy * dt);
        let h = room.half;
        if nx.abs() > h && nx * vx > 0.0 {
            vx = -vx;
        }
        if ny.abs() > h && ny * vy > 0.0 {
            vy = -vy;
        }
        // Plainly outside the keep-out disc (by more than the squares' rounding): no root.
        let near = room.keep_out + 1e-4;
        let r = if nx * nx + ny * ny >= near * near {
            room.keep_out
        } else {
            nx.hypot(ny)
        };
        if r < room.keep_out && r > 0.0 {
            let (ux, uy) = (nx / r, ny / r);
            let vr = vx * ux + vy * uy;
            if vr < 0.0 {
                vx -= bounce * vr * ux;
                vy -= bounce * vr * uy;
            }
        }
        if let Some((_, [ax, ay])) = fixtures.overlap_near([nx, ny], &self.clearing) {
            let va = vx * ax + vy * ay;
            if va < 0.0 {
                vx -= bounce * va * ax;
                vy -= bounce * va * ay;
            }
        }
        if let Some((crowd, me)) = crowd {
            let v = [vx, vy];
            [vx, vy] = self.keep_clear((crowd, me), [nx, ny], v, bounce, step.speed_max, dt);
        }
        // At rest the heading is kept (atan2 of a zero vector would reset it). A walk to a
        // goal leaves it to be worked out when read.
        let heading = if self.speed > 0.0 && goal.is_some() {
            self.heading_of = Some((vx, vy));
            self.pose.heading
        } else if self.speed > 0.0 {
            vy.atan2(vx)
        } else {
            self.pose.heading
        };
        let next = [self.pose.x + vx * dt, self.pose.y + vy * dt];
        // A reflected step can still graze a boundary (corner of square and disc, a fixture
        // beside a wall): project back.
        let [x, y] = match crowd {
            None => room.project(fixtures.project_near(next, &self.clearing)),
            Some((crowd, me)) => self.settle(crowd, me, room, fixtures, next),
        };
        self.count_blocked(intended, [x - at[0], y - at[1]], dt);
        self.pose = HumanPose {
            x,
            y,
            heading,
            vx,
            vy,
        };
    }

    /// The velocity `v` kept clear of the crowd at the step's end point `n`: its component
    /// into the nearest other person taken `bounce` times off when they would overlap (2: a
    /// reflection, 1: a slide), likewise into the nearest link when within [`ARM_MARGIN`] of
    /// it; and, when the person already stands within the margin (the arm came at them), a
    /// step back at up to `retreat` m/s.
    fn keep_clear(
        &self,
        (crowd, me): (&Crowd, usize),
        n: [f32; 2],
        [mut vx, mut vy]: [f32; 2],
        bounce: f32,
        retreat: f32,
        dt: f32,
    ) -> [f32; 2] {
        let mut reflect = |[ax, ay]: [f32; 2]| {
            let va = vx * ax + vy * ay;
            if va < 0.0 {
                vx -= bounce * va * ax;
                vy -= bounce * va * ay;
            }
        };
        if let Some((_, away)) = crowd.overlapping_person(me, n, self.body.radius) {
            reflect(away);
        }
        if self.avoid_arm {
            if let Some((clear, away)) = self.nearest_link(crowd, n)
                && clear < ARM_MARGIN
            {
                reflect(away);
            }
            if let Some((clear, [ax, ay])) = self.nearest_link(crowd, [self.pose.x, self.pose.y])
                && clear < ARM_MARGIN
            {
                let back = ((ARM_MARGIN - clear) / dt).min(retreat);
                vx += back * ax;
                vy += back * ay;
                // Stepping back is walking too: no faster than the walk's top speed or the
                // pace the person had.
                let (cap, v) = (retreat.max(self.speed), vx.hypot(vy));
                if v > cap {
                    (vx, vy) = (vx * cap / v, vy * cap / v);
                }
            }
        }
        [vx, vy]
    }

    /// Where a step ending at `p` settles among the crowd and the fixed boundaries: pushed out
    /// of the people and links it overlaps, then back into the room and out of the fixtures,
    /// a few times over. Pinned (a link coming at a person against the keep-out disc, a
    /// fixture or another person), the person slips sideways: along the boundary, whichever
    /// way leaves the most clearance.
    fn settle(
        &self,
        crowd: &Crowd,
        me: usize,
        room: &Room,
        fixtures: &Footprints,
        mut p: [f32; 2],
    ) -> [f32; 2] {
        let bounded = |q: [f32; 2]| room.project(fixtures.project_near(q, &self.clearing));
        for _ in 0..8 {
            let (pushed, clear_there) = self.push_out(crowd, me, p);
            p = bounded(pushed);
            // Where the push found no overlap and the bounds moved nothing, it need not be
            // asked again (the usual step: nothing in the way).
            if clear_there && p.map(f32::to_bits) == pushed.map(f32::to_bits) {
                break;
            }
            let Some((clear, _)) = self.overlap(crowd, me, p) else {
                break;
            };
            // Pinned: of sixteen slips as long as the overlap, the one that leaves the most
            // clearance (along the boundary, or around the end of a link).
            let push = -clear + 1e-5;
            let mut best = (clear, p);
            for &(sn, cs) in SLIPS.iter() {
                let q = bounded([p[0] + cs * push, p[1] + sn * push]);
                if let Some(c) = self.room_above(crowd, me, q, best.0)
                    && c > best.0
                {
                    best = (c, q);
                }
            }
            p = best.1;
        }
        p
    }

    /// [`Crowd::nearest_link`] for this person at `p`, answered `None` without a look where the
    /// link clearance measured at the step's start says no link is within the margin (it is
    /// measured anew whenever the links are set, so a stale one never answers).
    fn nearest_link(&self, crowd: &Crowd, p: [f32; 2]) -> Option<(f32, [f32; 2])> {
        let (set, seen) = self.link_clearing;
        if set == crowd.links_set() && seen.holds(p) {
            None
        } else {
            crowd.nearest_link(p, &self.body)
        }
    }

    /// The room a person standing at `p` has: the clearance to the nearest other person or
    /// (for a person who watches the arm) link within the margin, 1 m when there is none.
    /// `None` when it is certainly at most `floor`: the nearest person already leaves no more
    /// (and the links, the dearer test, are not looked at), or a link does.
    fn room_above(&self, crowd: &Crowd, me: usize, p: [f32; 2], floor: f32) -> Option<f32> {
        let person = crowd.nearest_person(me, p, self.body.radius);
        if person.is_some_and(|(c, _)| c <= floor) {
            return None;
        }
        let link = if self.avoid_arm {
            crowd
                .nearest_link_clearance_above(p, &self.body, floor)
                .ok()?
        } else {
            None
        };
        Some(match (person.map(|o| o.0), link) {
            (Some(a), Some(b)) => {
                if a < b {
                    a
                } else {
                    b
                }
            }
            (a, b) => a.or(b).unwrap_or(1.0),
        })
    }

    /// The other person or (for a person who watches the arm) link that a person standing at
    /// `p` overlaps most: the clearance (m, below 0) and the floor direction away from it, a
    /// link on a tie; `None` when they overlap nothing. Whatever is clear is passed over
    /// without its exact clearance (the common case, asked at least twice a step).
    fn overlap(&self, crowd: &Crowd, me: usize, p: [f32; 2]) -> Option<(f32, [f32; 2])> {
        let person = crowd.overlapping_person(me, p, self.body.radius);
        let link = if self.avoid_arm {
            self.nearest_link(crowd, p).filter(|o| o.0 < 0.0)
        } else {
            None
        };
        match (person, link) {
            (Some(a), Some(b)) => Some(if a.0 < b.0 { a } else { b }),
            (a, b) => a.or(b),
        }
    }

    /// `p` moved out of the other people and (for a person who watches the arm) the links it
    /// overlaps, along the way out of each, a few times over; and whether the point returned
    /// is known to overlap nothing.
    fn push_out(&self, crowd: &Crowd, me: usize, mut p: [f32; 2]) -> ([f32; 2], bool) {
        for _ in 0..4 {
            match self.overlap(crowd, me, p) {
                Some((clear, away)) => {
                    // Out to a few millimetres' clearance: what a link moves in one physics
                    // step, so that the next step's overlap is the arm's motion less this.
                    let push = -clear + PUSH_SLACK;
                    p = [p[0] + away[0] * push, p[1] + away[1] * push];
                }
                None => return (p, true),
            }
        }
        (p, false)
    }

    /// A straight walk's give-up clock: it runs while the step made less than a quarter of the
    /// progress intended, and resets otherwise.
    fn count_blocked(&mut self, intended: [f32; 2], moved: [f32; 2], dt: f32) {
        let want = (intended[0] * intended[0] + intended[1] * intended[1]) * dt;
        let made = intended[0] * moved[0] + intended[1] * moved[1];
        if let Plan::Approach { blocked } | Plan::Cross { blocked, .. } = &mut self.plan {
            *blocked = if want > 0.0 && made < 0.25 * want {
                *blocked + dt
            } else {
                0.0
            };
        }
    }
}

/// The velocity that walks from `at` straight to `to` at `speed`, slowing so as not to pass it
/// within the step of `dt` seconds.
fn toward(at: [f32; 2], to: [f32; 2], speed: f32, dt: f32) -> [f32; 2] {
    let (dx, dy) = (to[0] - at[0], to[1] - at[1]);
    let d = dx.hypot(dy);
    if d < 1e-6 {
        return [0.0, 0.0];
    }
    let s = speed.min(d / dt);
    [dx / d * s, dy / d * s]
}

fn distance(a: [f32; 2], b: [f32; 2]) -> f32 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// `distance(a, b) < ARRIVED`, without the root when plainly not (by more than the squares'
/// rounding): asked every physics step of a walk to a goal.
fn arrived(a: [f32; 2], b: [f32; 2]) -> bool {
    let (dx, dy) = (a[0] - b[0], a[1] - b[1]);
    let far = ARRIVED + 1e-4;
    dx * dx + dy * dy < far * far && distance(a, b) < ARRIVED
}

/// The side of the room's square nearest to `p`: 0 +x, 1 +y, 2 -x, 3 -y.
fn nearest_side(p: [f32; 2]) -> usize {
    if p[0].abs() >= p[1].abs() {
        if p[0] >= 0.0 { 0 } else { 2 }
    } else if p[1] >= 0.0 {
        1
    } else {
        3
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// A wanderer of the default body walking `walk`, alone in `room` without fixtures.
    fn lone(walk: WalkStats, room: &Room, rng: &mut StdRng) -> Walker {
        let cfg = HumanConfig {
            walk,
            ..HumanConfig::default()
        };
        let (body, free) = (Body::default(), Footprints::default());
        Walker::start(&cfg, body, room, &free, &Crowd::default(), rng)
    }

    #[test]
    fn walk_stays_in_the_room_at_its_mean_speed() {
        let (walk, room) = (WalkStats::default(), Room::default());
        let step = walk.step(0.002);
        let mut rng = StdRng::seed_from_u64(7);
        let mut w = lone(walk, &room, &mut rng);
        let mut speed_sum = 0.0f64;
        let n = 200_000;
        for _ in 0..n {
            w.advance(&step, &room, &Footprints::default(), None, 0.002, &mut rng);
            assert!(
                room.contains([w.pose.x, w.pose.y]),
                "left the room: {:?}",
                w.pose
            );
            speed_sum += w.speed as f64;
        }
        // The clamp to [0.5, 1.5] is symmetric about the mean: the mean speed stays 1.0.
        let mean = speed_sum / n as f64;
        assert!((mean - 1.0).abs() < 0.05, "mean speed {mean}");
    }

    #[test]
    fn heading_statistics_follow_turn_sigma() {
        // Far from the walls the heading change over 1 s has standard deviation turn_sigma.
        let walk = WalkStats {
            turn_sigma: 0.5,
            ..WalkStats::default()
        };
        let room = Room {
            half: 1e3,
            keep_out: 0.0,
        };
        let dt = 0.01;
        let step = walk.step(dt);
        let mut rng = StdRng::seed_from_u64(3);
        let (mut s2, n) = (0.0f64, 2000);
        for _ in 0..n {
            let mut w = lone(walk, &room, &mut rng);
            w.pose.x = 0.0;
            w.pose.y = 0.0;
            let h0 = w.pose.heading;
            let mut unwrapped = 0.0f32;
            let mut last = h0;
            for _ in 0..100 {
                w.advance(&step, &room, &Footprints::default(), None, dt, &mut rng);
                let mut d = w.pose.heading - last;
                d = (d + std::f32::consts::PI).rem_euclid(std::f32::consts::TAU)
                    - std::f32::consts::PI;
                unwrapped += d;
                last = w.pose.heading;
            }
            s2 += (unwrapped as f64).powi(2);
        }
        let sd = (s2 / n as f64).sqrt();
        assert!((sd - 0.5).abs() < 0.03, "heading sd after 1 s: {sd}");
    }
}
