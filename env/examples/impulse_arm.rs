//! Would rapier's impulse joints make the dynamic arm cheaper? The env's dynamic world twice:
//! as built (a multibody whose joint servos are implicit springs, [`insideout_env::ArmMode::Dynamic`])
//! and with its six multibody joints replaced by impulse joints with the same frames and
//! acceleration-based motors of the same gains (impulse joints have no implicit joint
//! springs). Both follow one smooth commanded
//! trajectory inside the joint limits; the example prints each one's physics steps per second
//! and how far its links' origins stray from the forward kinematics of the command.
//!
//! `cargo run --release -p insideout-env --example impulse_arm -- [steps] [row]` (a row number
//! runs that row only, for `valgrind --tool=callgrind`). The rows: the env's own gains
//! (stiffness 1e4 1/s², damping 200 1/s) on either arm, then gains 100× stiffer, which the
//! impulse arm needs to track at all, at 1, 2 and 4 solver iterations.

use std::time::Instant;

use insideout_env::kinematics::forward_kinematics;
use insideout_env::low_level::{World, arm_joint};
use insideout_env::rapier3d::prelude::*;
use insideout_env::{Body, NUM_JOINTS, PhysicsConfig, RobotConfig};

/// The commanded trajectory: every joint swings ±0.5 rad around the middle of its range at its
/// own frequency (at most 0.63 rad/s, inside every speed limit). Returns (angles, rates).
fn command(cfg: &RobotConfig, t: f32) -> ([f32; NUM_JOINTS], [f32; NUM_JOINTS]) {
    let mut q = [0.0; NUM_JOINTS];
    let mut qd = [0.0; NUM_JOINTS];
    for j in 0..NUM_JOINTS {
        let mid = 0.5 * (cfg.joint_low[j] + cfg.joint_high[j]);
        let w = std::f32::consts::TAU * (0.1 + 0.02 * j as f32);
        q[j] = mid + 0.5 * (w * t).sin();
        qd[j] = 0.5 * w * (w * t).cos();
    }
    (q, qd)
}

/// One row of the table: which arm, rapier's solver iterations, the servo or motor gains.
#[derive(Clone, Copy)]
struct Setup {
    impulse: bool,
    iterations: usize,
    stiffness: f32,
    damping: f32,
}

impl Setup {
    fn robot(&self) -> RobotConfig {
        RobotConfig {
            stiffness: self.stiffness,
            damping: self.damping,
            ..RobotConfig::default()
        }
    }
}

struct Arm {
    world: World,
    robot: RobotConfig,
    impulse: Option<[ImpulseJointHandle; NUM_JOINTS]>,
}

impl Arm {
    fn new(setup: Setup) -> Arm {
        let robot = setup.robot();
        let physics = PhysicsConfig {
            solver_iterations: setup.iterations,
            ..PhysicsConfig::default()
        };
        let (q0, _) = command(&robot, 0.0);
        let mut world = World::new(
            &physics,
            &robot,
            &insideout_env::RobotModel::ur10(&robot),
            &Body::default(),
            &q0,
            3.0,
            3.0,
        );
        let handles = setup.impulse.then(|| {
            let joints = world.joints.expect("a dynamic world has joints");
            for h in joints.iter().rev() {
                world.physics.multibody_joints.remove(*h, true);
            }
            std::array::from_fn(|i| {
                let (parent, child) = (world.links[i], world.links[i + 1]);
                let mut joint = arm_joint(i);
                joint.set_motor(JointAxis::AngX, q0[i], 0.0, robot.stiffness, robot.damping);
                joint.set_motor_max_force(JointAxis::AngX, 1.0e6);
                world
                    .physics
                    .impulse_joints
                    .insert(parent, child, joint, true)
            })
        });
        Arm {
            world,
            robot,
            impulse: handles,
        }
    }

    fn command(&mut self, q: &[f32; NUM_JOINTS], qd: &[f32; NUM_JOINTS]) {
        let robot = &self.robot;
        match self.impulse {
            None => self.world.command(robot, q, qd),
            Some(handles) => {
                for (j, h) in handles.iter().enumerate() {
                    if let Some(joint) = self.world.physics.impulse_joints.get_mut(*h, false) {
                        joint.data.set_motor(
                            JointAxis::AngX,
                            q[j],
                            qd[j],
                            robot.stiffness,
                            robot.damping,
                        );
                    }
                }
            }
        }
    }

    /// The largest distance (m) from a link origin to its commanded forward-kinematics pose.
    fn error(&self, q: &[f32; NUM_JOINTS]) -> f32 {
        let fk = forward_kinematics(q);
        (0..NUM_JOINTS)
            .map(|i| {
                let at = self.world.physics.bodies[self.world.links[i + 1]].translation();
                (at - fk[i].translation).length()
            })
            .fold(0.0, f32::max)
    }
}

/// Runs `steps` physics steps of 2 ms; returns (steps/s, RMS and max link error after 1 s).
fn run(setup: Setup, steps: usize) -> (f64, f32, f32) {
    let dt = PhysicsConfig::default().dt;
    let mut arm = Arm::new(setup);
    let (mut sum2, mut max, mut n) = (0.0f64, 0.0f32, 0usize);
    let start = Instant::now();
    for k in 0..steps {
        let t = (k + 1) as f32 * dt;
        let (q, qd) = command(&arm.robot, t);
        arm.command(&q, &qd);
        arm.world.step();
        if t > 1.0 {
            let e = arm.error(&q);
            sum2 += f64::from(e * e);
            max = max.max(e);
            n += 1;
        }
    }
    let rate = steps as f64 / start.elapsed().as_secs_f64();
    let rms = if n > 0 {
        (sum2 / n as f64).sqrt() as f32
    } else {
        0.0
    };
    (rate, rms, max)
}

fn main() {
    let mut args = std::env::args().skip(1);
    let steps: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(20_000);
    let only: Option<usize> = args.next().and_then(|s| s.parse().ok());
    let row = |impulse, iterations, stiffness, damping| Setup {
        impulse,
        iterations,
        stiffness,
        damping,
    };
    let rows = [
        row(false, 1, 1.0e4, 200.0),
        row(true, 1, 1.0e4, 200.0),
        row(false, 1, 1.0e6, 2000.0),
        row(true, 1, 1.0e6, 2000.0),
        row(true, 2, 1.0e6, 2000.0),
        row(true, 4, 1.0e6, 2000.0),
    ];
    println!(
        "row  arm        iterations  stiffness  damping   steps/s   link error after 1 s: RMS / max (m)"
    );
    for (i, s) in rows.iter().enumerate() {
        if only.is_some_and(|o| o != i) {
            continue;
        }
        let (rate, rms, max) = run(*s, steps);
        let name = if s.impulse { "impulse" } else { "multibody" };
        println!(
            "{i:<4} {name:<10} {:>10} {:>10.0e} {:>8.0} {rate:>9.0}   {rms:.4} / {max:.4}",
            s.iterations, s.stiffness, s.damping
        );
    }
}
