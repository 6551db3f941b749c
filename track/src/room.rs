//! The fenced cell as the particle loops need it: [`reflect`] keeps every particle inside the
//! env's [`Room`] (a square minus the keep-out disc around the base), [`keep_clear`] out of the
//! cell's fixtures (the env's [`Footprints`]: walls, pillars, tables), and [`validate_room`]
//! turns the room's own check into this crate's error. The room itself is defined once, in
//! `insideout-env`; trackers are given it as a constructor argument, because an installer knows
//! the fence, not because the simulator told them.

use insideout_env::{Footprints, Room};

use crate::error::TrackError;
use crate::validate::from_env;

/// Checks a tracker's room; the error names `room.half` or `room.keep_out`.
pub(crate) fn validate_room(room: &Room) -> Result<(), TrackError> {
    room.validate("room").map_err(from_env)
}

/// Reflects particles in place at the square's walls and the keep-out disc, turning their
/// velocity so they move back in (a person at a wall turns round, as the env's walker does).
/// Written branch-free over slices so it vectorises.
pub fn reflect(room: &Room, x: &mut [f32], y: &mut [f32], vx: &mut [f32], vy: &mut [f32]) {
    // Most particles are inside: a cheap vectorised test per block of 64 skips the full
    // reflection where no particle of the block left the room.
    const BLOCK: usize = 64;
    let n = x.len().min(y.len()).min(vx.len()).min(vy.len());
    let (h, k2) = (room.half, room.keep_out * room.keep_out);
    let mut start = 0;
    while start < n {
        let end = (start + BLOCK).min(n);
        let mut out = false;
        for i in start..end {
            let (px, py) = (x[i], y[i]);
            // Written so NaN counts as outside.
            out |= !(px.abs() <= h && py.abs() <= h && px * px + py * py >= k2);
        }
        if out {
            reflect_all(
                room,
                &mut x[start..end],
                &mut y[start..end],
                &mut vx[start..end],
                &mut vy[start..end],
            );
        }
        start = end;
    }
}

/// Moves particles in place out of every fixture they entered, turning the velocity component
/// that points into it (a person at a pillar turns as at a wall, as the env's walker does).
/// A per-particle loop, unlike [`reflect`]: a cell with fixtures is the rarer case, and the
/// empty cell's loops are untouched.
pub fn keep_clear(
    fixtures: &Footprints,
    x: &mut [f32],
    y: &mut [f32],
    vx: &mut [f32],
    vy: &mut [f32],
) {
    if fixtures.is_empty() {
        return;
    }
    let n = x.len().min(y.len()).min(vx.len()).min(vy.len());
    for i in 0..n {
        if let Some((clear, [ax, ay])) = fixtures.nearest([x[i], y[i]])
            && clear < 0.0
        {
            let va = vx[i] * ax + vy[i] * ay;
            if va < 0.0 {
                vx[i] -= 2.0 * va * ax;
                vy[i] -= 2.0 * va * ay;
            }
            [x[i], y[i]] = fixtures.project([x[i], y[i]]);
        }
    }
}

fn reflect_all(room: &Room, x: &mut [f32], y: &mut [f32], vx: &mut [f32], vy: &mut [f32]) {
    let h = room.half;
    let k = room.keep_out;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reflect_keeps_points_legal_and_turns_velocity() {
        let room = Room::default();
        let mut x = vec![2.3, -2.1, 0.1, 0.0, 1.0, 9.0];
        let mut y = vec![0.0, 1.0, 0.2, 0.0, -2.5, 1.0];
        let mut vx = vec![1.0, -1.0, -1.0, 0.0, 0.0, 1.0];
        let mut vy = vec![0.0, 0.0, 0.0, 0.0, -1.0, 0.0];
        reflect(&room, &mut x, &mut y, &mut vx, &mut vy);
        for i in 0..x.len() {
            assert!(room.contains([x[i], y[i]]), "{i}: ({}, {})", x[i], y[i]);
        }
        assert!((x[0] - 1.7).abs() < 1e-6 && vx[0] == -1.0);
        assert!((x[1] + 1.9).abs() < 1e-6 && vx[1] == 1.0);
        // (0.1, 0.2) moving -x: pushed to the disc's rim along its radius, the inward radial
        // velocity -1 · 0.447 reflected to +0.447.
        let radial = (vx[2] * x[2] + vy[2] * y[2]) / x[2].hypot(y[2]);
        assert!((radial - 0.447_214).abs() < 1e-5, "{radial}");
        assert!((x[2].hypot(y[2]) - 0.6).abs() < 1e-5);
        assert!((x[2] - 0.268_328).abs() < 1e-5, "{}", x[2]);
        // The base axis itself goes to (keep_out, 0).
        assert_eq!((x[3], y[3]), (0.6, 0.0));
        assert!((y[4] + 1.5).abs() < 1e-6 && vy[4] == 1.0);
        // 9 m, a step longer than the room: mirrored at +2 to -5, then at -2 to +1.
        assert!(
            (x[5] - 1.0).abs() < 1e-6 && vx[5] == 1.0,
            "{} {}",
            x[5],
            vx[5]
        );
    }

    #[test]
    fn keep_clear_moves_particles_out_of_a_pillar_and_turns_them() {
        use insideout_env::{Body, CellMap, CellShape};
        let cell = CellMap {
            shapes: vec![
                CellShape::FLOOR,
                CellShape::Capsule {
                    a: [1.0, 0.0, 0.0],
                    b: [1.0, 0.0, 2.5],
                    radius: 0.1,
                },
            ],
        };
        let f = Footprints::new(&cell, &Body::default());
        // Inside, moving in; inside, moving out; outside: only the first two move, only the
        // first turns.
        let (mut x, mut y) = (vec![0.8, 1.2, 0.0], vec![0.0, 0.0, 0.0]);
        let (mut vx, mut vy) = (vec![1.0, 1.0, 1.0], vec![0.0, 0.0, 0.0]);
        keep_clear(&f, &mut x, &mut y, &mut vx, &mut vy);
        assert!(
            (x[0] - 0.7).abs() < 1e-4 && vx[0] == -1.0,
            "{} {}",
            x[0],
            vx[0]
        );
        assert!(
            (x[1] - 1.3).abs() < 1e-4 && vx[1] == 1.0,
            "{} {}",
            x[1],
            vx[1]
        );
        assert_eq!((x[2], vx[2]), (0.0, 1.0));
        for i in 0..3 {
            assert!(f.contains([x[i], y[i]]));
        }
    }

    #[test]
    fn room_errors_name_the_field() {
        let bad = Room {
            half: 0.5,
            keep_out: 0.6,
        };
        assert_eq!(
            validate_room(&bad).unwrap_err().field(),
            Some("room.keep_out")
        );
        let bad = Room {
            half: f32::NAN,
            keep_out: 0.1,
        };
        assert_eq!(validate_room(&bad).unwrap_err().field(), Some("room.half"));
        validate_room(&Room::default()).unwrap();
    }
}
