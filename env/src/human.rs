//! The simulated person: a [`Body`] on a random-turn walk ([`WalkStats`]), confined to the
//! [`Room`]. At the room's walls the velocity component pointing out is reflected; at the
//! keep-out disc the radial component pointing in is reflected (the MuJoCo anchor's rule), so
//! the person turns back smoothly and never enters either region.

use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::body::Body;
use crate::error::ConfigError;
use crate::footprint::Footprints;
use crate::robot::uniform;
use crate::room::Room;
use crate::walk::{WalkStats, WalkStep};

/// The simulated person: its shape and how it walks. `Default`: the paper's person.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HumanConfig {
    /// The capsule.
    pub body: Body,
    /// The walk's statistics.
    pub walk: WalkStats,
}

impl HumanConfig {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.body.validate("human.body")?;
        self.walk.validate("human.walk")
    }
}

/// The person's ground-truth floor pose, in the world frame (the paper's ^World T_Human, z dropped).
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

/// The walk's state.
#[derive(Clone, Debug)]
pub(crate) struct Walker {
    /// Current pose.
    pub pose: HumanPose,
    /// Current speed (m/s).
    pub speed: f32,
}

impl Walker {
    /// A random legal start: uniform over the room's floor clear of the cell's fixtures,
    /// random heading, mean speed.
    pub fn start(walk: &WalkStats, room: &Room, fixtures: &Footprints, rng: &mut StdRng) -> Self {
        let h = room.half;
        let (mut x, mut y) = (h, h);
        let legal = |p: [f32; 2]| room.contains(p) && fixtures.contains(p);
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
        Walker { pose, speed }
    }

    /// Advances the walk by one step of `dt` seconds of the law `step` (see [`WalkStats::step`]).
    /// At a fixture the velocity component pointing into it is reflected, as at the walls.
    pub fn advance(
        &mut self,
        step: &WalkStep,
        room: &Room,
        fixtures: &Footprints,
        dt: f32,
        rng: &mut StdRng,
    ) {
        let n1: f32 = StandardNormal.sample(rng);
        let n2: f32 = StandardNormal.sample(rng);
        let (uy, ux) = self.pose.heading.sin_cos();
        let [mut vx, mut vy] = step.advance(ux, uy, self.speed, (step.turn_sd * n1).sin_cos(), n2);
        self.speed = vx.hypot(vy);
        let (nx, ny) = (self.pose.x + vx * dt, self.pose.y + vy * dt);
        let h = room.half;
        if nx.abs() > h && nx * vx > 0.0 {
            vx = -vx;
        }
        if ny.abs() > h && ny * vy > 0.0 {
            vy = -vy;
        }
        let r = nx.hypot(ny);
        if r < room.keep_out && r > 0.0 {
            let (ux, uy) = (nx / r, ny / r);
            let vr = vx * ux + vy * uy;
            if vr < 0.0 {
                vx -= 2.0 * vr * ux;
                vy -= 2.0 * vr * uy;
            }
        }
        if let Some((clear, [ax, ay])) = fixtures.nearest([nx, ny])
            && clear < 0.0
        {
            let va = vx * ax + vy * ay;
            if va < 0.0 {
                vx -= 2.0 * va * ax;
                vy -= 2.0 * va * ay;
            }
        }
        // At rest the heading is kept (atan2 of a zero vector would reset it).
        let heading = if self.speed > 0.0 {
            vy.atan2(vx)
        } else {
            self.pose.heading
        };
        // A reflected step can still graze a boundary (corner of square and disc, a fixture
        // beside a wall): project back.
        let [x, y] = room.project(fixtures.project([self.pose.x + vx * dt, self.pose.y + vy * dt]));
        self.pose = HumanPose {
            x,
            y,
            heading,
            vx,
            vy,
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn walk_stays_in_the_room_at_its_mean_speed() {
        let (walk, room) = (WalkStats::default(), Room::default());
        let step = walk.step(0.002);
        let mut rng = StdRng::seed_from_u64(7);
        let mut w = Walker::start(&walk, &room, &Footprints::default(), &mut rng);
        let mut speed_sum = 0.0f64;
        let n = 200_000;
        for _ in 0..n {
            w.advance(&step, &room, &Footprints::default(), 0.002, &mut rng);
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
            let mut w = Walker::start(&walk, &room, &Footprints::default(), &mut rng);
            w.pose.x = 0.0;
            w.pose.y = 0.0;
            let h0 = w.pose.heading;
            let mut unwrapped = 0.0f32;
            let mut last = h0;
            for _ in 0..100 {
                w.advance(&step, &room, &Footprints::default(), dt, &mut rng);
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
