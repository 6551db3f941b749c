//! The geometry of the separation: the arm as its link capsules (the env's [`RobotModel`]:
//! the built-in UR10 or the config's URDF) against the person as a vertical capsule standing at a floor point.
//! [`ArmModel::closest_approach`] finds the closest pair of points, the separation between the
//! two surfaces, the line joining them, and for each joint how far one radian of it moves the
//! arm's closest point along that line (the row of the point's Jacobian that `v_r` and `S_s`
//! need).

use insideout_env::kinematics::LinkCapsule;
use insideout_env::rapier3d::prelude::Vector;
use insideout_env::{Body, ConfigError, NUM_JOINTS, RobotConfig, RobotModel};
use serde::{Deserialize, Serialize};

use super::stopping::Levers;

/// The closest approach of the arm to a person, world frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Approach {
    /// Surface-to-surface distance between the nearest link capsule and the person's capsule
    /// (m); negative when they overlap. The env's `Info::min_separation` for the same state.
    pub separation: f32,
    /// The link (1..=6) the closest point lies on.
    pub link: usize,
    /// The closest point on that link's capsule axis (m).
    pub arm_point: [f32; 3],
    /// The closest point on the person's axis (m).
    pub person_point: [f32; 3],
    /// Unit vector from `arm_point` toward `person_point`.
    pub direction: [f32; 3],
    /// For each joint, how far one radian moves `arm_point` along `direction` (m/rad): joint
    /// `j` turns about its axis `z_j` through `o_j`, so the gain is `direction · (z_j × (p -
    /// o_j))` for the joints before the link, 0 for those after it.
    pub gains: [f32; NUM_JOINTS],
    /// How far this link capsule's points are from each joint's axis now, and how far they
    /// can ever be from its origin: what `S_s` ([`super::StoppingModel::stop`]) needs, since
    /// a stop's travel is a path, not the first-order projection `gains` give.
    pub levers: Levers,
}

impl Approach {
    /// `v_r`: the speed of the arm's closest point toward the person (m/s, negative when it
    /// moves away) for joint speeds `qd` (rad/s).
    pub fn robot_speed(&self, qd: &[f32; NUM_JOINTS]) -> f32 {
        self.gains.iter().zip(qd).map(|(g, v)| g * v).sum()
    }

    /// The floor-plane part of `direction` (length at most 1): how much the separation grows
    /// per metre the person moves along each floor axis.
    pub fn along(&self) -> [f32; 2] {
        [self.direction[0], self.direction[1]]
    }
}

/// A bound on each joint's speed over a look-ahead (rad/s, base to wrist 3): joint `j` runs
/// somewhere in `[lo[j], hi[j]]` the whole time. `S_p` for a bound takes its worst case per
/// term: `v_r` from the end of each interval that moves the closest point toward the person
/// ([`SpeedBounds::worst_approach`]), `S_s` from the faster end ([`SpeedBounds::fastest`]).
/// An interval that excludes the speeds toward the person is what an arm known to move away
/// (or to be unable to turn round within the look-ahead) earns.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SpeedBounds {
    /// The lowest speed of each joint (rad/s), <= `hi`.
    pub lo: [f32; NUM_JOINTS],
    /// The highest speed of each joint (rad/s), >= `lo`.
    pub hi: [f32; NUM_JOINTS],
}

impl SpeedBounds {
    /// Exactly the speeds `qd` (rad/s): a one-point interval per joint.
    pub fn exact(qd: &[f32; NUM_JOINTS]) -> Self {
        SpeedBounds { lo: *qd, hi: *qd }
    }

    /// Any speed of magnitude up to `m[j]` (rad/s, >= 0), either way: the bound that knows
    /// nothing of where the joint runs now.
    pub fn symmetric(m: &[f32; NUM_JOINTS]) -> Self {
        SpeedBounds {
            lo: m.map(|v| -v),
            hi: *m,
        }
    }

    /// The largest `v_r` (m/s; negative when every joint can only move the point away) any
    /// speeds inside the bound give at gains `gains` (m/rad, [`Approach::gains`]):
    /// `Σ_j max(g_j lo_j, g_j hi_j)`, each joint at the end of its interval that moves the
    /// point toward the person most (or away least).
    pub fn worst_approach(&self, gains: &[f32; NUM_JOINTS]) -> f32 {
        (0..NUM_JOINTS)
            .map(|j| f32::max(gains[j] * self.lo[j], gains[j] * self.hi[j]))
            .sum()
    }

    /// Each joint's largest speed magnitude inside the bound (rad/s): `max(|lo|, |hi|)`, what
    /// `S_s` and `T_s` grow with whichever way the joint turns.
    pub fn fastest(&self) -> [f32; NUM_JOINTS] {
        std::array::from_fn(|j| self.lo[j].abs().max(self.hi[j].abs()))
    }

    /// Whether every joint speed of `qd` lies inside the bound, to `tol` rad/s.
    pub fn contains(&self, qd: &[f32; NUM_JOINTS], tol: f32) -> bool {
        (0..NUM_JOINTS).all(|j| qd[j] >= self.lo[j] - tol && qd[j] <= self.hi[j] + tol)
    }
}

/// The arm as speed and separation monitoring sees it: the robot model's link capsules in
/// their link frames (the same the env measures its separation with).
#[derive(Clone, Debug, PartialEq)]
pub struct ArmModel {
    model: RobotModel,
}

impl ArmModel {
    /// The built-in UR10 with capsule radii `link_radius` (m, links 1..=6).
    pub fn new(link_radius: &[f32; NUM_JOINTS]) -> Self {
        let robot = RobotConfig {
            link_radius: *link_radius,
            ..RobotConfig::default()
        };
        ArmModel::of(RobotModel::ur10(&robot))
    }

    /// The arm of a robot model.
    pub fn of(model: RobotModel) -> Self {
        ArmModel { model }
    }

    /// The arm of an env config (its `robot.model` or `robot.urdf`).
    ///
    /// # Errors
    /// As [`RobotModel::from_config`].
    pub fn from_robot(robot: &RobotConfig) -> Result<Self, ConfigError> {
        Ok(ArmModel::of(RobotModel::from_config(robot)?))
    }

    /// The link capsules, in their link frames.
    pub fn capsules(&self) -> &[LinkCapsule] {
        self.model.capsules()
    }

    /// The robot model the capsules belong to.
    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    /// An upper bound on how far from the base axis (horizontally) any point of the arm's
    /// surface can reach (m): every capsule segment laid end to end, plus the widest radius.
    pub fn reach(&self) -> f32 {
        let caps = self.capsules();
        let len: f32 = caps.iter().map(|c| (c.b - c.a).length()).sum();
        let r = caps.iter().map(|c| c.radius).fold(0.0, f32::max);
        len + r
    }

    /// The closest approach at joint angles `q` (rad) to a person of shape `body` standing at
    /// floor point `person` (m): of [`ArmModel::approaches`], the one with the smallest
    /// separation.
    pub fn closest_approach(
        &self,
        q: &[f32; NUM_JOINTS],
        person: [f32; 2],
        body: &Body,
    ) -> Approach {
        self.approaches(q, person, body)
            .into_iter()
            .min_by(|a, b| a.separation.total_cmp(&b.separation))
            .expect("the UR10 has link capsules")
    }

    /// Each link capsule's own closest approach to the person, in [`ArmModel::capsules`]
    /// order: speed and separation monitoring must hold for every part of the arm, and the
    /// part that binds is not always the nearest (a farther link may move much faster).
    pub fn approaches(
        &self,
        q: &[f32; NUM_JOINTS],
        person: [f32; 2],
        body: &Body,
    ) -> Vec<Approach> {
        let frames = self.model.forward_kinematics(q);
        let axes = self.model.joint_axes(&frames);
        let (z0, z1) = body.axis_ends();
        let (hp, hq) = (
            Vector::new(person[0], person[1], z0),
            Vector::new(person[0], person[1], z1),
        );
        self.capsules()
            .iter()
            .map(|c| {
                let pose = frames[c.link - 1];
                let (a, b) = (pose.transform_point(c.a), pose.transform_point(c.b));
                let (pa, ph) = closest_points(a, b, hp, hq);
                let separation = (pa - ph).length() - c.radius - body.radius;
                let mut ap = approach(&axes, c.link, separation, pa, ph, person);
                ap.levers = levers(&axes, c.link, a, b);
                ap
            })
            .collect()
    }
}

/// The approach of the arm point `pa` on `link` to the person's axis point `ph`.
fn approach(
    axes: &[(Vector, Vector); NUM_JOINTS],
    link: usize,
    separation: f32,
    pa: Vector,
    ph: Vector,
    person: [f32; 2],
) -> Approach {
    let d = ph - pa;
    let direction = if d.length() > 1e-6 {
        d / d.length()
    } else {
        // The axes meet: push the person out horizontally (or along x on the base axis).
        let h = Vector::new(person[0] - pa.x, person[1] - pa.y, 0.0);
        if h.length() > 1e-6 {
            h / h.length()
        } else {
            Vector::X
        }
    };
    let gains = std::array::from_fn(|j| {
        if j >= link {
            return 0.0;
        }
        let (o, z) = axes[j];
        direction.dot(z.cross(pa - o))
    });
    Approach {
        separation,
        link,
        arm_point: pa.to_array(),
        person_point: ph.to_array(),
        direction: direction.to_array(),
        gains,
        levers: Levers::default(),
    }
}

/// [`Approach::levers`] of the capsule `[a, b]` (world frame) on `link`. For joint `j` before
/// the link, with `o_j` a fixed point of its axis and `z_j` its direction (the origin and z
/// of DH frame `j` for the UR10, frame 0 the world's):
/// `axis_j`, the farther end's distance from the axis (a segment's distance from a line is
/// largest at an end), and `chain_j`, a bound on any capsule point's distance from `o_j` that
/// holds whatever the joints do. For the link's own joint that is the farther end's distance
/// from its origin now (the joint turns the capsule about a line through that origin); each
/// earlier joint adds the fixed distance `|o_{j+1} - o_j|` between consecutive axis points
/// (the triangle inequality).
fn levers(axes: &[(Vector, Vector); NUM_JOINTS], link: usize, a: Vector, b: Vector) -> Levers {
    let mut out = Levers::default();
    let Some(own) = link.checked_sub(1).filter(|j| *j < NUM_JOINTS) else {
        return out;
    };
    let o = axes[own].0;
    let mut chain = (a - o).length().max((b - o).length());
    for j in (0..=own).rev() {
        let (o, z) = axes[j];
        if j < own {
            chain += (axes[j + 1].0 - o).length();
        }
        out.chain[j] = chain;
        out.axis[j] = z.cross(a - o).length().max(z.cross(b - o).length());
    }
    out
}

/// The closest points of segments `[p1, q1]` and `[p2, q2]` (Ericson, *Real-Time Collision
/// Detection*, 5.1.9; the parameters of the env's `segment_distance`), robust to point
/// segments.
fn closest_points(p1: Vector, q1: Vector, p2: Vector, q2: Vector) -> (Vector, Vector) {
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.dot(d1);
    let e = d2.dot(d2);
    let f = d2.dot(r);
    const EPS: f32 = 1e-12;
    let (s, t) = if a <= EPS && e <= EPS {
        (0.0, 0.0)
    } else if a <= EPS {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(r);
        if e <= EPS {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            let mut s = if denom > EPS {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    (p1 + d1 * s, p2 + d2 * t)
}

#[cfg(test)]
mod tests {
    use insideout_env::geometry::segment_distance;
    use insideout_env::kinematics::forward_kinematics;
    use insideout_env::rapier3d::prelude::Pose;

    use super::*;

    const Q: [f32; 6] = [0.3, -1.2, 0.9, -0.4, 0.8, 0.1];

    #[test]
    fn levers_of_the_stretched_forearm_by_hand() {
        // All DH zero: the forearm (link 3) runs from the elbow (-0.612, 0, 0.1273) to the
        // wrist (-1.1843, 0, 0.1273); the base axis is world z, the shoulder's and elbow's run
        // along y at height 0.1273.
        let arm = ArmModel::new(&RobotConfig::default().link_radius);
        let all = arm.approaches(&[0.0; 6], [-2.1843, 0.0], &Body::default());
        let fore = all.iter().find(|a| a.link == 3).unwrap();
        let want = Levers {
            axis: [1.1843, 1.1843, 0.5723, 0.0, 0.0, 0.0],
            // The elbow's own reach, then + 0.612 (elbow to shoulder), + 0.1273 (to the base).
            chain: [1.3116, 1.1843, 0.5723, 0.0, 0.0, 0.0],
        };
        for j in 0..NUM_JOINTS {
            assert!(
                (fore.levers.axis[j] - want.axis[j]).abs() < 1e-5,
                "{:?}",
                fore.levers
            );
            assert!(
                (fore.levers.chain[j] - want.chain[j]).abs() < 1e-5,
                "{:?}",
                fore.levers
            );
        }
    }

    #[test]
    fn no_joint_ever_moves_a_capsule_point_beyond_its_chain() {
        // From random states, every capsule end stays within chain_j of o_j whatever the
        // joints after j do (the bound S_s relies on for the stop's drift).
        let frame =
            |f: &[Pose; NUM_JOINTS], i: usize| if i == 0 { Pose::IDENTITY } else { f[i - 1] };
        let body = Body::default();
        let arm = ArmModel::new(&RobotConfig::default().link_radius);
        let mut q = Q;
        for step in 0..200 {
            let ap = arm.approaches(&q, [1.0, 0.5], &body);
            let mut q2 = q;
            for (j, v) in q2.iter_mut().enumerate() {
                *v += ((step * 7 + j * 13) % 17) as f32 * 0.37 - 3.0;
            }
            let f2 = forward_kinematics(&q2);
            for (c, a) in arm.capsules().iter().zip(&ap) {
                let pose = f2[c.link - 1];
                for end in [c.a, c.b] {
                    let p = pose.transform_point(end);
                    for j in 0..c.link {
                        // Joints before j move o_j and the point together: measure in frame j.
                        let d = (p - frame(&f2, j).translation).length();
                        assert!(
                            d <= a.levers.chain[j] + 1e-4,
                            "link {} joint {j}: {d} > {:?}",
                            c.link,
                            a.levers
                        );
                    }
                }
            }
            q = q2;
        }
    }

    #[test]
    fn closest_points_give_the_env_segment_distance() {
        let v = |x: f32, y: f32, z: f32| Vector::new(x, y, z);
        for (p1, q1, p2, q2) in [
            (
                v(0., 0., 0.),
                v(1., 0., 0.),
                v(0.5, 1., -1.),
                v(0.5, 1., 1.),
            ),
            (v(0., 0., 0.), v(1., 1., 0.), v(2., 0., 0.), v(3., 0., 0.)),
            (v(0., 0., 0.), v(0., 0., 0.), v(1., 1., 1.), v(1., 1., 3.)),
            (v(0., 0., 0.), v(1., 0., 0.), v(0., 1., 0.), v(1., 1., 0.)),
        ] {
            let (a, b) = closest_points(p1, q1, p2, q2);
            assert!(((a - b).length() - segment_distance(p1, q1, p2, q2)).abs() < 1e-6);
        }
    }

    #[test]
    fn gains_are_the_closest_points_velocity_along_the_line() {
        // Finite differences of the closest point's position along the line, per joint.
        let arm = ArmModel::new(&RobotConfig::default().link_radius);
        let body = Body::default();
        let person = [0.9, -0.6];
        let ap = arm.closest_approach(&Q, person, &body);
        assert!(ap.separation > 0.0, "{ap:?}");
        let u = Vector::from_array(ap.direction);
        let frames = forward_kinematics(&Q);
        // The closest point, expressed in its link's frame, moved with that frame.
        let local = frames[ap.link - 1].inverse_transform_point(Vector::from_array(ap.arm_point));
        let h = 1e-3;
        for j in 0..6 {
            let mut q = Q;
            q[j] += h;
            let moved = forward_kinematics(&q)[ap.link - 1].transform_point(local);
            let fd = u.dot(moved - Vector::from_array(ap.arm_point)) / h;
            assert!(
                (fd - ap.gains[j]).abs() < 2e-3,
                "joint {j}: {fd} vs {}",
                ap.gains[j]
            );
        }
        // The separation changes by the gain when the joint turns (the point's motion along
        // the line is the separation's first-order change).
        let qd = [0.5, -0.3, 0.2, 0.0, 0.4, 0.0];
        let dt = 1e-3;
        let q2: [f32; 6] = std::array::from_fn(|j| Q[j] + qd[j] * dt);
        let later = arm.closest_approach(&q2, person, &body).separation;
        let rate = (ap.separation - later) / dt;
        assert!(
            (rate - ap.robot_speed(&qd)).abs() < 0.01,
            "{rate} vs {}",
            ap.robot_speed(&qd)
        );
    }

    #[test]
    fn separation_of_a_stretched_arm_by_hand() {
        // All DH-zero: the upper arm and forearm lie along -x at z = d1 = 0.1273, the forearm
        // ending at x = -(0.612 + 0.5723) = -1.1843; the wrist links leave that end toward -y
        // and down. A person (r 0.2, axis from z = 0.2) standing 1 m further out along -x
        // is closest to the forearm's tip: the axis distance is hypot(1, 0.2 - 0.1273).
        let arm = ArmModel::new(&[0.075, 0.075, 0.06, 0.045, 0.045, 0.045]);
        let ap = arm.closest_approach(&[0.0; 6], [-2.1843, 0.0], &Body::default());
        let dz = 0.2f32 - 0.1273;
        let axis = 1.0f32.hypot(dz);
        assert_eq!(ap.link, 3, "{ap:?}");
        assert!((ap.separation - (axis - 0.06 - 0.2)).abs() < 1e-5, "{ap:?}");
        let u = [-1.0 / axis, 0.0, dz / axis];
        for (d, u) in ap.direction.iter().zip(u) {
            assert!((d - u).abs() < 1e-5, "{ap:?}");
        }
        // The base swings the tip sideways (no gain); the shoulder (axis -y through the
        // base's top) and the elbow (axis -y through x = -0.612) lift it down at 1.1843 and
        // 0.5723 m/rad, which the line (rising by dz) sees as a small approach.
        let want = [0.0, -1.1843 * u[2], -0.5723 * u[2], 0.0, 0.0, 0.0];
        for (j, (g, w)) in ap.gains.iter().zip(want).enumerate() {
            assert!((g - w).abs() < 1e-5, "joint {j}: {ap:?}");
        }
    }

    #[test]
    fn reach_bounds_every_capsule_point() {
        let arm = ArmModel::from_robot(&RobotConfig::default()).unwrap();
        let reach = arm.reach();
        assert!(reach > 1.3 && reach < 2.0, "{reach}");
        for q in [Q, [0.0; 6], [1.0, -0.9, -1.2, 2.0, 0.3, -2.0]] {
            let frames = forward_kinematics(&q);
            for c in arm.capsules() {
                for p in [c.a, c.b] {
                    let w = frames[c.link - 1].transform_point(p);
                    assert!(w.x.hypot(w.y) + c.radius <= reach);
                }
            }
        }
    }
    #[test]
    fn speed_bounds_worst_cases_by_hand() {
        let b = SpeedBounds {
            lo: [-0.5, 1.0, -2.0, 0.0, -1.0, 0.0],
            hi: [0.5, 1.5, -1.0, 0.0, 3.0, 0.0],
        };
        // Gains 1, 2, 0.5, 9, -1, 0: joint 0 at +0.5 (0.5), joint 1 at 1.5 (3), joint 2 at -1
        // (-0.5: moving away at least that), joint 3 still (0), joint 4 at -1 (1): 4.0.
        let g = [1.0, 2.0, 0.5, 9.0, -1.0, 0.0];
        assert!((b.worst_approach(&g) - 4.0).abs() < 1e-6);
        assert_eq!(b.fastest(), [0.5, 1.5, 2.0, 0.0, 3.0, 0.0]);
        // A symmetric bound: every joint at its magnitude toward the person, sum |g| m.
        let m = [1.0, 0.5, 2.0, 0.0, 1.0, 4.0];
        let s = SpeedBounds::symmetric(&m);
        assert!((s.worst_approach(&g) - (1.0 + 1.0 + 1.0 + 0.0 + 1.0)).abs() < 1e-6);
        assert_eq!(s.fastest(), m);
        // An exact bound gives the approach speed itself.
        let qd = [0.3, -0.2, 1.0, 0.0, 0.5, -1.0];
        let ap = Approach {
            gains: g,
            ..ArmModel::from_robot(&RobotConfig::default())
                .unwrap()
                .closest_approach(&Q, [1.0, 0.0], &Body::default())
        };
        let e = SpeedBounds::exact(&qd);
        assert!((e.worst_approach(&g) - ap.robot_speed(&qd)).abs() < 1e-6);
        assert!(e.contains(&qd, 0.0) && b.contains(&[0.0, 1.2, -1.5, 0.0, 2.0, 0.0], 0.0));
        assert!(!b.contains(&[0.0, 1.6, -1.5, 0.0, 2.0, 0.0], 0.05));
    }
}
