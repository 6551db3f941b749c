//! [`Observation`]: what the robot senses in one frame — its readings and its own joint state.
//! Nothing in it is ground truth (that is [`crate::Info`]), so a detector, a tracker or a
//! policy that takes an observation cannot read the answer by accident.

use serde::{Deserialize, Serialize};

use crate::reading::Reading;
use crate::robot::NUM_JOINTS;

/// What the robot senses: one reading per sensor and its own joint state.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    /// One reading per sensor, in [`crate::SensorLayout`] order (ring-major).
    pub readings: Vec<Reading>,
    /// Joint angles (rad).
    pub joint_angles: [f32; NUM_JOINTS],
    /// Joint velocities (rad/s).
    pub joint_velocities: [f32; NUM_JOINTS],
    /// Episode time (s): the readings' time stamp.
    pub time: f32,
    /// The joint-state sample's time stamp (s): when `joint_angles` and `joint_velocities`
    /// were measured. The env samples them with the readings, so it equals `time`; a real arm
    /// stamps its joint-state stream on its own (a UR's RTDE `timestamp`), and a stamp that
    /// stops advancing is a frozen stream, which the joint angles alone cannot show while the
    /// arm stands still.
    #[serde(default)]
    pub joints_time: f32,
}

impl Observation {
    /// Copies `other` into `self`, reusing `self`'s buffer (no allocation once sized).
    pub fn copy_from(&mut self, other: &Observation) {
        self.readings.clone_from(&other.readings);
        self.joint_angles = other.joint_angles;
        self.joint_velocities = other.joint_velocities;
        self.time = other.time;
        self.joints_time = other.joints_time;
    }

    /// Appends the flat vector of [`crate::Env::observation_space`] to `out`.
    pub fn write_flat(&self, out: &mut Vec<f32>) {
        out.extend(self.readings.iter().map(|r| r.distance));
        out.extend_from_slice(&self.joint_angles);
        out.extend_from_slice(&self.joint_velocities);
    }
}
