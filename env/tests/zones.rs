//! Sensor kinds and measured effects: every reading reports the status and sigma its model
//! says (single-zone and 8×8 multizone), a multizone sensor gives one reading per zone whose
//! direction lies in that zone's cell, the range bias follows its formula, and a multizone
//! config whose step is shorter than the frame is an error naming the field, and a small
//! target placed on one zone's centre ray returns in that zone only, at the analytic distance.

use insideout_env::prelude::*;
use insideout_env::{SensorKind, Status};

/// An 8×8 multizone layout, two sensors per ring (3 · 2 · 64 = 384 readings), stepping at
/// the 8×8 frame of 15 Hz (68 ms: 34 physics steps of 2 ms).
fn multizone() -> EnvConfig {
    let mut cfg = EnvConfig::default();
    cfg.sensors.kind = SensorKind::Multizone;
    cfg.sensors.sensors_per_ring = 2;
    cfg.physics.sensor_period = 0.068;
    cfg
}

fn steps(cfg: EnvConfig, n: usize, mut f: impl FnMut(&Env, &Step)) {
    let mut env = Env::new(cfg).unwrap();
    env.reset(Some(3));
    let mut step = Step::default();
    for _ in 0..n {
        env.step_into(&Action::Auto, &mut step).unwrap();
        f(&env, &step);
    }
}

#[test]
fn every_reading_reports_the_status_and_sigma_of_its_model() {
    for (name, cfg) in [("single zone", EnvConfig::default()), ("8x8", multizone())] {
        let (mut valid, mut none, mut invalid) = (0, 0, 0);
        let p_invalid = match cfg.sensors.kind {
            SensorKind::SingleZone => cfg.sensors.invalid,
            SensorKind::Multizone => cfg.sensors.multizone.invalid,
        };
        steps(cfg, 150, |env, step| {
            let layout = env.sensor_layout();
            assert_eq!(step.observation.readings.len(), layout.len());
            let readings = step.observation.readings.iter().zip(&step.info.labels);
            for ((r, label), spec) in readings.zip(&layout.sensors) {
                let cone = &spec.cone;
                match label {
                    Label::NoReturn => {
                        // Nothing within range: no target, at the sensor's max range.
                        assert_eq!(r.status, Status::NoTarget, "{name}: {r:?}");
                        assert_eq!(r.distance, cone.max_range, "{name}: {r:?}");
                        none += 1;
                    }
                    Label::Human | Label::Robot | Label::Static => {
                        assert_eq!(r.status, Status::Valid, "{name}: {r:?}");
                        assert!(
                            (0.0..=cone.max_range).contains(&r.distance),
                            "{name}: {r:?}"
                        );
                        valid += 1;
                    }
                    // No dropout is configured: a dropout label is a flagged, invalid reading.
                    Label::Dropout => {
                        assert_eq!(r.status, Status::Invalid, "{name}: {r:?}");
                        assert_eq!(r.distance, cone.max_range, "{name}: {r:?}");
                        invalid += 1;
                    }
                }
                // The reported sigma is the noise model at the reported range.
                let want = cone.noise_abs + cone.noise_rel * r.distance;
                assert!(
                    (r.sigma - want).abs() < 1e-6,
                    "{name}: sigma {} vs {want}",
                    r.sigma
                );
            }
        });
        assert!(
            valid > 1000 && none > 1000,
            "{name}: {valid} valid, {none} none"
        );
        // Invalid readings are drawn among those that ranged something, at the configured
        // probability (single zone 0, the VL53L5CX-like default 5 %), within 4 binomial sigmas.
        let n = (valid + invalid) as f32;
        let sd = (n * p_invalid * (1.0 - p_invalid)).sqrt();
        assert!(
            (invalid as f32 - n * p_invalid).abs() <= 4.0 * sd + 0.5,
            "{name}: {invalid} invalid of {n}, p {p_invalid}"
        );
    }
}

#[test]
fn a_multizone_sensor_reads_once_per_zone_in_that_zones_cell() {
    let cfg = multizone();
    let (rings, per_ring) = (cfg.sensors.rings.len(), cfg.sensors.sensors_per_ring);
    steps(cfg, 3, |env, step| {
        let layout = env.sensor_layout();
        assert_eq!(layout.len(), rings * per_ring * 64);
        for (k, (r, spec)) in step
            .observation
            .readings
            .iter()
            .zip(&layout.sensors)
            .enumerate()
        {
            let cell = spec.cone.zone.expect("a multizone reading has its zone");
            // Readings i·8 + j of each sensor's block are zone (i, j).
            let z = k % 64;
            assert_eq!((cell.i as usize, cell.j as usize), (z / 8, z % 8));
            // The reading's centre direction lies in its own cell of its sensor's grid.
            let up = r.up.into();
            let axis = cell.sensor_axis(r.direction.into(), up);
            assert!(
                cell.contains(r.direction.into(), axis, up),
                "reading {k}: {:?} not in zone ({}, {})",
                r.direction,
                cell.i,
                cell.j
            );
        }
    });
}

#[test]
fn the_range_bias_follows_its_formula() {
    // No noise: a valid return reads true + bias_abs + bias_rel · true (true: the distance to
    // the true hit point of the ray that returned).
    let mut cfg = EnvConfig::default();
    cfg.sensors.noise_abs = 0.0;
    cfg.sensors.noise_rel = 0.0;
    cfg.sensors.bias_abs = 0.02;
    cfg.sensors.bias_rel = 0.05;
    let mut checked = 0;
    steps(cfg, 100, |_, step| {
        for (r, hit) in step.observation.readings.iter().zip(&step.info.true_hits) {
            if r.status != Status::Valid {
                continue;
            }
            let t = (0..3)
                .map(|i| (hit[i] - r.origin[i]).powi(2))
                .sum::<f32>()
                .sqrt();
            if t > 1.8 {
                continue; // clamped at the 2 m range
            }
            let want = t + 0.02 + 0.05 * t;
            assert!(
                (r.distance - want).abs() < 1e-4,
                "{} vs {want} (true {t})",
                r.distance
            );
            checked += 1;
        }
    });
    assert!(checked > 500, "only {checked} returns checked");
}

#[test]
fn a_step_shorter_than_the_multizone_frame_names_the_field() {
    let mut cfg = multizone();
    cfg.physics.sensor_period = 0.030;
    let e = cfg.validate().unwrap_err().to_string();
    assert!(Env::new(cfg).is_err());
    assert!(e.contains("physics.sensor_period"), "{e}");
}

/// The noise-free 8×8 layout with a 2 cm ball for a person (a capsule as tall as it is wide),
/// four sensors a ring so one of each ring faces the floor, and a small keep-out disc so balls
/// may lie under the arm. The arm is kinematic, so that a teleport puts it exactly where it
/// was before (a dynamic arm's first step after one depends on the solver's warm start).
fn ball_scene() -> EnvConfig {
    let mut cfg = multizone();
    cfg.robot.mode = insideout_env::ArmMode::Kinematic;
    cfg.sensors.sensors_per_ring = 4;
    let mz = &mut cfg.sensors.multizone;
    (mz.noise_abs, mz.noise_rel, mz.bias_abs, mz.bias_rel) = (0.0, 0.0, 0.0, 0.0);
    (mz.invalid, mz.dropout) = (0.0, 0.0);
    cfg.human.body.radius = 0.02;
    cfg.human.body.height = 0.04;
    cfg.room.keep_out = 0.1;
    // The zones' own sampled rays, each checked along its centre ray: no floor ray, which
    // would range the floor nearer than the ball at the zone's steep edge.
    cfg.sensors.floor_ray = false;
    cfg
}

/// The distance along unit ray (`o`, `d`) to the sphere of radius `r` about `c`, if it hits.
fn ray_sphere(o: [f32; 3], d: [f32; 3], c: [f32; 3], r: f32) -> Option<f32> {
    let oc: Vec<f64> = (0..3).map(|i| (o[i] - c[i]) as f64).collect();
    let b: f64 = (0..3).map(|i| oc[i] * d[i] as f64).sum();
    let cc: f64 = oc.iter().map(|v| v * v).sum::<f64>() - (r as f64).powi(2);
    let disc = b * b - cc;
    (disc >= 0.0).then(|| (-b - disc.sqrt()) as f32)
}

#[test]
fn a_target_placed_in_one_zone_returns_in_that_zone_only_at_the_analytic_distance() {
    let cfg = ball_scene();
    // The ball's radius is also its centre's height above the floor.
    let r = cfg.human.body.radius;
    let n = cfg.sensors.multizone.zones;
    let zones = n * n;
    let mut env = Env::new(cfg).unwrap();
    env.reset(Some(1));
    let mut tested = std::collections::BTreeSet::new();
    // Arm poses that hold the forearm level at different heights and headings; the ball
    // parked in a corner first, where no downward zone sees it.
    let poses = [
        [0.0, -1.2, 1.2, -1.57, -1.57, 0.0],
        [1.0, -1.0, 1.0, -1.0, -1.57, 0.0],
        [-2.0, -1.1, 1.1, -1.2, -1.57, 0.0],
    ];
    for q in poses {
        let obs = env.set_state(q, 1.9, 1.9).unwrap().clone();
        let labels = env.info().labels.clone();
        for (k, zone) in obs.readings.iter().enumerate() {
            // A zone that sees the bare floor (not the arm) at 0.6 m or more: put the ball on
            // its centre ray, resting on the floor.
            let (o, d) = (zone.origin, zone.direction);
            let floor_hit = labels[k] == Label::Static && zone.point[2].abs() < 1e-3;
            if !floor_hit || d[2] > -0.3 || zone.distance < 0.6 || zone.distance > 3.0 {
                continue;
            }
            let t = (r - o[2]) / d[2];
            let c = [o[0] + t * d[0], o[1] + t * d[1], r];
            if c[0].abs() > 1.9 || c[1].abs() > 1.9 || c[0].hypot(c[1]) < 0.2 {
                continue;
            }
            let seen = env.set_state(q, c[0], c[1]).unwrap().clone();
            let seen_labels = env.info().labels.clone();
            let block = k - k % zones;
            for (m, other) in seen.readings[block..block + zones].iter().enumerate() {
                if block + m == k {
                    assert_eq!((other.origin, other.direction), (o, d));
                    let want = ray_sphere(o, d, c, r).expect("the centre ray hits the ball");
                    assert_eq!(
                        seen_labels[block + m],
                        Label::Human,
                        "zone {m} of reading block {block}"
                    );
                    assert!(
                        (other.distance - want).abs() < 1e-4,
                        "zone {m}: {} m, analytic {want} m",
                        other.distance
                    );
                } else {
                    assert_ne!(
                        seen_labels[block + m],
                        Label::Human,
                        "zone {m} sees the ball placed in zone {}",
                        k % zones
                    );
                }
            }
            tested.insert((q.map(|v| v.to_bits()), k % zones));
        }
    }
    // Enough different zones (the downward sensors' footprints on three poses) to mean it.
    eprintln!("{} placements tested", tested.len());
    assert!(
        tested.len() >= 40,
        "only {} placements tested",
        tested.len()
    );
}
