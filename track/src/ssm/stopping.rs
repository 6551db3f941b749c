//! [`StoppingModel`]: how long the arm takes to stop from its current joint speeds (`T_s`) and
//! how far its closest point travels toward the person meanwhile (`S_s`). A stop is not
//! instantaneous: each joint keeps its speed for `delay`, then brakes at its deceleration
//! limit until it rests (ISO 10218-1:2011, Annex B asks the maker for these figures; a UR10's
//! manual lists them per joint and payload).

use insideout_env::NUM_JOINTS;
use serde::{Deserialize, Serialize};

use crate::error::TrackError;
use crate::validate::{check_deceleration, check_time, path};

/// A stop's duration and the distance its closest point covers toward the person.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Stop {
    /// `T_s` (s): until the slowest joint rests.
    pub time: f32,
    /// `S_s` (m), >= 0: the closest point's travel toward the person, counting only the joints
    /// that move it toward.
    pub distance: f32,
}

/// The arm's stop. `Default`: this simulator's UR10, whose speed override brakes every joint
/// at `robot.max_accel` (10 rad/s²) and whose motors follow the braking target about 20 ms
/// late (measured: a stop from 2.1 rad/s at the base rests after 0.21–0.24 s).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StoppingModel {
    /// Each joint's deceleration while stopping (rad/s²), > 0, base to wrist 3. Default 10
    /// for all six: the env's `robot.max_accel`, the rate its speed override slows at.
    pub deceleration: [f32; NUM_JOINTS],
    /// Time from the stop command to braking at full deceleration (s), >= 0: the motor and
    /// controller lag. Default 0.02 (the env's motors: damping / stiffness = 200 / 10⁴ s).
    pub delay: f32,
}

impl Default for StoppingModel {
    fn default() -> Self {
        StoppingModel {
            deceleration: [10.0; NUM_JOINTS],
            delay: 0.02,
        }
    }
}

impl StoppingModel {
    /// Checks the fields; `prefix` is this block's dotted path (`stopping`).
    pub fn validate(&self, prefix: &str) -> Result<(), TrackError> {
        check_deceleration(prefix, &self.deceleration)?;
        check_time(&path(prefix, "delay"), self.delay, true)
    }

    /// `T_s` (s) from joint speeds `qd` (rad/s): the delay, then the longest joint's braking.
    pub fn stopping_time(&self, qd: &[f32; NUM_JOINTS]) -> f32 {
        let brake = (0..NUM_JOINTS)
            .map(|j| qd[j].abs() / self.deceleration[j])
            .fold(0.0, f32::max);
        self.delay + brake
    }

    /// The stop from joint speeds `qd` (rad/s), where `gains[j]` (m/rad) is how far joint `j`
    /// moves the closest arm point toward the person per radian ([`super::Approach::gains`]).
    /// With the gains frozen over the stop (a stop is a fraction of a second), joint `j`
    /// turns `qd_j (delay + |qd_j| / (2 a_j))`, and only the joints that move the point toward
    /// the person count: `S_s = Σ_j max(0, gains_j qd_j) (delay + |qd_j| / (2 a_j))`. A joint
    /// moving away must not cancel one approaching: the joints brake at different rates, so
    /// the one moving away may rest first while the other still approaches (ISO/TS 15066
    /// asks for the arm's travel toward the person, not a net displacement).
    pub fn stop(&self, qd: &[f32; NUM_JOINTS], gains: &[f32; NUM_JOINTS]) -> Stop {
        let distance: f32 = (0..NUM_JOINTS)
            .map(|j| {
                let toward = (gains[j] * qd[j]).max(0.0);
                toward * (self.delay + qd[j].abs() / (2.0 * self.deceleration[j]))
            })
            .sum();
        Stop {
            time: self.stopping_time(qd),
            distance,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stop_time_and_distance_by_hand() {
        let m = StoppingModel {
            deceleration: [10.0, 10.0, 20.0, 10.0, 10.0, 10.0],
            delay: 0.02,
        };
        let qd = [2.0, 0.0, -3.0, 0.0, 0.0, 0.0];
        // Joint 0: 0.2 s; joint 2: 3 / 20 = 0.15 s; plus the delay.
        assert!((m.stopping_time(&qd) - 0.22).abs() < 1e-6);
        // Joint 0 turns 2·(0.02 + 0.1) = 0.24 rad, joint 2 -3·(0.02 + 0.075) = -0.285 rad.
        let gains = [1.0, 5.0, -0.5, 0.0, 0.0, 0.0];
        let s = m.stop(&qd, &gains);
        assert!((s.distance - (0.24 + 0.1425)).abs() < 1e-6, "{s:?}");
        // Both moving away: no distance toward the person, the same time.
        let away = m.stop(&qd.map(|v| -v), &gains);
        assert_eq!(away.distance, 0.0);
        assert!((away.time - 0.22).abs() < 1e-6);
        // One toward, one away: the one away does not cancel (joint 0 approaches 0.24 m,
        // joint 2 recedes 0.1425 m; a net sum would say 0.0975).
        let mixed = m.stop(&qd, &[1.0, 0.0, 0.5, 0.0, 0.0, 0.0]);
        assert!((mixed.distance - 0.24).abs() < 1e-6, "{mixed:?}");
        // At rest: only the delay.
        assert_eq!(
            m.stop(&[0.0; 6], &gains),
            Stop {
                time: 0.02,
                distance: 0.0
            }
        );
    }
}
