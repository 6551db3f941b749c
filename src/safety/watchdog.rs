//! [`Watchdog`]: the robot's check that the streams it decides from are alive, before the eyes
//! or the controller read a frame. A frame whose readings' time stamp does not advance is
//! stale (the interface stopped updating: deciding from it would move the arm on a picture of
//! the past). A joint-state sample whose own stamp does not advance is a frozen joint-state
//! stream — the only way to see one frozen while the arm stood still, since its angles then
//! report a consistent standstill while the arm resumes unseen — and joint angles that stand
//! still to the last bit while the same sample reports the joints moving are a frozen
//! register behind a live stamp (integrating a reported speed always moves a floating-point
//! angle). Each is a fault: the controller's safe state is a protective stop.

use std::cmp::Ordering;

use insideout_env::{NUM_JOINTS, Observation};

/// Reported joint motion over one frame (rad) above which unchanged angles are a frozen
/// stream: far above the rounding of an f32 angle (below 1e-6 rad within ±2π).
const MOVED: f32 = 1e-4;

/// Why a frame is not fit to decide from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StreamFault {
    /// The readings' time stamp is not later than the last frame's.
    Stale,
    /// The joint-state stamp is not later than the last frame's, or the joint angles equal
    /// the last frame's although its speeds say a joint moved.
    FrozenJoints,
}

/// Watches one robot's stream of observations. [`Watchdog::reset`] between episodes.
#[derive(Clone, Debug, Default)]
pub struct Watchdog {
    /// The last frame's readings stamp, joint-state stamp and joint angles.
    last: Option<(f32, f32, [f32; NUM_JOINTS])>,
}

impl Watchdog {
    /// A watchdog that has seen no frame.
    pub fn new() -> Watchdog {
        Watchdog::default()
    }

    /// Forgets the last frame.
    pub fn reset(&mut self) {
        self.last = None;
    }

    /// Checks `obs`, `dt` seconds of sensing after the last frame, and remembers it.
    pub fn check(&mut self, obs: &Observation, dt: f32) -> Option<StreamFault> {
        // A NaN stamp is no later than anything.
        let later = |now: f32, then: f32| now.partial_cmp(&then) == Some(Ordering::Greater);
        let fault = match self.last {
            Some((t, _, _)) if !later(obs.time, t) => Some(StreamFault::Stale),
            Some((_, tj, _)) if !later(obs.joints_time, tj) => Some(StreamFault::FrozenJoints),
            Some((_, _, q))
                if q == obs.joint_angles
                    && obs.joint_velocities.iter().any(|v| v.abs() * dt > MOVED) =>
            {
                Some(StreamFault::FrozenJoints)
            }
            _ => None,
        };
        self.last = Some((obs.time, obs.joints_time, obs.joint_angles));
        fault
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(time: f32, q0: f32, qd0: f32) -> Observation {
        let mut o = Observation {
            time,
            joints_time: time,
            ..Observation::default()
        };
        o.joint_angles[0] = q0;
        o.joint_velocities[0] = qd0;
        o
    }

    #[test]
    fn stale_and_frozen_frames_are_caught_and_honest_ones_are_not() {
        let mut w = Watchdog::new();
        assert_eq!(w.check(&frame(0.0, 0.0, 0.5), 0.03), None);
        assert_eq!(w.check(&frame(0.03, 0.015, 0.5), 0.03), None);
        // A standstill repeats its angles honestly.
        assert_eq!(w.check(&frame(0.06, 0.015, 0.0), 0.03), None);
        assert_eq!(w.check(&frame(0.09, 0.015, 0.0), 0.03), None);
        // The same stamp again: stale, whatever it holds.
        assert_eq!(
            w.check(&frame(0.09, 0.02, 0.0), 0.03),
            Some(StreamFault::Stale)
        );
        // Angles frozen while the frame says joint 0 turns at 0.5 rad/s.
        assert_eq!(w.check(&frame(0.12, 0.025, 0.5), 0.03), None);
        assert_eq!(
            w.check(&frame(0.15, 0.025, 0.5), 0.03),
            Some(StreamFault::FrozenJoints)
        );
        // A speed too small to move an angle by MOVED in a frame is not evidence.
        assert_eq!(w.check(&frame(0.18, 0.025, 0.001), 0.03), None);
        // Fresh readings beside a joint-state sample whose stamp stalled, at a standstill.
        let mut stalled = frame(0.21, 0.025, 0.0);
        stalled.joints_time = 0.18;
        assert_eq!(w.check(&stalled, 0.03), Some(StreamFault::FrozenJoints));
        // After a reset the first frame has nothing to be compared with.
        w.reset();
        assert_eq!(w.check(&frame(0.0, 0.02, 0.5), 0.03), None);
    }
}
