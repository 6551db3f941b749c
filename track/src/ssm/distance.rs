//! The protective separation distance itself: [`protective_distance`] adds ISO/TS 15066's
//! terms, [`assess`] measures them for one frame from the arm's joint state and an estimate of
//! the person.

use insideout_env::{Body, NUM_JOINTS};
use serde::{Deserialize, Serialize};

use super::config::SsmConfig;
use super::separation::{Approach, ArmModel, SpeedBounds};
use super::stopping::Stop;
use crate::estimate::Estimate;

/// Every term of `S_p = v_h (T_r + T_s) + v_r T_r + S_s + C + Z_d + Z_r` (SI units), kept so
/// that a report can say which one dominated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SsmTerms {
    /// `v_h`, the person's speed toward the arm (m/s).
    pub v_h: f32,
    /// `v_r`, the arm's closest point's speed toward the person (m/s), >= 0.
    pub v_r: f32,
    /// `T_r`, the reaction time (s).
    pub t_r: f32,
    /// `T_s`, the stopping time (s).
    pub t_s: f32,
    /// `S_h = v_h (T_r + T_s)` (m).
    pub s_h: f32,
    /// `S_r = v_r T_r` (m).
    pub s_r: f32,
    /// `S_s`, the stopping distance (m).
    pub s_s: f32,
    /// `C`, the intrusion distance (m).
    pub c: f32,
    /// `Z_d`, the person's position uncertainty (m).
    pub z_d: f32,
    /// `Z_r`, the arm's position uncertainty (m).
    pub z_r: f32,
    /// `S_p`, their sum (m).
    pub s_p: f32,
}

/// `S_p` and its terms from `v_h` (m/s), `v_r` (m/s; speeds away from the person count as 0),
/// the arm's `stop` and `Z_d` (m); `T_r`, `C` and `Z_r` come from `cfg`.
pub fn protective_distance(cfg: &SsmConfig, v_h: f32, v_r: f32, stop: Stop, z_d: f32) -> SsmTerms {
    let t_r = cfg.reaction_time();
    let v_r = v_r.max(0.0);
    let s_h = v_h * (t_r + stop.time);
    let s_r = v_r * t_r;
    let (c, z_r) = (cfg.intrusion, cfg.robot_uncertainty);
    SsmTerms {
        v_h,
        v_r,
        t_r,
        t_s: stop.time,
        s_h,
        s_r,
        s_s: stop.distance,
        c,
        z_d,
        z_r,
        s_p: s_h + s_r + stop.distance + c + z_d + z_r,
    }
}

/// One frame's monitoring: the arm's separation from the person, and the part of the arm that
/// binds — the link capsule with the least `separation - S_p`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Assessment {
    /// The arm's separation from the person (m): the smallest over its link capsules.
    pub separation: f32,
    /// The binding capsule's approach (its own separation, line and joint gains).
    pub approach: Approach,
    /// The binding capsule's `S_p` terms for the arm's joint speeds.
    pub terms: SsmTerms,
}

impl Assessment {
    /// `min over capsules of (separation - S_p)` (m): negative when the arm moves faster than
    /// the separation allows.
    pub fn margin(&self) -> f32 {
        self.approach.separation - self.terms.s_p
    }

    /// The protective distance the arm's nearest surface must keep, in effect:
    /// `separation - margin` (the binding capsule's `S_p` carried over to the nearest one, so
    /// that `separation < required()` exactly when the margin is negative).
    pub fn required(&self) -> f32 {
        self.separation - self.margin()
    }
}

/// Monitors one frame: the arm at joint angles `q` (rad) moving at `qd` (rad/s), the person as
/// `person` — a tracker's [`Estimate`] (mean and covariance of x, y, vx, vy; a zero covariance
/// for a known state) — with the shape `body`. Every link capsule is checked against its own
/// closest approach: `Z_d` comes from the position covariance along that line, `v_h` from
/// `cfg.human_speed` (the tracked speed toward the arm and its spread along the same line,
/// where that source is chosen), `v_r` and `S_s` from that point's joint gains.
pub fn assess(
    cfg: &SsmConfig,
    arm: &ArmModel,
    q: &[f32; NUM_JOINTS],
    qd: &[f32; NUM_JOINTS],
    person: &Estimate,
    body: &Body,
) -> Assessment {
    let approaches = arm.approaches(q, person.position(), body);
    let separation = approaches
        .iter()
        .map(|a| a.separation)
        .fold(f32::INFINITY, f32::min);
    let (approach, terms) = approaches
        .into_iter()
        .map(|a| (a, cfg.terms(&a, qd, person)))
        .min_by(|(a, s), (b, t)| (a.separation - s.s_p).total_cmp(&(b.separation - t.s_p)))
        .expect("the UR10 has link capsules");
    Assessment {
        separation,
        approach,
        terms,
    }
}

impl SsmConfig {
    /// The terms of `S_p` for the arm at `approach` moving at `qd` (rad/s), with `person` the
    /// estimate the approach was found for: [`assess`] without repeating the geometry (a
    /// controller tries several speeds at one frame's approach).
    pub fn terms(
        &self,
        approach: &Approach,
        qd: &[f32; NUM_JOINTS],
        person: &Estimate,
    ) -> SsmTerms {
        self.terms_within(approach, &SpeedBounds::exact(qd), person)
    }

    /// `v_h` and `Z_d` at `approach` for the estimate `person`: `Z_d` from the position
    /// covariance along the line, `v_h` from `human_speed` (the tracked speed toward the arm
    /// and its spread along the same line, where that source is chosen).
    fn person_terms(&self, approach: &Approach, person: &Estimate) -> (f32, f32) {
        let cfg = self;
        let along = approach.along();
        let cov = person.position_cov();
        let z_d = cfg.position_uncertainty.value(cov, along);
        // The person's speed toward the arm is against the arm-to-person line.
        let v = person.velocity();
        let toward = -(along[0] * v[0] + along[1] * v[1]);
        let c = &person.cov;
        let var = along[0] * along[0] * c[2][2]
            + along[0] * along[1] * (c[2][3] + c[3][2])
            + along[1] * along[1] * c[3][3];
        let v_h = cfg
            .human_speed
            .value(approach.separation, Some((toward, var.max(0.0).sqrt())));
        (v_h, z_d)
    }

    /// [`SsmConfig::terms`] for joint speeds known only to lie inside `bounds`: the worst
    /// case of each speed-dependent term, `v_r` from [`SpeedBounds::worst_approach`] and the
    /// stop (`T_s`, `S_s`) from [`SpeedBounds::fastest`] (the stop grows with each joint's
    /// speed whichever way it turns). For `SpeedBounds::exact(qd)` it is `terms(approach, qd,
    /// person)`; no speeds inside the bound give a larger `S_p`.
    pub fn terms_within(
        &self,
        approach: &Approach,
        bounds: &SpeedBounds,
        person: &Estimate,
    ) -> SsmTerms {
        let (v_h, z_d) = self.person_terms(approach, person);
        let stop = self.stopping.stop(&bounds.fastest(), &approach.levers);
        let v_r = bounds.worst_approach(&approach.gains);
        protective_distance(self, v_h, v_r, stop, z_d)
    }
}

#[cfg(test)]
mod tests {
    use insideout_env::RobotConfig;

    use super::*;
    use crate::ssm::{Levers, StoppingModel};

    fn known(x: f32, y: f32, vx: f32, vy: f32) -> Estimate {
        Estimate {
            mean: [x, y, vx, vy],
            cov: [[0.0; 4]; 4],
        }
    }

    #[test]
    fn the_braking_residual_drops_the_reaction_and_the_delay_and_fixes_v_h() {
        let cfg = SsmConfig::default();
        let r = cfg.braking_residual(1.6);
        assert_eq!(r.reaction_time(), 0.0);
        // Close in, the standard's rule would switch to 2.0 m/s; the residual keeps 1.6.
        assert_eq!(cfg.human_speed.value(0.1, None), 2.0);
        assert_eq!(r.human_speed.value(0.1, None), 1.6);
        // Joint 0 at 2 rad/s, 1 m from its axis: 2·(0.02 + 0.1) = 0.24 m with the delay, 0.2
        // without; the brake takes 0.2 s.
        let (qd, levers) = ([2.0, 0.0, 0.0, 0.0, 0.0, 0.0], Levers::uniform(1.0));
        assert!((cfg.stopping.stop(&qd, &levers).distance - 0.24).abs() < 1e-6);
        let stop = r.stopping.stop(&qd, &levers);
        assert!((stop.distance - 0.2).abs() < 1e-6 && (stop.time - 0.2).abs() < 1e-6);
        // S_p by hand: 1.6·0.2 (no T_r) + 0 (no S_r) + 0.2 + C 0 + Z_d 0 + Z_r 0.001.
        let t = protective_distance(&r, 1.6, 2.0, stop, 0.0);
        assert!((t.s_p - 0.521).abs() < 1e-6, "{t:?}");
    }

    #[test]
    fn the_formula_by_hand() {
        let cfg = SsmConfig::default();
        // T_r = 0.04 s. v_h 1.6, v_r 2, T_s 0.3, S_s 0.25, Z_d 0.1, C 0, Z_r 0.001:
        // 1.6·0.34 + 2·0.04 + 0.25 + 0.1 + 0.001 = 0.544 + 0.08 + 0.351 = 0.975.
        let stop = Stop {
            time: 0.3,
            distance: 0.25,
        };
        let t = protective_distance(&cfg, 1.6, 2.0, stop, 0.1);
        assert!((t.s_p - 0.975).abs() < 1e-6, "{t:?}");
        assert!((t.s_h - 0.544).abs() < 1e-6 && (t.s_r - 0.08).abs() < 1e-6);
        // An arm moving away contributes no S_r.
        let away = protective_distance(&cfg, 1.6, -2.0, stop, 0.1);
        assert!((away.s_p - 0.895).abs() < 1e-6, "{away:?}");
        // C and a longer latency add in directly: C 0.2, T_r 0.1 (1.6·0.4 + 2·0.1 = 0.84).
        let slow = SsmConfig {
            intrusion: 0.2,
            latency: 0.07,
            ..cfg.clone()
        };
        let t = protective_distance(&slow, 1.6, 2.0, stop, 0.1);
        assert!(
            (t.s_p - (0.84 + 0.25 + 0.2 + 0.1 + 0.001)).abs() < 1e-6,
            "{t:?}"
        );
    }

    #[test]
    fn monotone_in_every_speed_time_and_uncertainty() {
        let cfg = SsmConfig::default();
        let stop = Stop {
            time: 0.2,
            distance: 0.1,
        };
        let grid = [0.0f32, 0.1, 0.5, 1.0, 2.0, 4.0];
        for w in grid.windows(2) {
            let (lo, hi) = (w[0], w[1]);
            let sp = |v_h: f32, v_r: f32, z_d: f32, latency: f32| {
                let c = SsmConfig {
                    latency,
                    ..cfg.clone()
                };
                protective_distance(&c, v_h, v_r, stop, z_d).s_p
            };
            assert!(
                sp(hi, 1.0, 0.1, 0.01) > sp(lo, 1.0, 0.1, 0.01),
                "v_h {lo} -> {hi}"
            );
            assert!(
                sp(1.6, hi, 0.1, 0.01) > sp(1.6, lo, 0.1, 0.01),
                "v_r {lo} -> {hi}"
            );
            assert!(
                sp(1.6, 1.0, hi, 0.01) > sp(1.6, 1.0, lo, 0.01),
                "Z_d {lo} -> {hi}"
            );
            assert!(
                sp(1.6, 1.0, 0.1, hi) > sp(1.6, 1.0, 0.1, lo),
                "T_r {lo} -> {hi}"
            );
        }
    }

    #[test]
    fn the_terms_at_the_stretched_arm_by_hand() {
        // The arm stretched along -x (all DH-zero) and a person 1 m beyond its forearm's tip
        // (see separation.rs): at the tip only the shoulder and elbow have gain, both small.
        let arm = ArmModel::from_robot(&RobotConfig::default()).unwrap();
        let cfg = SsmConfig::default();
        let body = Body::default();
        let person = known(-2.1843, 0.0, 1.0, 0.0);
        let tip = arm.closest_approach(&[0.0; 6], person.position(), &body);
        assert_eq!(tip.link, 3);
        let rest = cfg.terms(&tip, &[0.0; 6], &person);
        // At rest: v_h (T_r + delay) + Z_r = 1.6·0.06 + 0.001.
        assert!((rest.s_p - (1.6 * 0.06 + 0.001)).abs() < 1e-6, "{rest:?}");
        // The base at 2 rad/s swings the tip sideways: v_r = 0, but the stop still carries
        // the tip along its 0.24 rad arc of radius 1.1843 m (S_s, a path, whatever its
        // direction), and T_s grows to 0.02 + 0.2 s.
        let swing = cfg.terms(&tip, &[2.0, 0.0, 0.0, 0.0, 0.0, 0.0], &person);
        let arc = 0.24 * 1.1843;
        assert!(
            swing.v_r.abs() < 1e-5 && (swing.s_s - arc).abs() < 1e-5,
            "{swing:?}"
        );
        assert!(
            (swing.s_p - (1.6 * 0.26 + arc + 0.001)).abs() < 1e-5,
            "{swing:?}"
        );
        // The shoulder at -2 rad/s lifts the tip toward the person's axis start: the gain is
        // -1.1843 dz / hypot(1, dz) m/rad, dz = 0.0727.
        let dz = 0.2f32 - 0.1273;
        let g = -1.1843 * dz / 1.0f32.hypot(dz);
        let qd = [0.0, -2.0, 0.0, 0.0, 0.0, 0.0];
        let lift = cfg.terms(&tip, &qd, &person);
        let v_r = -2.0 * g;
        // S_s: the tip, 1.1843 m from the shoulder's axis, turns 2·(0.02 + 0.1) rad.
        let s_s = 1.1843 * 2.0 * (0.02 + 2.0 / 20.0);
        let want = 1.6 * (0.04 + 0.22) + v_r * 0.04 + s_s + 0.001;
        assert!((lift.v_r - v_r).abs() < 1e-5, "{lift:?}");
        assert!((lift.s_p - want).abs() < 1e-5, "{lift:?} vs {want}");
        // Within half a metre the standard's person is faster: 2.0 m/s.
        let near = known(-1.1843 - 0.6, 0.0, 0.0, 0.0);
        let n = assess(&cfg, &arm, &[0.0; 6], &[0.0; 6], &near, &body);
        assert!(n.separation < 0.5 && n.terms.v_h == 2.0, "{n:?}");
    }

    #[test]
    fn assess_binds_on_the_capsule_with_the_least_margin() {
        let arm = ArmModel::from_robot(&RobotConfig::default()).unwrap();
        let (cfg, body) = (SsmConfig::default(), Body::default());
        let person = known(-2.1843, 0.0, 0.0, 0.0);
        let qd = [0.0, -2.0, 0.0, 0.0, 3.0, 0.0];
        let a = assess(&cfg, &arm, &[0.0; 6], &qd, &person, &body);
        let all = arm.approaches(&[0.0; 6], person.position(), &body);
        assert_eq!(all.len(), arm.capsules().len());
        let margins: Vec<f32> = all
            .iter()
            .map(|ap| ap.separation - cfg.terms(ap, &qd, &person).s_p)
            .collect();
        let least = margins.iter().copied().fold(f32::INFINITY, f32::min);
        assert_eq!(a.margin(), least);
        assert_eq!(
            a.separation,
            arm.closest_approach(&[0.0; 6], person.position(), &body)
                .separation
        );
        // The lifted and turning wrist (link 6, 0.04 m further than the forearm tip, but
        // turned by wrist 2 as well as by the shoulder, whose stop it also moves further from)
        // binds, not the nearer forearm tip: its margin is the smaller.
        assert_eq!(a.approach.link, 6, "{a:?}");
        assert!(a.margin() < margins[2], "{margins:?}");
        assert!((a.required() - (a.separation - a.margin())).abs() < 1e-6);
    }

    #[test]
    fn uncertainty_and_tracked_speed_come_from_the_covariance() {
        let arm = ArmModel::from_robot(&RobotConfig::default()).unwrap();
        let body = Body::default();
        let mut person = known(-2.1843, 0.0, 1.0, 0.0);
        // σx = 0.1 m along the line (which is almost -x), σy = 0.3 across it.
        person.cov[0][0] = 0.01;
        person.cov[1][1] = 0.09;
        // Velocity: the person walks +x at 1 m/s (toward the arm), σvx = 0.2 m/s.
        person.cov[2][2] = 0.04;
        let cfg = SsmConfig::default();
        let tip = arm.closest_approach(&[0.0; 6], person.position(), &body);
        let a = cfg.terms(&tip, &[0.0; 6], &person);
        let ux = 1.0 / 1.0f32.hypot(0.2 - 0.1273);
        assert!((a.z_d - 3.0 * 0.1 * ux).abs() < 1e-5, "{a:?}");
        let tracked = SsmConfig {
            human_speed: crate::ssm::HumanSpeed {
                source: crate::ssm::SpeedSource::Tracked,
                ..Default::default()
            },
            ..cfg.clone()
        };
        let t = tracked.terms(&tip, &[0.0; 6], &person);
        assert!((t.v_h - (ux * 1.0 + 2.0 * 0.2 * ux)).abs() < 1e-5, "{t:?}");
        // A slower decelerating arm stops later.
        let soft = SsmConfig {
            stopping: StoppingModel {
                deceleration: [5.0; 6],
                ..StoppingModel::default()
            },
            ..cfg
        };
        let qd = [2.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let hard = assess(&SsmConfig::default(), &arm, &[0.0; 6], &qd, &person, &body);
        let soft = assess(&soft, &arm, &[0.0; 6], &qd, &person, &body);
        assert!((soft.terms.t_s - 0.42).abs() < 1e-6 && (hard.terms.t_s - 0.22).abs() < 1e-6);
        assert!(soft.terms.s_p > hard.terms.s_p);
    }
}
