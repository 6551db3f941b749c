//! The UR10 arm: its kinematics (standard DH), its links as capsules, and the joint-target
//! generator that drives it (the paper's uniform random targets, rate-limited to the UR10's
//! joint speed limits).
//!
//! Frames: link `i` (1..=6) carries the standard DH frame `i`; link 0 is the fixed base whose
//! frame is the world frame (origin on the floor under the base, z up).

use rand::{RngExt, rngs::StdRng};
use rapier3d::prelude::{Pose, Rotation, Vector};
use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::validate::{check_finite, check_positive, check_range};

/// Number of revolute joints of the UR10.
pub const NUM_JOINTS: usize = 6;

/// Universal Robots' published UR10 standard-DH `d` parameters (m).
pub const UR10_D: [f32; NUM_JOINTS] = [0.1273, 0.0, 0.0, 0.163941, 0.1157, 0.0922];
/// UR10 standard-DH `a` parameters (m).
pub const UR10_A: [f32; NUM_JOINTS] = [0.0, -0.612, -0.5723, 0.0, 0.0, 0.0];
/// UR10 standard-DH `alpha` parameters (rad).
pub const UR10_ALPHA: [f32; NUM_JOINTS] = [
    std::f32::consts::FRAC_PI_2,
    0.0,
    0.0,
    std::f32::consts::FRAC_PI_2,
    -std::f32::consts::FRAC_PI_2,
    0.0,
];
/// UR10 link masses (kg), links 1..=6.
pub const UR10_MASS: [f32; NUM_JOINTS] = [7.1, 12.7, 4.27, 2.0, 2.0, 0.365];

/// The shipped robots `robot.model` names: the built-in UR10 and the URDFs under
/// `env/robots/` (see [`crate::RobotModel`]).
pub const SHIPPED_MODELS: [&str; 2] = ["ur10", "ur5e"];

/// The error of a `robot.model` that names no shipped robot.
pub(crate) fn unknown_model(name: &str) -> ConfigError {
    ConfigError::invalid(
        "robot.model",
        name,
        format!(
            "a shipped robot is one of {} (or give your own with robot.urdf = \"FILE\")",
            SHIPPED_MODELS.join(", ")
        ),
    )
}

/// Names of the links, index 0 = base, for configs and error messages.
pub const LINK_NAMES: [&str; NUM_JOINTS + 1] = [
    "base",
    "shoulder",
    "upper_arm",
    "forearm",
    "wrist_1",
    "wrist_2",
    "wrist_3",
];

/// The arm's configuration: joint target ranges, speed limits and servo gains.
///
/// `Default` is the paper's setup: uniform random joint targets, re-drawn every 2–4 s, inside
/// ranges that keep every link above the floor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotConfig {
    /// Which shipped robot: `"ur10"` (default: the paper's, built in from Universal Robots' DH
    /// table) or `"ur5e"` (from Universal Robots' description, `env/robots/ur5e.urdf`). See
    /// [`crate::RobotModel`].
    pub model: String,
    /// A URDF file of the user's own six-joint arm (path relative to the working directory),
    /// instead of `model`: its chain, collision shapes (as capsules), masses and joint limits
    /// ([`crate::RobotModel`] says what it may hold). The joint ranges and speeds below are
    /// then cut to the file's limits. Default none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub urdf: Option<std::path::PathBuf>,
    /// Lower bound of the random (and of explicit) joint targets (rad). Default: base ±π,
    /// shoulder −130°, elbow −70°, wrists −π.
    pub joint_low: [f32; NUM_JOINTS],
    /// Upper bound of the joint targets (rad). Default: shoulder −50°, elbow +70°, others +π.
    pub joint_high: [f32; NUM_JOINTS],
    /// Maximum joint speeds (rad/s); the commanded target moves no faster. Default: the UR10's
    /// 120°/s for base and shoulder, 180°/s for elbow and wrists.
    pub max_speed: [f32; NUM_JOINTS],
    /// Maximum joint acceleration of the commanded target (rad/s²): it speeds up and brakes at
    /// this rate, and its rate never exceeds the (scaled) speed limits. The dynamic arm's joints
    /// follow it with a lag and can overshoot those limits while catching up (up to 0.69 rad/s
    /// at wrist 1 in the safety loop; `controller.speed_overshoot` in the safety docs).
    /// Default 10.
    pub max_accel: f32,
    /// Time from an [`crate::Action`]'s speed override to the arm (s), >= 0 and shorter than a
    /// sensor period: the robot controller's cycle that a new override waits for (a UR's is
    /// 8 ms). Until then the previous override holds. Rounded to whole physics steps. Default
    /// 0.008.
    pub override_delay: f32,
    /// Shortest time between two random targets (s). Default 2.0.
    pub target_period_min: f32,
    /// Longest time between two random targets (s); each period is uniform in [min, max]. Default 4.0.
    pub target_period_max: f32,
    /// Joint servo stiffness (acceleration-based, 1/s²: scaled by each joint's effective
    /// inertia, see `world.rs`). Default 1e4.
    pub stiffness: f32,
    /// Joint servo damping (acceleration-based, 1/s). Default 200.
    pub damping: f32,
    /// Capsule radius of each link 1..=6 (m). Default 0.075, 0.075, 0.06, 0.045, 0.045, 0.045.
    pub link_radius: [f32; NUM_JOINTS],
    /// Radius of the base cylinder (m). Default 0.095.
    pub base_radius: f32,
    /// Height of the base cylinder standing on the floor (m). Default 0.09.
    pub base_height: f32,
    /// How the arm moves: `"dynamic"` (default) or `"kinematic"`; see [`ArmMode`].
    pub mode: ArmMode,
}

/// How the simulated arm follows its commanded joint trajectory.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ArmMode {
    /// A rapier multibody of six revolute joints whose servos (a spring and a damper on each
    /// joint) track the commanded trajectory (gravity, inertia and the servos' lag included).
    /// Default.
    #[default]
    Dynamic,
    /// The arm follows the rate- and acceleration-limited commanded trajectory exactly, as a
    /// UR10's own controller does to within millimetres: its links are rapier kinematic bodies
    /// posed from the DH forward kinematics once per sensor period (the same colliders, labels
    /// and casters), the joint velocities are the trajectory's. `stiffness` and `damping` are
    /// unused. No rapier multibody is simulated, so a step costs a fraction of a dynamic one.
    Kinematic,
}

impl Default for RobotConfig {
    fn default() -> Self {
        use std::f32::consts::PI;
        let deg = PI / 180.0;
        RobotConfig {
            model: "ur10".into(),
            urdf: None,
            joint_low: [-PI, -130.0 * deg, -70.0 * deg, -PI, -PI, -PI],
            joint_high: [PI, -50.0 * deg, 70.0 * deg, PI, PI, PI],
            max_speed: [
                120.0 * deg,
                120.0 * deg,
                180.0 * deg,
                180.0 * deg,
                180.0 * deg,
                180.0 * deg,
            ],
            max_accel: 10.0,
            override_delay: 0.008,
            target_period_min: 2.0,
            target_period_max: 4.0,
            stiffness: 1.0e4,
            damping: 200.0,
            link_radius: [0.075, 0.075, 0.06, 0.045, 0.045, 0.045],
            base_radius: 0.095,
            base_height: 0.09,
            mode: ArmMode::Dynamic,
        }
    }
}

impl RobotConfig {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !SHIPPED_MODELS.contains(&self.model.as_str()) {
            return Err(unknown_model(&self.model));
        }
        if self.urdf.is_some() && self.model != "ur10" {
            return Err(ConfigError::invalid(
                "robot.urdf",
                &self.urdf,
                format!(
                    "set either robot.model (here {:?}) or robot.urdf, not both",
                    self.model
                ),
            ));
        }
        for j in 0..NUM_JOINTS {
            let (lo, hi) = (self.joint_low[j], self.joint_high[j]);
            check_finite(&format!("robot.joint_low[{j}]"), lo)?;
            check_finite(&format!("robot.joint_high[{j}]"), hi)?;
            if lo > hi {
                return Err(ConfigError::invalid(
                    format!("robot.joint_low[{j}]"),
                    lo,
                    format!("must not exceed robot.joint_high[{j}] = {hi}"),
                ));
            }
            if lo < -2.0 * std::f32::consts::PI || hi > 2.0 * std::f32::consts::PI {
                return Err(ConfigError::invalid(
                    format!("robot.joint_low/high[{j}]"),
                    (lo, hi),
                    "joint ranges must lie within [-2π, 2π] rad (the UR10's travel)",
                ));
            }
            check_positive(&format!("robot.max_speed[{j}]"), self.max_speed[j])?;
            check_range(
                &format!("robot.max_speed[{j}]"),
                self.max_speed[j],
                0.0,
                20.0,
            )?;
            check_positive(&format!("robot.link_radius[{j}]"), self.link_radius[j])?;
            check_range(
                &format!("robot.link_radius[{j}]"),
                self.link_radius[j],
                0.0,
                0.3,
            )?;
        }
        if !(self.override_delay.is_finite() && (0.0..=1.0).contains(&self.override_delay)) {
            return Err(ConfigError::invalid(
                "robot.override_delay",
                self.override_delay,
                "must be in [0, 1] s (and shorter than physics.sensor_period)",
            ));
        }
        check_positive("robot.max_accel", self.max_accel)?;
        check_range("robot.max_accel", self.max_accel, 0.0, 1000.0)?;
        check_positive("robot.target_period_min", self.target_period_min)?;
        check_positive("robot.target_period_max", self.target_period_max)?;
        check_range(
            "robot.target_period_max",
            self.target_period_max,
            0.0,
            3600.0,
        )?;
        if self.target_period_min > self.target_period_max {
            return Err(ConfigError::invalid(
                "robot.target_period_min",
                self.target_period_min,
                "must not exceed robot.target_period_max",
            ));
        }
        // The range the servos were checked in (the `safety` figures use the defaults).
        check_positive("robot.stiffness", self.stiffness)?;
        check_range("robot.stiffness", self.stiffness, 0.0, 1.0e5)?;
        check_positive("robot.damping", self.damping)?;
        check_range("robot.damping", self.damping, 0.0, 2.0e3)?;
        check_positive("robot.base_radius", self.base_radius)?;
        check_range("robot.base_radius", self.base_radius, 0.0, 0.5)?;
        check_positive("robot.base_height", self.base_height)?;
        check_range("robot.base_height", self.base_height, 0.0, 0.12)?;
        Ok(())
    }
}

/// The fixed transform from DH frame `i-1` to frame `i` at joint angle `theta`:
/// `Rz(theta) · Tz(d) · Tx(a) · Rx(alpha)`.
pub fn dh_transform(i: usize, theta: f32) -> Pose {
    let rz = Rotation::from_rotation_z(theta);
    let rx = Rotation::from_rotation_x(UR10_ALPHA[i]);
    let t = rz * Vector::new(UR10_A[i], 0.0, UR10_D[i]);
    Pose::from_parts(t, rz * rx)
}

/// World poses of the DH frames 1..=6 for the given joint angles (forward kinematics).
pub fn forward_kinematics(q: &[f32; NUM_JOINTS]) -> [Pose; NUM_JOINTS] {
    let mut out = [Pose::IDENTITY; NUM_JOINTS];
    let mut acc = Pose::IDENTITY;
    for i in 0..NUM_JOINTS {
        acc *= dh_transform(i, q[i]);
        out[i] = acc;
    }
    out
}

/// A capsule segment of a link, in that link's DH frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkCapsule {
    /// Link index 1..=6 (0 = base).
    pub link: usize,
    /// Segment start, link frame (m).
    pub a: Vector,
    /// Segment end, link frame (m).
    pub b: Vector,
    /// Radius (m).
    pub radius: f32,
}

/// The capsules making up link `i` (1..=6), in its DH frame.
///
/// Link `i` spans from the origin of frame `i-1` to that of frame `i`, first along `z_{i-1}`
/// by `d_i`, then along `x_i` by `a_i`; in frame `i` these points are
/// `(-a, -d·sin α, -d·cos α)`, `(-a, 0, 0)` and the origin. Each non-empty leg is one capsule.
pub fn link_capsules(i: usize, radius: f32) -> Vec<LinkCapsule> {
    let j = i - 1;
    let (a, d, alpha) = (UR10_A[j], UR10_D[j], UR10_ALPHA[j]);
    let prev = Vector::new(-a, -d * alpha.sin(), -d * alpha.cos());
    let knee = Vector::new(-a, 0.0, 0.0);
    let mut out = Vec::new();
    if d.abs() > 0.0 {
        // The shoulder column starts on top of the base cylinder, not on the floor.
        let start = if i == 1 { prev.lerp(knee, 0.6) } else { prev };
        out.push(LinkCapsule {
            link: i,
            a: start,
            b: knee,
            radius,
        });
    }
    if a.abs() > 0.0 {
        out.push(LinkCapsule {
            link: i,
            a: knee,
            b: Vector::ZERO,
            radius,
        });
    }
    out
}

/// The main (longest) segment of link `i`, in its DH frame: where a ring sits.
pub fn link_axis(i: usize) -> (Vector, Vector) {
    let caps = link_capsules(i, 1.0);
    let best = caps
        .iter()
        .max_by(|x, y| (x.b - x.a).length().total_cmp(&(y.b - y.a).length()))
        .copied();
    // Every UR10 link has a non-zero a or d, so there is always one segment.
    let c = best.expect("every UR10 link has a segment");
    (c.a, c.b)
}

/// The joint-target generator: the paper's uniform random targets, or explicit ones, with the
/// commanded target rate-limited to the joint speed limits (scaled by the speed override).
#[derive(Clone, Debug)]
pub struct TargetGenerator {
    /// The goal drawn (or given) last (rad).
    pub goal: [f32; NUM_JOINTS],
    /// The rate-limited target sent to the joint servos (rad).
    pub commanded: [f32; NUM_JOINTS],
    /// The commanded target's rate of change (rad/s).
    pub commanded_rate: [f32; NUM_JOINTS],
    /// Seconds until the next random goal (counted down at `speed_scale` per second).
    pub time_to_next: f32,
    /// The speed override in [0, 1] (1 = full speed): it scales every joint's speed limit and
    /// the random goals' clock. The acceleration limit is not scaled, so a lower override is
    /// reached by braking at `max_accel`, never faster.
    pub speed_scale: f32,
}

impl TargetGenerator {
    /// Starts at rest at `q0` with a first random goal.
    pub fn new(cfg: &RobotConfig, q0: [f32; NUM_JOINTS], rng: &mut StdRng) -> Self {
        let mut g = TargetGenerator {
            goal: q0,
            commanded: q0,
            commanded_rate: [0.0; NUM_JOINTS],
            time_to_next: 0.0,
            speed_scale: 1.0,
        };
        g.draw(cfg, rng);
        g
    }

    /// Draws a new uniform goal and the time until the next one.
    pub fn draw(&mut self, cfg: &RobotConfig, rng: &mut StdRng) {
        for j in 0..NUM_JOINTS {
            self.goal[j] = uniform(rng, cfg.joint_low[j], cfg.joint_high[j]);
        }
        self.time_to_next = uniform(rng, cfg.target_period_min, cfg.target_period_max);
    }

    /// Advances by `dt`: re-draws the goal when its period is over (if `automatic`; the period
    /// runs at `speed_scale`), then moves the commanded target toward the goal along an
    /// acceleration- and speed-limited profile (up to `speed_scale` × the joint's speed limit,
    /// then braking so as to stop on the goal). A lower `speed_scale` than the current speed is
    /// reached by braking at `max_accel`.
    pub fn advance(&mut self, cfg: &RobotConfig, dt: f32, automatic: bool, rng: &mut StdRng) {
        if automatic {
            self.time_to_next -= dt * self.speed_scale;
            if self.time_to_next <= 0.0 {
                self.draw(cfg, rng);
            }
        }
        let a = cfg.max_accel;
        for j in 0..NUM_JOINTS {
            let err = self.goal[j] - self.commanded[j];
            let brake = braking_rate(err.abs(), a, dt);
            let cap = cfg.max_speed[j] * self.speed_scale;
            let wanted = err.signum() * brake.min(cap);
            let v = self.commanded_rate[j];
            let v_new = wanted.clamp(v - a * dt, v + a * dt);
            // Land exactly on the goal when this step would reach it (judged on the rounded
            // sum, so rounding cannot step past it) and both the landing rate and the stop
            // after it are within the acceleration limit. A goal too close to stop for (one
            // just re-drawn ahead of a moving joint) is passed and come back to.
            let next = self.commanded[j] + v_new * dt;
            let land = err / dt;
            if (self.goal[j] - next) * err <= 0.0
                && (land - v).abs() <= a * dt
                && land.abs() <= a * dt
            {
                self.commanded[j] = self.goal[j];
                self.commanded_rate[j] = land;
                continue;
            }
            self.commanded[j] = next;
            self.commanded_rate[j] = v_new;
        }
    }
}

/// The fastest rate (rad/s) from which the stepped profile — the position advanced by each
/// step's new rate, the rate changed by at most `accel · dt` a step — can still come to rest
/// exactly `dist` (rad, ≥ 0) ahead. At rate `(n + f)·a·dt` the hardest stop covers
/// `a dt² (n + 1)(n/2 + f)` including the step about to be taken, so the answer is
/// `(n/2 + E/(n + 1))·a·dt` for `E = dist / (a dt²)` and the largest whole `n` with
/// `n (n + 1) < 2E`: the continuous `√(2 a dist)` on the lattice of reachable rates. The
/// continuous curve brakes too late, and the last step then had to stop up to 13× harder
/// than `accel` allows.
fn braking_rate(dist: f32, accel: f32, dt: f32) -> f32 {
    let e = dist / (accel * dt * dt);
    let mut n = (0.5 * ((1.0 + 8.0 * e).sqrt() - 1.0)).floor().max(0.0);
    // The float root can land one above the integer bound.
    if n > 0.0 && n * (n + 1.0) >= 2.0 * e {
        n -= 1.0;
    }
    (0.5 * n + e / (n + 1.0)) * accel * dt
}

/// A uniform draw in `[lo, hi]` that tolerates `lo == hi`.
pub(crate) fn uniform(rng: &mut StdRng, lo: f32, hi: f32) -> f32 {
    if hi > lo {
        rng.random_range(lo..=hi)
    } else {
        lo
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forward_kinematics_matches_ur10_home_geometry() {
        // Arm straight up (shoulder -90°): the flange sits above the base at the sum of
        // the link lengths and d1, offset sideways by d4 + d6 and forward by d5.
        let q = [
            0.0,
            -std::f32::consts::FRAC_PI_2,
            0.0,
            -std::f32::consts::FRAC_PI_2,
            0.0,
            0.0,
        ];
        let f = forward_kinematics(&q);
        let elbow = f[1].translation;
        assert!(
            (elbow.z - (0.1273 + 0.612)).abs() < 1e-5,
            "elbow height {}",
            elbow.z
        );
        let wrist = f[2].translation;
        assert!(
            (wrist.z - (0.1273 + 0.612 + 0.5723)).abs() < 1e-5,
            "wrist height {}",
            wrist.z
        );
        // All DH-zero: the arm lies horizontal along -x, total reach 1.1843 m.
        let f0 = forward_kinematics(&[0.0; 6]);
        assert!((f0[2].translation.x + 1.1843).abs() < 1e-5);
        assert!((f0[2].translation.z - 0.1273).abs() < 1e-5);
    }

    #[test]
    fn link_capsules_connect_consecutive_frames() {
        let q = [0.3, -1.0, 0.7, 0.2, -0.4, 0.9];
        let f = forward_kinematics(&q);
        for i in 2..=6 {
            let caps = link_capsules(i, 0.05);
            let first = caps.first().unwrap();
            let last = caps.last().unwrap();
            // The capsule chain of link i runs from the origin of frame i-1 to that of frame i.
            let start_world = f[i - 1] * first.a;
            let end_world = f[i - 1] * last.b;
            assert!(
                (start_world - f[i - 2].translation).length() < 1e-5,
                "link {i} start"
            );
            assert!(
                (end_world - f[i - 1].translation).length() < 1e-5,
                "link {i} end"
            );
        }
    }

    #[test]
    fn rate_limit_respects_speed() {
        let cfg = RobotConfig::default();
        let mut rng = <StdRng as rand::SeedableRng>::seed_from_u64(1);
        let mut g = TargetGenerator::new(&cfg, [0.0; 6], &mut rng);
        g.goal = [3.0, -1.0, 1.0, -3.0, 3.0, -3.0];
        for _ in 0..10 {
            let before = g.commanded;
            g.advance(&cfg, 0.002, false, &mut rng);
            for ((now, was), max) in g.commanded.iter().zip(before).zip(cfg.max_speed) {
                assert!((now - was).abs() <= max * 0.002 + 1e-6);
            }
        }
        assert!(g.commanded[0] > 0.0 && g.commanded[3] < 0.0);
    }

    #[test]
    fn speed_override_caps_the_rate_and_brakes_at_the_acceleration_limit() {
        let cfg = RobotConfig::default();
        let mut rng = <StdRng as rand::SeedableRng>::seed_from_u64(1);
        let mut g = TargetGenerator::new(&cfg, [0.0; 6], &mut rng);
        g.goal = [3.0, -2.0, 3.0, -3.0, 3.0, -3.0];
        // At 0.5 every joint cruises at half its limit.
        g.speed_scale = 0.5;
        for _ in 0..300 {
            g.advance(&cfg, 0.002, false, &mut rng);
        }
        for j in 0..6 {
            let want = 0.5 * cfg.max_speed[j];
            assert!((g.commanded_rate[j].abs() - want).abs() < 1e-4, "joint {j}");
        }
        // A stop brakes by exactly max_accel * dt per step, then holds.
        g.speed_scale = 0.0;
        let mut steps = 0;
        while g.commanded_rate.iter().any(|v| *v != 0.0) {
            let before = g.commanded_rate;
            g.advance(&cfg, 0.002, false, &mut rng);
            for (j, (b, a)) in before.iter().zip(&g.commanded_rate).enumerate() {
                let dv = (b - a).abs();
                assert!(dv <= cfg.max_accel * 0.002 + 1e-5, "joint {j}: {dv}");
            }
            steps += 1;
        }
        // The fastest joint (0.5 · π rad/s) needs π/2 / 10 s = 0.157 s: 79 steps of 2 ms.
        assert_eq!(steps, 79);
        let held = g.commanded;
        g.advance(&cfg, 0.5, false, &mut rng);
        assert_eq!(g.commanded, held);
        // The random goals' clock runs at the override: a stopped arm draws no new goal.
        let goal = g.goal;
        g.time_to_next = 0.1;
        g.advance(&cfg, 1.0, true, &mut rng);
        assert_eq!(g.goal, goal);
        g.speed_scale = 0.5;
        g.advance(&cfg, 0.1, true, &mut rng);
        assert!((g.time_to_next - 0.05).abs() < 1e-6);
    }

    #[test]
    fn validate_names_the_field() {
        let mut cfg = RobotConfig::default();
        cfg.max_speed[2] = f32::NAN;
        let e = cfg.validate().unwrap_err().to_string();
        assert!(e.contains("robot.max_speed[2]"), "{e}");
        let mut cfg = RobotConfig::default();
        cfg.joint_low[1] = 0.0;
        cfg.joint_high[1] = -1.0;
        assert!(
            cfg.validate()
                .unwrap_err()
                .to_string()
                .contains("robot.joint_low[1]")
        );
    }

    #[test]
    fn the_commanded_profile_keeps_to_max_accel_and_lands_on_its_goals() {
        // Random goals for 10⁵ steps of 2 ms and of 10 ms: no joint's rate ever changes by
        // more than max_accel·dt in a step, nor exceeds its speed limit. (The profile before
        // the stepped braking curve fails this at 13.0× max_accel; over 5·10⁵ steps of 2 ms,
        // 3,787 of its 3·10⁶ joint-steps broke the limit, all on the step that landed on a
        // goal.)
        let cfg = RobotConfig::default();
        let a = cfg.max_accel;
        for dt in [0.002, 0.01] {
            let mut rng = <StdRng as rand::SeedableRng>::seed_from_u64(3);
            let mut g = TargetGenerator::new(&cfg, [0.0; 6], &mut rng);
            let (mut worst, mut landed) = (0.0f32, 0);
            for _ in 0..100_000 {
                let (goal, rate) = (g.goal, g.commanded_rate);
                g.advance(&cfg, dt, true, &mut rng);
                for j in 0..6 {
                    let now = g.commanded_rate[j];
                    worst = worst.max((now - rate[j]).abs() / (a * dt));
                    assert!(now.abs() <= cfg.max_speed[j] * 1.000_01);
                    let same_goal = goal[j] == g.goal[j];
                    landed += (same_goal && g.commanded[j] == goal[j] && rate[j] != 0.0) as usize;
                }
            }
            assert!(worst <= 1.000_01, "dt {dt}: {worst} × max_accel");
            assert!(landed > 500, "dt {dt}: only {landed} landings");
        }
        // From rest, a goal anywhere from 10 µrad to 0.84 rad away is reached without passing
        // it by more than float rounding (measured: at most 0.24 µrad) and held exactly. The
        // continuous curve `√(2 a |err|)` brakes too late by `v dt / 2`: with the landing held
        // to max_accel as here, it passed these goals by up to 10.5 mrad.
        let mut worst_pass = 0.0f32;
        for dt in [0.002, 0.01] {
            for k in 0..120 {
                let dist = 1e-5 * 1.1f32.powi(k);
                let mut rng = <StdRng as rand::SeedableRng>::seed_from_u64(1);
                let mut g = TargetGenerator::new(&cfg, [0.0; 6], &mut rng);
                g.goal = [dist, 0.0, 0.0, 0.0, 0.0, 0.0];
                for step in 0.. {
                    let before = g.commanded_rate[0];
                    g.advance(&cfg, dt, false, &mut rng);
                    assert!((g.commanded_rate[0] - before).abs() <= a * dt * 1.000_01);
                    worst_pass = worst_pass.max(g.commanded[0] - dist);
                    if g.commanded[0] == dist && g.commanded_rate[0] == 0.0 {
                        break;
                    }
                    assert!(step < 10_000, "dt {dt}: never came to rest {dist} rad away");
                }
            }
        }
        assert!(worst_pass < 1e-6, "passed a goal by {worst_pass} rad");
        // A goal 1 mrad ahead of a joint at full speed cannot be stopped on: the
        // joint passes it, brakes at max_accel, comes back and rests exactly on it.
        let dt = 0.002;
        let mut rng = <StdRng as rand::SeedableRng>::seed_from_u64(1);
        let mut g = TargetGenerator::new(&cfg, [0.0; 6], &mut rng);
        g.commanded_rate[0] = cfg.max_speed[0];
        g.goal = [0.001, 0.0, 0.0, 0.0, 0.0, 0.0];
        let mut furthest = 0.0f32;
        let mut steps = 0;
        while g.commanded[0] != g.goal[0] || g.commanded_rate[0] != 0.0 {
            let before = g.commanded_rate[0];
            g.advance(&cfg, dt, false, &mut rng);
            assert!((g.commanded_rate[0] - before).abs() <= cfg.max_accel * dt * 1.000_01);
            furthest = furthest.max(g.commanded[0]);
            steps += 1;
            assert!(steps < 1000, "never came to rest on the goal");
        }
        // Braking from 2π/3 rad/s at 10 rad/s² in steps of 2 ms takes v²/2a − v·dt/2 =
        // 0.2172 rad.
        let v = cfg.max_speed[0];
        let stop = v * v / (2.0 * cfg.max_accel) - 0.5 * v * dt;
        assert!(
            (furthest - stop).abs() < 1e-4,
            "went {furthest} rad, not {stop}"
        );
        g.advance(&cfg, dt, false, &mut rng);
        assert_eq!((g.commanded[0], g.commanded_rate[0]), (0.001, 0.0));
    }
}
