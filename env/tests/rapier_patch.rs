//! The rapier fork's shortcuts that claim to change no bit (vendor/README.md), on the env
//! itself: 3,000 sensor frames at 1 and at 9 rays per sensor, dynamic and kinematic arm,
//! with every switch of `rapier3d::insideout_patch` on and with every one off (the code the
//! patch replaces), must give the same joint angles, joint velocities and readings, bit for
//! bit. One test in this binary: the switches are process-wide.

use std::sync::atomic::Ordering;

use insideout_env::prelude::*;
use insideout_env::rapier3d::insideout_patch::{
    FREE_MULTIBODY_PATH, SKIP_REDUNDANT_WRITE_BACK, SKIP_UNCHANGED_FORWARD_KINEMATICS,
};
use insideout_env::{ArmMode, NUM_JOINTS};

/// Every frame's joint angles, velocities and distances, as bits, and the frames' count of
/// distinct joint-angle vectors (so that a run that stood still cannot pass).
fn run(mode: ArmMode, rays: usize, frames: usize) -> (Vec<u32>, usize) {
    let mut cfg = EnvConfig::default();
    cfg.robot.mode = mode;
    cfg.sensors.rays_per_sensor = rays;
    let mut env = Env::new(cfg).expect("a valid config");
    env.reset(Some(7));
    let mut step = Step::default();
    let mut bits = Vec::new();
    let mut poses = std::collections::BTreeSet::new();
    for _ in 0..frames {
        if env.is_done() {
            env.reset(None);
        }
        env.step_into(&Action::Auto, &mut step).expect("a step");
        let o = &step.observation;
        let q: [u32; NUM_JOINTS] = o.joint_angles.map(f32::to_bits);
        poses.insert(q);
        bits.extend(q);
        bits.extend(o.joint_velocities.map(f32::to_bits));
        bits.extend(o.readings.iter().map(|r| r.distance.to_bits()));
    }
    (bits, poses.len())
}

#[test]
fn the_forks_shortcuts_change_no_bit_of_an_episode() {
    let switches = [
        &FREE_MULTIBODY_PATH,
        &SKIP_REDUNDANT_WRITE_BACK,
        &SKIP_UNCHANGED_FORWARD_KINEMATICS,
    ];
    for mode in [ArmMode::Dynamic, ArmMode::Kinematic] {
        for rays in [1, 9] {
            let (patched, distinct) = run(mode, rays, 3_000);
            switches
                .iter()
                .for_each(|s| s.store(false, Ordering::SeqCst));
            let (original, _) = run(mode, rays, 3_000);
            switches
                .iter()
                .for_each(|s| s.store(true, Ordering::SeqCst));
            // The arm holds at some goals; most frames still see it at a new pose.
            assert!(
                distinct > 1_500,
                "{mode:?}, {rays} rays: the arm moved ({distinct})"
            );
            let first = patched.iter().zip(&original).position(|(a, b)| a != b);
            assert_eq!(
                first,
                None,
                "{mode:?}, {rays} rays: the shortcuts changed value {first:?} of {}",
                patched.len()
            );
            assert_eq!(patched.len(), original.len());
        }
    }
}
