//! [`Frame`]: a link's world pose as a rotation matrix and translation, the form in which the
//! analytic caster transforms sensor origins and ray directions from the link frame to the
//! world frame.
//!
//! A pose's quaternion costs about twice the arithmetic of a matrix per transformed vector, and
//! a scan transforms several vectors per sensor, so each link's quaternion is converted once per
//! scan. (The ranger model transforms a reading's geometry with the quaternion itself: the two
//! agree only to float rounding, and the quaternion keeps the readings, and every figure
//! measured on them, bit for bit what they were.)

use rapier3d::prelude::{Pose, Vector};

use crate::robot::NUM_JOINTS;
use crate::simd::{F, Packet};

/// A link's world pose: rotation matrix columns `c0`, `c1`, `c2` and translation `t`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Frame {
    pub c0: Vector,
    pub c1: Vector,
    pub c2: Vector,
    pub t: Vector,
}

impl Frame {
    /// The frame of `pose` (its unit quaternion as a matrix).
    #[inline]
    pub fn of(pose: &Pose) -> Frame {
        let q = pose.rotation;
        let (x2, y2, z2) = (q.x + q.x, q.y + q.y, q.z + q.z);
        let (xx, xy, xz) = (q.x * x2, q.x * y2, q.x * z2);
        let (yy, yz, zz) = (q.y * y2, q.y * z2, q.z * z2);
        let (wx, wy, wz) = (q.w * x2, q.w * y2, q.w * z2);
        Frame {
            c0: Vector::new(1.0 - (yy + zz), xy + wz, xz - wy),
            c1: Vector::new(xy - wz, 1.0 - (xx + zz), yz + wx),
            c2: Vector::new(xz + wy, yz - wx, 1.0 - (xx + yy)),
            t: pose.translation,
        }
    }

    /// The frames of every link's pose, base first.
    pub fn of_links(poses: &[Pose; NUM_JOINTS + 1]) -> [Frame; NUM_JOINTS + 1] {
        poses.each_ref().map(Frame::of)
    }

    /// A link-frame direction in the world frame.
    #[inline(always)]
    pub fn vector(&self, v: Vector) -> Vector {
        self.c0 * v.x + self.c1 * v.y + self.c2 * v.z
    }

    /// A link-frame point in the world frame.
    #[inline(always)]
    pub fn point(&self, p: Vector) -> Vector {
        self.vector(p) + self.t
    }

    /// Four link-frame directions (x, y and z lanes) in the world frame.
    #[inline(always)]
    pub fn packet(&self, lanes: &[F; 3]) -> Packet {
        Packet::rotated(lanes, self.c0, self.c1, self.c2)
    }

    /// Four link-frame points (x, y and z lanes) in the world frame.
    #[inline(always)]
    pub fn points(&self, lanes: &[F; 3]) -> [F; 3] {
        let p = self.packet(lanes);
        [
            p.x + F::splat(self.t.x),
            p.y + F::splat(self.t.y),
            p.z + F::splat(self.t.z),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rapier3d::prelude::Rotation;

    /// The matrix transforms what the pose's quaternion transforms, to rounding.
    #[test]
    fn a_frame_moves_points_and_directions_as_its_pose_does() {
        let pose = Pose::from_parts(
            Vector::new(0.3, -1.2, 0.8),
            Rotation::from_scaled_axis(Vector::new(0.4, -1.1, 2.0)),
        );
        let f = Frame::of(&pose);
        for v in [
            Vector::X,
            Vector::new(0.2, -0.7, 1.9),
            Vector::new(-3.0, 0.1, 0.5),
        ] {
            assert!((f.vector(v) - pose.rotation * v).length() < 1e-6 * v.length().max(1.0));
            assert!((f.point(v) - pose.transform_point(v)).length() < 3e-6);
        }
    }
}
