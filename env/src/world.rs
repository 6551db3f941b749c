//! The rapier scene: floor, UR10 multibody, human capsule, and the ray casts against them.
//!
//! Contacts: none are ever solved. Every collider is a member of one group (static, robot,
//! human) and filters none, so the narrow phase creates no contact pairs: the human and the arm
//! pass through each other (the arm moves blind, as in the paper, and the person never pushes
//! the multibody — which made rapier's arm diverge in our measurements), self-contacts are off,
//! and the joint target ranges keep the arm above the floor instead of the floor pushing it.
//! Ray casts ignore collision groups and see every collider except the sensor's own link.
//!
//! The arm is one of two things ([`ArmMode`]): a rapier multibody whose joint servos track the
//! commanded trajectory, stepped every `dt` (dynamic), or six kinematic rigid bodies posed from
//! the DH forward kinematics of the commanded trajectory (kinematic). Either way its links are
//! the same colliders with the same labels in the same rapier world: the casters, the own-link
//! exclusion and the reference query pipeline cannot tell the modes apart. In kinematic mode
//! nothing in the world is dynamic: [`World::step`] places the links' and the person's colliders
//! where their bodies were commanded, once per sensor period, and nothing else. Rapier's
//! broad phase, which only its query pipeline (the reference caster, [`World::cast`]) reads, is
//! refitted on demand by [`World::refresh_queries`]: its collision-detection update allocates
//! (about 16 blocks a call), and the default caster never needs it.
//!
//! A dynamic joint's servo is a spring and a damper on the joint itself, which rapier's
//! multibody integrates implicitly in its mass matrix (MuJoCo's position actuator with joint
//! damping, as the MuJoCo anchor's arm has). [`RobotConfig`]'s gains are accelerations: they
//! are scaled every physics step by the joint's effective inertia (the inverse of the diagonal
//! of the inverse joint-space inertia matrix), as rapier's acceleration-based joint motor does.
//! That inertia changes fast (over 30 ms, by 47 % for some joint at the 99th percentile of
//! 20,000 frames), so a slower refresh would detune the servos. The velocity target enters as
//! the spring's rest angle led by `rate · damping / stiffness`. Motors would add six
//! constraints to rapier's solver every step; the springs add nothing to it.
//!
//! Every change of pose gives the world a new [`World::stamp`], unique across worlds: a caster
//! that keeps the scene's layout between scans re-reads the poses only when the stamp moved.
//!
//! A sensor whose origin lies inside the human capsule (the arm sweeping through the person)
//! reads distance 0 labelled [`Label::Human`]: rays are cast as solid, as a ToF sensor pressed
//! against a body reads its minimum range. Likewise inside another link: 0, [`Label::Robot`].

use std::sync::atomic::{AtomicU64, Ordering};

use rapier3d::prelude::*;

use crate::body::Body;
use crate::cell::{CellMap, CellShape};
use crate::label::Label;
use crate::physics::PhysicsConfig;
use crate::robot::{ArmMode, NUM_JOINTS, RobotConfig};
use crate::robot_model::RobotModel;
use crate::sensor::{Return, Sensor};

/// The height of the floor's top face in the world frame (m): the world's origin is on the floor
/// under the robot base. The floor slab is 16 m square, beyond any ranger's reach.
pub(crate) const FLOOR_HEIGHT: f32 = 0.0;

/// The source of [`World::stamp`]s: one counter for every world in the process, so that no two
/// states of any two worlds share a stamp.
static NEXT_STAMP: AtomicU64 = AtomicU64::new(1);

fn next_stamp() -> u64 {
    NEXT_STAMP.fetch_add(1, Ordering::Relaxed)
}

const USER_STATIC: u128 = 0;
const USER_ROBOT: u128 = 1;
const USER_HUMAN: u128 = 2;

fn groups(member: Group) -> InteractionGroups {
    InteractionGroups::new(member, Group::NONE, InteractionTestMode::And)
}

/// The physics world and the handles of what lives in it.
pub struct World {
    /// Rapier's sets and pipelines.
    pub physics: PhysicsWorld,
    /// Body of link `i`, 0 = base (fixed), 1..=6 the moving links (dynamic multibody links, or
    /// kinematic bodies in [`ArmMode::Kinematic`]).
    pub links: [RigidBodyHandle; NUM_JOINTS + 1],
    /// Multibody joint `i` drives link `i + 1`; `None` in [`ArmMode::Kinematic`] (no multibody).
    pub joints: Option<[MultibodyJointHandle; NUM_JOINTS]>,
    /// Each person's kinematic body, in id order: the first is built with the world, the
    /// others by [`World::add_people`].
    pub humans: Vec<RigidBodyHandle>,
    /// Each person's capsule centre height (m).
    human_centre_z: Vec<f32>,
    mode: ArmMode,
    /// The arm's chain: where the kinematic links are posed.
    model: RobotModel,
    /// Kinematic mode: the joint angles (rad) and rates (rad/s) the links were posed at last.
    q: [f32; NUM_JOINTS],
    qd: [f32; NUM_JOINTS],
    /// This world's first stamp, fixed for its life.
    id: u64,
    /// Changes whenever a pose may have changed (see the module docs).
    stamp: u64,
    /// Kinematic mode: colliders moved since rapier's broad phase was last refitted.
    queries_stale: bool,
    /// Dynamic mode: the arm was placed since its last physics step, so rapier's last mass
    /// matrix is not of this pose (see [`effective_inertias`]).
    placed: bool,
}

impl World {
    /// Builds the scene with the arm `model` (in `robot.mode`) at joint angles `q0` (rad) and
    /// the person, a capsule of `body`, centred at (`hx`, `hy`).
    pub fn new(
        physics_cfg: &PhysicsConfig,
        robot: &RobotConfig,
        model: &RobotModel,
        body: &Body,
        q0: &[f32; NUM_JOINTS],
        hx: f32,
        hy: f32,
    ) -> World {
        let kinematic = robot.mode == ArmMode::Kinematic;
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::new(0.0, 0.0, -physics_cfg.gravity);
        physics.integration_parameters.dt = physics_cfg.dt;
        physics.integration_parameters.num_solver_iterations = physics_cfg.solver_iterations;
        // No body here has CCD enabled and no contact is ever solved: skip the CCD stage's
        // per-step walk over the bodies.
        physics.integration_parameters.max_ccd_substeps = 0;

        // Floor: a thin slab whose top face is z = FLOOR_HEIGHT.
        let floor = physics.bodies.insert(RigidBodyBuilder::fixed());
        let slab = ColliderBuilder::cuboid(8.0, 8.0, 0.05)
            .translation(Vector::new(0.0, 0.0, FLOOR_HEIGHT - 0.05))
            .collision_groups(groups(Group::GROUP_3))
            .user_data(USER_STATIC);
        physics
            .colliders
            .insert_with_parent(slab, floor, &mut physics.bodies);

        let links = build_arm(&mut physics, robot, model, kinematic);
        let joints = (!kinematic).then(|| {
            std::array::from_fn(|i| {
                let joint = revolute(model.joint_frames(i));
                insert_joint(&mut physics, links[i], links[i + 1], joint)
            })
        });

        let (human, human_centre_z) = insert_person(&mut physics, body, [hx, hy]);

        let id = next_stamp();
        let mut world = World {
            physics,
            links,
            joints,
            humans: vec![human],
            human_centre_z: vec![human_centre_z],
            mode: robot.mode,
            model: model.clone(),
            q: *q0,
            qd: [0.0; NUM_JOINTS],
            id,
            stamp: id,
            queries_stale: true,
            placed: true,
        };
        world.set_joint_angles(q0);
        world
    }

    /// Adds the fixtures of `cell` (every shape but the floor, which the world always has) as
    /// static colliders labelled [`Label::Static`], after every other collider so that a world
    /// without fixtures is the world it always was: a wall as a slab 16 m square and 0.1 m thick
    /// whose face is its plane (beyond any ranger's reach, like the floor's), a capsule and a
    /// box as themselves. Up to seven colliders beyond the paper's nine (fixtures and further
    /// people, [`World::add_people`]) keep the analytic caster; with more the casts go to
    /// rapier's query pipeline (the same hits, slower). Call it before the first scan: a
    /// caster reads a world's layout once.
    pub fn add_fixtures(&mut self, cell: &CellMap) {
        if cell.shapes.iter().all(CellShape::is_floor) {
            return;
        }
        let fixed = self.physics.bodies.insert(RigidBodyBuilder::fixed());
        for shape in cell.shapes.iter().filter(|s| !s.is_floor()) {
            let builder = match *shape {
                CellShape::Plane { normal, offset } => {
                    let n = Vector::from(normal).normalize();
                    ColliderBuilder::cuboid(8.0, 8.0, 0.05)
                        .rotation(Rotation::from_rotation_arc(Vector::Z, n).to_scaled_axis())
                        .translation(n * (offset - 0.05))
                }
                CellShape::Capsule { a, b, radius } => {
                    ColliderBuilder::capsule_from_endpoints(a.into(), b.into(), radius)
                }
                CellShape::Box {
                    center,
                    half_extents: h,
                    yaw,
                } => ColliderBuilder::cuboid(h[0], h[1], h[2])
                    .rotation(Vector::new(0.0, 0.0, yaw))
                    .translation(center.into()),
            };
            let collider = builder
                .collision_groups(groups(Group::GROUP_3))
                .user_data(USER_STATIC);
            self.physics
                .colliders
                .insert_with_parent(collider, fixed, &mut self.physics.bodies);
        }
        self.queries_stale = true;
        self.touch();
    }

    /// Adds further people, capsules of their bodies standing at their floor points (m), as
    /// kinematic bodies labelled [`Label::Human`], after every other collider (so that a world
    /// of one person is the world it always was). Call it before the first scan, after
    /// [`World::add_fixtures`].
    pub fn add_people(&mut self, people: &[(Body, [f32; 2])]) {
        if people.is_empty() {
            return;
        }
        for (body, at) in people {
            let (handle, z) = insert_person(&mut self.physics, body, *at);
            self.humans.push(handle);
            self.human_centre_z.push(z);
        }
        self.queries_stale = true;
        self.touch();
    }

    /// How the arm moves.
    pub fn mode(&self) -> ArmMode {
        self.mode
    }

    /// A number that changes whenever a pose in the world may have changed (a step, a
    /// teleport), unique across all worlds of the process: equal stamps mean the same scene.
    /// Code that edits [`World::physics`] directly must call [`World::touch`] afterwards.
    pub fn stamp(&self) -> u64 {
        self.stamp
    }

    /// This world's identity: its first [`World::stamp`], fixed for its life. The fixed
    /// colliders (floor, base) of a world never move.
    pub fn id(&self) -> u64 {
        self.id
    }

    /// Gives the world a new [`World::stamp`]: for code that moved something through
    /// [`World::physics`] directly.
    pub fn touch(&mut self) {
        self.stamp = next_stamp();
    }

    /// Teleports the arm to joint angles `q` (rad) at rest: for resets only. The rays see the
    /// new pose after the next [`World::step`].
    pub fn set_joint_angles(&mut self, q: &[f32; NUM_JOINTS]) {
        self.touch();
        let Some(joints) = self.joints else {
            self.q = *q;
            self.qd = [0.0; NUM_JOINTS];
            for (i, pose) in self.model.forward_kinematics(q).iter().enumerate() {
                if let Some(rb) = self.physics.bodies.get_mut(self.links[i + 1]) {
                    rb.set_position(*pose, true);
                }
            }
            return;
        };
        let (mb, _) = self
            .physics
            .multibody_joints
            .get_mut(joints[0])
            .expect("arm joints exist");
        // Rapier settles the root's joint type (fixed, for our bolted base) on the first forward
        // kinematics; only then do the links' degree-of-freedom indices mean what we expect.
        mb.forward_kinematics(&self.physics.bodies, true);
        let current = multibody_angles(mb);
        let mut disp = [0.0; NUM_JOINTS];
        for (j, link) in mb.links().skip(1).take(NUM_JOINTS).enumerate() {
            disp[link.assembly_id()] = q[j] - current[j];
        }
        mb.apply_displacements(&disp[..mb.ndofs()]);
        mb.generalized_velocity_mut().fill(0.0);
        mb.forward_kinematics(&self.physics.bodies, true);
        mb.update_rigid_bodies(&mut self.physics.bodies, true);
        self.placed = true;
    }

    /// Commands the arm along the rate-limited trajectory: joint targets `target` (rad) and
    /// their rates `rate` (rad/s). Dynamic: the joint servos' set points (module docs).
    /// Kinematic: the links are placed at the DH forward kinematics of `target` exactly (the
    /// rays see it after the next [`World::step`]), and the joint velocities are `rate`.
    pub fn command(
        &mut self,
        cfg: &RobotConfig,
        target: &[f32; NUM_JOINTS],
        rate: &[f32; NUM_JOINTS],
    ) {
        let Some(joints) = self.joints else {
            self.q = *target;
            self.qd = *rate;
            for (i, pose) in self.model.forward_kinematics(target).iter().enumerate() {
                if let Some(rb) = self.physics.bodies.get_mut(self.links[i + 1]) {
                    rb.set_position(*pose, false);
                }
            }
            return;
        };
        let Some((mb, _)) = self.physics.multibody_joints.get_mut(joints[0]) else {
            return;
        };
        let mut dofs = [0; NUM_JOINTS];
        for (j, link) in mb.links().skip(1).take(NUM_JOINTS).enumerate() {
            dofs[j] = link.assembly_id();
        }
        let dt = self.physics.integration_parameters.dt;
        let inertia = effective_inertias(mb, &dofs, &self.physics.bodies, dt, self.placed);
        let lead = cfg.damping / cfg.stiffness;
        let ang_x = JointAxis::AngX as usize;
        for (j, link) in mb.links_mut().skip(1).take(NUM_JOINTS).enumerate() {
            let stiffness = cfg.stiffness * inertia[j];
            link.joint
                .set_spring(ang_x, stiffness, target[j] + lead * rate[j]);
        }
        let damping = mb.damping_mut();
        for (j, dof) in dofs.iter().enumerate() {
            damping[*dof] = cfg.damping * inertia[j];
        }
    }

    /// Moves person `k`'s capsule to floor point (`x`, `y`) at the next physics step (no
    /// such person: nothing).
    pub fn set_human(&mut self, k: usize, x: f32, y: f32) {
        let (Some(handle), Some(z)) = (self.humans.get(k), self.human_centre_z.get(k)) else {
            return;
        };
        let at = Vector::new(x, y, *z);
        if let Some(rb) = self.physics.bodies.get_mut(*handle) {
            if self.joints.is_some() {
                rb.set_next_kinematic_translation(at);
            } else {
                rb.set_translation(at, false);
            }
        }
    }

    /// Dynamic: one rapier physics step of `dt`. Kinematic: the moving bodies' colliders are
    /// placed at their bodies' poses set since (nothing is simulated: every moving body is
    /// placed); rapier's broad phase waits for [`World::refresh_queries`].
    pub fn step(&mut self) {
        if self.joints.is_some() {
            self.physics.step();
            self.placed = false;
        } else {
            self.place_colliders();
            self.queries_stale = true;
        }
        self.touch();
    }

    /// Brings rapier's broad phase (the bounding-volume tree its query pipeline walks) up to
    /// the colliders' poses: needed before [`World::cast`] or [`World::cast_ray`] after a
    /// kinematic [`World::step`], a no-op otherwise. [`crate::Env`] calls it before every
    /// scan with [`crate::CasterKind::Rapier`], as [`crate::low_level::scan`] and
    /// [`crate::low_level::queried_world`] do.
    pub fn refresh_queries(&mut self) {
        if self.queries_stale {
            self.physics.detect_collisions(&(), &());
            self.queries_stale = false;
        }
    }

    /// Kinematic mode: each moving body's colliders at the body's pose (what rapier's
    /// collision-detection update would do first), without allocating.
    fn place_colliders(&mut self) {
        let PhysicsWorld {
            bodies, colliders, ..
        } = &mut self.physics;
        for handle in self.links[1..].iter().chain(&self.humans) {
            let Some(body) = bodies.get(*handle) else {
                continue;
            };
            let pose = *body.position();
            for c in body.colliders() {
                if let Some(co) = colliders.get_mut(*c) {
                    let local = co.position_wrt_parent().copied().unwrap_or(Pose::IDENTITY);
                    co.set_position(pose * local);
                }
            }
        }
    }

    /// Joint angles (rad).
    pub fn joint_angles(&self) -> [f32; NUM_JOINTS] {
        let Some(joints) = self.joints else {
            return self.q;
        };
        let (mb, _) = self
            .physics
            .multibody_joints
            .get(joints[0])
            .expect("arm joints exist");
        multibody_angles(mb)
    }

    /// Joint velocities (rad/s).
    pub fn joint_velocities(&self) -> [f32; NUM_JOINTS] {
        let Some(joints) = self.joints else {
            return self.qd;
        };
        let mut out = [0.0; NUM_JOINTS];
        let (mb, _) = self
            .physics
            .multibody_joints
            .get(joints[0])
            .expect("arm joints exist");
        for (j, h) in joints.iter().enumerate() {
            if let Some((_, id)) = self.physics.multibody_joints.get(*h)
                && let Some(link) = mb.link(id)
            {
                out[j] = mb.joint_velocity(link)[0];
            }
        }
        out
    }

    /// World pose of link `i` (0 = base, 1..=6 = DH frames 1..=6).
    pub fn link_pose(&self, i: usize) -> Pose {
        *self.physics.bodies[self.links[i]].position()
    }

    /// World poses of all links, 0 = base.
    pub fn link_poses(&self) -> [Pose; NUM_JOINTS + 1] {
        std::array::from_fn(|i| self.link_pose(i))
    }

    /// The nearest return of one sensor among its cone rays, as of the last physics step
    /// (kinematic mode: of the last [`World::refresh_queries`]).
    pub fn cast(&self, sensor: &Sensor, link_pose: &Pose, max_range: f32) -> Option<Return> {
        let filter = QueryFilter::default().exclude_rigid_body(self.links[sensor.link]);
        let qp = self.physics.broad_phase.as_query_pipeline(
            self.physics.narrow_phase.query_dispatcher(),
            &self.physics.bodies,
            &self.physics.colliders,
            filter,
        );
        let origin = link_pose.transform_point(sensor.origin);
        let mut best: Option<(ColliderHandle, f32, usize)> = None;
        for (k, dir) in sensor.rays.iter().enumerate() {
            let ray = Ray::new(origin, link_pose.transform_vector(*dir));
            let max = best.map_or(max_range, |b| b.1);
            if let Some(hit) = qp.cast_ray(&ray, max, true)
                && best.is_none_or(|b| hit.1 < b.1)
            {
                best = Some((hit.0, hit.1, k));
            }
        }
        best.map(|(h, distance, k)| Return {
            distance,
            label: self.label_of(h),
            ray: k as u16,
        })
    }

    /// The first hit of one world-frame ray (unit `dir`) within `max_range`, through rapier's
    /// query pipeline, ignoring the colliders of link `exclude_link` (0..=6; any other value
    /// excludes nothing). Kinematic mode: as of the last [`World::refresh_queries`].
    pub fn cast_ray(
        &self,
        origin: Vector,
        dir: Vector,
        exclude_link: usize,
        max_range: f32,
    ) -> Option<Return> {
        let mut filter = QueryFilter::default();
        if let Some(link) = self.links.get(exclude_link) {
            filter = filter.exclude_rigid_body(*link);
        }
        let qp = self.physics.broad_phase.as_query_pipeline(
            self.physics.narrow_phase.query_dispatcher(),
            &self.physics.bodies,
            &self.physics.colliders,
            filter,
        );
        qp.cast_ray(&Ray::new(origin, dir), max_range, true)
            .map(|(h, distance)| Return {
                distance,
                label: self.label_of(h),
                ray: 0,
            })
    }

    fn label_of(&self, h: ColliderHandle) -> Label {
        self.physics
            .colliders
            .get(h)
            .map_or(Label::Static, |c| label_of_user_data(c.user_data))
    }
}

/// Each joint's effective inertia (kg·m²): the inverse of the diagonal of the inverse
/// joint-space inertia matrix M, the inertia the joint's servo moves with the other joints
/// free (what rapier's acceleration-based motor scales its gains by). From the mass matrix
/// rapier assembled for the last step, less the servos' own `dt · damping + dt² · stiffness`
/// on its diagonal: no second assembly (rapier's `dof_inverse_inertia` re-runs the forward
/// kinematics and the assembly, about half a physics step). Where there was no step since
/// the arm was `placed` (a reset), rapier assembles M anew. `dofs[j]`: joint `j`'s index
/// among the multibody's degrees of freedom.
fn effective_inertias(
    mb: &mut Multibody,
    dofs: &[usize; NUM_JOINTS],
    bodies: &RigidBodySet,
    dt: f32,
    placed: bool,
) -> [f32; NUM_JOINTS] {
    let assembled = mb.augmented_mass();
    let mut out = [0.0; NUM_JOINTS];
    if !placed && assembled.nrows() == mb.ndofs() && mb.ndofs() == NUM_JOINTS {
        let ang_x = JointAxis::AngX as usize;
        let mut m = [[0.0; NUM_JOINTS]; NUM_JOINTS];
        for (r, row) in m.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                *v = assembled[(dofs[r], dofs[c])];
            }
        }
        for (j, link) in mb.links().skip(1).take(NUM_JOINTS).enumerate() {
            let (stiffness, _) = link.joint().spring(ang_x);
            m[j][j] -= mb.damping()[dofs[j]] * dt + stiffness * dt * dt;
        }
        if let Some(diag) = inverse_diagonal(&m) {
            for (v, d) in out.iter_mut().zip(diag) {
                *v = 1.0 / d;
            }
            return out;
        }
    }
    let inv = mb.dof_inverse_inertia(bodies);
    for (j, v) in out.iter_mut().enumerate() {
        *v = 1.0 / inv[dofs[j]];
    }
    out
}

/// The diagonal of the inverse of a symmetric positive-definite `m`, through its Cholesky
/// factor L: (M⁻¹)_jj = Σ_i (L⁻¹)_ij². `None` where `m` is not positive definite. Written
/// out for the 6 × 6 case: nalgebra's generic `cholesky().inverse()` took 4 % of a dynamic
/// frame's time.
fn inverse_diagonal(m: &[[f32; NUM_JOINTS]; NUM_JOINTS]) -> Option<[f32; NUM_JOINTS]> {
    const N: usize = NUM_JOINTS;
    let mut l = [[0.0f32; N]; N];
    for j in 0..N {
        let d = m[j][j] - (0..j).map(|k| l[j][k] * l[j][k]).sum::<f32>();
        if !(d > 0.0 && d.is_finite()) {
            return None;
        }
        l[j][j] = d.sqrt();
        for i in j + 1..N {
            let s = m[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f32>();
            l[i][j] = s / l[j][j];
        }
    }
    // inv[i][j] = (L⁻¹)_ij, lower triangular: forward substitution, one column at a time.
    let mut inv = [[0.0f32; N]; N];
    for j in 0..N {
        inv[j][j] = 1.0 / l[j][j];
        for i in j + 1..N {
            let s: f32 = (j..i).map(|k| l[i][k] * inv[k][j]).sum();
            inv[i][j] = -s / l[i][i];
        }
    }
    let mut out = [0.0; N];
    for (j, o) in out.iter_mut().enumerate() {
        *o = (j..N).map(|i| inv[i][j] * inv[i][j]).sum();
    }
    Some(out)
}

/// What a collider is, from the tag this scene stores in its `user_data`.
pub(crate) fn label_of_user_data(user_data: u128) -> Label {
    match user_data {
        USER_HUMAN => Label::Human,
        USER_ROBOT => Label::Robot,
        _ => Label::Static,
    }
}

/// Inserts a person: a kinematic body carrying a vertical capsule of `body` standing at floor
/// point `at` (m). Returns its handle and the capsule centre's height (m).
fn insert_person(physics: &mut PhysicsWorld, body: &Body, at: [f32; 2]) -> (RigidBodyHandle, f32) {
    let z = body.height / 2.0;
    let handle = physics.bodies.insert(
        RigidBodyBuilder::kinematic_position_based().translation(Vector::new(at[0], at[1], z)),
    );
    let capsule = ColliderBuilder::capsule_z(z - body.radius, body.radius)
        .collision_groups(groups(Group::GROUP_2))
        .user_data(USER_HUMAN);
    physics
        .colliders
        .insert_with_parent(capsule, handle, &mut physics.bodies);
    (handle, z)
}

fn multibody_angles(mb: &Multibody) -> [f32; NUM_JOINTS] {
    let mut q = [0.0; NUM_JOINTS];
    // Link 0 is the fixed root; links 1..=6 each carry one revolute joint, in insertion order.
    for (j, link) in mb.links().skip(1).take(NUM_JOINTS).enumerate() {
        q[j] = link.joint().coords()[3];
    }
    q
}

/// Inserts the base and the six link bodies (dynamic, or kinematic position-based) with their
/// capsules, at the all-zero pose.
fn build_arm(
    physics: &mut PhysicsWorld,
    cfg: &RobotConfig,
    model: &RobotModel,
    kinematic: bool,
) -> [RigidBodyHandle; NUM_JOINTS + 1] {
    let base = physics.bodies.insert(RigidBodyBuilder::fixed());
    // Rapier's cylinder axis is y: turn it to z.
    let cyl = ColliderBuilder::cylinder(cfg.base_height / 2.0, cfg.base_radius)
        .position(Pose::from_parts(
            Vector::new(0.0, 0.0, cfg.base_height / 2.0),
            Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2),
        ))
        .collision_groups(groups(Group::GROUP_1))
        .user_data(USER_ROBOT);
    physics
        .colliders
        .insert_with_parent(cyl, base, &mut physics.bodies);

    let mut handles = vec![base];
    let mut pose = Pose::IDENTITY;
    for i in 1..=NUM_JOINTS {
        pose *= model.joint_transform(i - 1, 0.0);
        let builder = if kinematic {
            RigidBodyBuilder::kinematic_position_based()
        } else {
            RigidBodyBuilder::dynamic()
        };
        let body = physics.bodies.insert(builder.pose(pose).can_sleep(false));
        for (k, c) in model.link_capsules(i).enumerate() {
            // The first capsule carries the link's mass; the others add shape only.
            let mut b = ColliderBuilder::capsule_from_endpoints(c.a, c.b, c.radius)
                .collision_groups(groups(Group::GROUP_1))
                .user_data(USER_ROBOT);
            b = if k == 0 {
                b.mass(model.mass(i))
            } else {
                b.density(0.0)
            };
            physics
                .colliders
                .insert_with_parent(b, body, &mut physics.bodies);
        }
        handles.push(body);
    }
    handles
        .try_into()
        .unwrap_or_else(|_| unreachable!("base + six links"))
}

/// The arm's joint `i` (0-based) between DH frames i (parent) and i+1 (child): a revolute about
/// the parent's z axis, with no motor (the multibody's servo is a joint spring, set by
/// [`World::command`]). Rapier's revolute axis is the joint frame's x, so the joint frame in the
/// parent is a rotation taking x to z; in the child it is the same frame seen through the
/// zero-angle DH transform. Public (through [`crate::low_level`]) so that an experiment can
/// build the same joint as another kind of rapier joint and give it a motor.
pub fn arm_joint(i: usize) -> GenericJoint {
    revolute(RobotModel::ur10(&RobotConfig::default()).joint_frames(i))
}

/// A revolute joint about the x axis of its frames in the parent and the child, with no motor
/// and no contacts.
fn revolute((frame1, frame2): (Pose, Pose)) -> GenericJoint {
    GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
        .local_frame1(frame1)
        .local_frame2(frame2)
        .contacts_enabled(false)
        .build()
}

/// Inserts `joint` between `parent` and `child` as a multibody joint.
fn insert_joint(
    physics: &mut PhysicsWorld,
    parent: RigidBodyHandle,
    child: RigidBodyHandle,
    joint: GenericJoint,
) -> MultibodyJointHandle {
    let h = physics
        .multibody_joints
        .insert(parent, child, joint, true)
        .expect("a serial chain cannot close a loop");
    if let Some((mb, _)) = physics.multibody_joints.get_mut(h) {
        mb.set_self_contacts_enabled(false);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inverse_diagonal_matches_the_full_inverse() {
        // M = B Bᵀ + I/2 for a fixed B with entries in [-1, 1]: symmetric positive definite,
        // every entry coupled, condition number about 40.
        let b = |r: usize, c: usize| ((r * 7 + c * 13) % 11) as f32 / 5.0 - 1.0;
        let mut m = [[0.0f32; NUM_JOINTS]; NUM_JOINTS];
        for (r, row) in m.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                *v = (0..NUM_JOINTS).map(|k| b(r, k) * b(c, k)).sum::<f32>()
                    + if r == c { 0.5 } else { 0.0 };
            }
        }
        let full = rapier3d::na::Matrix6::from_fn(|r, c| f64::from(m[r][c]))
            .try_inverse()
            .expect("positive definite");
        let diag = inverse_diagonal(&m).expect("positive definite");
        for j in 0..NUM_JOINTS {
            let rel = (f64::from(diag[j]) / full[(j, j)] - 1.0).abs();
            assert!(
                rel < 1e-4,
                "joint {j}: {} against {}",
                diag[j],
                full[(j, j)]
            );
        }
        let mut indefinite = m;
        indefinite[2][2] = -1.0;
        assert_eq!(inverse_diagonal(&indefinite), None);
    }
}
