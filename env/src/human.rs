//! The human: a vertical capsule on a random-turn walk, kept inside a square workspace around
//! the robot and out of a keep-out disc around the base axis.
//!
//! The walk is a heading random walk (Brownian turn rate) with an Ornstein–Uhlenbeck speed,
//! integrated at the physics rate. At the workspace edge the velocity component pointing out is
//! reflected; at the keep-out disc the radial component pointing in is reflected (the MuJoCo
//! anchor's rule), so the person turns back smoothly and never enters either region.

use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::config::{check_finite, check_positive, check_range};
use crate::error::ConfigError;
use crate::robot::uniform;

/// The human's shape and walk statistics.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HumanConfig {
    /// Capsule radius (m). Default 0.2.
    pub radius: f32,
    /// Capsule height, floor to top (m). Default 1.75.
    pub height: f32,
    /// Mean walking speed (m/s). Default 1.0.
    pub speed_mean: f32,
    /// Stationary standard deviation of the speed (m/s). Default 0.25.
    pub speed_std: f32,
    /// Correlation time of the speed process (s). Default 2.0.
    pub speed_tau: f32,
    /// Speed never leaves [speed_min, speed_max] (m/s). Default 0.5.
    pub speed_min: f32,
    /// Default 1.5.
    pub speed_max: f32,
    /// Heading random-walk intensity (rad/√s): the heading's standard deviation after 1 s. Default 1.0.
    pub turn_sigma: f32,
    /// Half side of the square workspace centred on the base (m): |x|, |y| ≤ this. Default 2.0.
    pub workspace_half: f32,
    /// Radius of the keep-out disc around the base axis that the person's centre never enters (m). Default 0.6.
    pub keep_out: f32,
}

impl Default for HumanConfig {
    fn default() -> Self {
        HumanConfig {
            radius: 0.2,
            height: 1.75,
            speed_mean: 1.0,
            speed_std: 0.25,
            speed_tau: 2.0,
            speed_min: 0.5,
            speed_max: 1.5,
            turn_sigma: 1.0,
            workspace_half: 2.0,
            keep_out: 0.6,
        }
    }
}

impl HumanConfig {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_positive("human.radius", self.radius)?;
        check_range("human.radius", self.radius, 0.0, 1.0)?;
        check_positive("human.height", self.height)?;
        check_range("human.height", self.height, 0.0, 3.0)?;
        if self.height < 2.0 * self.radius {
            return Err(ConfigError::invalid(
                "human.height",
                self.height,
                "must be at least twice human.radius",
            ));
        }
        check_range("human.speed_mean", self.speed_mean, 0.0, 3.0)?;
        check_range("human.speed_std", self.speed_std, 0.0, 3.0)?;
        if self.speed_std < 0.0 {
            return Err(ConfigError::invalid(
                "human.speed_std",
                self.speed_std,
                "must be >= 0",
            ));
        }
        check_positive("human.speed_tau", self.speed_tau)?;
        check_range("human.speed_tau", self.speed_tau, 0.0, 3600.0)?;
        check_finite("human.speed_min", self.speed_min)?;
        check_finite("human.speed_max", self.speed_max)?;
        if self.speed_min < 0.0 || self.speed_min > self.speed_max {
            return Err(ConfigError::invalid(
                "human.speed_min",
                self.speed_min,
                "must satisfy 0 <= speed_min <= speed_max",
            ));
        }
        if self.speed_max > 3.0 {
            return Err(ConfigError::invalid(
                "human.speed_max",
                self.speed_max,
                "a walk above 3 m/s is not a walk",
            ));
        }
        check_range("human.turn_sigma", self.turn_sigma, 0.0, 100.0)?;
        if self.turn_sigma < 0.0 {
            return Err(ConfigError::invalid(
                "human.turn_sigma",
                self.turn_sigma,
                "must be >= 0",
            ));
        }
        check_positive("human.workspace_half", self.workspace_half)?;
        check_range("human.workspace_half", self.workspace_half, 0.0, 50.0)?;
        check_finite("human.keep_out", self.keep_out)?;
        if self.keep_out < 0.0 {
            return Err(ConfigError::invalid(
                "human.keep_out",
                self.keep_out,
                "must be >= 0",
            ));
        }
        // The walk needs room: an annulus between the keep-out disc and the square that fits the body.
        if self.workspace_half < self.keep_out + 2.0 * self.radius {
            return Err(ConfigError::invalid(
                "human.workspace_half",
                self.workspace_half,
                format!(
                    "the workspace is smaller than the human: it must exceed keep_out + 2·radius = {}",
                    self.keep_out + 2.0 * self.radius
                ),
            ));
        }
        Ok(())
    }

    /// Whether a floor point is a legal centre for the person.
    pub fn contains(&self, x: f32, y: f32) -> bool {
        x.abs() <= self.workspace_half
            && y.abs() <= self.workspace_half
            && x.hypot(y) >= self.keep_out
    }
}

/// The human's ground-truth floor pose, in the world frame (the paper's ^World T_Human, z dropped).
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
pub struct Walk {
    /// Current pose.
    pub pose: HumanPose,
    /// Current speed (m/s).
    pub speed: f32,
}

impl Walk {
    /// A random legal start: uniform in the workspace annulus, random heading, mean speed.
    pub fn start(cfg: &HumanConfig, rng: &mut StdRng) -> Self {
        let h = cfg.workspace_half;
        let (mut x, mut y) = (h, h);
        // Rejection sampling; validate() guarantees the legal region is not empty, and the
        // square's corners are always legal, so fall back there.
        for _ in 0..1000 {
            x = uniform(rng, -h, h);
            y = uniform(rng, -h, h);
            if cfg.contains(x, y) {
                break;
            }
        }
        if !cfg.contains(x, y) {
            (x, y) = (h, h);
        }
        let heading = uniform(rng, -std::f32::consts::PI, std::f32::consts::PI);
        let speed = cfg.speed_mean.clamp(cfg.speed_min, cfg.speed_max);
        let pose = HumanPose {
            x,
            y,
            heading,
            vx: speed * heading.cos(),
            vy: speed * heading.sin(),
        };
        Walk { pose, speed }
    }

    /// Advances the walk by `dt` seconds.
    pub fn advance(&mut self, cfg: &HumanConfig, dt: f32, rng: &mut StdRng) {
        let n1: f32 = StandardNormal.sample(rng);
        let n2: f32 = StandardNormal.sample(rng);
        let mut heading = self.pose.heading + cfg.turn_sigma * dt.sqrt() * n1;
        // Exact OU discretisation keeps the speed's stationary law whatever dt is.
        let decay = (-dt / cfg.speed_tau).exp();
        let speed = cfg.speed_mean
            + (self.speed - cfg.speed_mean) * decay
            + cfg.speed_std * (1.0 - decay * decay).sqrt() * n2;
        self.speed = speed.clamp(cfg.speed_min, cfg.speed_max);
        let (mut vx, mut vy) = (self.speed * heading.cos(), self.speed * heading.sin());
        let (nx, ny) = (self.pose.x + vx * dt, self.pose.y + vy * dt);
        let h = cfg.workspace_half;
        if nx.abs() > h && nx * vx > 0.0 {
            vx = -vx;
        }
        if ny.abs() > h && ny * vy > 0.0 {
            vy = -vy;
        }
        let r = nx.hypot(ny);
        if r < cfg.keep_out && r > 0.0 {
            let (ux, uy) = (nx / r, ny / r);
            let vr = vx * ux + vy * uy;
            if vr < 0.0 {
                vx -= 2.0 * vr * ux;
                vy -= 2.0 * vr * uy;
            }
        }
        heading = vy.atan2(vx);
        let (mut x, mut y) = (self.pose.x + vx * dt, self.pose.y + vy * dt);
        // A reflected step can still graze a boundary (corner of square and disc): project back.
        x = x.clamp(-h, h);
        y = y.clamp(-h, h);
        let r = x.hypot(y);
        if r < cfg.keep_out {
            let s = if r > 0.0 { cfg.keep_out / r } else { 1.0 };
            if r > 0.0 {
                x *= s;
                y *= s;
            } else {
                x = cfg.keep_out;
            }
        }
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
    fn walk_stays_in_workspace_and_out_of_keep_out() {
        let cfg = HumanConfig::default();
        let mut rng = StdRng::seed_from_u64(7);
        let mut w = Walk::start(&cfg, &mut rng);
        let mut speed_sum = 0.0f64;
        let n = 200_000;
        for _ in 0..n {
            w.advance(&cfg, 0.002, &mut rng);
            assert!(
                cfg.contains(w.pose.x, w.pose.y),
                "left the workspace: {:?}",
                w.pose
            );
            speed_sum += w.speed as f64;
        }
        let mean = speed_sum / n as f64;
        assert!((mean - 1.0).abs() < 0.1, "mean speed {mean}");
    }

    #[test]
    fn workspace_smaller_than_human_is_rejected() {
        let cfg = HumanConfig {
            workspace_half: 0.5,
            ..HumanConfig::default()
        };
        let e = cfg.validate().unwrap_err().to_string();
        assert!(
            e.contains("human.workspace_half") && e.contains("smaller than the human"),
            "{e}"
        );
    }
}
