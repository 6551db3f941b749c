//! How the arm moves: the speed override of the automatic motion (`Action::AutoScaled`, the UR
//! speed slider the safety controller drives) and the kinematic arm mode against the dynamic
//! one. Path lengths are of the commanded trajectory (`Info::robot.commanded`), the motion the
//! arm's own controller follows.

use insideout_env::kinematics::forward_kinematics;
use insideout_env::prelude::*;
use insideout_env::rapier3d::prelude::Vector as Vec3;
use insideout_env::{ArmMode, Body, NUM_JOINTS, PhysicsConfig, RobotConfig, low_level};

fn env(mode: ArmMode) -> Env {
    let mut cfg = EnvConfig::default();
    cfg.robot.mode = mode;
    cfg.episode.max_steps = 100_000;
    Env::new(cfg).unwrap()
}

fn dist(a: &[f32; NUM_JOINTS], b: &[f32; NUM_JOINTS]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| ((x - y) as f64).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Joint-space path of the commanded trajectory over `steps` frames at speed override `s`.
fn commanded_path(s: f32, steps: usize, seed: u64) -> f64 {
    let mut e = env(ArmMode::Dynamic);
    e.reset(Some(seed));
    let mut last = e.info().robot.commanded;
    let mut step = Step::default();
    let mut path = 0.0;
    for _ in 0..steps {
        e.step_into(&Action::AutoScaled(s), &mut step).unwrap();
        path += dist(&last, &step.info.robot.commanded);
        last = step.info.robot.commanded;
    }
    path
}

#[test]
fn half_speed_covers_half_the_path_in_the_same_time() {
    // 60 s of motion, three seeds: the path at 0.5 over the path at 1.0.
    let (mut full, mut half) = (0.0, 0.0);
    for seed in [1, 2, 3] {
        full += commanded_path(1.0, 2000, seed);
        half += commanded_path(0.5, 2000, seed);
    }
    let ratio = half / full;
    assert!(
        (ratio - 0.5).abs() < 0.05,
        "path ratio {ratio} (full {full} rad)"
    );
    // Scale 0 holds the arm where it is.
    assert!(commanded_path(0.0, 100, 4) < 1e-6);
}

#[test]
fn a_stop_from_full_speed_brakes_at_the_deceleration_limit() {
    let mut e = env(ArmMode::Dynamic);
    let (max_accel, dt) = (e.config().robot.max_accel, e.config().physics.sensor_period);
    // A frame's mean rate changes by at most max_accel · dt, plus the profile's last physics
    // step, which lands on the goal and may shed up to 2 · max_accel · dt_physics at once.
    let bound = max_accel * (dt + 2.0 * e.config().physics.dt) + 1e-3;
    e.reset(Some(7));
    let mut step = Step::default();
    // Run at full speed until some joint's commanded rate is at least 1 rad/s.
    let mut prev = e.info().robot.commanded;
    let mut rate = [0.0f32; NUM_JOINTS];
    for _ in 0..2000 {
        e.step_into(&Action::Auto, &mut step).unwrap();
        let c = step.info.robot.commanded;
        rate = std::array::from_fn(|j| (c[j] - prev[j]) / dt);
        prev = c;
        if rate.iter().any(|r| r.abs() >= 1.0) {
            break;
        }
    }
    let fastest = rate.iter().fold(0.0f32, |m, r| m.max(r.abs()));
    assert!(fastest >= 1.0, "the arm never reached 1 rad/s: {rate:?}");
    // Stop: frames until the command stands still, and no rate change beyond max_accel·dt.
    let mut frames = 0;
    loop {
        e.step_into(&Action::AutoScaled(0.0), &mut step).unwrap();
        let c = step.info.robot.commanded;
        let now: [f32; NUM_JOINTS] = std::array::from_fn(|j| (c[j] - prev[j]) / dt);
        for j in 0..NUM_JOINTS {
            assert!(
                (now[j] - rate[j]).abs() <= bound,
                "joint {j}: {} -> {} rad/s in one frame",
                rate[j],
                now[j]
            );
        }
        prev = c;
        rate = now;
        if now.iter().all(|r| r.abs() < 1e-6) {
            break;
        }
        frames += 1;
        assert!(frames < 200, "the arm did not stop");
    }
    // It takes at least the stopping time v / a (less one frame for the averaging).
    let t_stop = fastest / max_accel;
    assert!(
        (frames + 1) as f32 * dt >= t_stop - dt,
        "stopped in {} frames from {fastest} rad/s (>= {t_stop} s expected)",
        frames + 1
    );
    // And stays stopped.
    let held = step.info.robot.commanded;
    for _ in 0..20 {
        e.step_into(&Action::AutoScaled(0.0), &mut step).unwrap();
    }
    assert!(dist(&held, &step.info.robot.commanded) < 1e-6);
}

#[test]
fn a_bad_speed_override_names_the_field() {
    let mut e = env(ArmMode::Dynamic);
    e.reset(Some(1));
    for s in [f32::NAN, -0.1, 1.5, f32::INFINITY] {
        let err = e.step(&Action::AutoScaled(s)).unwrap_err().to_string();
        assert!(err.contains("speed_scale"), "{s}: {err}");
    }
}

#[test]
fn kinematic_links_are_posed_at_the_forward_kinematics_of_the_command() {
    let mut e = env(ArmMode::Kinematic);
    e.reset(Some(5));
    let mut step = Step::default();
    for k in 0..200 {
        e.step_into(&Action::Auto, &mut step).unwrap();
        let q = step.info.robot.commanded;
        // The arm is exactly where it was commanded.
        assert_eq!(step.observation.joint_angles, q, "frame {k}");
        if k % 20 != 0 {
            continue;
        }
        let fk = forward_kinematics(&q);
        let poses = low_level::world(&e).link_poses();
        for (i, pose) in fk.iter().enumerate() {
            let d = (poses[i + 1].translation - pose.translation).length();
            // Rotations compared by where they send the axes (an angle between two f32
            // quaternions this close is mostly rounding).
            let r = [Vec3::X, Vec3::Y, Vec3::Z]
                .iter()
                .map(|&a| (poses[i + 1].rotation * a - pose.rotation * a).length())
                .fold(0.0f32, f32::max);
            assert!(d < 1e-5 && r < 1e-5, "frame {k} link {i}: {d} m, {r}");
        }
    }
}

#[test]
fn the_two_arm_modes_follow_the_same_trajectory() {
    // Same seed: the same random goals and commanded trajectory; the dynamic arm tracks it
    // with its servos' lag, the kinematic arm exactly.
    let (mut d, mut k) = (env(ArmMode::Dynamic), env(ArmMode::Kinematic));
    d.reset(Some(11));
    k.reset(Some(11));
    let (mut sd, mut sk) = (Step::default(), Step::default());
    let (mut worst, mut sq, mut n) = (0.0f32, 0.0f64, 0usize);
    for _ in 0..1000 {
        d.step_into(&Action::Auto, &mut sd).unwrap();
        k.step_into(&Action::Auto, &mut sk).unwrap();
        assert_eq!(sd.info.robot.commanded, sk.info.robot.commanded);
        assert_eq!(sd.info.human, sk.info.human);
        for j in 0..NUM_JOINTS {
            let e = (sd.observation.joint_angles[j] - sk.observation.joint_angles[j]).abs();
            worst = worst.max(e);
            sq += (e as f64).powi(2);
            n += 1;
        }
    }
    // The dynamic arm's tracking error over these 30 s: measured max 0.0274 rad (1.6°), rms
    // 0.0047 rad (0.3°); the bounds leave a third for other seeds and platforms. The joint
    // motors these servos replaced (2026-12-20) lagged twice as far: 0.053 and 0.0104 rad.
    let rms = (sq / n as f64).sqrt();
    assert!(
        worst < 0.037 && rms < 0.0065,
        "dynamic vs kinematic joint angles: max {worst} rad, rms {rms} rad"
    );
}

#[test]
fn kinematic_mode_is_deterministic() {
    let run = || {
        let mut e = env(ArmMode::Kinematic);
        e.reset(Some(3));
        let mut step = Step::default();
        let mut out = Vec::new();
        for _ in 0..300 {
            e.step_into(&Action::Auto, &mut step).unwrap();
            out.extend(step.observation.readings.iter().map(|r| r.distance));
        }
        out
    };
    assert_eq!(run(), run());
}

#[test]
fn a_dynamic_arm_starts_still() {
    // Placed at rest, the arm sags under gravity and rings before its servos hold it; reset
    // lets that settle, so a safety monitor's first frames see an arm at rest. Held at speed
    // 0 for six frames (0.18 s) from reset, over ten seeds, at the default 2 ms physics step
    // and at 0.5 ms: measured largest angle change in a frame 1.9e-5 and 5.2e-5 rad, reported
    // speed 0.0008 and 0.0019 rad/s (see `SETTLED_SPEED` in env.rs). The joint motors these
    // servos replaced reported 0.018 rad/s at 2 ms while the angles stood still; without the
    // settling they moved 6.0e-3 rad and 0.24 rad/s at 2 ms.
    for dt in [0.002, 0.0005] {
        let mut cfg = EnvConfig::default();
        cfg.robot.mode = ArmMode::Dynamic;
        cfg.physics.dt = dt;
        let mut e = Env::new(cfg).unwrap();
        let mut step = Step::default();
        let (mut moved, mut speed) = (0.0f32, 0.0f32);
        for seed in 0..10 {
            let (obs, _) = e.reset(Some(seed));
            let mut q = obs.joint_angles;
            speed = obs
                .joint_velocities
                .iter()
                .fold(speed, |m, v| m.max(v.abs()));
            for _ in 0..6 {
                e.step_into(&Action::AutoScaled(0.0), &mut step).unwrap();
                let now = step.observation.joint_angles;
                moved = (0..NUM_JOINTS).fold(moved, |m, j| m.max((now[j] - q[j]).abs()));
                speed = step
                    .observation
                    .joint_velocities
                    .iter()
                    .fold(speed, |m, v| m.max(v.abs()));
                q = now;
            }
        }
        assert!(
            moved < 1e-4,
            "dt {dt}: a held arm moved {moved} rad in one frame after reset"
        );
        assert!(
            speed < 0.005,
            "dt {dt}: a held arm reported {speed} rad/s after reset"
        );
    }
}

#[test]
fn a_joint_moved_through_rapier_between_steps_is_seen_by_the_next_step() {
    // The vendored rapier skips the forward kinematics at the start of a step when none of
    // its inputs changed (vendor/README.md). A joint displaced through rapier's own API must
    // still be where the next step's dynamics start: the step must come out the same whether
    // or not the caller ran the forward kinematics itself. 0.3 rad on the elbow changes the
    // gravity torques, so a step from the stale pose ends at other joint velocities.
    let robot = RobotConfig::default();
    let q0 = [0.0, -1.6, 0.5, -1.0, 0.0, 0.0];
    let run = |explicit_fk: bool| {
        let mut world = low_level::World::new(
            &PhysicsConfig::default(),
            &robot,
            &insideout_env::RobotModel::ur10(&robot),
            &Body::default(),
            &q0,
            2.0,
            2.0,
        );
        let joints = world.joints.expect("a dynamic world has joints");
        world.command(&robot, &q0, &[0.0; NUM_JOINTS]);
        world.step();
        let (mb, _) = world.physics.multibody_joints.get_mut(joints[0]).unwrap();
        let mut disp = [0.0; NUM_JOINTS];
        disp[mb.link(2 + 1).unwrap().assembly_id()] = 0.3;
        mb.apply_displacements(&disp[..mb.ndofs()]);
        if explicit_fk {
            mb.forward_kinematics(&world.physics.bodies, true);
        }
        world.step();
        (world.joint_angles(), world.joint_velocities())
    };
    let ((qa, va), (qb, vb)) = (run(true), run(false));
    assert_eq!(qa, qb, "joint angles after the step");
    assert_eq!(va, vb, "joint velocities after the step");
    assert!(
        (qa[2] - q0[2] - 0.3).abs() < 0.01,
        "the elbow is at {} rad, displaced from {}",
        qa[2],
        q0[2]
    );
}
