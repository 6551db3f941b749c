//! Soak: over a million physics steps across many seeds, the simulation stays physical —
//! no NaN anywhere, the person inside the workspace and out of the keep-out disc, every link
//! above the floor, joints inside their ranges, sensors inside the person reading ~0 m
//! `Human`, and memory flat.

use insideout::env::geometry::segment_distance;
use insideout::env::low_level;
use insideout::env::prelude::*;
use rapier3d::prelude::Vector;

fn rss_bytes() -> Option<u64> {
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: u64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4096)
}

#[test]
fn a_million_physics_steps_stay_physical() {
    let cfg = EnvConfig::default();
    let (h, room, r) = (cfg.human.body, cfg.room, cfg.robot.clone());
    let n_envs = 4;
    let mut v = VecEnv::new(cfg.clone(), n_envs, 2).unwrap();
    v.reset(Some(1000));
    let actions = vec![Action::Auto; n_envs];
    let substeps = cfg.physics.substeps() as u64;
    let target_physics_steps = 1_000_000u64;
    let rounds = target_physics_steps.div_ceil(substeps * n_envs as u64);
    let (mut episodes, mut inside_readings, mut physics_steps) = (n_envs as u64, 0u64, 0u64);
    let mut seeds = std::collections::BTreeSet::new();
    let mut rss_start = None;
    for round in 0..rounds {
        let steps = v.step(&actions).unwrap().to_vec();
        for (i, s) in steps.iter().enumerate() {
            seeds.insert(s.info.episode_seed);
            if s.info.step == 0 {
                episodes += 1;
            } else {
                physics_steps += substeps;
            }
            let p = s.info.human;
            assert!(
                [p.x, p.y, p.vx, p.vy, p.heading, s.reward]
                    .iter()
                    .all(|x| x.is_finite()),
                "non-finite ground truth {s:?}"
            );
            assert!(
                room.contains([p.x, p.y]),
                "person outside the workspace or in the keep-out disc: {p:?}"
            );
            let o = &s.observation;
            for j in 0..6 {
                let q = o.joint_angles[j];
                assert!(q.is_finite() && o.joint_velocities[j].is_finite());
                assert!(
                    q >= r.joint_low[j] - 0.05 && q <= r.joint_high[j] + 0.05,
                    "joint {j} at {q} rad"
                );
            }
            let axis = (
                Vector::new(p.x, p.y, h.radius),
                Vector::new(p.x, p.y, h.height - h.radius),
            );
            for (rd, label) in o.readings.iter().zip(&s.info.labels) {
                assert!(
                    rd.distance.is_finite()
                        && rd.distance >= 0.0
                        && rd.distance <= cfg.sensors.max_range
                );
                assert!(
                    rd.point
                        .iter()
                        .chain(&rd.origin)
                        .chain(&rd.direction)
                        .all(|x| x.is_finite())
                );
                let origin = Vector::from(rd.origin);
                if segment_distance(origin, origin, axis.0, axis.1) < h.radius - 1e-3 {
                    // Documented: a sensor inside the person reads 0 m (plus the noise floor), Human.
                    assert_eq!(*label, Label::Human, "sensor inside the person: {rd:?}");
                    assert!(rd.distance <= 5.0 * cfg.sensors.noise_abs + 1e-6, "{rd:?}");
                    inside_readings += 1;
                }
            }
            let env = &v.envs()[i];
            let poses = low_level::world(env).link_poses();
            for c in env.capsules() {
                for e in [c.a, c.b] {
                    let z = poses[c.link].transform_point(e).z - c.radius;
                    assert!(z >= 0.0, "link {} below the floor: {z} m", c.link);
                }
            }
        }
        if round == rounds / 10 {
            rss_start = rss_bytes();
        }
    }
    assert!(
        physics_steps >= 990_000,
        "soaked only {physics_steps} physics steps"
    );
    assert!(episodes >= 30, "only {episodes} episodes");
    assert!(seeds.len() as u64 >= episodes - 1);
    if let (Some(a), Some(b)) = (rss_start, rss_bytes()) {
        let grew = b.saturating_sub(a) as f64 / 1e6;
        assert!(
            grew < 16.0,
            "resident memory grew by {grew:.1} MB during the soak"
        );
    }
    eprintln!(
        "soak: {physics_steps} physics steps, {episodes} episodes, {} seeds, {inside_readings} readings from inside the person",
        seeds.len()
    );
}
