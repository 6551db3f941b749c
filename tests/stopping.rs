//! The stopping model against the env's own stops: from random states of the moving arm, a
//! protective stop (`Action::AutoScaled(0.0)`, the speed override the safety controller
//! drives) must never bring any link capsule closer to a person standing still than the
//! model's `S_s` for that capsule says (ISO/TS 15066 asks `S_s` to bound the real stop).

use insideout::env::prelude::*;
use insideout::env::{Body, NUM_JOINTS};
use insideout::track::ssm::{ArmModel, StoppingModel};
use rand::{RngExt, SeedableRng};

#[test]
fn no_stop_of_the_env_travels_further_toward_a_person_than_s_s() {
    let cfg = EnvConfig::default();
    let arm = ArmModel::new(&cfg.robot.link_radius);
    // The stop starts when the override reaches the arm: S_s is counted from the command, so
    // the override's way there is part of the delay here (in S_p it is part of T_r).
    let model = StoppingModel {
        delay: StoppingModel::default().delay + cfg.robot.override_delay,
        ..StoppingModel::default()
    };
    let body = Body::default();
    let mut rng = rand::rngs::StdRng::seed_from_u64(77);
    let mut env = Env::new(cfg.clone()).unwrap();
    let mut step = Step::default();
    let (mut worst_excess, mut worst_ratio, mut stops) = (f32::NEG_INFINITY, 0.0f32, 0);
    let mut fast = 0;
    for trial in 0..40u64 {
        env.reset(Some(1000 + trial));
        // Run the arm for a random while, so that it stops from every kind of motion.
        for _ in 0..rng.random_range(20..200) {
            env.step_into(&Action::Auto, &mut step).unwrap();
        }
        let (q0, qd0) = (
            step.observation.joint_angles,
            step.observation.joint_velocities,
        );
        if qd0.iter().map(|v| v.abs()).fold(0.0, f32::max) > 1.0 {
            fast += 1;
        }
        // Persons standing around the arm, within and beyond its reach.
        let persons: Vec<[f32; 2]> = (0..8)
            .map(|_| {
                let (a, r) = (
                    rng.random_range(0.0..std::f32::consts::TAU),
                    rng.random_range(0.4..1.8),
                );
                [r * a.cos(), r * a.sin()]
            })
            .collect();
        let before: Vec<Vec<(f32, f32)>> = persons
            .iter()
            .map(|p| {
                arm.approaches(&q0, *p, &body)
                    .iter()
                    .map(|a| (a.separation, model.stop(&qd0, &a.levers).distance))
                    .collect()
            })
            .collect();
        let mut closest: Vec<Vec<f32>> = before
            .iter()
            .map(|c| c.iter().map(|(s, _)| *s).collect())
            .collect();
        // The stop, until the arm rests.
        for _ in 0..30 {
            env.step_into(&Action::AutoScaled(0.0), &mut step).unwrap();
            let q = step.observation.joint_angles;
            for (p, c) in persons.iter().zip(&mut closest) {
                for (a, m) in arm.approaches(&q, *p, &body).iter().zip(c.iter_mut()) {
                    *m = m.min(a.separation);
                }
            }
        }
        let rest: f32 = step
            .observation
            .joint_velocities
            .iter()
            .map(|v| v.abs())
            .sum();
        assert!(
            rest < 0.05 * NUM_JOINTS as f32,
            "trial {trial}: still moving ({rest} rad/s)"
        );
        for (b, c) in before.iter().zip(&closest) {
            for ((s0, s_s), m) in b.iter().zip(c) {
                let travel = s0 - m;
                worst_excess = worst_excess.max(travel - s_s);
                if *s_s > 0.01 {
                    worst_ratio = worst_ratio.max(travel / s_s);
                }
                stops += 1;
            }
        }
    }
    println!(
        "{stops} capsule stops ({fast} of 40 from over 1 rad/s): worst travel - S_s {worst_excess:.4} m, worst travel / S_s {worst_ratio:.3}"
    );
    assert!(fast >= 10, "too few fast stops to test: {fast}");
    assert!(
        worst_excess <= 0.002,
        "a stop travelled {worst_excess} m beyond S_s"
    );
}
