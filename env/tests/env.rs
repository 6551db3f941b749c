//! Behaviour of the whole environment: geometry of the readings, labels, physics bounds,
//! joint tracking and seeding.

use insideout_env::geometry::ray_vertical_capsule;
use insideout_env::kinematics::forward_kinematics;
use insideout_env::low_level;
use insideout_env::prelude::*;
use insideout_env::{EnvError, NUM_JOINTS};
use rapier3d::prelude::Vector;

/// The default scene with exact sensors: no noise, centre rays only (unless told).
fn exact(rays: usize) -> EnvConfig {
    let mut cfg = EnvConfig::default();
    cfg.sensors.noise_abs = 0.0;
    cfg.sensors.noise_rel = 0.0;
    cfg.sensors.rays_per_sensor = rays;
    cfg
}

/// Upper arm straight up, forearm straight up: ring 0 (upper arm) and ring 1 (forearm) sensors
/// point horizontally.
const UPRIGHT: [f32; NUM_JOINTS] = [0.0, -std::f32::consts::FRAC_PI_2, 0.0, 0.0, 0.0, 0.0];

fn v(a: [f32; 3]) -> Vector {
    Vector::new(a[0], a[1], a[2])
}

/// Floor point at horizontal distance `dist` from the reading's origin, turned `yaw` rad from its ray.
fn point_from(r: &Reading, dist: f32, yaw: f32) -> (f32, f32) {
    let (dx, dy) = (r.direction[0], r.direction[1]);
    let n = dx.hypot(dy);
    let (c, s) = (yaw.cos(), yaw.sin());
    let (ux, uy) = ((dx * c - dy * s) / n, (dx * s + dy * c) / n);
    (r.origin[0] + ux * dist, r.origin[1] + uy * dist)
}

#[test]
fn ray_distance_equals_analytic_capsule_distance() {
    let cfg = exact(1);
    let h = cfg.human.body;
    let mut env = Env::new(cfg).unwrap();
    env.reset(Some(1));
    let obs = env.set_state(UPRIGHT, 1.0, 0.0).unwrap().clone();
    // Aim a known sensor of ring 0 at the person: place them 1.2 m out along its ray.
    let s = obs.readings[3];
    let (x, y) = point_from(&s, 1.2 + h.radius, 0.0);
    let obs = env.set_state(UPRIGHT, x, y).unwrap().clone();
    let r = obs.readings[3];
    assert_eq!(env.info().labels[3], Label::Human, "{r:?}");
    let expect = ray_vertical_capsule(
        v(r.origin),
        v(r.direction),
        x,
        y,
        h.radius,
        h.height - h.radius,
        h.radius,
    )
    .unwrap();
    assert!(
        (r.distance - expect).abs() < 1e-4,
        "ray {} vs analytic {}",
        r.distance,
        expect
    );
    assert!(
        (r.distance - 1.2).abs() < 2e-3,
        "horizontal ray should read 1.2 m, got {}",
        r.distance
    );
    // Every human return of the frame agrees with the analytic capsule.
    let mut checked = 0;
    let labels = &env.info().labels;
    for (r, _) in obs
        .readings
        .iter()
        .zip(labels)
        .filter(|(_, l)| **l == Label::Human)
    {
        let e = ray_vertical_capsule(
            v(r.origin),
            v(r.direction),
            x,
            y,
            h.radius,
            h.height - h.radius,
            h.radius,
        )
        .expect("a human return must hit the analytic capsule");
        assert!((r.distance - e).abs() < 1e-4, "{} vs {}", r.distance, e);
        checked += 1;
    }
    assert!(checked >= 1);
}

#[test]
fn target_beyond_max_range_gives_no_return() {
    let cfg = exact(1);
    let r_h = cfg.human.body.radius;
    let mut env = Env::new(cfg).unwrap();
    env.reset(Some(2));
    let obs = env.set_state(UPRIGHT, 1.0, 0.0).unwrap().clone();
    // The ring-0 sensor facing most nearly along the workspace diagonal, where there is room.
    let i = (0..16)
        .max_by(|&a, &b| {
            let f = |r: &Reading| r.direction[0] + r.direction[1];
            f(&obs.readings[a]).total_cmp(&f(&obs.readings[b]))
        })
        .unwrap();
    let s = obs.readings[i];
    // Surface 1.95 m away: a return; 2.05 m: none.
    let (x, y) = point_from(&s, 1.95 + r_h, 0.0);
    let near = env.set_state(UPRIGHT, x, y).unwrap().readings[i];
    assert_eq!(env.info().labels[i], Label::Human);
    assert!((near.distance - 1.95).abs() < 2e-3);
    let (x, y) = point_from(&s, 2.05 + r_h, 0.0);
    let far = env.set_state(UPRIGHT, x, y).unwrap().readings[i];
    assert_eq!(env.info().labels[i], Label::NoReturn, "{far:?}");
    assert_eq!(far.distance, 2.0);
}

#[test]
fn cone_sees_a_target_inside_it_and_not_outside() {
    let half = 12.5_f32.to_radians();
    for (rays, yaw, seen) in [
        // 10° off the centre ray at 1.5 m: the body spans 2.4°..17.6° off axis, so the
        // centre ray misses but the cone's rays hit.
        (9, 10.0_f32.to_radians(), true),
        (1, 10.0_f32.to_radians(), false),
        // 25° off: the body starts 17.4° off axis, outside the 12.5° half-angle.
        (9, 25.0_f32.to_radians(), false),
        (9, 0.0, true),
    ] {
        let cfg = exact(rays);
        let mut env = Env::new(cfg).unwrap();
        env.reset(Some(3));
        let s = env.set_state(UPRIGHT, 1.0, 0.0).unwrap().readings[5];
        let (x, y) = point_from(&s, 1.5, yaw);
        let r = env.set_state(UPRIGHT, x, y).unwrap().readings[5];
        let hit = env.info().true_hits[5];
        assert_eq!(
            env.info().labels[5] == Label::Human,
            seen,
            "rays {rays}, yaw {yaw}: {r:?} (half-angle {half})"
        );
        if seen {
            // The oracle hit point lies on the body's surface at the reading's distance, while
            // the centre-ray point does not when an edge ray returned.
            let off_axis = (hit[0] - x).hypot(hit[1] - y);
            assert!(
                (off_axis - 0.2).abs() < 2e-3,
                "hit {hit:?} is {off_axis} m from the axis",
            );
            let d = v(hit) - v(r.origin);
            assert!((d.length() - r.distance).abs() < 1e-4);
        }
    }
}

#[test]
fn a_link_in_front_of_a_sensor_is_labelled_robot_not_human() {
    let cfg = exact(1);
    let (r_h, room) = (cfg.human.body.radius, cfg.room);
    let mut env = Env::new(cfg).unwrap();
    env.reset(Some(4));
    // Look for a pose where a sensor's ray ends on another link, then put the person behind it.
    let mut found = 0;
    for k in 0..400 {
        env.reset(Some(100 + k));
        for _ in 0..20 {
            env.step(&Action::Auto).unwrap();
        }
        let q = env.observation().joint_angles;
        let q = std::array::from_fn(|j| {
            q[j].clamp(
                env.config().robot.joint_low[j],
                env.config().robot.joint_high[j],
            )
        });
        let obs = env.set_state(q, 1.9, 1.9).unwrap().clone();
        let labels = env.info().labels.clone();
        for (i, r) in obs.readings.iter().enumerate() {
            if labels[i] != Label::Robot || r.distance > 1.0 || r.direction[2].abs() > 0.3 {
                continue;
            }
            let (x, y) = point_from(r, r.distance + 0.3 + r_h, 0.0);
            if !room.contains([x, y]) {
                continue;
            }
            let behind = env.set_state(q, x, y).unwrap().readings[i];
            assert_eq!(
                env.info().labels[i],
                Label::Robot,
                "sensor {i}: the link in front must win: {behind:?}"
            );
            assert!((behind.distance - r.distance).abs() < 1e-3);
            found += 1;
            break;
        }
        if found >= 3 {
            break;
        }
    }
    assert!(found >= 3, "no self-occluding pose found");
}

#[test]
fn rapier_link_poses_match_dh_forward_kinematics() {
    let mut env = Env::new(exact(1)).unwrap();
    env.reset(Some(5));
    let q = [0.4, -1.2, 0.9, -0.7, 1.1, 2.0];
    env.set_state(q, 1.5, 1.5).unwrap();
    let fk = forward_kinematics(&q);
    let poses = low_level::world(&env).link_poses();
    for i in 0..NUM_JOINTS {
        let d = (poses[i + 1].translation - fk[i].translation).length();
        assert!(d < 1e-3, "link {} off by {d} m", i + 1);
        let rot = poses[i + 1].rotation.angle_between(fk[i].rotation);
        assert!(rot < 5e-3, "link {} rotated by {rot} rad", i + 1);
    }
}

#[test]
fn arm_reaches_explicit_targets_within_speed_limits() {
    let mut env = Env::new(EnvConfig::default()).unwrap();
    env.reset(Some(6));
    let limits = env.config().robot.max_speed;
    for target in [
        [1.0, -1.0, 0.8, 1.5, -2.0, 0.5],
        [-2.0, -2.0, -1.0, -1.0, 1.0, -2.5],
    ] {
        // Longest move 4.5 rad at 3.14 rad/s, base 3 rad at 2.09 rad/s: 3 s is enough.
        let mut worst_speed = 0.0f32;
        for _ in 0..120 {
            let s = env.step(&Action::JointTargets(target)).unwrap();
            for (v, limit) in s.observation.joint_velocities.iter().zip(limits) {
                worst_speed = worst_speed.max(v.abs() / limit);
            }
        }
        let q = env.observation().joint_angles;
        for j in 0..NUM_JOINTS {
            assert!(
                (q[j] - target[j]).abs() < 0.02,
                "joint {j}: {} vs target {}",
                q[j],
                target[j]
            );
        }
        assert!(
            worst_speed < 1.1,
            "a joint ran at {worst_speed:.2}x its speed limit"
        );
    }
}

#[test]
fn long_run_stays_in_bounds() {
    let cfg = EnvConfig::default();
    let room = cfg.room;
    let mut env = Env::new(cfg).unwrap();
    let mut step = Step::default();
    let mut lowest = f32::INFINITY;
    // 10 episodes x 1000 steps = 150k physics steps.
    for seed in 0..10 {
        env.reset(Some(seed));
        for _ in 0..1000 {
            env.step_into(&Action::Auto, &mut step).unwrap();
            let p = step.info.human;
            assert!(room.contains([p.x, p.y]), "human left the room: {p:?}");
            assert!(
                step.observation
                    .readings
                    .iter()
                    .all(|r| r.distance.is_finite() && r.distance >= 0.0)
            );
            assert!(step.observation.joint_angles.iter().all(|q| q.is_finite()));
            let poses = low_level::world(&env).link_poses();
            for c in env.capsules() {
                for e in [c.a, c.b] {
                    let z = poses[c.link].transform_point(e).z - c.radius;
                    lowest = lowest.min(z);
                }
            }
        }
    }
    assert!(
        lowest >= 0.0,
        "a link went below the floor: lowest point {lowest} m"
    );
}

#[test]
fn same_seed_same_episode_whatever_the_history() {
    let cfg = EnvConfig::default();
    let run = |env: &mut Env, seed| {
        env.reset(Some(seed));
        (0..150)
            .map(|_| env.step(&Action::Auto).unwrap())
            .collect::<Vec<_>>()
    };
    let mut a = Env::new(cfg.clone()).unwrap();
    let mut b = Env::new(cfg).unwrap();
    let first = run(&mut a, 11);
    // b has a different history before the same seed.
    run(&mut b, 99);
    b.step(&Action::JointTargets([0.0, -1.5, 0.0, 0.0, 0.0, 0.0]))
        .unwrap();
    let second = run(&mut b, 11);
    assert_eq!(first, second, "same seed gave a different episode");
    let other = run(&mut a, 12);
    assert_ne!(first[100].info.human, other[100].info.human);
    // Gymnasium's checker: reset(seed) twice gives the same first observation.
    assert_eq!(a.reset(Some(5)), a.reset(Some(5)));
}

#[test]
fn episode_truncates_and_demands_reset() {
    let mut cfg = EnvConfig::default();
    cfg.episode.max_steps = 5;
    let mut env = Env::new(cfg).unwrap();
    env.reset(Some(0));
    for i in 1..=5 {
        let s = env.step(&Action::Auto).unwrap();
        assert_eq!(s.truncated, i == 5);
        assert!(!s.terminated);
    }
    assert!(matches!(env.step(&Action::Auto), Err(EnvError::NeedsReset)));
    let bad = env.reset(Some(0));
    drop(bad);
    let e = env
        .step(&Action::JointTargets([0.0, 0.5, 0.0, 0.0, 0.0, 0.0]))
        .unwrap_err()
        .to_string();
    assert!(e.contains("joint 1"), "{e}");
    assert!(env.step(&Action::JointTargets([f32::NAN; 6])).is_err());
}

#[test]
fn spaces_describe_the_flat_observation() {
    let mut env = Env::new(EnvConfig::default()).unwrap();
    let (obs, _) = env.reset(Some(0));
    let space = env.observation_space();
    assert_eq!(space.shape(), [48 + 12]);
    let mut flat = Vec::new();
    for _ in 0..50 {
        flat.clear();
        env.step(&Action::Auto)
            .unwrap()
            .observation
            .write_flat(&mut flat);
        assert!(space.contains(&flat), "observation outside its space");
    }
    assert_eq!(obs.readings.len(), 48);
    let act = env.action_space();
    let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(0);
    let a = act.sample(&mut rng);
    assert!(act.contains(&a));
    env.step(&Action::JointTargets(a.try_into().unwrap()))
        .unwrap();
}

#[test]
fn reward_is_the_human_robot_separation() {
    let mut env = Env::new(exact(1)).unwrap();
    env.reset(Some(0));
    // Arm straight up at the origin: the nearest link surface is the upper arm's (r 0.075);
    // the person at 1.0 m is 1.0 - 0.2 - 0.075 away (the base axis offset is zero here).
    env.set_state(UPRIGHT, 1.0, 0.0).unwrap();
    let sep = env.info().min_separation;
    assert!(sep > 0.6 && sep < 0.75, "separation {sep}");
    env.set_state(UPRIGHT, 0.0, 0.7).unwrap();
    assert!(env.info().min_separation < sep);
}

#[test]
fn vec_env_is_independent_of_thread_count_and_auto_resets() {
    let mut cfg = EnvConfig::default();
    cfg.episode.max_steps = 30;
    let run = |threads| {
        let mut v = VecEnv::new(cfg.clone(), 3, threads).unwrap();
        v.reset(Some(7));
        let acts = vec![Action::Auto; 3];
        let mut out = Vec::new();
        for _ in 0..45 {
            out.push(v.step(&acts).unwrap().to_vec());
        }
        out
    };
    let one = run(1);
    let two = run(2);
    assert_eq!(one, two);
    // Step 30 truncates, step 31 is the auto-reset frame (step 0, reward 0).
    assert!(one[29].iter().all(|s| s.truncated));
    assert!(
        one[30]
            .iter()
            .all(|s| s.info.step == 0 && s.reward == 0.0 && !s.truncated)
    );
    // Sub-env i is seeded with seed + i, like a single env.
    let mut single = Env::new(cfg.clone()).unwrap();
    single.reset(Some(8));
    assert_eq!(single.step(&Action::Auto).unwrap(), one[0][1]);
}

#[test]
fn samples_pair_observations_with_truth() {
    let mut cfg = EnvConfig::default();
    cfg.episode.max_steps = 10;
    let mut env = Env::new(cfg).unwrap();
    let v: Vec<_> = env
        .samples(Some(1))
        .take(25)
        .collect::<Result<_, _>>()
        .unwrap();
    assert_eq!(v.len(), 25);
    assert_eq!(v[0].episode, 0);
    assert_eq!(v[11].episode, 1);
    assert_eq!(v[11].info.step, 0);
    assert!(
        v.iter()
            .all(|s| s.info.true_hits.len() == s.observation.readings.len())
    );
}

#[test]
fn render_writes_svg_and_png() {
    let mut env = Env::new(EnvConfig::default()).unwrap();
    env.reset(Some(0));
    env.step(&Action::Auto).unwrap();
    let fig = insideout_env::render::render_frame(&env, 300);
    let svg = fig.to_svg();
    assert!(svg.starts_with("<svg") && svg.contains("<circle") && svg.contains("<line"));
    let png = fig.to_png().unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let dir = std::env::temp_dir();
    assert!(fig.save(dir.join("insideout-frame.bmp")).is_err());
}
