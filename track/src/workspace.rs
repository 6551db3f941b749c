//! The room the person walks in: a square centred on the robot base minus a keep-out disc
//! around the base axis. Filters use it to reject absurd measurements and to keep particles
//! (and the Kalman mean) inside the room during long gaps.

use insideout_env::HumanConfig;
use serde::{Deserialize, Serialize};

use crate::error::{TrackError, check_positive};

/// Legal region for the person's floor centre, world frame: `|x|, |y| <= half` and
/// `hypot(x, y) >= keep_out`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Workspace {
    /// Half side of the square (m). Default 2.0 (the env's default `workspace_half`).
    pub half: f32,
    /// Radius of the disc around the base the person's centre never enters (m). Default 0.6.
    pub keep_out: f32,
}

impl Default for Workspace {
    fn default() -> Self {
        Workspace {
            half: 2.0,
            keep_out: 0.6,
        }
    }
}

impl Workspace {
    /// The workspace the env's walking human is confined to.
    pub fn from_human(h: &HumanConfig) -> Self {
        Workspace {
            half: h.workspace_half,
            keep_out: h.keep_out,
        }
    }

    /// Checks the fields: `half` finite > 0, `keep_out` finite in [0, half).
    pub fn validate(&self) -> Result<(), TrackError> {
        check_positive("workspace.half", self.half, false)?;
        check_positive("workspace.keep_out", self.keep_out, true)?;
        if self.keep_out >= self.half {
            return Err(TrackError::config(
                "workspace.keep_out",
                format!(
                    "must be below workspace.half = {}, got {}",
                    self.half, self.keep_out
                ),
            ));
        }
        Ok(())
    }

    /// Whether the point lies in the square and outside the keep-out disc.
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

    /// The nearest legal point (clamp into the square, then push out of the disc radially).
    pub fn project(&self, p: [f32; 2]) -> [f32; 2] {
        let x = p[0].clamp(-self.half, self.half);
        let y = p[1].clamp(-self.half, self.half);
        let r = x.hypot(y);
        if r >= self.keep_out {
            [x, y]
        } else if r > 1e-6 {
            [x * self.keep_out / r, y * self.keep_out / r]
        } else {
            [self.keep_out, 0.0]
        }
    }

    /// Reflects particles in place at the square's walls and the keep-out disc, turning their
    /// velocity so they move back in (a person at a wall turns round, as the env's walker does).
    /// Written branch-free over slices so it vectorises.
    pub(crate) fn reflect(&self, x: &mut [f32], y: &mut [f32], vx: &mut [f32], vy: &mut [f32]) {
        // Most particles are inside: a cheap vectorised test per block of 64 skips the full
        // reflection where no particle of the block left the room.
        const BLOCK: usize = 64;
        let (h, k2) = (self.half, self.keep_out * self.keep_out);
        let mut start = 0;
        while start < x.len() {
            let end = (start + BLOCK).min(x.len());
            let mut out = false;
            for i in start..end {
                let (px, py) = (x[i], y[i]);
                // Written so NaN counts as outside.
                out |= !(px.abs() <= h && py.abs() <= h && px * px + py * py >= k2);
            }
            if out {
                self.reflect_all(
                    &mut x[start..end],
                    &mut y[start..end],
                    &mut vx[start..end],
                    &mut vy[start..end],
                );
            }
            start = end;
        }
    }

    fn reflect_all(&self, x: &mut [f32], y: &mut [f32], vx: &mut [f32], vy: &mut [f32]) {
        let h = self.half;
        let k = self.keep_out;
        let k2 = k * k;
        for i in 0..x.len() {
            let (mut px, mut py, mut ux, mut uy) = (x[i], y[i], vx[i], vy[i]);
            let hi = px > h;
            px = if hi { 2.0 * h - px } else { px };
            ux = if hi { -ux.abs() } else { ux };
            let lo = px < -h;
            px = if lo { -2.0 * h - px } else { px };
            ux = if lo { ux.abs() } else { ux };
            let hi = py > h;
            py = if hi { 2.0 * h - py } else { py };
            uy = if hi { -uy.abs() } else { uy };
            let lo = py < -h;
            py = if lo { -2.0 * h - py } else { py };
            uy = if lo { uy.abs() } else { uy };
            // A step longer than the room can overshoot the mirror: clamp the rest.
            px = px.clamp(-h, h);
            py = py.clamp(-h, h);
            let r2 = px * px + py * py;
            let inside = r2 < k2;
            let r = r2.sqrt().max(1e-6);
            let (nx, ny) = (px / r, py / r);
            let vr = ux * nx + uy * ny;
            let turn = inside && vr < 0.0;
            ux = if turn { ux - 2.0 * vr * nx } else { ux };
            uy = if turn { uy - 2.0 * vr * ny } else { uy };
            let at_axis = r2 < 1e-12;
            px = if inside {
                if at_axis { k } else { nx * k }
            } else {
                px
            };
            py = if inside {
                if at_axis { 0.0 } else { ny * k }
            } else {
                py
            };
            x[i] = px;
            y[i] = py;
            vx[i] = ux;
            vy[i] = uy;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reflect_keeps_points_legal_and_turns_velocity() {
        let ws = Workspace::default();
        let mut x = vec![2.3, -2.1, 0.1, 0.0, 1.0, 9.0];
        let mut y = vec![0.0, 1.0, 0.2, 0.0, -2.5, 1.0];
        let mut vx = vec![1.0, -1.0, -1.0, 0.0, 0.0, 1.0];
        let mut vy = vec![0.0, 0.0, 0.0, 0.0, -1.0, 0.0];
        ws.reflect(&mut x, &mut y, &mut vx, &mut vy);
        for i in 0..x.len() {
            assert!(ws.contains([x[i], y[i]]), "{i}: ({}, {})", x[i], y[i]);
        }
        assert!((x[0] - 1.7).abs() < 1e-6 && vx[0] == -1.0);
        assert!((x[1] + 1.9).abs() < 1e-6 && vx[1] == 1.0);
        let radial = (vx[2] * x[2] + vy[2] * y[2]) / x[2].hypot(y[2]);
        assert!(
            radial > 0.4,
            "inward radial velocity is reflected: {radial}"
        );
        assert!((x[2].hypot(y[2]) - 0.6).abs() < 1e-5);
        assert!((y[4] + 1.5).abs() < 1e-6 && vy[4] == 1.0);
    }

    #[test]
    fn project_and_validate() {
        let ws = Workspace::default();
        assert_eq!(ws.project([3.0, -3.0]), [2.0, -2.0]);
        let p = ws.project([0.1, 0.0]);
        assert!((p[0] - 0.6).abs() < 1e-6);
        assert!((ws.distance_outside([3.0, 0.0]) - 1.0).abs() < 1e-6);
        assert!(
            Workspace {
                half: 0.5,
                keep_out: 0.6
            }
            .validate()
            .is_err()
        );
        assert!(
            Workspace {
                half: f32::NAN,
                keep_out: 0.1
            }
            .validate()
            .is_err()
        );
        assert!(ws.validate().is_ok());
    }
}
