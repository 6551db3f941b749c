//! [`Watchdog`]: the robot's check that the streams it decides from are alive, before the eyes
//! or the controller read a frame. A frame whose time stamp does not advance is stale (the
//! interface stopped updating: deciding from it would move the arm on a picture of the past),
//! and joint angles that stand still to the last bit while the same frame reports the joints
//! moving are a frozen joint-state stream (integrating a reported speed always moves a
//! floating-point angle). Either is a fault: the controller's safe state is a protective stop.
//!
//! What it cannot see: a joint-state stream frozen while the arm stood still reports a
//! consistent standstill; only a sequence counter or time stamp per stream (which the env's
//! single [`Observation::time`] does not model) would show it.

use std::cmp::Ordering;

use insideout_env::{NUM_JOINTS, Observation};

/// Reported joint motion over one frame (rad) above which unchanged angles are a frozen
/// stream: far above the rounding of an f32 angle (below 1e-6 rad within ±2π).
const MOVED: f32 = 1e-4;

/// Why a frame is not fit to decide from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StreamFault {
    /// The frame's time stamp is not later than the last frame's.
    Stale,
    /// The joint angles equal the last frame's although its speeds say a joint moved.
    FrozenJoints,
}

/// Watches one robot's stream of observations. [`Watchdog::reset`] between episodes.
#[derive(Clone, Debug, Default)]
pub struct Watchdog {
    last: Option<(f32, [f32; NUM_JOINTS])>,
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
        let fault = match self.last {
            // A NaN stamp is no later than anything.
            Some((t, _)) if obs.time.partial_cmp(&t) != Some(Ordering::Greater) => {
                Some(StreamFault::Stale)
            }
            Some((_, q))
                if q == obs.joint_angles
                    && obs.joint_velocities.iter().any(|v| v.abs() * dt > MOVED) =>
            {
                Some(StreamFault::FrozenJoints)
            }
            _ => None,
        };
        self.last = Some((obs.time, obs.joint_angles));
        fault
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(time: f32, q0: f32, qd0: f32) -> Observation {
        let mut o = Observation {
            time,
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
        // After a reset the first frame has nothing to be compared with.
        w.reset();
        assert_eq!(w.check(&frame(0.0, 0.02, 0.5), 0.03), None);
    }
}
