//! [`Status`]: what the ranger itself says about a reading — the target status a ToF driver
//! reports beside each distance. It is the sensor's own flag, not the physics' label: a
//! reading can be `Invalid` although something was in range (the part could not range it).
//!
//! The codes are ours and stable (datasets, the Python binding); each maps onto the statuses
//! of ST's drivers (UM2884 for the VL53L5CX, the same for the VL53L7CX/L8CX):
//!
//! | code | status | ST target status | distance |
//! |---|---|---|---|
//! | 0 | [`Status::Valid`] | 5 (range complete: the only fully valid one) | the measured range |
//! | 1 | [`Status::NoTarget`] | no target detected (`nb_target_detected` = 0; VL53L0X: out of range) | `max_range` |
//! | 2 | [`Status::Invalid`] | any other than 5, 6 and 9 (3 sigma check, 4 phase consistency, 12 blur, ...) | `max_range` |
//! | 3 | [`Status::Dropout`] | — (no frame delivered: a bus error, a lost interrupt) | `max_range` |
//!
//! Out of range is no target: a return beyond the sensor's `max_range` gives `NoTarget`. An
//! `Invalid` or `Dropout` reading carries no evidence either way: its truth label is
//! [`crate::Label::Dropout`], and the [`crate::Twin`] classes it so from the status alone.

use serde::{Deserialize, Serialize};

/// The sensor's own status of one reading; see the module docs for the codes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// A target within range was ranged (ST status 5).
    Valid,
    /// Nothing within range.
    #[default]
    NoTarget,
    /// The sensor flagged the measurement as not to be used (ST statuses other than 5, 6, 9).
    Invalid,
    /// No measurement arrived.
    Dropout,
}

impl Status {
    /// Every status, in the order of their codes ([`Status::code`]).
    pub const ALL: [Status; 4] = [
        Status::Valid,
        Status::NoTarget,
        Status::Invalid,
        Status::Dropout,
    ];

    /// The status's numeric code: 0 valid, 1 no target, 2 invalid, 3 dropout.
    pub fn code(self) -> u8 {
        match self {
            Status::Valid => 0,
            Status::NoTarget => 1,
            Status::Invalid => 2,
            Status::Dropout => 3,
        }
    }

    /// The status of a code, `None` for an unknown one.
    pub fn from_code(c: u8) -> Option<Status> {
        Status::ALL.get(c as usize).copied()
    }

    /// Whether the distance is a measurement (only [`Status::Valid`]).
    pub fn is_valid(self) -> bool {
        self == Status::Valid
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_round_trip() {
        for (k, s) in Status::ALL.iter().enumerate() {
            assert_eq!(s.code() as usize, k);
            assert_eq!(Status::from_code(s.code()), Some(*s));
        }
        assert_eq!(Status::from_code(4), None);
        assert!(Status::Valid.is_valid() && !Status::Invalid.is_valid());
    }
}
