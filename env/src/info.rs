//! [`Info`]: the ground truth that comes with every step, Gymnasium's `info`. Privileged: a
//! robot cannot measure it. Scores compare against it; nothing that estimates may read it.

use serde::{Deserialize, Serialize};

use crate::human::HumanPose;
use crate::label::Label;
use crate::robot::NUM_JOINTS;

/// The arm's state as the controller knows it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RobotState {
    /// Joint angles (rad).
    pub joint_angles: [f32; NUM_JOINTS],
    /// Joint velocities (rad/s).
    pub joint_velocities: [f32; NUM_JOINTS],
    /// The rate-limited target sent to the joint servos (rad).
    pub commanded: [f32; NUM_JOINTS],
    /// The goal the commanded target moves toward (rad).
    pub goal: [f32; NUM_JOINTS],
}

/// Ground truth that comes with every step (Gymnasium's `info`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Info {
    /// The person's floor pose, world frame.
    pub human: HumanPose,
    /// The arm.
    pub robot: RobotState,
    /// Minimum human–arm capsule separation (m), negative when overlapping.
    pub min_separation: f32,
    /// Episode time (s).
    pub time: f32,
    /// Steps taken in this episode.
    pub step: u32,
    /// The seed this episode's streams derive from (reproduce it with `reset(Some(seed))` on a fresh env).
    pub episode_seed: u64,
    /// Per reading (same order), the noise-free point the return really came from: the hit of
    /// the cone ray that returned, world frame (m); the reading's `point` when there is no
    /// return. A single-zone sensor cannot report it (it does not know which part of its cone
    /// returned): it exists for oracle baselines (`insideout paper --oracle-hits`) and checks.
    pub true_hits: Vec<[f32; 3]>,
    /// Per reading (same order), what its return really hit, as the physics engine knows it:
    /// the person, the arm, static geometry, nothing within range, or a dropout. A real sensor
    /// never reports it; the robot's own estimate is the [`crate::Twin`]'s. Scorers read it
    /// (which frames saw the person, how well the twin associates), and the `--oracle-labels`
    /// baselines hand it to the estimators in the twin's place.
    pub labels: Vec<Label>,
}

impl Info {
    /// Copies `other` into `self`, reusing `self`'s buffer (no allocation once sized).
    pub fn copy_from(&mut self, other: &Info) {
        self.human = other.human;
        self.robot = other.robot;
        self.min_separation = other.min_separation;
        self.time = other.time;
        self.step = other.step;
        self.episode_seed = other.episode_seed;
        self.true_hits.clone_from(&other.true_hits);
        self.labels.clone_from(&other.labels);
    }

    /// Number of readings whose return truly came from the person.
    pub fn human_returns(&self) -> usize {
        self.labels.iter().filter(|l| **l == Label::Human).count()
    }
}
