//! The floor ray (`sensors.floor_ray`): every reading that sees the floor ranges it at the
//! nearest point of its continuous field of view, by a closed form computed here on its own,
//! whichever caster casts it; the sampled rays alone range it farther; and a person standing
//! in front of that point is what the reading returns.

use insideout_env::prelude::*;
use insideout_env::{ArmMode, CasterKind, NUM_JOINTS, SensorKind};
use rapier3d::prelude::Vector;

/// Poses that tilt the rings toward the floor at many angles.
const POSES: [[f32; NUM_JOINTS]; 4] = [
    [0.0, -1.2, 1.2, -1.57, -1.57, 0.0],
    [1.0, -0.9, 1.2, -1.0, -1.2, 0.0],
    [-2.0, -1.9, 0.7, -2.2, -1.57, 0.5],
    [2.5, -1.0, -1.0, -0.3, -0.8, 1.0],
];

/// The default scene (floor ray on) with noise-free rangers, a kinematic arm and `caster`.
fn exact(caster: CasterKind) -> EnvConfig {
    let mut cfg = EnvConfig::default();
    cfg.robot.mode = ArmMode::Kinematic;
    cfg.sensors.noise_abs = 0.0;
    cfg.sensors.noise_rel = 0.0;
    cfg.sensors.caster = caster;
    cfg
}

/// The env of `cfg` with the floor ray and without it, each reset with `seed`.
fn pair(cfg: &EnvConfig, seed: u64) -> [Env; 2] {
    [true, false].map(|on| {
        let mut c = cfg.clone();
        c.sensors.floor_ray = on;
        let mut env = Env::new(c).unwrap();
        env.reset(Some(seed));
        env
    })
}

/// What a frame posed at `q` (the person in a far corner, out of every cone that sees the
/// floor near the arm) reads: with the floor ray its readings, truth labels and true hits;
/// without it, its readings.
struct Posed {
    readings: Vec<Reading>,
    labels: Vec<Label>,
    hits: Vec<[f32; 3]>,
    sampled: Vec<Reading>,
}

fn posed(envs: &mut [Env; 2], q: [f32; NUM_JOINTS]) -> Posed {
    let readings = envs[0].set_state(q, 1.9, -1.9).unwrap().readings.clone();
    let (labels, hits) = (
        envs[0].info().labels.clone(),
        envs[0].info().true_hits.clone(),
    );
    let sampled = envs[1].set_state(q, 1.9, -1.9).unwrap().readings.clone();
    Posed {
        readings,
        labels,
        hits,
        sampled,
    }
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
        let mut envs = pair(&exact(caster), 1);
        for q in POSES {
            let Posed {
                readings,
                labels,
                hits,
                sampled,
            } = posed(&mut envs, q);
            for (k, (r, s)) in readings.iter().zip(&sampled).enumerate() {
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
    let mut env = Env::new(exact(CasterKind::Analytic)).unwrap();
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
    // A multizone ring: each zone ranges the floor at a point of its own square pyramid (the
    // angles of its direction in the sensor frame inside the zone's cell), never farther
    // than its sampled rays do, and nearer than them in a good share of the floor zones.
    let mut cfg = exact(CasterKind::Analytic);
    cfg.sensors.kind = SensorKind::Multizone;
    cfg.sensors.sensors_per_ring = 4;
    let mz = &mut cfg.sensors.multizone;
    (mz.noise_abs, mz.noise_rel) = (0.0, 0.0);
    cfg.physics.sensor_period = 0.068;
    cfg.robot.override_delay = 0.0;
    let mz = cfg.sensors.multizone.clone();
    let zones = mz.zone_count();
    let mut envs = pair(&cfg, 2);
    let v = |a: [f32; 3]| Vector::new(a[0], a[1], a[2]);
    let (mut nearer, mut floor_zones) = (0, 0);
    for q in POSES {
        let p = posed(&mut envs, q);
        for (k, (r, s)) in p.readings.iter().zip(&p.sampled).enumerate() {
            assert!(r.distance <= s.distance + 1e-5, "zone {k}");
            if p.labels[k] != Label::Static || p.hits[k][2].abs() >= 1e-4 {
                continue;
            }
            floor_zones += 1;
            let z = k % zones;
            let cell = mz.cell(z / mz.zones, z % mz.zones);
            // The sensor frame: +z its axis, +x its up (the link axis), +y = z × x.
            let ez = cell.sensor_axis(v(r.direction), v(r.up));
            let ex = (v(r.up) - ez * v(r.up).dot(ez)).normalize();
            let ey = ez.cross(ex);
            let d = v(p.hits[k]) - v(r.origin);
            let (alpha, beta) = (d.dot(ex).atan2(d.dot(ez)), d.dot(ey).atan2(d.dot(ez)));
            let [a, b] = cell.bounds();
            let tol = 1e-4;
            assert!(
                alpha >= a[0] - tol
                    && alpha <= a[1] + tol
                    && beta >= b[0] - tol
                    && beta <= b[1] + tol,
                "zone {k}: ({alpha}, {beta}) outside {a:?} × {b:?}"
            );
            nearer += (r.distance < s.distance - 1e-3) as usize;
        }
    }
    assert!(floor_zones >= 100, "{floor_zones} floor zones");
    assert!(nearer >= 20, "{nearer} zones nearer with the floor ray");
}
