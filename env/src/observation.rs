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
    /// Episode time (s).
    pub time: f32,
}

impl Observation {
    /// Copies `other` into `self`, reusing `self`'s buffer (no allocation once sized).
    pub fn copy_from(&mut self, other: &Observation) {
        self.readings.clone_from(&other.readings);
        self.joint_angles = other.joint_angles;
        self.joint_velocities = other.joint_velocities;
        self.time = other.time;
    }

    /// Appends the flat vector of [`crate::Env::observation_space`] to `out`.
    pub fn write_flat(&self, out: &mut Vec<f32>) {
        out.extend(self.readings.iter().map(|r| r.distance));
        out.extend_from_slice(&self.joint_angles);
        out.extend_from_slice(&self.joint_velocities);
    }
}
