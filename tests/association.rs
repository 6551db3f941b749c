//! The robot's own association (the background twin) against the simulator's truth, case by
//! case: a person standing where a tilted cone meets the floor is the person, a foot near the
//! floor is the person beside the person the robot sees and the floor alone, a link inside
//! part of a cone is the arm, a cone that grazes the floor at its range edge is the floor; and
//! the safety eyes never read the truth labels they are handed (only the `oracle_labels`
//! baseline does).

use insideout::data::Dataset;
use insideout::env::prelude::*;
use insideout::env::{ArmMode, Label, NUM_JOINTS, Status};
use insideout::learn::{CircleFitConfig, Classed, Detector, DetectorKind, TrainConfig};
use insideout::paper::PaperConfig;
use insideout::safety::{EyesKind, SensingEyes};

fn kinematic() -> EnvConfig {
    let mut cfg = EnvConfig::default();
    cfg.robot.mode = ArmMode::Kinematic;
    cfg
}

fn twin_of(cfg: &EnvConfig) -> Twin {
    Twin::of_env(cfg, &TwinConfig::default()).unwrap()
}

/// The circle-fit detector (no training) for `cfg`, built on `episodes` short episodes of
/// `seed`, their readings classed by the twin.
fn circle_fit(cfg: &EnvConfig, episodes: usize, seed: u64) -> Detector {
    let data = Dataset::generate(cfg, episodes, seed, 1, |_, _| {}).unwrap();
    let last = episodes as u32 - 1;
    let (train, val) = (
        data.select(&(0..last).collect::<Vec<_>>()),
        data.select(&[last]),
    );
    let twin = twin_of(cfg);
    let (lt, lv) = (
        train.associate(&twin).unwrap(),
        val.associate(&twin).unwrap(),
    );
    Detector::train(
        DetectorKind::CircleFit,
        &CircleFitConfig::default(),
        Classed::new(&train, &lt).unwrap(),
        Classed::new(&val, &lv).unwrap(),
        &TrainConfig::default(),
        1,
    )
    .unwrap()
}

/// An observation of the default layout where every sensor sees nothing, far from the arm
/// (the arm at zero joint angles), pointing up.
fn empty_observation(cfg: &EnvConfig) -> Observation {
    let n = cfg.sensors.layout().len();
    let r = Reading {
        distance: cfg.sensors.max_range,
        origin: [3.0, 3.0, 1.0],
        direction: [0.0, 0.0, 1.0],
        up: [1.0, 0.0, 0.0],
        point: [3.0, 3.0, 1.0 + cfg.sensors.max_range],
        status: Status::NoTarget,
        sigma: 0.0,
    };
    Observation {
        readings: vec![r; n],
        joint_angles: [0.0; NUM_JOINTS],
        ..Observation::default()
    }
}

/// Reading `k` of `obs` set to a valid return at `d` m from `origin` along `dir`.
fn set(obs: &mut Observation, k: usize, origin: [f32; 3], dir: [f32; 3], d: f32, cfg: &EnvConfig) {
    let r = &mut obs.readings[k];
    r.origin = origin;
    r.direction = dir;
    r.distance = d;
    r.status = Status::Valid;
    r.sigma = cfg.sensors.noise_abs + cfg.sensors.noise_rel * d;
    r.point = std::array::from_fn(|i| origin[i] + d * dir[i]);
}

#[test]
fn a_cone_that_grazes_the_floor_at_its_range_edge_is_floor_not_person() {
    let cfg = kinematic();
    let twin = twin_of(&cfg);
    let half = cfg.sensors.fov / 2.0;
    let mut assoc = Association::default();
    // Tilted so that the cone's steepest ray meets the floor at `b` m: h / sin(e + half) = b.
    let h = 0.5f32;
    for (b, d, want) in [
        // The floor's nearest point just inside the 2 m range, a return at 1.985 m.
        (1.96f32, 1.985f32, Label::Static),
        // Just beyond the range: a floor return that noise brought inside it.
        (2.04, 1.99, Label::Static),
        // A return well short of that floor: something is there.
        (1.96, 1.5, Label::Human),
    ] {
        let e = (h / b).asin() - half;
        let dir = [e.cos(), 0.0, -e.sin()];
        let mut obs = empty_observation(&cfg);
        set(&mut obs, 7, [3.0, 0.0, h], dir, d, &cfg);
        twin.associate(&obs, &mut assoc).unwrap();
        assert_eq!(assoc.labels[7], want, "floor at {b} m, return at {d} m");
        assert!(
            (assoc.background[7] - b).abs() < 1e-3,
            "{}",
            assoc.background[7]
        );
        // Every other sensor: no target.
        assert!(
            assoc
                .labels
                .iter()
                .enumerate()
                .all(|(k, l)| k == 7 || *l == Label::NoReturn)
        );
    }
}

#[test]
fn a_person_standing_where_a_tilted_cone_meets_the_floor_is_the_person() {
    let cfg = kinematic();
    let twin = twin_of(&cfg);
    let (room, radius) = (cfg.room, cfg.human.body.radius);
    let half = cfg.sensors.fov / 2.0;
    let mut env = Env::new(cfg).unwrap();
    env.reset(Some(5));
    let mut assoc = Association::default();
    let (mut tested, mut legs) = (0, 0);
    for pose in 0..40 {
        env.reset(Some(200 + pose));
        for _ in 0..30 {
            env.step(&Action::Auto).unwrap();
        }
        let q = env.observation().joint_angles;
        let obs = env.set_state(q, 1.9, 1.9).unwrap().clone();
        for (k, r) in obs.readings.iter().enumerate() {
            // A downward cone whose lower edge meets the bare floor within range.
            let e = (-r.direction[2]).asin();
            if e < 0.15 || e + half > 1.3 || r.origin[2] < 0.3 {
                continue;
            }
            let reach = r.origin[2] / (e + half).tan();
            let hz = r.direction[0].hypot(r.direction[1]);
            let u = [r.direction[0] / hz, r.direction[1] / hz];
            // The person's front 0.3 m before the cone's lower edge meets the floor.
            let c = reach - 0.3 + radius;
            let (x, y) = (r.origin[0] + c * u[0], r.origin[1] + c * u[1]);
            if !room.contains([x, y]) || reach - 0.3 < 0.2 {
                continue;
            }
            let seen = env.set_state(q, x, y).unwrap().clone();
            let truth = env.info().labels[k];
            let hit = env.info().true_hits[k];
            if truth != Label::Human {
                continue;
            }
            twin.associate(&seen, &mut assoc).unwrap();
            assert_eq!(
                assoc.labels[k],
                Label::Human,
                "pose {pose}, sensor {k}: the person at {x:.2}, {y:.2} (hit at {:.2} m high) \
                 classed {:?}, reading {:?}, background {}",
                hit[2],
                assoc.labels[k],
                seen.readings[k],
                assoc.background[k]
            );
            tested += 1;
            legs += (hit[2] < 0.6) as usize;
            break;
        }
    }
    assert!(tested >= 10, "only {tested} cases");
    assert!(legs >= 3, "only {legs} cases hit the legs");
}

#[test]
fn a_foot_beside_the_person_the_robot_sees_is_the_person_and_alone_is_floor() {
    let cfg = kinematic();
    let half = cfg.sensors.fov / 2.0;
    let sigma = |d: f32| cfg.sensors.noise_abs + cfg.sensors.noise_rel * d;
    // Reading 7 looks down from 0.5 m so that its cone's steepest ray meets the floor at 1 m
    // (x = 3.87); its return lies 3.5 sigmas short of that: inside the full margin (4.5), past
    // the support margin (2.5).
    let (h, b) = (0.5f32, 1.0f32);
    let e = (h / b).asin() - half;
    let down = [e.cos(), 0.0, -e.sin()];
    let foot = b - 3.5 * sigma(b);
    // Reading 8, level at 1 m height: a clear return from a person standing at (3.9, y).
    let seen = |y: f32| {
        let mut obs = empty_observation(&cfg);
        set(&mut obs, 7, [3.0, 0.0, h], down, foot, &cfg);
        if y.is_finite() {
            set(&mut obs, 8, [2.7, y, 1.0], [1.0, 0.0, 0.0], 1.0, &cfg);
        }
        obs
    };
    let classes = |twin: &Twin, obs: &Observation| {
        let mut assoc = Association::default();
        twin.associate(obs, &mut assoc).unwrap();
        (assoc.labels[7], assoc.labels[8])
    };
    let twin = twin_of(&cfg);
    // Alone, the foot is the floor's noise; beside the person, it is the person.
    assert_eq!(classes(&twin, &seen(f32::NAN)).0, Label::Static);
    assert_eq!(
        classes(&twin, &seen(0.0)),
        (Label::Human, Label::Human),
        "a foot where the person seen stands"
    );
    // A person 1.5 m to the side does not reach the cone: the return stays the floor.
    assert_eq!(classes(&twin, &seen(1.5)), (Label::Static, Label::Human));
    // A return nearer the floor than the support margin stays the floor even beside the person.
    let mut obs = seen(0.0);
    set(&mut obs, 7, [3.0, 0.0, h], down, b - 2.0 * sigma(b), &cfg);
    assert_eq!(classes(&twin, &obs).0, Label::Static);
    // The rule off (its margin at the full one): the floor.
    let off = TwinConfig {
        support_sigma: 4.5,
        ..TwinConfig::default()
    };
    let twin = Twin::of_env(&cfg, &off).unwrap();
    assert_eq!(classes(&twin, &seen(0.0)).0, Label::Static);
}

#[test]
fn a_link_inside_part_of_a_cone_is_the_arm() {
    let cfg = kinematic();
    let twin = twin_of(&cfg);
    let mut env = Env::new(cfg).unwrap();
    env.reset(Some(8));
    let mut assoc = Association::default();
    // Over a minute of random arm motion: every truth arm return and every twin arm class.
    let (mut truth_arm, mut twin_arm, mut both) = (0usize, 0usize, 0usize);
    for _ in 0..2000 {
        if env.is_done() {
            env.reset(None);
        }
        let s = env.step(&Action::Auto).unwrap();
        twin.associate(&s.observation, &mut assoc).unwrap();
        for (t, c) in s.info.labels.iter().zip(&assoc.labels) {
            truth_arm += (*t == Label::Robot) as usize;
            twin_arm += (*c == Label::Robot) as usize;
            both += (*t == Label::Robot && *c == Label::Robot) as usize;
        }
    }
    assert!(truth_arm >= 500, "only {truth_arm} arm returns");
    let (precision, recall) = (
        both as f64 / twin_arm as f64,
        both as f64 / truth_arm as f64,
    );
    println!("arm precision {precision}, recall {recall} over {truth_arm} arm returns");
    // Measured 0.9944 and 1.0 over 5,179 arm returns (seed 8, 2000 frames; printed above).
    assert!(
        precision > 0.97 && recall > 0.98,
        "arm precision {precision}, recall {recall}"
    );
}

#[test]
fn a_link_in_front_of_the_person_is_the_arm_not_the_person() {
    let cfg = kinematic();
    let twin = twin_of(&cfg);
    let (room, radius) = (cfg.room, cfg.human.body.radius);
    let mut env = Env::new(cfg).unwrap();
    let mut assoc = Association::default();
    let mut found = 0;
    for k in 0..400 {
        env.reset(Some(100 + k));
        for _ in 0..20 {
            env.step(&Action::Auto).unwrap();
        }
        let q = env.observation().joint_angles;
        let obs = env.set_state(q, 1.9, 1.9).unwrap().clone();
        let labels = env.info().labels.clone();
        for (i, r) in obs.readings.iter().enumerate() {
            if labels[i] != Label::Robot || r.distance > 1.0 || r.direction[2].abs() > 0.3 {
                continue;
            }
            let c = r.distance + 0.3 + radius;
            let (x, y) = (
                r.origin[0] + c * r.direction[0],
                r.origin[1] + c * r.direction[1],
            );
            if !room.contains([x, y]) {
                continue;
            }
            let behind = env.set_state(q, x, y).unwrap().clone();
            if env.info().labels[i] != Label::Robot {
                continue;
            }
            twin.associate(&behind, &mut assoc).unwrap();
            assert_eq!(
                assoc.labels[i],
                Label::Robot,
                "sensor {i}: {:?}",
                behind.readings[i]
            );
            found += 1;
            break;
        }
        if found >= 5 {
            break;
        }
    }
    assert!(found >= 5, "only {found} cases");
}

#[test]
fn the_safety_eyes_never_read_the_truth_labels() {
    let mut paper = PaperConfig::default();
    paper.env.episode.max_steps = 400;
    let env_cfg = paper.env.clone();
    let det = circle_fit(&env_cfg, 3, 31);
    let layout = env_cfg.sensors.layout();
    for kind in [EyesKind::Pf, EyesKind::RayPf, EyesKind::Detector] {
        let mut a = SensingEyes::new(kind, &paper, &layout, &det, 0.1, 3).unwrap();
        let mut b = SensingEyes::new(kind, &paper, &layout, &det, 0.1, 3).unwrap();
        let mut env = Env::new(env_cfg.clone()).unwrap();
        env.reset(Some(77));
        let dt = env_cfg.physics.sensor_period;
        let mut persons = 0;
        for t in 0..300 {
            let s = env.step(&Action::Auto).unwrap();
            // The truth, and a scramble of it: every label rotated to another class.
            let scrambled: Vec<Label> = (s.info.labels.iter())
                .map(|l| Label::ALL[(l.code() as usize + 1 + t % 3) % Label::ALL.len()])
                .collect();
            let (sa, sb) = (
                a.see(&s.observation, &s.info.labels, dt).unwrap(),
                b.see(&s.observation, &scrambled, dt).unwrap(),
            );
            assert_eq!(sa, sb, "{kind:?} eyes read the truth labels at frame {t}");
            persons += s.info.human_returns();
        }
        assert!(
            persons > 100,
            "the person was hardly seen: {persons} returns"
        );
    }
}

#[test]
fn a_dark_sensor_cannot_clear_its_cone_where_its_axis_meets_the_floor() {
    // Sensor 8 goes dark (always "no target") from frame 50: wherever its axis meets the floor
    // well within its range, the eyes must hand the trackers a dropout, not "nothing there";
    // the honest eyes, on the same frames, never turn a "no target" into a dropout.
    // Ring 0's sensor 8 faces the floor on about half of this episode's frames.
    const DEAD: usize = 8;
    let mut paper = PaperConfig::default();
    paper.env.episode.max_steps = 600;
    let env_cfg = paper.env.clone();
    let det = circle_fit(&env_cfg, 2, 43);
    let layout = env_cfg.sensors.layout();
    let mut dark = SensingEyes::new(EyesKind::RayPf, &paper, &layout, &det, 0.1, 3).unwrap();
    let mut honest = SensingEyes::new(EyesKind::RayPf, &paper, &layout, &det, 0.1, 3).unwrap();
    let mut env = Env::new(env_cfg.clone()).unwrap();
    env.reset(Some(8));
    let dt = env_cfg.physics.sensor_period;
    let max_range = layout.sensors[DEAD].cone.max_range;
    let (mut facing, mut silent_honest) = (0, 0);
    for t in 0..600 {
        let s = env.step(&Action::Auto).unwrap();
        honest.see(&s.observation, &s.info.labels, dt).unwrap();
        for (l, r) in honest.labels().iter().zip(&s.observation.readings) {
            if r.status == Status::NoTarget {
                assert_eq!(
                    *l,
                    Label::NoReturn,
                    "frame {t}: an honest silence was discounted"
                );
                silent_honest += 1;
            }
        }
        let mut obs = s.observation.clone();
        if t >= 50 {
            obs.readings[DEAD].status = Status::NoTarget;
        }
        dark.see(&obs, &s.info.labels, dt).unwrap();
        // The floor along the sensor's axis, from its pose (what the robot knows).
        let r = &obs.readings[DEAD];
        let floor = if r.direction[2] < 0.0 {
            -r.origin[2] / r.direction[2]
        } else {
            f32::INFINITY
        };
        if t >= 50 && floor < max_range - 0.2 {
            facing += 1;
            assert_eq!(
                dark.labels()[DEAD],
                Label::Dropout,
                "frame {t}: the dead sensor cleared its cone"
            );
        }
    }
    assert!(
        facing >= 50,
        "the dead sensor faced the floor on {facing} frames only"
    );
    assert!(silent_honest > 1000, "{silent_honest}");
}

#[test]
fn a_foreground_return_no_track_accounts_for_is_an_obstacle() {
    let mut paper = PaperConfig::default();
    paper.env.episode.max_steps = 400;
    let env_cfg = paper.env.clone();
    let det = circle_fit(&env_cfg, 2, 41);
    let layout = env_cfg.sensors.layout();
    let mut eyes = SensingEyes::new(EyesKind::RayPf, &paper, &layout, &det, 0.1, 3).unwrap();
    let mut env = Env::new(env_cfg.clone()).unwrap();
    env.reset(Some(5));
    let dt = env_cfg.physics.sensor_period;
    let mut tested = 0;
    for t in 0..300 {
        let s = env.step(&Action::Auto).unwrap();
        let mut obs = s.observation.clone();
        // Every 20th frame: one near-horizontal sensor far from the person reports a return at
        // 0.8 m, which the twin cannot explain (nothing of the cell is there).
        let pick = (t % 20 == 19)
            .then(|| {
                (0..obs.readings.len()).find(|&k| {
                    let r = &obs.readings[k];
                    let p = [
                        r.origin[0] + 0.8 * r.direction[0],
                        r.origin[1] + 0.8 * r.direction[1],
                    ];
                    r.direction[2].abs() < 0.2
                        && (p[0] - s.info.human.x).hypot(p[1] - s.info.human.y) > 1.5
                })
            })
            .flatten();
        if let Some(k) = pick {
            let r = &mut obs.readings[k];
            r.distance = 0.8;
            r.status = Status::Valid;
            r.sigma = 0.017;
            r.point = std::array::from_fn(|i| r.origin[i] + 0.8 * r.direction[i]);
        }
        let sight = eyes.see(&obs, &s.info.labels, dt).unwrap();
        if let Some(k) = pick {
            let p = obs.readings[k].point;
            let insideout::safety::Sight::Person(est) = sight else {
                continue;
            };
            let m = est.position();
            // Only where the track is itself far from the planted return.
            if (p[0] - m[0]).hypot(p[1] - m[1]) < 1.5 {
                continue;
            }
            assert!(
                eyes.obstacles()
                    .iter()
                    .any(|o| (o.mean[0] - p[0]).abs() < 1e-4 && (o.mean[1] - p[1]).abs() < 1e-4),
                "frame {t}: the planted return at {p:?} is no obstacle: {:?}",
                eyes.obstacles()
            );
            tested += 1;
        }
    }
    assert!(tested >= 5, "only {tested} planted returns tested");
}
