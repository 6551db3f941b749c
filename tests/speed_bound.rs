//! The safety controller's joint-speed bound against the env's dynamic arm: from random
//! states under random speed overrides (the safety loop's: one every 30 ms, each reaching the
//! arm `robot.override_delay` later), every joint speed the arm actually runs at over the
//! look-ahead (the sample's age, 0 here, plus `T_r`) must lie inside the interval
//! [`SsmController::speed_bounds`] assumed for that override ([`SpeedBound::Reachable`]), so
//! that the `S_r` and `S_s` it judged the override at are never exceeded. The arm is sampled
//! every 10 ms (an env whose frame is a third of the safety loop's; the physics step is the
//! same 2 ms). The test also says how much tighter the bound is than the old
//! [`SpeedBound::Cap`] (every joint at the cap, toward the person), in `S_p` at persons
//! standing around the arm, and checks the cap bound against every speed as well. The
//! reachable controller is the default one, as it ships.

use insideout::env::prelude::*;
use insideout::env::{Body, NUM_JOINTS};
use insideout::safety::{ControllerConfig, SpeedBound, SsmController};
use insideout::track::Estimate;
use insideout::track::ssm::{ArmModel, SsmConfig};
use rand::{RngExt, SeedableRng};

/// The sampling period (s) and how many samples make one safety-loop frame.
const SAMPLE: f32 = 0.010;
const PER_FRAME: usize = 3;

#[test]
fn the_dynamic_arm_stays_inside_the_reachable_speed_bound_and_it_is_tighter_than_the_cap() {
    let mut cfg = EnvConfig::default();
    cfg.physics.sensor_period = SAMPLE;
    let ssm = SsmConfig::default();
    let reach_cfg = ControllerConfig::default();
    assert_eq!(reach_cfg.speed_bound, SpeedBound::Reachable);
    let cap_cfg = ControllerConfig {
        speed_bound: SpeedBound::Cap,
        ..reach_cfg
    };
    let reach = SsmController::new(&ssm, &reach_cfg, &cfg.robot, &cfg.room).unwrap();
    let cap = SsmController::new(&ssm, &cap_cfg, &cfg.robot, &cfg.room).unwrap();
    // The look-ahead in samples: T_r = 40 ms.
    let look = (ssm.reaction_time() / SAMPLE).round() as usize;
    assert_eq!(look, 4);
    let arm = ArmModel::new(&cfg.robot.link_radius);
    let body = Body::default();
    let mut rng = rand::rngs::StdRng::seed_from_u64(27);
    let mut env = Env::new(cfg.clone()).unwrap();
    let mut step = Step::default();
    let (mut states, mut tighter, mut looser, mut outside_cap) = (0usize, 0usize, 0usize, 0usize);
    let mut worst_excess = [0.0f32; NUM_JOINTS];
    // The measured acceleration bound: the largest |qd(t + u) - qd(t)| / u over the samples.
    let mut worst_accel = [0.0f32; NUM_JOINTS];
    let mut fast = 0usize;
    for trial in 0..100u64 {
        env.reset(Some(2700 + trial));
        // A first frame at full speed so the episode's first override is not the special one.
        env.step_into(&Action::Auto, &mut step).unwrap();
        let mut previous = 1.0f32;
        let mut speeds = vec![step.observation.joint_velocities];
        let mut decided = Vec::new();
        for k in 0..PER_FRAME * 200 {
            if k % PER_FRAME == 0 {
                let obs = &step.observation;
                let r: f32 = rng.random();
                let scale = if r < 0.4 {
                    previous
                } else if r < 0.55 {
                    0.0
                } else if r < 0.7 {
                    1.0
                } else if r < 0.85 {
                    rng.random_range(0.05..1.0)
                } else {
                    0.5 * previous
                };
                let new = reach.speed_bounds(obs, previous, scale);
                let old = cap.speed_bounds(obs, previous, scale);
                if obs.joint_velocities.iter().any(|v| v.abs() > 1.0) {
                    fast += 1;
                }
                // S_p under each bound at persons standing around the arm, capsule by capsule.
                let (a, r) = (
                    rng.random_range(0.0..std::f32::consts::TAU),
                    rng.random_range(0.5..2.0),
                );
                let person = Estimate {
                    mean: [r * a.cos(), r * a.sin(), 0.0, 0.0],
                    cov: [[0.0; 4]; 4],
                };
                let (mut all_less, mut any_more) = (true, false);
                for ap in arm.approaches(&obs.joint_angles, person.position(), &body) {
                    let n = ssm.terms_within(&ap, &new, &person).s_p;
                    let o = ssm.terms_within(&ap, &old, &person).s_p;
                    all_less &= n < o - 1e-6;
                    any_more |= n > o + 1e-6;
                }
                states += 1;
                tighter += all_less as usize;
                looser += any_more as usize;
                decided.push((speeds.len() - 1, new, old));
                previous = scale;
            }
            env.step_into(&Action::AutoScaled(previous), &mut step)
                .unwrap();
            speeds.push(step.observation.joint_velocities);
        }
        for (i, new, old) in decided {
            let mut out_of_cap = false;
            for u in 1..=look {
                let Some(qd) = speeds.get(i + u) else {
                    break;
                };
                for j in 0..NUM_JOINTS {
                    let excess = (qd[j] - new.hi[j]).max(new.lo[j] - qd[j]);
                    worst_excess[j] = worst_excess[j].max(excess);
                    let rate = (qd[j] - speeds[i][j]).abs() / (u as f32 * SAMPLE);
                    worst_accel[j] = worst_accel[j].max(rate);
                }
                out_of_cap |= !old.contains(qd, 1e-3);
            }
            outside_cap += out_of_cap as usize;
        }
    }
    let share = |n: usize| 100.0 * n as f32 / states as f32;
    println!(
        "{states} states ({fast} with a joint over 1 rad/s): worst speed beyond the reachable \
         bound {worst_excess:.4?} rad/s; worst |dqd| / dt {worst_accel:.2?} rad/s²; S_p tighter \
         than the cap's at every capsule in {:.1}% of states, looser at some capsule in {:.1}%; \
         the cap bound exceeded in {:.1}%",
        share(tighter),
        share(looser),
        share(outside_cap)
    );
    assert!(
        fast >= states / 10,
        "too few fast states to test: {fast} of {states}"
    );
    for (j, e) in worst_excess.iter().enumerate() {
        assert!(
            *e <= 1e-3,
            "joint {j} ran {e} rad/s outside the reachable bound"
        );
    }
    // The cap bound holds the reachable one, so it holds every speed the arm ran at. (Until
    // 2026-12-25 it floored a joint at the speed it could have braked to a frame later, and
    // the arm ran outside it in 8.8 % of these states, by up to 0.10 rad/s.)
    assert_eq!(
        outside_cap, 0,
        "the cap bound was exceeded in {outside_cap} states"
    );
    assert_eq!(
        looser, 0,
        "the reachable bound was looser than the cap in {looser} states"
    );
    assert!(
        share(tighter) >= 30.0,
        "tighter in only {:.1}%",
        share(tighter)
    );
}
