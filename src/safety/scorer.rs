//! [`Scorer`]: each frame's decision judged against the truth ([`FrameTruth`]) with the
//! standard's semantics — the full `S_p` at a stop's decision, its braking residual for the
//! rest of it, a monitored standstill — against whoever in the cell the arm's motion
//! endangers most.

use insideout_env::{Body, Info, NUM_JOINTS, Observation, RobotModel};
use insideout_track::Estimate;
use insideout_track::ssm::assess;

use super::config::SafetyConfig;
use super::controller::{Decision, Mode, Reason, SsmController};
use super::record::FrameRecord;

/// What the scorer needs of the truth each frame.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameTruth {
    /// Episode time (s).
    pub time: f32,
    /// Person 0's floor state (x, y, vx, vy; m, m/s).
    pub human: [f32; 4],
    /// The true separation (m).
    pub min_separation: f32,
    /// The arm program's commanded joint target (rad): a change means the arm moves.
    pub commanded: [f32; NUM_JOINTS],
    /// Everyone else in the cell: floor state (x, y, vx, vy) and body. The arm is scored
    /// against whoever its motion endangers most.
    pub others: Vec<([f32; 4], Body)>,
}

impl FrameTruth {
    /// The scorer's part of the env's truth.
    pub fn of(info: &Info) -> FrameTruth {
        let h = &info.human;
        FrameTruth {
            time: info.time,
            human: [h.x, h.y, h.vx, h.vy],
            min_separation: info.min_separation,
            commanded: info.robot.commanded,
            others: (info.people.iter())
                .filter(|p| p.id != 0)
                .map(|p| ([p.pose.x, p.pose.y, p.pose.vx, p.pose.vy], p.body))
                .collect(),
        }
    }
}

/// Scores each frame's decision against the truth with the standard's semantics: a stop is
/// scored at its decision with the full `S_p`, and for the rest of it against its braking
/// residual (no second `T_r`, `v_h` as at the decision); the arm moves while its commanded
/// target changes or a joint frame moves at `standstill_below` m/s or faster.
pub struct Scorer {
    model: RobotModel,
    body: Body,
    dt: f32,
    /// `v_h` at the decision of the protective stop under way, if one is.
    stop_v_h: Option<f32>,
    commanded: [f32; NUM_JOINTS],
    /// The joint frames' world positions at the last frame, for the standstill monitor.
    frames_at: [[f32; 3]; NUM_JOINTS],
}

impl Scorer {
    /// A scorer for the arm `model` starting at joint angles `q0` with commanded target
    /// `commanded0`, frames `dt` apart, the person's body `body`.
    pub fn new(
        model: RobotModel,
        body: Body,
        dt: f32,
        q0: &[f32; NUM_JOINTS],
        commanded0: [f32; NUM_JOINTS],
    ) -> Scorer {
        let frames_at = joint_origins(&model, q0);
        Scorer {
            model,
            body,
            dt,
            stop_v_h: None,
            commanded: commanded0,
            frames_at,
        }
    }

    /// The frame whose robot state is `obs`, truth `truth` and decision `decision`.
    pub fn score(
        &mut self,
        cfg: &SafetyConfig,
        controller: &SsmController,
        obs: &Observation,
        truth: &FrameTruth,
        decision: &Decision,
    ) -> FrameRecord {
        let est = Estimate {
            mean: truth.human,
            cov: [[0.0; 4]; 4],
        };
        let (q, qd) = (obs.joint_angles, obs.joint_velocities);
        let braking = self.stop_v_h.is_some();
        let ssm = match self.stop_v_h {
            Some(v_h) => cfg.ssm.braking_residual(v_h),
            None => cfg.ssm.clone(),
        };
        let mut truth_now = assess(&ssm, controller.arm(), &q, &qd, &est, &self.body);
        for (state, body) in &truth.others {
            let other = Estimate {
                mean: *state,
                cov: [[0.0; 4]; 4],
            };
            let a = assess(&ssm, controller.arm(), &q, &qd, &other, body);
            if a.margin() < truth_now.margin() {
                truth_now = a;
            }
        }
        self.stop_v_h = match decision.mode {
            Mode::Stopped => Some(self.stop_v_h.unwrap_or(truth_now.terms.v_h)),
            _ => None,
        };
        let commanded_moved = truth.commanded != self.commanded;
        self.commanded = truth.commanded;
        let now_at = joint_origins(&self.model, &q);
        let speed = frame_speed(&self.frames_at, &now_at, self.dt);
        self.frames_at = now_at;
        FrameRecord {
            time: truth.time,
            scale: decision.scale,
            mode: decision.mode,
            separation: decision.separation,
            protective_distance: decision.protective_distance,
            true_separation: truth.min_separation,
            true_margin: truth_now.margin(),
            moving: commanded_moved || speed >= cfg.standstill_below,
            braking,
            fault: decision.reason == Reason::Fault,
            reason: decision.reason,
            terms: decision.terms,
            link: decision.link,
            true_terms: truth_now.terms,
            true_link: truth_now.approach.link,
        }
    }
}

/// The world positions of the arm's six link frames at joint angles `q` (rad).
fn joint_origins(model: &RobotModel, q: &[f32; NUM_JOINTS]) -> [[f32; 3]; NUM_JOINTS] {
    model.forward_kinematics(q).map(|p| {
        let t = p.translation;
        [t.x, t.y, t.z]
    })
}

/// The fastest joint frame's speed between two frames `dt` apart (m/s): what a monitored
/// standstill watches (the tool flange is the last frame; the elbow can be faster).
fn frame_speed(before: &[[f32; 3]; NUM_JOINTS], after: &[[f32; 3]; NUM_JOINTS], dt: f32) -> f32 {
    before
        .iter()
        .zip(after)
        .map(|(a, b)| {
            let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() / dt
        })
        .fold(0.0, f32::max)
}
