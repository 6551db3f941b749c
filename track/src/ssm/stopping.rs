//! [`StoppingModel`]: how long the arm takes to stop from its current joint speeds (`T_s`) and
//! how far any point of an arm part can travel meanwhile (`S_s`). A stop is not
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
    /// `S_s` (m), >= 0: a bound on how far any point of the arm part travels while stopping.
    pub distance: f32,
}

/// What [`StoppingModel::stop`] needs of an arm part's geometry (world frame, m): how far its
/// points are from each joint now, and how far they can ever be.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Levers {
    /// For each joint, the farthest any point of the part is from the joint's axis now (m);
    /// 0 for the joints after the part.
    pub axis: [f32; NUM_JOINTS],
    /// For each joint, a bound on any point of the part's distance from the joint's origin
    /// that no motion of the joints can break (m): the rigid chain of link lengths from it to
    /// the part's farther end; 0 for the joints after the part.
    pub chain: [f32; NUM_JOINTS],
}

impl Levers {
    /// Every joint `reach` (m) from every point, now and ever: the bound when the part is
    /// not known.
    pub fn uniform(reach: f32) -> Self {
        Levers {
            axis: [reach; NUM_JOINTS],
            chain: [reach; NUM_JOINTS],
        }
    }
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

    /// The stop from joint speeds `qd` (rad/s) of the arm part whose geometry `levers` gives
    /// ([`super::Approach::levers`]). Joint `j` turns `θ_j = |qd_j| (delay + |qd_j| / (2 a_j))`
    /// while stopping. A point of the part moves at most `Σ_j |qd_j| r_j` (m/s), `r_j` its
    /// distance from joint `j`'s axis, and `r_j` grows during the stop only by what the later
    /// joints move the point, at most `Σ_{k>j} chain_k θ_k`. So no point of the part travels,
    /// in any direction, further than
    /// `S_s = Σ_j θ_j (axis_j + Σ_{k>j} chain_k θ_k)`:
    /// ISO/TS 15066's `S_s`, the distance the robot travels while stopping. Neither the
    /// direction a joint turns nor a joint moving away can lower it: the first-order projection
    /// on the line to the person is not a bound (a joint turning a point tangentially still
    /// brings it closer by the arc's sagitta, and the part's closest point slides along it;
    /// `tests/stopping.rs`: from the env's own stops, the projection under-estimated the travel
    /// toward a person by up to 0.17 m).
    pub fn stop(&self, qd: &[f32; NUM_JOINTS], levers: &Levers) -> Stop {
        let turn: [f32; NUM_JOINTS] = std::array::from_fn(|j| {
            qd[j].abs() * (self.delay + qd[j].abs() / (2.0 * self.deceleration[j]))
        });
        let distance: f32 = (0..NUM_JOINTS)
            .map(|j| {
                let drift: f32 = (j + 1..NUM_JOINTS).map(|k| levers.chain[k] * turn[k]).sum();
                turn[j] * (levers.axis[j] + drift)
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
        // Joint 0 turns 2·(0.02 + 0.1) = 0.24 rad, joint 2 3·(0.02 + 0.075) = 0.285 rad. With
        // axis distances 1 and 0.5 m, joint 0's radius may grow by joint 2's travel, 2 m ·
        // 0.285: S_s = 0.24·(1 + 0.57) + 0.285·0.5, whichever way the joints turn (a joint
        // moving away does not cancel one approaching).
        let levers = Levers {
            axis: [1.0, 5.0, 0.5, 0.0, 0.0, 0.0],
            chain: [3.0, 2.5, 2.0, 0.0, 0.0, 0.0],
        };
        let s = m.stop(&qd, &levers);
        assert!((s.distance - (0.24 * 1.57 + 0.1425)).abs() < 1e-6, "{s:?}");
        let back = m.stop(&qd.map(|v| -v), &levers);
        assert_eq!(back, s);
        assert!((back.time - 0.22).abs() < 1e-6);
        // Joint 2 alone: nothing after it to grow its radius.
        let alone = m.stop(&[0.0, 0.0, -3.0, 0.0, 0.0, 0.0], &levers);
        assert!((alone.distance - 0.1425).abs() < 1e-6, "{alone:?}");
        // At rest: only the delay.
        assert_eq!(
            m.stop(&[0.0; 6], &levers),
            Stop {
                time: 0.02,
                distance: 0.0
            }
        );
    }
}
