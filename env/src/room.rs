//! [`Room`]: the fenced floor the person walks on, a square centred on the robot base minus a
//! keep-out disc around the base axis. Defined once: the simulator confines its walker to it,
//! and trackers are given the same cell (an installer knows the fence; see `track`).

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::validate::{check_finite, check_positive_at_most};

/// The legal region of the person's floor centre, world frame: `|x|, |y| <= half` and
/// `hypot(x, y) >= keep_out` (m). `Default`: a 4 m square, a 0.6 m disc (the paper's scale).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Room {
    /// Half side of the square (m), in (0, 50]. Default 2.0.
    pub half: f32,
    /// Radius of the disc around the base the person's centre never enters (m), in
    /// [0, half). Default 0.6 (keeps the person out of the arm's base, which rapier's
    /// multibody does not survive being pushed into).
    pub keep_out: f32,
}

impl Default for Room {
    fn default() -> Self {
        Room {
            half: 2.0,
            keep_out: 0.6,
        }
    }
}

impl Room {
    /// Checks the fields; `prefix` is the dotted path of this room in its config (`room`).
    pub fn validate(&self, prefix: &str) -> Result<(), ConfigError> {
        check_positive_at_most(&format!("{prefix}.half"), self.half, 50.0)?;
        check_finite(&format!("{prefix}.keep_out"), self.keep_out)?;
        if !(self.keep_out >= 0.0 && self.keep_out < self.half) {
            return Err(ConfigError::invalid(
                format!("{prefix}.keep_out"),
                self.keep_out,
                format!("must be in [0, {prefix}.half = {})", self.half),
            ));
        }
        Ok(())
    }

    /// Whether a floor point lies in the square and outside the keep-out disc.
    pub fn contains(&self, p: [f32; 2]) -> bool {
        p[0].abs() <= self.half && p[1].abs() <= self.half && p[0].hypot(p[1]) >= self.keep_out
    }

    /// How far the point lies outside the square (m, 0 inside; the keep-out disc is ignored
    /// because a detector may legitimately report a point a little inside it).
    pub fn distance_outside(&self, p: [f32; 2]) -> f32 {
        let dx = (p[0].abs() - self.half).max(0.0);
        let dy = (p[1].abs() - self.half).max(0.0);
        dx.hypot(dy)
    }

    /// The nearest legal point: clamped into the square, then pushed out of the disc radially
    /// (a point on the base axis goes to `(keep_out, 0)`).
    pub fn project(&self, p: [f32; 2]) -> [f32; 2] {
        let x = p[0].clamp(-self.half, self.half);
        let y = p[1].clamp(-self.half, self.half);
        // Plainly outside the disc (by 0.1 mm, more than the squares' rounding): no root.
        let clear = self.keep_out + 1e-4;
        if x * x + y * y >= clear * clear {
            return [x, y];
        }
        let r = x.hypot(y);
        if r >= self.keep_out {
            [x, y]
        } else if r > 1e-6 {
            [x * self.keep_out / r, y * self.keep_out / r]
        } else {
            [self.keep_out, 0.0]
        }
    }

    /// Whether a body of radius `r` centred anywhere in the room has space: the annulus between
    /// the disc and the square must be wider than the body.
    pub fn fits(&self, r: f32) -> bool {
        self.half >= self.keep_out + 2.0 * r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn project_contains_and_distance() {
        let room = Room::default();
        assert_eq!(room.project([3.0, -3.0]), [2.0, -2.0]);
        let p = room.project([0.1, 0.0]);
        assert!((p[0] - 0.6).abs() < 1e-6 && p[1] == 0.0);
        assert_eq!(room.project([0.0, 0.0]), [0.6, 0.0]);
        assert!(room.contains([1.0, 1.0]) && !room.contains([0.3, 0.3]));
        assert!(!room.contains([2.01, 0.0]));
        assert!((room.distance_outside([3.0, 0.0]) - 1.0).abs() < 1e-6);
        assert!((room.distance_outside([3.0, 3.0]) - 2f32.sqrt()).abs() < 1e-6);
        assert_eq!(room.distance_outside([0.1, 0.1]), 0.0);
    }

    #[test]
    fn bad_rooms_name_the_field() {
        for (r, field) in [
            (
                Room {
                    half: 0.0,
                    keep_out: 0.0,
                },
                "room.half",
            ),
            (
                Room {
                    half: f32::NAN,
                    keep_out: 0.1,
                },
                "room.half",
            ),
            (
                Room {
                    half: 0.5,
                    keep_out: 0.6,
                },
                "room.keep_out",
            ),
            (
                Room {
                    half: 2.0,
                    keep_out: -0.1,
                },
                "room.keep_out",
            ),
        ] {
            let e = r.validate("room").unwrap_err().to_string();
            assert!(e.contains(field), "{r:?}: {e}");
        }
        Room::default().validate("room").unwrap();
    }
}
