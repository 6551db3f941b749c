//! [`RobotModel`]: the arm as its maker publishes it — the kinematic chain, the links'
//! collision capsules, their masses and the joint limits — built in for the paper's UR10
//! (standard DH) or read from a URDF file.
//!
//! The env poses its rapier links from this model, the twin predicts the background from it
//! and speed and separation monitoring measures the arm with it: one description of the robot,
//! read once, the same in all three (what a robot controller knows of its own arm, never the
//! simulator's live world).
//!
//! Frames. The world frame is the URDF's root link (z up, the floor at z = 0 under the base).
//! Link `i` (1..=6) is the child of the `i`-th movable joint along the chain, and its frame is
//! that URDF link's frame: `link_i = link_{i-1} · origin_i · R(axis_i, q_i)`, where `origin_i`
//! folds in every fixed joint between the two. The built-in UR10 keeps its DH frames
//! ([`crate::kinematics::forward_kinematics`]), so the paper scene is the one it always was.
//!
//! What a URDF may hold: one serial chain of exactly six `revolute` or `continuous` joints
//! (fixed joints anywhere, fixed branches such as `tool0` allowed; a 7-joint arm such as the
//! Franka Panda is refused: every array of joint angles in insideout holds six). Collision
//! geometry becomes capsules in the link frame, at most two per link so that the casters and
//! the twin keep their fixed-size lanes: a `cylinder` or `capsule` is the capsule on its axis
//! (same radius and axis length, its caps beyond the ends, as a rounded link is), a `sphere`
//! a capsule of zero length, a `box` the capsule along its longest edge through its centre
//! with the radius of its cross-section's half diagonal (it bounds the box). A `mesh` is not
//! read (no mesh is loaded, so the casters stay analytic): a link whose collision is a mesh, or
//! missing, gets the capsule from its origin to its child joint (or, for the last link, to its
//! first fixed child frame that is not at its origin, else a ball) with the radius
//! `robot.link_radius[i]` gives. The base is always `robot.base_radius` × `robot.base_height`.

use rapier3d::prelude::{Pose, Rotation, Vector};

use crate::error::ConfigError;
use crate::robot::{
    LINK_NAMES, LinkCapsule, NUM_JOINTS, RobotConfig, UR10_MASS, dh_transform, forward_kinematics,
    link_capsules, unknown_model,
};

/// Collision capsules a model may give one link: the twin's and the casters' lanes hold
/// `2 · NUM_JOINTS` arm capsules.
pub const MAX_LINK_CAPSULES: usize = 2;

/// The UR5e, from Universal Robots' ROS 2 description (kinematics, masses, limits, radii; see
/// `env/robots/README.md`), with its collision meshes replaced by capsules.
const UR5E_URDF: &str = include_str!("../robots/ur5e.urdf");

/// One movable joint's limits as the model states them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimit {
    /// Lowest angle (rad); `-inf` for a continuous joint.
    pub lower: f32,
    /// Highest angle (rad); `+inf` for a continuous joint.
    pub upper: f32,
    /// Fastest speed (rad/s); `+inf` where the description gives none.
    pub velocity: f32,
}

impl JointLimit {
    const NONE: JointLimit = JointLimit {
        lower: f32::NEG_INFINITY,
        upper: f32::INFINITY,
        velocity: f32::INFINITY,
    };
}

/// How a link's pose follows from its parent's and its joint angle.
#[derive(Clone, Debug, PartialEq)]
enum Kinematics {
    /// The built-in UR10: standard DH, `Rz(q) · Tz(d) · Tx(a) · Rx(α)` per joint.
    Ur10Dh,
    /// A URDF chain: `origin · R(axis, q)` per joint, the axis a unit vector in the joint frame.
    Chain(Box<Chain>),
}

/// Each joint's origin in its parent link's frame (fixed joints folded in) and its unit axis.
#[derive(Clone, Debug, PartialEq)]
struct Chain {
    origins: [Pose; NUM_JOINTS],
    axes: [Vector; NUM_JOINTS],
}

/// The arm's published model: kinematics, link capsules, masses and limits (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct RobotModel {
    name: String,
    kinematics: Kinematics,
    capsules: Vec<LinkCapsule>,
    mass: [f32; NUM_JOINTS],
    link_names: [String; NUM_JOINTS + 1],
    limits: [JointLimit; NUM_JOINTS],
}

impl RobotModel {
    /// The paper's UR10: Universal Robots' DH table, masses, and capsules of the radii
    /// `cfg.link_radius`; its limits are those of `cfg` (the UR10's travel is ±2π).
    pub fn ur10(cfg: &RobotConfig) -> RobotModel {
        RobotModel {
            name: "ur10".into(),
            kinematics: Kinematics::Ur10Dh,
            capsules: (1..=NUM_JOINTS)
                .flat_map(|i| link_capsules(i, cfg.link_radius[i - 1]))
                .collect(),
            mass: UR10_MASS,
            link_names: LINK_NAMES.map(String::from),
            limits: [JointLimit::NONE; NUM_JOINTS],
        }
    }

    /// The model `cfg` names: the file `robot.urdf` when set, else the shipped `robot.model`.
    ///
    /// # Errors
    /// [`ConfigError::Io`] when the file cannot be read, [`ConfigError::Robot`] when it is
    /// not a URDF this env can drive (the message says why), [`ConfigError::Invalid`] for an
    /// unknown `robot.model`.
    pub fn from_config(cfg: &RobotConfig) -> Result<RobotModel, ConfigError> {
        if let Some(path) = &cfg.urdf {
            let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
                path: path.clone(),
                source,
            })?;
            return RobotModel::from_urdf(&text, &path.display().to_string(), cfg);
        }
        match cfg.model.as_str() {
            "ur10" => Ok(RobotModel::ur10(cfg)),
            "ur5e" => RobotModel::from_urdf(UR5E_URDF, "model \"ur5e\"", cfg),
            other => Err(unknown_model(other)),
        }
    }

    /// Reads a URDF document; `source` names it in errors; `cfg.link_radius` sizes the
    /// capsules of links whose collision geometry is a mesh or missing.
    ///
    /// # Errors
    /// [`ConfigError::Robot`] saying what the description lacks (module docs for what it may
    /// hold).
    pub fn from_urdf(
        text: &str,
        source: &str,
        cfg: &RobotConfig,
    ) -> Result<RobotModel, ConfigError> {
        let fail = |message: String| ConfigError::Robot {
            source_name: source.to_string(),
            message,
        };
        let robot = urdf_rs::read_from_string(text).map_err(|e| fail(format!("not URDF: {e}")))?;
        chain_of(&robot, cfg).map_err(fail)
    }

    /// The model's name: `ur10`, or the URDF's `<robot name>`.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The name of link `i` (0 = the base, the URDF's root).
    pub fn link_name(&self, i: usize) -> &str {
        &self.link_names[i]
    }

    /// The mass of link `i` (1..=6, kg), fixed children included.
    pub fn mass(&self, i: usize) -> f32 {
        self.mass[i - 1]
    }

    /// The joint limits the description states (the built-in UR10 states none beyond its
    /// config).
    pub fn limits(&self) -> &[JointLimit; NUM_JOINTS] {
        &self.limits
    }

    /// Every link capsule, links in order, in their link frames.
    pub fn capsules(&self) -> &[LinkCapsule] {
        &self.capsules
    }

    /// The capsules of link `i` (1..=6).
    pub fn link_capsules(&self, i: usize) -> impl Iterator<Item = &LinkCapsule> {
        self.capsules.iter().filter(move |c| c.link == i)
    }

    /// The main (longest; the first of equals) capsule of link `i` (1..=6), in its frame:
    /// where a ring sits, on its axis at its radius.
    pub fn main_capsule(&self, i: usize) -> &LinkCapsule {
        let mut best: Option<&LinkCapsule> = None;
        for c in self.link_capsules(i) {
            if best.is_none_or(|b| (c.b - c.a).length() > (b.b - b.a).length()) {
                best = Some(c);
            }
        }
        // `chain_of` gives every link a capsule, and so does the DH table.
        best.expect("every link has a capsule")
    }

    /// The pose of link `i + 1` in link `i`'s frame at joint angle `q` (rad), `i` 0-based.
    pub fn joint_transform(&self, i: usize, q: f32) -> Pose {
        match &self.kinematics {
            Kinematics::Ur10Dh => dh_transform(i, q),
            Kinematics::Chain(c) => {
                c.origins[i] * Pose::from_rotation(Rotation::from_axis_angle(c.axes[i], q))
            }
        }
    }

    /// World poses of links 1..=6 at joint angles `q` (rad).
    pub fn forward_kinematics(&self, q: &[f32; NUM_JOINTS]) -> [Pose; NUM_JOINTS] {
        if matches!(self.kinematics, Kinematics::Ur10Dh) {
            return forward_kinematics(q);
        }
        let mut out = [Pose::IDENTITY; NUM_JOINTS];
        let mut acc = Pose::IDENTITY;
        for (i, pose) in out.iter_mut().enumerate() {
            acc *= self.joint_transform(i, q[i]);
            *pose = acc;
        }
        out
    }

    /// Each joint's axis in the world at link poses `frames` (from
    /// [`RobotModel::forward_kinematics`]): a point on it and its unit direction. Joint `j`
    /// (0-based) turns links `j + 1` and beyond about it.
    pub fn joint_axes(&self, frames: &[Pose; NUM_JOINTS]) -> [(Vector, Vector); NUM_JOINTS] {
        match &self.kinematics {
            // A DH joint turns about z of the frame before it (frame 0 is the world's).
            Kinematics::Ur10Dh => std::array::from_fn(|j| {
                let f = if j == 0 {
                    Pose::IDENTITY
                } else {
                    frames[j - 1]
                };
                (f.translation, f.rotation * Vector::Z)
            }),
            // A URDF link's frame sits on its joint's axis.
            Kinematics::Chain(c) => {
                std::array::from_fn(|j| (frames[j].translation, frames[j].rotation * c.axes[j]))
            }
        }
    }

    /// Rapier's frames of joint `i` (0-based): the joint frame in the parent link's frame and
    /// in the child's, rapier's revolute axis being the joint frame's x.
    pub(crate) fn joint_frames(&self, i: usize) -> (Pose, Pose) {
        match &self.kinematics {
            Kinematics::Ur10Dh => {
                // The DH joint turns about the parent's z.
                let frame1 =
                    Pose::from_rotation(Rotation::from_rotation_y(-std::f32::consts::FRAC_PI_2));
                (frame1, dh_transform(i, 0.0).inverse() * frame1)
            }
            Kinematics::Chain(c) => {
                let (origins, axes) = (&c.origins, &c.axes);
                let x_to_axis =
                    Pose::from_rotation(Rotation::from_rotation_arc(Vector::X, axes[i]));
                (origins[i] * x_to_axis, x_to_axis)
            }
        }
    }

    /// An upper bound on how far any point of a link capsule's axis can be from the world
    /// origin (m), whatever the joints do: for the UR10, `Σ|a| + Σ|d|` of its DH table; for a
    /// URDF chain, over its capsules, the joint offsets up to the capsule's link laid end to
    /// end plus the capsule's farther end from its link's origin. Add the widest radius for
    /// the arm's surface.
    pub fn reach(&self) -> f32 {
        use crate::robot::{UR10_A, UR10_D};
        match &self.kinematics {
            Kinematics::Ur10Dh => UR10_A.iter().chain(&UR10_D).map(|x| x.abs()).sum(),
            Kinematics::Chain(c) => {
                let origins = &c.origins;
                let mut upto = [0.0f32; NUM_JOINTS + 1];
                for i in 0..NUM_JOINTS {
                    upto[i + 1] = upto[i] + origins[i].translation.length();
                }
                self.capsules
                    .iter()
                    .map(|c| upto[c.link] + c.a.length().max(c.b.length()))
                    .fold(0.0, f32::max)
            }
        }
    }

    /// `cfg` with its joint ranges cut to the description's limits and its speed limits to
    /// the description's: the env never commands past what the robot states.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming `robot.joint_low[j]` when a range and the
    /// description's limits do not overlap.
    pub fn limit(&self, cfg: &RobotConfig) -> Result<RobotConfig, ConfigError> {
        let mut out = cfg.clone();
        for (j, lim) in self.limits.iter().enumerate() {
            let (lo, hi) = (
                cfg.joint_low[j].max(lim.lower),
                cfg.joint_high[j].min(lim.upper),
            );
            if lo > hi {
                return Err(ConfigError::invalid(
                    format!("robot.joint_low[{j}]"),
                    (cfg.joint_low[j], cfg.joint_high[j]),
                    format!(
                        "the range misses {}'s limits [{}, {}] rad for joint {j}",
                        self.name, lim.lower, lim.upper
                    ),
                ));
            }
            out.joint_low[j] = lo;
            out.joint_high[j] = hi;
            out.max_speed[j] = cfg.max_speed[j].min(lim.velocity);
        }
        Ok(out)
    }
}

/// A URDF pose as ours: `xyz` then fixed-axis roll, pitch, yaw (`Rz · Ry · Rx`).
fn pose_of(p: &urdf_rs::Pose) -> Pose {
    let [x, y, z] = p.xyz.0.map(|v| v as f32);
    let [roll, pitch, yaw] = p.rpy.0.map(|v| v as f32);
    let rot = Rotation::from_rotation_z(yaw)
        * Rotation::from_rotation_y(pitch)
        * Rotation::from_rotation_x(roll);
    Pose::from_parts(Vector::new(x, y, z), rot)
}

/// The capsule of one collision element, in its link's frame; `None` for a mesh.
fn capsule_of(c: &urdf_rs::Collision, link: usize) -> Option<LinkCapsule> {
    let at = pose_of(&c.origin);
    let seg = |half: Vector, radius: f64| LinkCapsule {
        link,
        a: at.transform_point(-half),
        b: at.transform_point(half),
        radius: radius as f32,
    };
    match &c.geometry {
        urdf_rs::Geometry::Cylinder { radius, length }
        | urdf_rs::Geometry::Capsule { radius, length } => {
            Some(seg(Vector::new(0.0, 0.0, *length as f32 / 2.0), *radius))
        }
        urdf_rs::Geometry::Sphere { radius } => Some(seg(Vector::ZERO, *radius)),
        urdf_rs::Geometry::Box { size } => {
            let h = size.0.map(|v| v / 2.0);
            let long = (0..3).max_by(|&a, &b| h[a].total_cmp(&h[b])).unwrap_or(0);
            let (u, v) = ((long + 1) % 3, (long + 2) % 3);
            let mut half = [0.0f32; 3];
            half[long] = h[long] as f32;
            Some(seg(Vector::from_array(half), h[u].hypot(h[v])))
        }
        urdf_rs::Geometry::Mesh { .. } => None,
    }
}

/// The serial chain of a parsed URDF (module docs), or why it is not one.
fn chain_of(robot: &urdf_rs::Robot, cfg: &RobotConfig) -> Result<RobotModel, String> {
    use urdf_rs::JointType;
    let children: std::collections::HashSet<&str> =
        robot.joints.iter().map(|j| j.child.link.as_str()).collect();
    let roots: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|n| !children.contains(n))
        .collect();
    let [root] = roots[..] else {
        return Err(format!(
            "needs one root link (one that no joint has as its child), found {roots:?}"
        ));
    };
    let link_by_name = |name: &str| robot.links.iter().find(|l| l.name == name);
    let movable =
        |j: &urdf_rs::Joint| matches!(j.joint_type, JointType::Revolute | JointType::Continuous);
    // Whether anything movable hangs below `link`.
    fn drives(robot: &urdf_rs::Robot, link: &str, depth: usize) -> bool {
        depth < 256
            && robot
                .joints
                .iter()
                .filter(|j| j.parent.link == link)
                .any(|j| {
                    !matches!(j.joint_type, urdf_rs::JointType::Fixed)
                        || drives(robot, &j.child.link, depth + 1)
                })
    }

    let mut origins = Vec::new();
    let mut axes = Vec::new();
    let mut limits = Vec::new();
    let mut names = vec![root.to_string()];
    // Per link 1..=6: its capsules and mass, fixed children folded in; the offsets of its
    // fixed children's frames (for the last link's fallback capsule).
    let mut capsules: Vec<Vec<LinkCapsule>> = Vec::new();
    let mut masses = Vec::new();
    let mut meshes = vec![false];
    let mut tips: Vec<Vec<Vector>> = Vec::new();
    // Walk the chain: at each link, the fixed children are folded into it and the one joint
    // that leads on (movable, or fixed with something movable below) is followed.
    let mut link = root.to_string();
    let mut offset = Pose::IDENTITY; // `link`'s frame in the current movable link's frame
    let mut current = 0usize; // 0 = the base
    let mut steps = 0;
    loop {
        steps += 1;
        if steps > 1024 {
            return Err("the joint tree is deeper than 1024 links (a loop?)".into());
        }
        if current > 0
            && let Some(l) = link_by_name(&link)
        {
            fold(l, offset, current, &mut capsules, &mut masses, &mut meshes);
        }
        let below: Vec<&urdf_rs::Joint> = robot
            .joints
            .iter()
            .filter(|j| j.parent.link == link)
            .collect();
        for j in &below {
            if !movable(j) && current > 0 && !drives(robot, &j.child.link, 0) {
                // A fixed branch (flange, tool0): its frames' shapes and masses join this link.
                let mut stack = vec![(j.child.link.as_str(), offset * pose_of(&j.origin))];
                let mut visited = 0;
                while let Some((name, at)) = stack.pop() {
                    visited += 1;
                    if visited > 1024 {
                        return Err("the joint tree has more than 1024 fixed frames".into());
                    }
                    tips[current - 1].push(at.translation);
                    if let Some(l) = link_by_name(name) {
                        fold(l, at, current, &mut capsules, &mut masses, &mut meshes);
                    }
                    for k in robot.joints.iter().filter(|k| k.parent.link == name) {
                        stack.push((k.child.link.as_str(), at * pose_of(&k.origin)));
                    }
                }
            }
        }
        let on: Vec<&&urdf_rs::Joint> = below
            .iter()
            .filter(|j| movable(j) || drives(robot, &j.child.link, 0))
            .collect();
        let next = match on[..] {
            [] => break,
            [j] => *j,
            _ => {
                return Err(format!(
                    "link {link:?} branches into {} moving chains; insideout drives one serial arm",
                    on.len()
                ));
            }
        };
        match next.joint_type {
            JointType::Fixed => {
                offset *= pose_of(&next.origin);
            }
            JointType::Revolute | JointType::Continuous => {
                if current == NUM_JOINTS {
                    let total = current + count_movable(robot, &next.child.link);
                    return Err(format!(
                        "has {total} revolute joints; insideout drives arms of exactly \
                         {NUM_JOINTS} (every joint-angle array holds {NUM_JOINTS})"
                    ));
                }
                let axis = next.axis.xyz.0.map(|v| v as f32);
                let axis = Vector::from_array(axis);
                if axis.length().is_nan() || axis.length() <= 1e-6 || !axis.is_finite() {
                    return Err(format!("joint {:?}: its axis is zero", next.name));
                }
                origins.push(offset * pose_of(&next.origin));
                axes.push(axis.normalize());
                let lim = &next.limit;
                limits.push(if next.joint_type == JointType::Continuous {
                    JointLimit {
                        velocity: positive_or_inf(lim.velocity),
                        ..JointLimit::NONE
                    }
                } else {
                    if lim.lower.is_nan() || lim.upper.is_nan() || lim.lower > lim.upper {
                        return Err(format!(
                            "joint {:?}: limit lower {} above upper {}",
                            next.name, lim.lower, lim.upper
                        ));
                    }
                    JointLimit {
                        lower: lim.lower as f32,
                        upper: lim.upper as f32,
                        velocity: positive_or_inf(lim.velocity),
                    }
                });
                // The previous link's capsule toward this joint, if it needs the fallback.
                if current > 0 {
                    let to = origins[current].translation;
                    tips[current - 1].insert(0, to);
                }
                current += 1;
                names.push(next.child.link.clone());
                capsules.push(Vec::new());
                masses.push(0.0);
                meshes.push(false);
                tips.push(Vec::new());
                offset = Pose::IDENTITY;
            }
            ref other => {
                return Err(format!(
                    "joint {:?} is {other:?}; insideout drives revolute and continuous joints",
                    next.name
                ));
            }
        }
        link = next.child.link.clone();
    }
    if current != NUM_JOINTS {
        return Err(format!(
            "has {current} revolute joints; insideout drives arms of exactly {NUM_JOINTS}"
        ));
    }
    // Links without primitive geometry: the capsule toward their child joint (module docs).
    for i in 0..NUM_JOINTS {
        if capsules[i].is_empty() {
            let tip = tips[i]
                .iter()
                .copied()
                .find(|t| t.length() > 1e-6)
                .unwrap_or(Vector::ZERO);
            capsules[i].push(LinkCapsule {
                link: i + 1,
                a: Vector::ZERO,
                b: tip,
                radius: cfg.link_radius[i],
            });
        } else if meshes[i + 1] {
            return Err(format!(
                "link {:?} mixes mesh and primitive collision shapes; give it primitives only \
                 (or meshes only, for the capsule to its child joint)",
                names[i + 1]
            ));
        }
        if capsules[i].len() > MAX_LINK_CAPSULES {
            return Err(format!(
                "link {:?} has {} collision shapes; insideout holds {MAX_LINK_CAPSULES} per link \
                 (merge them into fewer cylinders)",
                names[i + 1],
                capsules[i].len()
            ));
        }
        for c in &capsules[i] {
            if !(c.radius > 0.0 && c.radius <= 0.3 && c.a.is_finite() && c.b.is_finite()) {
                return Err(format!(
                    "link {:?}: a collision shape of radius {} m (insideout takes (0, 0.3] m)",
                    names[i + 1],
                    c.radius
                ));
            }
        }
    }
    if cfg.mode == crate::ArmMode::Dynamic
        && let Some(i) = masses.iter().position(|m| !(*m > 0.0 && m.is_finite()))
    {
        return Err(format!(
            "link {:?} has no <inertial> mass; the dynamic arm needs one \
             (or set robot.mode = \"kinematic\")",
            names[i + 1]
        ));
    }
    let arr =
        |v: Vec<Pose>| -> [Pose; NUM_JOINTS] { v.try_into().unwrap_or_else(|_| unreachable!()) };
    Ok(RobotModel {
        name: robot.name.clone(),
        kinematics: Kinematics::Chain(Box::new(Chain {
            origins: arr(origins),
            axes: axes.try_into().unwrap_or_else(|_| unreachable!()),
        })),
        capsules: capsules.into_iter().flatten().collect(),
        mass: masses.try_into().unwrap_or_else(|_| unreachable!()),
        link_names: names.try_into().unwrap_or_else(|_| unreachable!()),
        limits: limits.try_into().unwrap_or_else(|_| unreachable!()),
    })
}

/// Adds the collision capsules and the mass of URDF link `l`, whose frame is `at` in movable
/// link `current`'s (1..=6), to that link; notes a mesh.
fn fold(
    l: &urdf_rs::Link,
    at: Pose,
    current: usize,
    capsules: &mut [Vec<LinkCapsule>],
    masses: &mut [f32],
    meshes: &mut [bool],
) {
    for c in &l.collision {
        match capsule_of(c, current) {
            Some(mut cap) => {
                cap.a = at.transform_point(cap.a);
                cap.b = at.transform_point(cap.b);
                capsules[current - 1].push(cap);
            }
            None => meshes[current] = true,
        }
    }
    masses[current - 1] += l.inertial.mass.value as f32;
}

/// Movable joints at or below `link` along any path (for the error message only).
fn count_movable(robot: &urdf_rs::Robot, link: &str) -> usize {
    let mut n = 0;
    let mut frontier = vec![link.to_string()];
    let mut seen = 0;
    while let Some(l) = frontier.pop() {
        seen += 1;
        if seen > 1024 {
            break;
        }
        for j in robot.joints.iter().filter(|j| j.parent.link == l) {
            n += usize::from(!matches!(j.joint_type, urdf_rs::JointType::Fixed));
            frontier.push(j.child.link.clone());
        }
    }
    n + 1
}

fn positive_or_inf(v: f64) -> f32 {
    if v > 0.0 && v.is_finite() {
        v as f32
    } else {
        f32::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const Q: [f32; NUM_JOINTS] = [0.4, -1.2, 0.9, -0.7, 1.1, 2.0];

    fn ur10_urdf() -> RobotModel {
        let text = include_str!("../robots/ur10.urdf");
        RobotModel::from_urdf(text, "ur10.urdf", &RobotConfig::default()).unwrap()
    }

    /// A chain of `n` revolute joints along z, each link a cylinder, in URDF.
    fn chain(n: usize, extra: &str) -> String {
        let mut s = String::from("<robot name=\"t\"><link name=\"l0\"/>");
        for i in 1..=n {
            s += &format!(
                "<link name=\"l{i}\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" \
                 ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial><collision><origin \
                 xyz=\"0 0 0.05\"/><geometry><cylinder radius=\"0.04\" length=\"0.1\"/>\
                 </geometry></collision></link>\
                 <joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/><child \
                 link=\"l{i}\"/><origin xyz=\"0 0 0.1\"/><axis xyz=\"0 1 0\"/><limit \
                 lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"2\"/></joint>",
                i - 1
            );
        }
        s + extra + "</robot>"
    }

    fn error_of(text: &str) -> String {
        RobotModel::from_urdf(text, "t.urdf", &RobotConfig::default())
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn the_shipped_ur10_urdf_is_the_built_in_arm() {
        // Same robot, other link frames (URDF folds d_i into the joint origin): every capsule's
        // ends and every joint axis land on the built-in's, at any pose.
        let cfg = RobotConfig::default();
        let (dh, urdf) = (RobotModel::ur10(&cfg), ur10_urdf());
        assert_eq!(urdf.capsules().len(), dh.capsules().len());
        for k in 0..20 {
            let q: [f32; NUM_JOINTS] =
                std::array::from_fn(|j| Q[j] + 0.37 * k as f32 * (j as f32 - 2.5));
            let (fd, fu) = (dh.forward_kinematics(&q), urdf.forward_kinematics(&q));
            for (c, u) in dh.capsules().iter().zip(urdf.capsules()) {
                assert_eq!((c.link, c.radius), (u.link, u.radius));
                let (pd, pu) = (&fd[c.link - 1], &fu[u.link - 1]);
                let da = (pd.transform_point(c.a) - pu.transform_point(u.a)).length();
                let db = (pd.transform_point(c.b) - pu.transform_point(u.b)).length();
                assert!(da < 2e-6 && db < 2e-6, "link {}: {da} m, {db} m", c.link);
            }
            for ((od, zd), (ou, zu)) in dh.joint_axes(&fd).into_iter().zip(urdf.joint_axes(&fu)) {
                assert!((zd - zu).length() < 1e-6, "axis {zd} against {zu}");
                // The URDF's axis point lies on the DH axis line.
                assert!(zd.cross(ou - od).length() < 2e-6);
            }
        }
        assert_eq!(urdf.mass(2), 12.7);
        assert_eq!(urdf.link_name(3), "forearm_link");
        let elbow = urdf.limits()[2];
        assert!((elbow.upper - std::f32::consts::PI).abs() < 1e-6);
        assert!((urdf.limits()[0].velocity - 120f32.to_radians()).abs() < 1e-6);
        // The paper's ranges and speeds lie inside the UR10's limits: nothing is cut.
        assert_eq!(urdf.limit(&cfg).unwrap(), cfg);
    }

    #[test]
    fn the_ur5e_flange_sits_where_universal_robots_dh_puts_it() {
        // UR's published UR5e DH: d1 0.1625, a2 -0.425, a3 -0.3922, d4 0.1333, d5 0.0997,
        // d6 0.0996. At zero, the flange lies at (a2 + a3, -(d4 + d6), d1 - d5) in the DH base
        // frame; ROS's base_link is that frame turned half a turn about z.
        let cfg = RobotConfig {
            model: "ur5e".into(),
            ..RobotConfig::default()
        };
        let m = RobotModel::from_config(&cfg).unwrap();
        assert_eq!(m.name(), "ur5e");
        let flange = m.forward_kinematics(&[0.0; NUM_JOINTS])[5].translation;
        let want = Vector::new(0.425 + 0.3922, 0.1333 + 0.0996, 0.1625 - 0.0997);
        assert!((flange - want).length() < 1e-5, "{flange} against {want}");
        // Elbow up and wrist 1 back: the flange 1.0 m above the base.
        let up = [
            0.0,
            -std::f32::consts::FRAC_PI_2,
            0.0,
            -std::f32::consts::FRAC_PI_2,
            0.0,
            0.0,
        ];
        let z = m.forward_kinematics(&up)[5].translation.z;
        assert!((z - (0.1625 + 0.425 + 0.3922 + 0.0997)).abs() < 1e-5, "{z}");
        assert_eq!(m.capsules().len(), 9);
        assert!((m.mass(1) - 3.761).abs() < 1e-6);
        assert!(
            m.limits()
                .iter()
                .all(|l| (l.velocity - std::f32::consts::PI).abs() < 1e-6)
        );
        // Cut to the UR5e's limits, the paper's ranges keep their values (inside ±2π, the
        // elbow's ±π) and its speeds (under π rad/s).
        let limited = m.limit(&cfg).unwrap();
        assert_eq!(limited.joint_low, cfg.joint_low);
        assert_eq!(limited.max_speed, cfg.max_speed);
        let fast = RobotConfig {
            max_speed: [4.0; NUM_JOINTS],
            ..cfg.clone()
        };
        assert_eq!(
            m.limit(&fast).unwrap().max_speed,
            [std::f32::consts::PI; NUM_JOINTS]
        );
        // The world axis of joint 2 (shoulder lift) is horizontal.
        let axes = m.joint_axes(&m.forward_kinematics(&Q));
        assert!(axes[1].1.z.abs() < 1e-6);
    }

    #[test]
    fn a_six_joint_chain_reads_its_shapes_limits_and_fixed_children() {
        let tool = "<link name=\"tool\"><collision><geometry><sphere radius=\"0.03\"/></geometry>\
                    </collision></link><joint name=\"f\" type=\"fixed\"><parent link=\"l6\"/>\
                    <child link=\"tool\"/><origin xyz=\"0 0 0.2\"/></joint>";
        let m = RobotModel::from_urdf(&chain(6, tool), "t", &RobotConfig::default()).unwrap();
        assert_eq!(m.capsules().len(), 7);
        // The cylinder on its axis: z from 0 to 0.1 in the link frame.
        let c = m.main_capsule(1);
        assert!(
            (c.a - Vector::ZERO).length() < 1e-6
                && (c.b - Vector::new(0.0, 0.0, 0.1)).length() < 1e-6
        );
        // The tool's ball joins link 6, 0.2 m up.
        let ball = m.link_capsules(6).nth(1).unwrap();
        assert!((ball.a - Vector::new(0.0, 0.0, 0.2)).length() < 1e-6 && ball.a == ball.b);
        assert_eq!(m.mass(6), 1.0);
        assert_eq!(
            m.limits()[3],
            JointLimit {
                lower: -1.0,
                upper: 1.0,
                velocity: 2.0
            }
        );
        // Straight up, link 6 stands 0.6 m high; joint 1 at 90° about y lays it along x.
        let f = m.forward_kinematics(&[0.0; NUM_JOINTS]);
        assert!((f[5].translation.z - 0.6).abs() < 1e-6);
        let f = m.forward_kinematics(&[std::f32::consts::FRAC_PI_2, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert!((f[5].translation - Vector::new(0.5, 0.0, 0.1)).length() < 1e-5);
        // The paper's shoulder range, cut to [-1, 1]: [-1, -50°]. A range the limits miss is
        // an error naming the joint's field.
        let mut cfg = RobotConfig::default();
        let cut = m.limit(&cfg).unwrap();
        assert_eq!(
            (cut.joint_low[1], cut.joint_high[1]),
            (-1.0, cfg.joint_high[1])
        );
        assert_eq!(cut.max_speed, [2.0; NUM_JOINTS]);
        cfg.joint_low[1] = -2.0;
        cfg.joint_high[1] = -1.5;
        let e = m.limit(&cfg).unwrap_err().to_string();
        assert!(e.contains("robot.joint_low[1]"), "{e}");
    }

    #[test]
    fn boxes_spheres_and_meshes_become_capsules() {
        let with = |geometry: &str| {
            let text =
                chain(6, "").replacen("<cylinder radius=\"0.04\" length=\"0.1\"/>", geometry, 1);
            RobotModel::from_urdf(&text, "t", &RobotConfig::default()).unwrap()
        };
        // A box bounds its cross-section and runs along its longest edge.
        let m = with("<box size=\"0.1 0.4 0.06\"/>");
        let c = m.main_capsule(1);
        assert!((c.radius - 0.05f32.hypot(0.03)).abs() < 1e-6);
        assert!(((c.b - c.a) - Vector::new(0.0, 0.4, 0.0)).length() < 1e-6);
        // A mesh gives the capsule to the child joint, 0.1 m up, of the config's radius.
        let m = with("<mesh filename=\"package://x/link1.stl\"/>");
        let c = m.main_capsule(1);
        assert!(((c.b - c.a) - Vector::new(0.0, 0.0, 0.1)).length() < 1e-6);
        assert_eq!(c.radius, RobotConfig::default().link_radius[0]);
    }

    #[test]
    fn descriptions_the_env_cannot_drive_are_refused_with_the_reason() {
        let e = error_of(&chain(7, ""));
        assert!(
            e.contains("has 7 revolute joints") && e.contains("exactly 6"),
            "{e}"
        );
        let e = error_of(&chain(5, ""));
        assert!(e.contains("has 5 revolute joints"), "{e}");
        let e = error_of(&chain(6, "").replacen("type=\"revolute\"", "type=\"prismatic\"", 1));
        assert!(e.contains("Prismatic"), "{e}");
        let e = error_of(&chain(6, "").replace("<mass value=\"1\"/>", "<mass value=\"0\"/>"));
        assert!(
            e.contains("no <inertial> mass") && e.contains("kinematic"),
            "{e}"
        );
        let kinematic = RobotConfig {
            mode: crate::ArmMode::Kinematic,
            ..RobotConfig::default()
        };
        let massless = chain(6, "").replace("<mass value=\"1\"/>", "<mass value=\"0\"/>");
        assert!(RobotModel::from_urdf(&massless, "t", &kinematic).is_ok());
        let branch = "<link name=\"b\"/><joint name=\"jb\" type=\"revolute\"><parent link=\"l3\"/>\
                      <child link=\"b\"/><axis xyz=\"0 0 1\"/></joint>";
        let e = error_of(&chain(6, branch));
        assert!(e.contains("branches"), "{e}");
        let three = "<collision><geometry><sphere radius=\"0.1\"/></geometry></collision>";
        let crowded = chain(6, "").replacen(
            "</collision></link>",
            &format!("</collision>{three}{three}</link>"),
            1,
        );
        let e = error_of(&crowded);
        assert!(
            e.contains("3 collision shapes") && e.contains("\"l1\""),
            "{e}"
        );
        let e = error_of(&chain(6, "").replacen("axis xyz=\"0 1 0\"", "axis xyz=\"0 0 0\"", 1));
        assert!(e.contains("axis is zero"), "{e}");
        let e = error_of("<robot name=\"x\"><link name=\"a\"/><link name=\"b\"/></robot>");
        assert!(e.contains("one root link"), "{e}");
        assert!(error_of("not xml <").contains("not URDF"));
        // The config's own errors name their field.
        let unknown = RobotConfig {
            model: "ur3".into(),
            ..RobotConfig::default()
        };
        assert!(
            unknown
                .validate()
                .unwrap_err()
                .to_string()
                .contains("robot.model")
        );
        let missing = RobotConfig {
            urdf: Some("/nonexistent/arm.urdf".into()),
            ..RobotConfig::default()
        };
        let e = RobotModel::from_config(&missing).unwrap_err().to_string();
        assert!(e.contains("/nonexistent/arm.urdf"), "{e}");
    }
}
