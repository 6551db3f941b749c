//! [`SsmController`]: the speed-and-separation controller. Each frame it takes the robot's own
//! state (the [`Observation`]'s joint angles and speeds) and what the chosen eyes report about
//! the person (a [`Sight`]: an estimate with covariance, "nobody seen", or "unknown") and
//! returns the speed override for the next frame. It never sees ground truth: the oracle's
//! truth reaches it only as the oracle eyes' [`Sight`].
//!
//! The rule, with `S_p` from [`insideout_track::ssm`] and a look-ahead of one reaction time
//! `T_r` (the next decision acts that much later, while the person and the arm keep closing):
//! a joint-speed bound `s × max_speed` is *safe* when, at every link capsule, after closing for
//! `T_r` at the person's `v_h` and the arm's worst approach speed under the bound, the
//! capsule's separation still exceeds the `S_p` of the arm moving at that bound with every
//! joint turned toward the person at that capsule. The
//! controller commands the largest safe scale: full speed when 1 is safe, a reduced speed
//! below that; a **protective stop** when even stopping from the arm's *current* joint
//! speeds is not safe any more, or no scale above `min_scale` is; and it **resumes** (or
//! raises the speed) only once the scale is safe with `resume_margin` metres to spare.

use insideout_env::{Body, NUM_JOINTS, Observation, RobotConfig, Room};
use insideout_track::Estimate;
use insideout_track::ssm::{Approach, ArmModel, Levers, SsmConfig, SsmTerms};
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
    /// scale is judged at its cap plus this. Default `[0.40, 0.25, 0.50, 0.70, 0.30, 0.20]`:
    /// the worst excess the dynamic arm showed in 40 oracle episodes (reset seeds 0–39, none
    /// a held-out episode), with the 8 ms override delay (0.35, 0.16, 0.45, 0.60, 0.24, 0.14
    /// rad/s) and without it (0.23, 0.20, 0.43, 0.69, 0.29, 0.17), rounded up. Without it the
    /// oracle violated `S_p` where the wrist overshot its cap by up to 0.69 rad/s.
    pub speed_overshoot: [f32; NUM_JOINTS],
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
            speed_overshoot: [0.40, 0.25, 0.50, 0.70, 0.30, 0.20],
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
        let mut c = SsmController {
            ssm: ssm.clone(),
            cfg: *cfg,
            arm: ArmModel::from_robot(robot),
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
        let (q, qd) = (&robot.joint_angles, &robot.joint_velocities);
        let fault = sight.is_fault();
        let mut a = match sight {
            Sight::Nobody => Assessed::without_estimate(1.0, false),
            Sight::Unknown => Assessed::without_estimate(self.blind_scale, false),
            Sight::Person(est) if !fault => self.assess(q, qd, est),
            Sight::Person(_) | Sight::Fault => Assessed::without_estimate(0.0, self.scale > 0.0),
        };
        for o in obstacles {
            let b = self.assess(q, qd, o);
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
    fn assess(&self, q: &[f32; NUM_JOINTS], qd: &[f32; NUM_JOINTS], est: &Estimate) -> Assessed {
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
        let stop_safe = aps.iter().all(|a| self.safe(a, qd, est, 0.0));
        let floor = self.reachable_floor(qd);
        let target = self.largest_safe(&aps, est, 0.0, &floor);
        let raise = self.largest_safe(&aps, est, self.cfg.resume_margin, &floor);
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

    /// Whether joint speeds `qd` are safe at `ap` with `margin` metres to spare: after one
    /// reaction time of closing at `v_h` and the arm's approach speed, the separation still
    /// exceeds `S_p` for those speeds (evaluated at the separation then, so the standard's
    /// faster person within 0.5 m applies when the gap will be that small).
    fn safe(&self, ap: &Approach, qd: &[f32; NUM_JOINTS], est: &Estimate, margin: f32) -> bool {
        let now = self.ssm.terms(ap, qd, est);
        let mut next = *ap;
        next.separation = ap.separation - margin - (now.v_h + now.v_r) * now.t_r;
        let then = self.ssm.terms(&next, qd, est);
        let closed = ap.separation - margin - (then.v_h.max(now.v_h) + then.v_r) * then.t_r;
        closed >= then.s_p
    }

    /// The least speed (rad/s) each joint can have turned down to by the next decision, from
    /// `qd` now: the override's way to the arm and the stop model's delay, then braking at its
    /// deceleration for the rest of a sensing period. A lower scale takes effect only as fast
    /// as the joints can slow, so a scale is judged at no less than these speeds (without this floor the decision after a
    /// cut still found the arm faster than the cut allowed, and the oracle violated `S_p`
    /// by a few millimetres where the person came within the standard's 0.5 m).
    fn reachable_floor(&self, qd: &[f32; NUM_JOINTS]) -> [f32; NUM_JOINTS] {
        let stop = &self.ssm.stopping;
        let braking = (self.ssm.sensor_period - self.override_delay - stop.delay).max(0.0);
        std::array::from_fn(|j| (qd[j].abs() - stop.deceleration[j] * braking).max(0.0))
    }

    /// The largest scale in [0, 1] at which every capsule's worst-case joint speeds (each
    /// joint at the scaled limit plus the servos' overshoot
    /// ([`ControllerConfig::speed_overshoot`]), or at the least it can have slowed to by then
    /// (`floor`), turning toward the person at that capsule) are [`Self::safe`].
    fn largest_safe(
        &self,
        aps: &[Approach],
        est: &Estimate,
        margin: f32,
        floor: &[f32; NUM_JOINTS],
    ) -> f32 {
        let ok = |s: f32| {
            aps.iter().all(|a| {
                let worst = a.worst_velocities(&self.max_speed, s);
                let over = &self.cfg.speed_overshoot;
                let v = std::array::from_fn(|j| {
                    worst[j].signum() * (worst[j].abs() + over[j]).max(floor[j])
                });
                self.safe(a, &v, est, margin)
            })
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
        self.largest_safe(&[worst], &still, 0.0, &[0.0; NUM_JOINTS])
    }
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
        c.reset();
        let sure = c.decide(&at_rest, &person(1.8, 0.0, 0.0)).scale;
        c.reset();
        let unsure = c.decide(&at_rest, &person(1.8, 0.0, 0.2)).scale;
        assert!(unsure < sure, "{unsure} vs {sure}");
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
}
