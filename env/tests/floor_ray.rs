//! The floor ray (`sensors.floor_ray`): every reading that sees the floor ranges it at the
//! nearest point of its continuous field of view, by a closed form computed here on its own,
//! whichever caster casts it; the sampled rays alone range it farther; and a person standing
//! in front of that point is what the reading returns.

use insideout_env::prelude::*;
use insideout_env::{ArmMode, CasterKind, NUM_JOINTS, SensorKind};

/// Poses that tilt the rings toward the floor at many angles.
const POSES: [[f32; NUM_JOINTS]; 4] = [
    [0.0, -1.2, 1.2, -1.57, -1.57, 0.0],
    [1.0, -0.9, 1.2, -1.0, -1.2, 0.0],
    [-2.0, -1.9, 0.7, -2.2, -1.57, 0.5],
    [2.5, -1.0, -1.0, -0.3, -0.8, 1.0],
];

fn exact(floor_ray: bool, caster: CasterKind) -> EnvConfig {
    let mut cfg = EnvConfig::default();
    cfg.robot.mode = ArmMode::Kinematic;
    cfg.sensors.noise_abs = 0.0;
    cfg.sensors.noise_rel = 0.0;
    cfg.sensors.floor_ray = floor_ray;
    cfg.sensors.caster = caster;
    cfg
}

/// The nearest floor range of the round cone of half-angle `half` at `o` along unit `d`.
fn cone_floor(o: [f32; 3], d: [f32; 3], half: f32) -> f32 {
    let (h, cos_phi) = (o[2] as f64, -d[2] as f64);
    let phi = cos_phi.clamp(-1.0, 1.0).acos();
    let steepest = (phi - half as f64).max(0.0);
    if steepest >= std::f64::consts::FRAC_PI_2 {
        return f32::INFINITY;
    }
    (h / steepest.cos()) as f32
}

#[test]
fn a_reading_that_sees_the_floor_ranges_its_nearest_point_in_the_cone() {
    let half = EnvConfig::default().sensors.fov / 2.0;
    let mut floor_readings = 0;
    let mut gained = 0.0f32;
    for caster in [CasterKind::Analytic, CasterKind::Rapier] {
        let mut with = Env::new(exact(true, caster)).unwrap();
        let mut without = Env::new(exact(false, caster)).unwrap();
        with.reset(Some(1));
        without.reset(Some(1));
        for q in POSES {
            // The person in a far corner, out of every cone that sees the floor near the arm.
            let a = with.set_state(q, 1.9, -1.9).unwrap().clone();
            let labels = with.info().labels.clone();
            let hits = with.info().true_hits.clone();
            let b = without.set_state(q, 1.9, -1.9).unwrap().clone();
            for (k, (r, s)) in a.readings.iter().zip(&b.readings).enumerate() {
                let want = cone_floor(r.origin, r.direction, half);
                if labels[k] != Label::Static || want > 1.9 {
                    // The floor ray never makes a reading farther.
                    assert!(r.distance <= s.distance + 1e-5, "reading {k}");
                    continue;
                }
                floor_readings += 1;
                assert!(
                    (r.distance - want).abs() < 2e-4,
                    "{caster:?} reading {k}: {} m, the cone's floor {want} m",
                    r.distance
                );
                // Its true hit is on the floor at that range.
                assert!(hits[k][2].abs() < 1e-4, "reading {k}: hit {:?}", hits[k]);
                // The sampled rays meet the floor no nearer.
                assert!(
                    s.distance >= want - 1e-4,
                    "reading {k}: sampled {}",
                    s.distance
                );
                gained = gained.max(s.distance - want);
            }
        }
    }
    eprintln!("{floor_readings} floor readings, sampled rays up to {gained} m farther");
    assert!(floor_readings >= 60, "only {floor_readings} floor readings");
    // Slanted cones are why the floor ray exists: the sampled rays miss by centimetres.
    assert!(gained > 0.05, "sampled rays at most {gained} m farther");
}

#[test]
fn a_person_in_front_of_the_cones_floor_point_is_what_the_reading_returns() {
    // Find a reading that sees the floor, then stand the person on the line to its nearest
    // floor point: the reading returns the person, nearer than the floor.
    let half = EnvConfig::default().sensors.fov / 2.0;
    let mut env = Env::new(exact(true, CasterKind::Analytic)).unwrap();
    env.reset(Some(1));
    let mut cases = 0;
    for q in POSES {
        let obs = env.set_state(q, 1.9, -1.9).unwrap().clone();
        let labels = env.info().labels.clone();
        let hits = env.info().true_hits.clone();
        for (k, r) in obs.readings.iter().enumerate() {
            let want = cone_floor(r.origin, r.direction, half);
            if labels[k] != Label::Static || !(0.8..=1.9).contains(&want) {
                continue;
            }
            // Two thirds of the way along the floor ray, in the floor plane.
            let p = [
                r.origin[0] + (hits[k][0] - r.origin[0]) * 0.67,
                r.origin[1] + (hits[k][1] - r.origin[1]) * 0.67,
            ];
            if p[0].abs() > 1.9 || p[1].abs() > 1.9 || p[0].hypot(p[1]) < 0.7 {
                continue;
            }
            let seen = env.set_state(q, p[0], p[1]).unwrap().clone();
            let l = env.info().labels[k];
            assert_eq!(l, Label::Human, "reading {k}");
            assert!(seen.readings[k].distance < want - 0.05, "reading {k}");
            cases += 1;
        }
    }
    assert!(cases >= 5, "only {cases} cases");
}

#[test]
fn a_zones_floor_ray_stays_in_its_square_field() {
    // A multizone ring: each zone ranges the floor at the nearest point of its own square
    // pyramid, which lies between the nearest and farthest floor ranges of its corner rays.
    let mut cfg = exact(true, CasterKind::Analytic);
    cfg.sensors.kind = SensorKind::Multizone;
    cfg.sensors.sensors_per_ring = 4;
    let mz = &mut cfg.sensors.multizone;
    (mz.noise_abs, mz.noise_rel) = (0.0, 0.0);
    cfg.physics.sensor_period = 0.068;
    cfg.robot.override_delay = 0.0;
    let mut floor_ray = cfg.clone();
    floor_ray.sensors.floor_ray = true;
    let mut sampled = cfg;
    sampled.sensors.floor_ray = false;
    let (mut a, mut b) = (Env::new(floor_ray).unwrap(), Env::new(sampled).unwrap());
    a.reset(Some(2));
    b.reset(Some(2));
    let mut nearer = 0;
    let mut floor_zones = 0;
    for q in POSES {
        let x = a.set_state(q, 1.9, -1.9).unwrap().clone();
        let labels = a.info().labels.clone();
        let hits = a.info().true_hits.clone();
        let y = b.set_state(q, 1.9, -1.9).unwrap().clone();
        for (k, (r, s)) in x.readings.iter().zip(&y.readings).enumerate() {
            assert!(r.distance <= s.distance + 1e-5, "zone {k}");
            if labels[k] == Label::Static && hits[k][2].abs() < 1e-4 {
                floor_zones += 1;
                // The floor point is in the zone's own field: its direction from the origin
                // is within the zone's corner cone about the centre ray.
                let d: Vec<f32> = (0..3).map(|i| hits[k][i] - r.origin[i]).collect();
                let n = d.iter().map(|v| v * v).sum::<f32>().sqrt();
                let cos = (0..3).map(|i| d[i] / n * r.direction[i]).sum::<f32>();
                assert!(cos > 4.5f32.to_radians().cos(), "zone {k}: {cos}");
                nearer += (r.distance < s.distance - 1e-3) as usize;
            }
        }
    }
    assert!(floor_zones >= 100, "{floor_zones} floor zones");
    assert!(nearer >= 20, "{nearer} zones nearer with the floor ray");
}
