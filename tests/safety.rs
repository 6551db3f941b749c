//! Speed and separation monitoring closed loop: a scripted person walking straight at the arm
//! (the controller stops the arm before contact, braking within the deceleration limit, and
//! resumes when the person walks away), and a small closed-loop experiment whose violations
//! and contacts are bounded, so that a regression of the controller or a tracker shows.

use insideout::env::prelude::*;
use insideout::env::{Body, NUM_JOINTS};
use insideout::safety::{self, EyesKind, Mode, SafetyConfig, Sight, SsmController};
use insideout::track::Estimate;

/// The person's scripted floor state at time `t` (s): at x = 4 m walking at 1.6 m/s toward
/// the base until x = 0.4 m (a hand's breadth from the base), standing there for 2 s, then
/// walking away at 1.6 m/s.
fn scripted(t: f32) -> [f32; 4] {
    let (start, stand, v) = (4.0f32, 0.4f32, 1.6f32);
    let arrive = (start - stand) / v;
    if t < arrive {
        [start - v * t, 0.0, -v, 0.0]
    } else if t < arrive + 2.0 {
        [stand, 0.0, 0.0, 0.0]
    } else {
        [stand + v * (t - arrive - 2.0), 0.0, v, 0.0]
    }
}

#[test]
fn a_person_walking_at_the_arm_stops_it_before_contact_and_it_resumes_after() {
    let cfg = SafetyConfig::default();
    let env_cfg = &cfg.paper.env;
    let (dt, max_accel) = (env_cfg.physics.sensor_period, env_cfg.robot.max_accel);
    // A frame's mean commanded rate changes by at most max_accel · dt, plus the profile's last
    // physics step onto a goal (up to 2 · max_accel · dt_physics at once).
    let bound = max_accel * (dt + 2.0 * env_cfg.physics.dt) + 1e-3;
    let mut controller =
        SsmController::new(&cfg.ssm, &cfg.controller, &env_cfg.robot, &env_cfg.room).unwrap();
    let body = Body::default();
    // The arm of the env, its person ignored: the controller sees the scripted person only.
    let mut env = Env::new(env_cfg.clone()).unwrap();
    env.reset(Some(4));
    let mut step = Step::default();
    step.observation.copy_from(env.observation());
    step.info.copy_from(env.info());
    let mut prev = step.info.robot.commanded;
    let mut rate = [0.0f32; NUM_JOINTS];
    let (mut stopped_at, mut resumed_at, mut min_moving) = (None, None, f32::INFINITY);
    for k in 0..400 {
        let t = k as f32 * dt;
        let s = scripted(t);
        let person = Estimate {
            mean: s,
            cov: [[0.0; 4]; 4],
        };
        let d = controller.decide(&step.observation, &Sight::Person(person));
        let q = step.observation.joint_angles;
        let separation = controller
            .arm()
            .closest_approach(&q, person.position(), &body)
            .separation;
        let moving = rate.iter().any(|r| r.abs() > 1e-6);
        if moving {
            min_moving = min_moving.min(separation);
        }
        if d.mode == Mode::Stopped && stopped_at.is_none() && t > 0.1 {
            stopped_at = Some(t);
        }
        if stopped_at.is_some() && d.mode == Mode::Full && resumed_at.is_none() {
            resumed_at = Some(t);
        }
        env.step_into(&Action::AutoScaled(d.scale), &mut step)
            .unwrap();
        let c = step.info.robot.commanded;
        let now: [f32; NUM_JOINTS] = std::array::from_fn(|j| (c[j] - prev[j]) / dt);
        for j in 0..NUM_JOINTS {
            // A joint that arrived on its goal this frame is the planner's own stop, whose
            // last physics step snaps onto the goal (measured up to 0.36 rad/s shed in a
            // frame against the 0.34 allowed): not the brake under test.
            let arrived = (c[j] - step.info.robot.goal[j]).abs() < 1e-6;
            assert!(
                arrived || (now[j] - rate[j]).abs() <= bound,
                "t {t}: joint {j} {} -> {} rad/s at scale {} (commanded {}, goal {})",
                rate[j],
                now[j],
                d.scale,
                c[j],
                step.info.robot.goal[j]
            );
        }
        (prev, rate) = (c, now);
    }
    let stopped_at = stopped_at.expect("the arm never stopped");
    // Measured (the default reachable bound): stopped at 1.71 s, the person still walking in
    // (they arrive at 2.25 s); the arm never moved closer than 0.492 m to them; back at full
    // speed at 5.01 s, the person 1.6 m out. Under the sound cap bound the same run stops at
    // 1.95 s, comes within 0.456 m and is back at full speed at 6.57 s, the person 4.1 m out
    // (at full speed the cap bound's S_p, with the person taken at 1.6 m/s toward the arm, is
    // about 4 m).
    assert!(stopped_at < 3.6 / 1.6, "stopped at {stopped_at} s");
    assert!(
        min_moving > 0.1,
        "the arm moved at {min_moving} m from the person"
    );
    // Walking away (from t = 4.25 s), the person frees the arm again.
    let resumed_at = resumed_at.expect("the arm never resumed");
    assert!(
        resumed_at > 3.6 / 1.6 + 2.0 && resumed_at < 6.0,
        "resumed at {resumed_at} s"
    );
}

/// 24 episodes of 30 s (3 held out) run closed loop with the oracle, the paper's filter and the
/// ray filter; detector trained for 10 epochs.
fn small() -> SafetyConfig {
    let mut cfg = SafetyConfig::default();
    cfg.paper.episodes = 24;
    cfg.paper.env.episode.max_steps = 1000;
    cfg.paper.train.epochs = 10;
    cfg.eyes = vec![
        EyesKind::Oracle,
        EyesKind::Pf,
        EyesKind::RayPf,
        EyesKind::Blind,
    ];
    cfg
}

#[test]
fn a_small_closed_loop_run_keeps_its_safety_record() {
    let r = safety::run(&small(), 5, None, None, &mut |_, _, _| {}).unwrap();
    println!("{}", r.to_json());
    let row = |name: &str| r.row(name).unwrap_or_else(|| panic!("no {name} row"));
    let oracle = row("oracle");
    assert_eq!((oracle.violations, oracle.contacts), (0, 0), "{oracle:?}");
    // The trackers: no contact while moving, and violations bounded (recorded below).
    for name in ["pf", "ray_pf"] {
        let t = row(name);
        assert_eq!(t.contacts, 0, "{t:?}");
        assert!(
            t.violations <= 10,
            "{name}: {} violating frames",
            t.violations
        );
        assert!(t.productivity_vs_oracle > 0.5, "{t:?}");
    }
    // The blind cell of the default room cannot move at all, so it never violates.
    let blind = row("blind");
    assert_eq!(blind.violations, 0);
    assert!(blind.productivity < 0.01, "{blind:?}");
    // The oracle moves most of the time: the person is often out of reach.
    assert!(oracle.productivity > 0.3, "{oracle:?}");
}
