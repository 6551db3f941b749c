//! [`SsmController`]: the speed-and-separation controller. Each frame it takes the robot's own
//! state (the [`Observation`]'s joint angles and speeds) and what the chosen eyes report about
//! the person (a [`Sight`]: an estimate with covariance, "nobody seen", or "unknown") and
//! returns the speed override for the next frame. It never sees ground truth: the oracle's
//! truth reaches it only as the oracle eyes' [`Sight`].
//!
//! The rule, with `S_p` from [`insideout_track::ssm`] and a look-ahead of one reaction time
//! `T_r` (the next decision acts that much later, while the person and the arm keep closing):
//! a speed override `s` is *safe* when, at every link capsule, after closing for `T_r` at the
//! person's `v_h` and the arm's worst approach speed under it, the capsule's separation still
//! exceeds the worst `S_p` of joint speeds the arm can have under it
//! ([`SsmController::speed_bounds`]: by default what it can reach from its measured joint
//! speeds within the look-ahead, [`SpeedBound::Reachable`]; or every joint at `s × max_speed`
//! plus its overshoot, or that reach if more, turned toward the person at that capsule,
//! [`SpeedBound::Cap`]). The
//! controller commands the largest safe scale: full speed when 1 is safe, a reduced speed
//! below that; a **protective stop** when even stopping from the arm's *current* joint
//! speeds is not safe any more, or no scale above `min_scale` is; and it **resumes** (or
//! raises the speed) only once the scale is safe with `resume_margin` metres to spare.

use insideout_env::{Body, NUM_JOINTS, Observation, RobotConfig, RobotModel, Room};
use insideout_track::Estimate;
use insideout_track::ssm::{Approach, ArmModel, Levers, SpeedBounds, SsmConfig, SsmTerms};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// What the eyes report about the person this frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sight {
    /// An estimate of the person's floor state: mean and covariance of (x, y, vx, vy).
    Person(Estimate),
    /// The eyes see nobody and believe nobody is there (a detector without memory between
    /// its detections): full speed.
    Nobody,
    /// No sensing at all: the blind cell's fixed speed.
    Unknown,
    /// The eyes failed this frame: an error, or an estimate that is not finite. The safe
    /// state is a protective stop, held until the eyes see again and the usual margin allows
    /// a restart.
    Fault,
}

impl Sight {
    /// Whether the eyes failed: [`Sight::Fault`], or an estimate that is not finite (a
    /// failure, not a far-away person).
    pub fn is_fault(&self) -> bool {
        match self {
            Sight::Fault => true,
            Sight::Person(est) => !est.is_finite(),
            Sight::Nobody | Sight::Unknown => false,
        }
    }
}

/// The controller's settings beyond the SSM terms.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerConfig {
    /// The person's shape the controller assumes around an estimated floor point (m).
    /// Default radius 0.25, height 2.0: the broadest body of the trackers' prior (0.15–0.25 m)
    /// and a tall adult, since a deployed cell is not told who walks in.
    pub person: Body,
    /// Extra separation (m), >= 0, before a protective stop is released or the speed raised
    /// again: the hysteresis that keeps the arm from chattering between speeds. Default 0.10.
    pub resume_margin: f32,
    /// Smallest speed scale the arm moves at, in [0, 1): a safe scale below it is a stop.
    /// Default 0.05.
    pub min_scale: f32,
    /// How far above the speed override's cap (`scale × max_speed`) each joint can be running
    /// by the next decision (rad/s, >= 0, base to wrist 3): the servos' tracking error while
    /// the arm speeds up, and the old override's last moments before a new one arrives. A
    /// scale is judged at its cap plus this ([`SpeedBound::Reachable`]: and a joint already
    /// beyond the caps at its speed now plus this). Default `[0.40, 0.25, 0.65, 0.75, 0.30,
    /// 0.20]`: the worst excess the dynamic arm showed in 40 oracle episodes (reset seeds
    /// 0–39, none a held-out episode), with the 8 ms override delay (0.35, 0.16, 0.45, 0.60,
    /// 0.24, 0.14 rad/s) and without it (0.23, 0.20, 0.43, 0.69, 0.29, 0.17), rounded up;
    /// the elbow's and wrist 1's raised to what random overrides (a cut while the joint still
    /// accelerates) showed over the 40 ms look-ahead in `tests/speed_bound.rs`, which asserts
    /// every speed of its 20 000 states inside the bound (at 0.50 and 0.70 it saw them
    /// exceeded by 0.10 and 0.02 rad/s). Without it the oracle violated `S_p` where the wrist
    /// overshot its cap by up to 0.69 rad/s.
    pub speed_overshoot: [f32; NUM_JOINTS],
    /// Which bound on the arm's joint speeds over the look-ahead a scale is judged at
    /// ([`SpeedBound`]). Default [`SpeedBound::Reachable`]: measured sound as the cap bound is
    /// (`tests/speed_bound.rs`), and with `--faults` on seeds 1, 2 and 9137 0 violating frames
    /// and 0 contacts for every eyes and every fault, the oracle's productivity 62.4 % of the
    /// unsupervised arm's on seed 1 (44.2 % with the cap bound) and `ray_pf`'s 85.6 % of the
    /// oracle's (79.5 %). (It had scored 1 violating frame under the dark ring before the
    /// elbow's and wrist 1's overshoot were raised to where the bound is sound.)
    pub speed_bound: SpeedBound,
    /// The most each joint's actual speed can change per second (rad/s², >= the env's
    /// `robot.max_accel`, base to wrist 3), for [`SpeedBound::Reachable`]. The commanded
    /// trajectory changes its rate by at most `robot.max_accel` (10), but the dynamic arm's
    /// joints are coupled springs on it, and a joint's speed changes faster while the links
    /// before it accelerate or its servo catches up. Default `[22, 19, 43, 56, 38, 32]`: the
    /// dynamic arm's worst `|qd(t + u) − qd(t)| / u` over spans `u` of 10–40 ms, sampled
    /// every 10 ms from 20 000 random states under random overrides, was `[20.4, 17.0, 39.2,
    /// 50.9, 34.1, 28.9]` (`tests/speed_bound.rs`, which asserts every speed it saw inside
    /// the bound), rounded up by about 10 %. The kinematic arm keeps to `robot.max_accel`.
    pub accel_bound: [f32; NUM_JOINTS],
}

/// How [`SsmController`] bounds each joint's speed over the look-ahead (from the decision's
/// joint-state sample to one reaction time `T_r` after the decision) when it judges a scale.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpeedBound {
    /// Every joint at the scale's cap plus its overshoot (`scale × max_speed +
    /// speed_overshoot`), or at the fastest it can run before the cut takes hold (the larger
    /// end of [`SpeedBound::Reachable`]'s interval) if more, turning toward the person: it
    /// holds `Reachable`'s interval whatever the arm does now, and is the most conservative.
    Cap,
    /// What the arm can reach from its measured speeds `qd` (the [`Observation`]'s joint
    /// velocities, sampled at `joints_time`): within the look-ahead `t` (the sample's age plus
    /// `T_r`), joint `j` runs inside `[qd_j − a_j t, qd_j + a_j t]` (`a_j` =
    /// [`ControllerConfig::accel_bound`]), and inside the new cap `±(scale × max_speed_j +
    /// speed_overshoot_j)` except while the previous override still holds (the age, the
    /// override's way to the arm and the stop model's delay): until then it may keep on
    /// toward the previous cap, by `a_j` times that time at most. `v_r` takes each joint at
    /// the end of its interval that closes on the person, `S_s` the faster end. Default.
    #[default]
    Reachable,
}

impl SpeedBound {
    /// The bound's name in config files and reports.
    pub fn name(self) -> &'static str {
        match self {
            SpeedBound::Cap => "cap",
            SpeedBound::Reachable => "reachable",
        }
    }
}

impl Default for ControllerConfig {
    fn default() -> Self {
        ControllerConfig {
            person: Body {
                radius: 0.25,
                height: 2.0,
            },
            resume_margin: 0.10,
            min_scale: 0.05,
            speed_overshoot: [0.40, 0.25, 0.65, 0.75, 0.30, 0.20],
            speed_bound: SpeedBound::Reachable,
            accel_bound: [22.0, 19.0, 43.0, 56.0, 38.0, 32.0],
        }
    }
}

impl ControllerConfig {
    /// Checks the fields; errors name them under `controller`.
    pub fn validate(&self) -> Result<()> {
        self.person.validate("controller.person")?;
        if !(self.resume_margin.is_finite() && (0.0..=2.0).contains(&self.resume_margin)) {
            return Err(Error::invalid(
                "controller.resume_margin",
                format!("must be in [0, 2] m, got {}", self.resume_margin),
            ));
        }
        if !(self.min_scale.is_finite() && (0.0..1.0).contains(&self.min_scale)) {
            return Err(Error::invalid(
                "controller.min_scale",
                format!("must be in [0, 1), got {}", self.min_scale),
            ));
        }
        for (j, v) in self.speed_overshoot.iter().enumerate() {
            if !(v.is_finite() && (0.0..=5.0).contains(v)) {
                return Err(Error::invalid(
                    format!("controller.speed_overshoot[{j}]"),
                    format!("must be in [0, 5] rad/s, got {v}"),
                ));
            }
        }
        for (j, a) in self.accel_bound.iter().enumerate() {
            if !(a.is_finite() && *a > 0.0 && *a <= 1000.0) {
                return Err(Error::invalid(
                    format!("controller.accel_bound[{j}]"),
                    format!("must be in (0, 1000] rad/s², got {a}"),
                ));
            }
        }
        Ok(())
    }
}

/// What the controller is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Full speed (scale 1).
    Full,
    /// A reduced speed (0 < scale < 1).
    Reduced,
    /// Stopped (scale 0): a protective stop, or no speed is safe.
    Stopped,
}

/// Why the controller chose this frame's scale, for the per-frame log.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reason {
    /// Full speed is safe (or the eyes see nobody).
    Clear,
    /// A reduced speed: the largest scale that keeps every capsule clear of `S_p`.
    Slowed,
    /// No sensing: the blind cell's fixed speed.
    Blind,
    /// A protective stop: stopping from the arm's current speed was no longer safe.
    ProtectiveStop,
    /// Stopped or held: no scale above `min_scale` is safe (with the resume margin, for a
    /// restart).
    NoSafeScale,
    /// The eyes failed (an error, or a non-finite estimate): the safe state.
    Fault,
}

impl Reason {
    /// The reason's name in logs and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Reason::Clear => "clear",
            Reason::Slowed => "slowed",
            Reason::Blind => "blind",
            Reason::ProtectiveStop => "protective_stop",
            Reason::NoSafeScale => "no_safe_scale",
            Reason::Fault => "fault",
        }
    }
}

/// One frame's decision and what it was based on (the eyes' view, not the truth).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Decision {
    /// The speed override for the next frame, in [0, 1].
    pub scale: f32,
    /// Full, reduced or stopped.
    pub mode: Mode,
    /// Whether this frame's stop was triggered because stopping from the arm's current speed
    /// was no longer safe (a protective stop, not merely "no speed is safe").
    pub protective: bool,
    /// The separation the eyes imply (m; `None` without an estimate).
    pub separation: Option<f32>,
    /// The protective distance the eyes imply for the arm's current joint speeds, carried over
    /// to the nearest capsule (`separation` minus the least margin over the capsules; m).
    pub protective_distance: Option<f32>,
    /// Why this scale.
    pub reason: Reason,
    /// Every `S_p` term at the binding capsule (the least margin) for the arm's current joint
    /// speeds, as the eyes see the person (`None` without an estimate).
    pub terms: Option<SsmTerms>,
    /// The binding capsule's link (1..=6; `None` without an estimate).
    pub link: Option<usize>,
}

/// What [`SsmController::assess`] finds for one person or obstacle estimate.
struct Assessed {
    target: f32,
    raise: f32,
    protective: bool,
    separation: Option<f32>,
    protective_distance: Option<f32>,
    terms: Option<SsmTerms>,
    link: Option<usize>,
}

impl Assessed {
    /// No estimate: the scales given, nothing to measure.
    fn without_estimate(target: f32, protective: bool) -> Self {
        Assessed {
            target,
            raise: target,
            protective,
            separation: None,
            protective_distance: None,
            terms: None,
            link: None,
        }
    }
}

/// The speed-and-separation controller of one arm. See the module docs for the rule.
#[derive(Clone, Debug)]
pub struct SsmController {
    ssm: SsmConfig,
    cfg: ControllerConfig,
    arm: ArmModel,
    max_speed: [f32; NUM_JOINTS],
    /// The arm's `override_delay` (s): a new scale waits this long before the joints slow.
    override_delay: f32,
    blind_scale: f32,
    scale: f32,
}

/// Bisection steps for the largest safe scale (2⁻¹⁶ of full speed).
const BISECT: usize = 16;

impl SsmController {
    /// A controller for the arm of `robot` in the fenced `room` (for the blind speed), with
    /// the SSM terms `ssm`.
    pub fn new(
        ssm: &SsmConfig,
        cfg: &ControllerConfig,
        robot: &RobotConfig,
        room: &Room,
    ) -> Result<SsmController> {
        ssm.validate().map_err(|e| {
            Error::invalid(format!("ssm.{}", e.field().unwrap_or("")), e.to_string())
        })?;
        cfg.validate()?;
        // The speeds the env commands: the config's, cut to a URDF's limits.
        let model = RobotModel::from_config(robot)?;
        let robot = &model.limit(robot)?;
        let mut c = SsmController {
            ssm: ssm.clone(),
            cfg: *cfg,
            arm: ArmModel::of(model),
            max_speed: robot.max_speed,
            override_delay: robot.override_delay,
            blind_scale: 0.0,
            scale: 0.0,
        };
        c.blind_scale = c.compute_blind_scale(room);
        Ok(c)
    }

    /// The arm model the separation is measured on.
    pub fn arm(&self) -> &ArmModel {
        &self.arm
    }

    /// The fixed speed scale of a blind cell: the largest at which `S_p` holds wherever the
    /// person may stand in `room` (closer than the keep-out disc allows the arm's reach, the
    /// separation can be 0, and then no speed is safe: 0).
    pub fn blind_scale(&self) -> f32 {
        self.blind_scale
    }

    /// Back to the start of an episode: the arm is taken as stopped until a first decision.
    pub fn reset(&mut self) {
        self.scale = 0.0;
    }

    /// The speed override for the next frame, from the robot's own state in `robot` (joint
    /// angles and speeds; its readings are not used here) and what the eyes report.
    pub fn decide(&mut self, robot: &Observation, sight: &Sight) -> Decision {
        self.decide_with_obstacles(robot, sight, &[])
    }

    /// [`SsmController::decide`], with `obstacles` besides the person: foreground returns the
    /// eyes could not account for (each a floor point with its spread), every one kept clear of
    /// as a person standing there would be. The most restrictive of them all binds.
    pub fn decide_with_obstacles(
        &mut self,
        robot: &Observation,
        sight: &Sight,
        obstacles: &[Estimate],
    ) -> Decision {
        let fault = sight.is_fault();
        let mut a = match sight {
            Sight::Nobody => Assessed::without_estimate(1.0, false),
            Sight::Unknown => Assessed::without_estimate(self.blind_scale, false),
            Sight::Person(est) if !fault => self.assess(robot, est),
            Sight::Person(_) | Sight::Fault => Assessed::without_estimate(0.0, self.scale > 0.0),
        };
        for o in obstacles {
            let b = self.assess(robot, o);
            a.target = f32::min(a.target, b.target);
            a.raise = f32::min(a.raise, b.raise);
            a.protective |= b.protective;
            if b.separation < a.separation.or(Some(f32::INFINITY)) {
                a.separation = b.separation;
                a.protective_distance = b.protective_distance;
                a.terms = b.terms;
                a.link = b.link;
            }
        }
        let (target, raise, protective) = (a.target, a.raise, a.protective);
        // Lower at once; raise (or resume) only with the margin to spare.
        let mut scale = if target < self.scale {
            target
        } else {
            self.scale.max(raise.min(target))
        };
        if scale < self.cfg.min_scale {
            scale = 0.0;
        }
        self.scale = scale;
        let mode = if scale >= 1.0 {
            Mode::Full
        } else if scale > 0.0 {
            Mode::Reduced
        } else {
            Mode::Stopped
        };
        let reason = if fault {
            Reason::Fault
        } else if scale >= 1.0 {
            Reason::Clear
        } else if matches!(sight, Sight::Unknown) && obstacles.is_empty() {
            Reason::Blind
        } else if scale > 0.0 {
            Reason::Slowed
        } else if protective {
            Reason::ProtectiveStop
        } else {
            Reason::NoSafeScale
        };
        Decision {
            scale,
            mode,
            protective,
            separation: a.separation,
            protective_distance: a.protective_distance,
            reason,
            terms: a.terms,
            link: a.link,
        }
    }

    /// The target and raise scales, whether a protective stop is forced, the separation and
    /// the protective distance implied, for a person (or an obstacle) estimated as `est`.
    fn assess(&self, robot: &Observation, est: &Estimate) -> Assessed {
        let (q, qd) = (&robot.joint_angles, &robot.joint_velocities);
        let aps = self.arm.approaches(q, est.position(), &self.cfg.person);
        let separation = aps
            .iter()
            .map(|a| a.separation)
            .fold(f32::INFINITY, f32::min);
        let (margin, terms, link) = aps
            .iter()
            .map(|a| {
                let t = self.ssm.terms(a, qd, est);
                (a.separation - t.s_p, t, a.link)
            })
            .min_by(|x, y| x.0.total_cmp(&y.0))
            .expect("the UR10 has link capsules");
        // Stopping from here is the least the arm can do; if even that is not safe, stop now
        // (braking at the limit, as any lower scale would).
        let exact = SpeedBounds::exact(qd);
        let stop_safe = aps.iter().all(|a| self.safe(a, &exact, est, 0.0));
        let bounds = |s: f32| self.speed_bounds(robot, self.scale, s);
        let target = self.largest_safe(&aps, est, 0.0, &bounds);
        let raise = self.largest_safe(&aps, est, self.cfg.resume_margin, &bounds);
        Assessed {
            target: if stop_safe { target } else { 0.0 },
            raise,
            // A stop the arm's own motion forced (a resting arm is merely held).
            protective: !stop_safe && self.scale > 0.0,
            separation: Some(separation),
            protective_distance: Some(separation - margin),
            terms: Some(terms),
            link: Some(link),
        }
    }

    /// Whether joint speeds inside `bounds` are safe at `ap` with `margin` metres to spare:
    /// after one reaction time of closing at `v_h` and the arm's worst approach speed, the
    /// separation still exceeds the worst `S_p` for those speeds (evaluated at the separation
    /// then, so the standard's faster person within 0.5 m applies when the gap will be that
    /// small).
    fn safe(&self, ap: &Approach, bounds: &SpeedBounds, est: &Estimate, margin: f32) -> bool {
        let now = self.ssm.terms_within(ap, bounds, est);
        let mut next = *ap;
        next.separation = ap.separation - margin - (now.v_h + now.v_r) * now.t_r;
        let then = self.ssm.terms_within(&next, bounds, est);
        let closed = ap.separation - margin - (then.v_h.max(now.v_h) + then.v_r) * then.t_r;
        closed >= then.s_p
    }

    /// Each joint's speed bound over the look-ahead if the arm is given the override `scale`
    /// now, `previous` being the override in force until it arrives (the last decision's),
    /// from the joint state in `robot` (angles unused), as [`ControllerConfig::speed_bound`]
    /// says ([`SpeedBound`]). The look-ahead runs from the joint-state sample
    /// (`robot.joints_time`) to one reaction time `T_r` after the decision (`robot.time`).
    pub fn speed_bounds(&self, robot: &Observation, previous: f32, scale: f32) -> SpeedBounds {
        let qd = &robot.joint_velocities;
        let over = &self.cfg.speed_overshoot;
        let (look, hold) = self.look_ahead(robot.time - robot.joints_time);
        let mut reach = SpeedBounds::exact(qd);
        for j in 0..NUM_JOINTS {
            let (v, a, over) = (qd[j], self.cfg.accel_bound[j], over[j]);
            let caps = (scale * self.max_speed[j], previous * self.max_speed[j]);
            reach.hi[j] = reachable(v, a, (look, hold), caps, over);
            reach.lo[j] = -reachable(-v, a, (look, hold), caps, over);
        }
        match self.cfg.speed_bound {
            // The cap, or what the joint can run at before a cut takes hold, if more: a cut
            // slows the arm only after the override's way and the servos' lag, and only as fast
            // as it can brake (a floor of the speed a frame later left the bound exceeded in
            // 8.8 % of `tests/speed_bound.rs`'s states, by up to 0.10 rad/s).
            SpeedBound::Cap => self.cap_bounds(
                scale,
                &std::array::from_fn(|j| reach.hi[j].max(-reach.lo[j])),
            ),
            SpeedBound::Reachable => reach,
        }
    }

    /// [`SpeedBound::Cap`]'s bound at `scale`: every joint at up to `scale × max_speed` plus
    /// its overshoot, or `floor` (rad/s) if more, either way.
    fn cap_bounds(&self, scale: f32, floor: &[f32; NUM_JOINTS]) -> SpeedBounds {
        let over = &self.cfg.speed_overshoot;
        SpeedBounds::symmetric(&std::array::from_fn(|j| {
            (scale * self.max_speed[j] + over[j]).max(floor[j])
        }))
    }

    /// The look-ahead and the hold (s) of [`SsmController::speed_bounds`] for a joint-state
    /// sample `age` seconds old (negative ages count as 0): the look-ahead is `age + T_r`; the
    /// previous override holds for `age` plus the override's way to the arm
    /// (`robot.override_delay`) plus the stop model's delay (the servos' lag), within the
    /// look-ahead.
    fn look_ahead(&self, age: f32) -> (f32, f32) {
        let age = age.max(0.0);
        let look = age + self.ssm.reaction_time();
        let hold = (age + self.override_delay + self.ssm.stopping.delay).min(look);
        (look, hold)
    }

    /// The largest scale in [0, 1] at which every capsule's worst-case joint speeds inside
    /// `bounds(scale)` ([`SsmController::speed_bounds`] for a decision) are [`Self::safe`].
    fn largest_safe(
        &self,
        aps: &[Approach],
        est: &Estimate,
        margin: f32,
        bounds: &dyn Fn(f32) -> SpeedBounds,
    ) -> f32 {
        let ok = |s: f32| {
            let b = bounds(s);
            aps.iter().all(|a| self.safe(a, &b, est, margin))
        };
        if ok(1.0) {
            return 1.0;
        }
        if !ok(0.0) {
            return 0.0;
        }
        let (mut lo, mut hi) = (0.0f32, 1.0f32);
        for _ in 0..BISECT {
            let mid = 0.5 * (lo + hi);
            if ok(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// See [`SsmController::blind_scale`]: the person's surface can come no closer to the
    /// arm's than `keep_out - radius - reach`, and any joint can move any arm point at up to
    /// `reach` metres per radian.
    fn compute_blind_scale(&self, room: &Room) -> f32 {
        let reach = self.arm.reach();
        let gap = (room.keep_out - self.cfg.person.radius - reach).max(0.0);
        let worst = Approach {
            separation: gap,
            link: NUM_JOINTS,
            arm_point: [0.0; 3],
            person_point: [gap, 0.0, 0.0],
            direction: [1.0, 0.0, 0.0],
            gains: [reach; NUM_JOINTS],
            levers: Levers::uniform(reach),
        };
        let still = Estimate {
            mean: [gap, 0.0, 0.0, 0.0],
            cov: [[0.0; 4]; 4],
        };
        let cap = |s: f32| self.cap_bounds(s, &[0.0; NUM_JOINTS]);
        self.largest_safe(&[worst], &still, 0.0, &cap)
    }
}

/// The highest speed (rad/s) a joint now at `v` can reach within a look-ahead of `look`
/// seconds, changing its speed by at most `a` rad/s², once the override arrives capped at
/// `new` (rad/s, >= 0, `scale × max_speed`) but free while the previous override (cap `old`)
/// holds, `hold` seconds, to go on toward `old` (not beyond it, nor beyond `v` if it already
/// runs faster), and beyond all that by the servos' overshoot `over`:
/// `min(v + a·look, over + max(new, min(v + a·hold, max(v, old))))`. Never below `v`. The
/// lowest speed is `-reachable(-v, ..)`.
fn reachable(v: f32, a: f32, (look, hold): (f32, f32), (new, old): (f32, f32), over: f32) -> f32 {
    let held = (v + a * hold).min(v.max(old));
    (v + a * look).min(over + new.max(held))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn controller() -> SsmController {
        SsmController::new(
            &SsmConfig::default(),
            &ControllerConfig::default(),
            &RobotConfig::default(),
            &Room::default(),
        )
        .unwrap()
    }

    fn robot(q: [f32; 6], qd: [f32; 6]) -> Observation {
        Observation {
            joint_angles: q,
            joint_velocities: qd,
            ..Observation::default()
        }
    }

    fn person(x: f32, y: f32, sigma: f32) -> Sight {
        let mut cov = [[0.0; 4]; 4];
        cov[0][0] = sigma * sigma;
        cov[1][1] = sigma * sigma;
        Sight::Person(Estimate {
            mean: [x, y, 0.0, 0.0],
            cov,
        })
    }

    #[test]
    fn an_unexplained_obstacle_binds_like_a_person_standing_there() {
        let q = [0.0, -1.6, 0.5, 0.0, 0.0, 0.0];
        let at_rest = robot(q, [0.0; 6]);
        let far = person(6.0, 0.0, 0.0);
        let Sight::Person(near) = person(0.3, 0.0, 0.01) else {
            unreachable!()
        };
        let mut c = controller();
        assert_eq!(
            c.decide_with_obstacles(&at_rest, &far, &[]).mode,
            Mode::Full
        );
        let mut c = controller();
        let d = c.decide_with_obstacles(&at_rest, &far, &[near]);
        assert_eq!(d.mode, Mode::Stopped, "{d:?}");
        // The separation reported is the obstacle's, the nearer one.
        assert!(d.separation.unwrap() < 0.3, "{d:?}");
        // Even with nobody seen, an obstacle within reach stops the arm.
        let mut c = controller();
        assert_eq!(
            c.decide_with_obstacles(&at_rest, &Sight::Nobody, &[near])
                .mode,
            Mode::Stopped
        );
    }

    #[test]
    fn far_is_full_near_is_reduced_touching_is_stopped() {
        let mut c = controller();
        let q = [0.0, -1.6, 0.5, 0.0, 0.0, 0.0];
        let at_rest = robot(q, [0.0; 6]);
        // No one around: full speed at once (from a standing start).
        assert_eq!(c.decide(&at_rest, &Sight::Nobody).mode, Mode::Full);
        // Far away: full; a person who comes closer slows the arm, monotonically.
        let mut last = 1.0;
        for x in [6.0f32, 3.0, 2.0, 1.6, 1.3, 1.0, 0.8] {
            let d = c.decide(&at_rest, &person(x, 0.0, 0.0));
            assert!(d.scale <= last, "x {x}: {d:?}");
            last = d.scale;
        }
        assert!(last < 1.0, "{last}");
        // Touching: stopped.
        let d = c.decide(&at_rest, &person(0.3, 0.0, 0.0));
        assert_eq!(d.mode, Mode::Stopped, "{d:?}");
        // The blind cell of the default room cannot move: the person may stand within reach.
        assert_eq!(c.blind_scale(), 0.0);
        assert_eq!(c.decide(&at_rest, &Sight::Unknown).mode, Mode::Stopped);
    }

    #[test]
    fn a_fault_or_a_non_finite_estimate_is_a_protective_stop() {
        let q = [0.0, -1.6, 0.5, 0.0, 0.0, 0.0];
        let at_rest = robot(q, [0.0; 6]);
        let nan = Sight::Person(Estimate {
            mean: [f32::NAN, 2.0, 0.0, 0.0],
            cov: [[0.0; 4]; 4],
        });
        let inf_cov = match person(6.0, 0.0, 0.01) {
            Sight::Person(mut e) => {
                e.cov[0][0] = f32::INFINITY;
                Sight::Person(e)
            }
            other => other,
        };
        for fault in [Sight::Fault, nan, inf_cov] {
            let mut c = controller();
            // Running at full speed with nobody around, then the fault.
            assert_eq!(c.decide(&at_rest, &Sight::Nobody).mode, Mode::Full);
            let d = c.decide(&at_rest, &fault);
            assert_eq!((d.mode, d.scale), (Mode::Stopped, 0.0), "{fault:?}: {d:?}");
            assert!(d.protective, "{fault:?}: a stop the fault forced");
            // Held while the fault lasts; released once the eyes see nobody again.
            assert_eq!(c.decide(&at_rest, &fault).mode, Mode::Stopped);
            assert_eq!(c.decide(&at_rest, &Sight::Nobody).mode, Mode::Full);
        }
    }

    #[test]
    fn uncertainty_slows_and_hysteresis_holds_the_stop() {
        let mut c = controller();
        let q = [0.0, -1.6, 0.5, 0.0, 0.0, 0.0];
        let at_rest = robot(q, [0.0; 6]);
        // (A resting arm can only speed up so much by the next decision: the spread slows it
        // where the person is close enough for that to matter.)
        let mut slower = 0;
        for x in [1.8f32, 1.5, 1.2, 1.0, 0.8] {
            c.reset();
            let sure = c.decide(&at_rest, &person(x, 0.0, 0.0)).scale;
            c.reset();
            let unsure = c.decide(&at_rest, &person(x, 0.0, 0.2)).scale;
            assert!(unsure <= sure, "x {x}: {unsure} vs {sure}");
            slower += (unsure < sure) as usize;
        }
        assert!(slower > 0);
        // Find the separation at which a stopped arm may just start: a little further out
        // and it starts; having started, it keeps moving a little closer in (hysteresis).
        c.reset();
        let mut x = 0.8;
        while c.decide(&at_rest, &person(x, 0.0, 0.0)).mode == Mode::Stopped {
            x += 0.01;
        }
        let moving = c.decide(&at_rest, &person(x - 0.05, 0.0, 0.0));
        assert!(moving.scale > 0.0, "{moving:?}");
    }
    #[test]
    fn the_reachable_speed_by_hand() {
        // a 10 rad/s², look-ahead 0.04 s, hold 0.028 s, overshoot 0.4.
        let r = |v, new, old| reachable(v, 10.0, (0.04, 0.028), (new, old), 0.4);
        // At rest, cap 2: the acceleration binds, 10·0.04.
        assert!((r(0.0, 2.0, 2.0) - 0.4).abs() < 1e-6);
        // Cruising at 1 under cap 1 with a joint able to change speed at 100 rad/s²: the cap
        // plus the overshoot, 1.4 (not 1 + 100·0.04).
        let cruise = reachable(1.0, 100.0, (0.04, 0.028), (1.0, 1.0), 0.4);
        assert!((cruise - 1.4).abs() < 1e-6, "{cruise}");
        // At 1, a cut to 0 after a cap of 2: for the hold it may go on to 1 + 10·0.028 =
        // 1.28, plus the overshoot 1.68; the acceleration binds first, 1 + 10·0.04.
        assert!((r(1.0, 0.0, 2.0) - 1.4).abs() < 1e-6);
        // The same at 100 rad/s²: the hold goes on to the old cap, min(3.8, 2) = 2, + 0.4.
        let fast = reachable(1.0, 100.0, (0.04, 0.028), (0.0, 2.0), 0.4);
        assert!((fast - 2.4).abs() < 1e-6, "{fast}");
        // Already beyond both caps (braking after a cut): its speed now plus the overshoot.
        let braking = reachable(2.0, 100.0, (0.04, 0.028), (0.5, 1.0), 0.4);
        assert!((braking - 2.4).abs() < 1e-6, "{braking}");
        // Moving away at -1.5, cap 2: the highest speed toward + is -1.5 + 0.4 = -1.1.
        assert!((r(-1.5, 2.0, 2.0) + 1.1).abs() < 1e-6);
        // Never below the speed now.
        for v in [-3.0f32, -0.5, 0.0, 0.7, 3.0] {
            for (new, old) in [(0.0, 0.0), (0.5, 2.0), (2.0, 0.5)] {
                assert!(r(v, new, old) >= v);
            }
        }
    }

    #[test]
    fn speed_bounds_from_a_measured_state_by_hand() {
        let robot_cfg = RobotConfig::default();
        let cfg = ControllerConfig {
            speed_bound: SpeedBound::Reachable,
            accel_bound: [10.0; NUM_JOINTS],
            speed_overshoot: [0.4; NUM_JOINTS],
            ..ControllerConfig::default()
        };
        let c =
            SsmController::new(&SsmConfig::default(), &cfg, &robot_cfg, &Room::default()).unwrap();
        let cap = robot_cfg.max_speed;
        // Joint speeds sampled 0.01 s before the readings: look-ahead 0.01 + T_r 0.04 = 0.05,
        // hold 0.01 + 0.008 + 0.02 = 0.038.
        let mut obs = robot([0.0; 6], [0.0, 1.0, -2.0, 0.0, 0.0, 0.0]);
        obs.time = 1.0;
        obs.joints_time = 0.99;
        let b = c.speed_bounds(&obs, 1.0, 1.0);
        // Base at rest: ±10·0.05.
        assert!(
            (b.hi[0] - 0.5).abs() < 1e-5 && (b.lo[0] + 0.5).abs() < 1e-5,
            "{b:?}"
        );
        // Shoulder at 1 under a full cap (2.094): 1 ± 0.5.
        assert!(
            (b.hi[1] - 1.5).abs() < 1e-5 && (b.lo[1] - 0.5).abs() < 1e-5,
            "{b:?}"
        );
        // Elbow at -2 with a cap of 3.14: -2 ± 0.5.
        assert!(
            (b.lo[2] + 2.5).abs() < 1e-5 && (b.hi[2] + 1.5).abs() < 1e-5,
            "{b:?}"
        );
        // A cut to 0: the elbow may keep on to -(2 + 10·0.038) for the hold, plus the
        // overshoot, -2.78; the acceleration binds first, -2.5.
        let cut = c.speed_bounds(&obs, 1.0, 0.0);
        assert!((cut.lo[2] + 2.5).abs() < 1e-5, "{cut:?}");
        // The base at rest, held at 0 before and after: within the overshoot, ±0.4.
        let held = c.speed_bounds(&obs, 0.0, 0.0);
        assert!((held.hi[0] - 0.4).abs() < 1e-5, "{held:?}");
        assert!((held.lo[0] + 0.4).abs() < 1e-5, "{held:?}");
        // The cap bound: every joint at half its cap plus 0.4 either way, or at the fastest it
        // can run before the cut holds if more — the shoulder's 1.5 and the elbow's 2.5 above.
        let reach_end = [0.0, 1.5, 2.5, 0.0, 0.0, 0.0];
        let old = SsmController::new(
            &SsmConfig::default(),
            &ControllerConfig {
                speed_bound: SpeedBound::Cap,
                ..cfg
            },
            &robot_cfg,
            &Room::default(),
        )
        .unwrap()
        .speed_bounds(&obs, 1.0, 0.5);
        for (j, (c, end)) in cap.iter().zip(reach_end).enumerate() {
            let m = (0.5 * c + 0.4).max(end);
            assert!(
                (old.hi[j] - m).abs() < 1e-5 && (old.lo[j] + m).abs() < 1e-5,
                "{old:?}"
            );
        }
        // The new bound is the tighter one here: the base can reach 0.5, not 1.45.
        let new = c.speed_bounds(&obs, 1.0, 0.5);
        assert!(
            new.hi[0] < old.hi[0] && new.lo[0] > old.lo[0],
            "{new:?} vs {old:?}"
        );
    }

    #[test]
    fn bad_speed_bound_fields_are_named() {
        let mut cfg = ControllerConfig::default();
        cfg.accel_bound[3] = -1.0;
        let e = cfg.validate().unwrap_err().to_string();
        assert!(e.contains("controller.accel_bound[3]"), "{e}");
        cfg.accel_bound[3] = f32::NAN;
        assert!(cfg.validate().is_err());
        assert!(toml::from_str::<ControllerConfig>("speed_bound = \"cap\"\n").is_ok());
        assert!(toml::from_str::<ControllerConfig>("speed_bound = \"fast\"\n").is_err());
    }
}
