//! [`Reading`]: one sensor's (or one zone's) output in one frame — what a real robot has: the
//! measured range, the sensor's status and reported range sigma, and the sensor's pose from its
//! own kinematics, all in the world frame. No ground truth lives here: what the return hit is
//! [`crate::Info::labels`] and where it really came from [`crate::Info::true_hits`]; telling the
//! person from the background is the robot's own job ([`crate::Twin`]).

use serde::{Deserialize, Serialize};

use crate::status::Status;

/// One sensor's reading, in the world frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Reading {
    /// Measured distance (m), noise included, clamped to [0, max_range] as the sensor's output
    /// register is. `max_range` when there is no return or a dropout.
    pub distance: f32,
    /// Sensor origin, world frame (m).
    pub origin: [f32; 3],
    /// Unit centre direction of the sensor (its frame's +z), world frame; for a zone of a
    /// multizone sensor, the zone's centre ray.
    pub direction: [f32; 3],
    /// Unit reference direction of the sensor frame (its +x; for a ring sensor, along the
    /// link), perpendicular to the sensor's axis (for a single-zone sensor, to `direction`):
    /// with `direction` it fixes the sensor's orientation, from the robot's own kinematics,
    /// which a model of the cone's ray pattern needs (a zone's, [`crate::Cone::pattern`]).
    pub up: [f32; 3],
    /// `origin + distance · direction`: where a robot that only knows its own kinematics places
    /// the return (which part of the cone returned is unknown to a single-zone sensor). World
    /// frame (m).
    pub point: [f32; 3],
    /// The sensor's own status of the reading ([`Status::Valid`] for a measured return).
    #[serde(default)]
    pub status: Status,
    /// The range standard deviation the sensor reports with the reading (m): its noise model
    /// at the reported distance (a multizone driver's `range_sigma_mm`). 0 when unknown (a
    /// hand-built reading): consumers then use the layout's noise model.
    #[serde(default)]
    pub sigma: f32,
}

impl Reading {
    /// Sets `point` from `origin`, `direction` and `distance`, after any of them changed (a
    /// monitor that rewrote the range, a pose recomputed from other joint angles).
    pub fn place(&mut self) {
        self.point = std::array::from_fn(|k| self.origin[k] + self.distance * self.direction[k]);
    }
}
