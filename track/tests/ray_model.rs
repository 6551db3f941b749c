//! The ray beam model on hand-built readings: its likelihood peaks at the person, not at the
//! body surface; each reading is explained by its own sensor's cone.

mod synthetic;

use insideout_env::geometry::ray_vertical_capsule;
use insideout_env::rapier3d::prelude::Vector as Vec3;
use insideout_env::{Cone, Label, Reading, SensorLayout, SensorSpec};
use insideout_track::{
    BodyPrior, ConeModel, Likelihood, ParticleView, RayModel, RayModelConfig, RayPfConfig,
    TrackError,
};
use synthetic::{Frame, aimed, layout, ring_readings};

fn model(cone: ConeModel) -> RayModel {
    let cfg = RayModelConfig {
        cone,
        ..RayModelConfig::default()
    };
    RayModel::new(cfg, &layout(1)).unwrap()
}

/// Grid search of the log-likelihood (radius 0.2) in a ±0.4 m square around `truth`, 1 cm
/// cells, of `frame`'s readings with their hand-made classes.
fn argmax(model: &RayModel, frame: &Frame, truth: [f32; 2]) -> [f32; 2] {
    let mut best = (f32::NEG_INFINITY, truth);
    for i in -40..=40 {
        for j in -40..=40 {
            let p = [truth[0] + 0.01 * i as f32, truth[1] + 0.01 * j as f32];
            let l = model
                .log_likelihood(&frame.readings, &frame.labels, p[0], p[1], 0.2)
                .unwrap();
            if l > best.0 {
                best = (l, p);
            }
        }
    }
    best.1
}

#[test]
fn likelihood_peaks_within_6cm_of_the_person() {
    // Noise-free readings: use the model's tight settings (its defaults are widened for the
    // env's correlated model errors). Tolerance 6 cm: with one or two returns the bearing
    // inside a 25° cone is only loosely fixed, by the NoReturn neighbours.
    let cfg = RayModelConfig {
        cone: ConeModel::Exact,
        range_sigma: 0.02,
        lateral_sigma: 0.03,
        hit_prob: 0.9,
        ..RayModelConfig::default()
    };
    let model = RayModel::new(cfg, &layout(1)).unwrap();
    for (truth, z) in [
        ([1.2f32, 0.5f32], 1.0f32),
        ([-0.7, 1.1], 0.8),
        ([0.3, -1.4], 1.3),
    ] {
        let frame = ring_readings([0.0, 0.0], z, truth[0], truth[1]);
        let humans = frame.humans();
        assert!(humans >= 1, "the ring sees the person at {truth:?}");
        let best = argmax(&model, &frame, truth);
        let err = (best[0] - truth[0]).hypot(best[1] - truth[1]);
        assert!(
            err < 0.06,
            "peak {best:?} vs truth {truth:?}: {err} m ({humans} human returns)"
        );
        // The naive estimate, the mean return point, sits on the body surface ~0.2 m short.
        let hits: Vec<_> = frame
            .readings
            .iter()
            .zip(&frame.labels)
            .filter(|(_, l)| **l == Label::Human)
            .map(|(r, _)| r)
            .collect();
        let mx = hits.iter().map(|r| r.point[0]).sum::<f32>() / hits.len() as f32;
        let my = hits.iter().map(|r| r.point[1]).sum::<f32>() / hits.len() as f32;
        let naive = (mx - truth[0]).hypot(my - truth[1]);
        assert!(naive > 0.15, "surface bias of the naive estimate: {naive}");
    }
}

#[test]
fn expected_range_matches_the_capsule_cast_on_the_centre_ray() {
    let readings = ring_readings([0.0, 0.0], 1.0, 1.5, 0.0).readings;
    for cone in [ConeModel::Exact, ConeModel::Wedge] {
        let m = model(cone);
        // Sensor 0 looks along +x from (0.08, 0, 1): the capsule surface is at 1.5 - 0.2 - 0.08.
        let (t, miss) = m.expected_range(0, &readings[0], 1.5, 0.0, 0.2).unwrap();
        // The cone reaches into the body: the exact pattern's deepest ray passes through its
        // centre (margin -0.2 m), the wedge holds the centre 1.42 sin 12.5° = 0.307 m inside
        // its edge (margin -0.507 m).
        let want = if cone == ConeModel::Exact {
            -0.2
        } else {
            -0.5074
        };
        assert!(
            (t - 1.22).abs() < 1e-4 && (miss - want).abs() < 1e-3,
            "{cone:?}: {t} {miss}"
        );
        // A 5 cm thinner person is 5 cm farther.
        let (t, _) = m.expected_range(0, &readings[0], 1.5, 0.0, 0.15).unwrap();
        assert!((t - 1.27).abs() < 1e-4, "{cone:?}: {t}");
        // Sensor 4 looks along +y: the person is 90° off its axis, far outside the cone.
        let (_, miss) = m.expected_range(4, &readings[4], 1.5, 0.0, 0.2).unwrap();
        assert!(miss > 1.0, "{cone:?}: {miss}");
    }
    assert!((readings[0].distance - 1.22).abs() < 1e-3);
    assert!(
        model(ConeModel::Wedge)
            .expected_range(16, &readings[0], 1.5, 0.0, 0.2)
            .is_none()
    );
}

#[test]
fn each_reading_uses_its_own_sensors_cone() {
    // Two sensors at the origin looking along +x, cones of 5° and 20° half-angle; a person
    // centred 1 m out and 0.35 m to the side: outside the narrow cone, inside the wide one.
    let spec = |deg: f32| SensorSpec {
        link: 2,
        ring: 0,
        cone: Cone {
            half_angle: deg.to_radians(),
            max_range: 2.0,
            rays: 9,
            noise_abs: 0.005,
            noise_rel: 0.015,
            bias_abs: 0.0,
            bias_rel: 0.0,
            invalid: 0.0,
            dropout: 0.0,
            zone: None,
        },
    };
    let layout = SensorLayout {
        sensors: vec![spec(5.0), spec(20.0)],
    };
    let r = Reading {
        distance: 2.0,
        origin: [0.0, 0.0, 1.0],
        direction: [1.0, 0.0, 0.0],
        up: [0.0, 0.0, 1.0],
        point: [2.0, 0.0, 1.0],
        ..Reading::default()
    };
    let m = RayModel::new(RayModelConfig::default(), &layout).unwrap();
    let (_, narrow) = m.expected_range(0, &r, 1.0, 0.35, 0.1).unwrap();
    let (_, wide) = m.expected_range(1, &r, 1.0, 0.35, 0.1).unwrap();
    // Narrow: the wedge edge at 5° passes 0.0875 m from the axis at 1 m; the body's edge is
    // at 0.25 m, so it misses by about (0.35 - 0.0875) cos 5° - 0.1 ≈ 0.16 m.
    assert!((narrow - 0.1615).abs() < 0.005, "{narrow}");
    // Wide: the centre lies 0.35 cos 20° - sin 20° = -0.0131 m from the 20° edge (inside),
    // so the cone reaches 0.113 m into the body.
    assert!((wide + 0.1131).abs() < 0.002, "{wide}");
    // A frame must match the layout.
    let none = Label::NoReturn;
    assert_eq!(
        m.log_likelihood(&[r; 3], &[none; 3], 1.0, 0.0, 0.2),
        Err(TrackError::ReadingCount {
            expected: 2,
            got: 3
        })
    );
    let e = m
        .log_likelihood(&[r], &[none], 1.0, 0.0, 0.2)
        .unwrap_err()
        .to_string();
    assert!(e.contains('2') && e.contains('1'), "{e}");
    // And its classes the readings, one each.
    assert_eq!(
        m.log_likelihood(&[r; 2], &[none], 1.0, 0.0, 0.2),
        Err(TrackError::ReadingCount {
            expected: 2,
            got: 1
        })
    );
    assert!(m.log_likelihood(&[r; 2], &[none; 2], 1.0, 0.0, 0.2).is_ok());
    // No readings at all: no evidence.
    assert_eq!(m.log_likelihood(&[], &[], 1.0, 0.0, 0.2), Ok(0.0));
}

#[test]
fn no_return_is_evidence_of_absence() {
    let m = model(ConeModel::Exact);
    // Person far behind the ring's reach: every reading is NoReturn.
    let f = ring_readings([0.0, 0.0], 1.0, 5.0, 5.0);
    assert!(f.labels.iter().all(|l| *l == Label::NoReturn));
    // A spot right in front of a sensor is much less likely than one out of every cone's
    // reach: ln(1 - 0.6) = -0.92 per cone that would have seen it.
    let seen = m
        .log_likelihood(&f.readings, &f.labels, 1.0, 0.0, 0.2)
        .unwrap();
    let unseen = m
        .log_likelihood(&f.readings, &f.labels, 1.9, 1.9, 0.2)
        .unwrap();
    assert_eq!(unseen, 0.0);
    assert!(
        (0.9..3.0).contains(&(unseen - seen)),
        "seen {seen}, unseen {unseen}"
    );
}

#[test]
fn cone_pattern_matches_independent_sunflower_directions() {
    // Ray k of n: polar angle half·sqrt(k/(n-1)) from the axis, azimuth k golden angles
    // (π(3 - √5)) from `up` toward axis × up. Computed here in f64 from the definition.
    let half = 12.5f64.to_radians();
    let n = 9;
    let cone = Cone {
        half_angle: half as f32,
        max_range: 2.0,
        rays: n,
        noise_abs: 0.0,
        noise_rel: 0.0,
        bias_abs: 0.0,
        bias_rel: 0.0,
        invalid: 0.0,
        dropout: 0.0,
        zone: None,
    };
    let axis = [0.6f64, 0.8, 0.0];
    let up = [0.0f64, 0.0, 1.0];
    let e2 = [
        axis[1] * up[2] - axis[2] * up[1],
        axis[2] * up[0] - axis[0] * up[2],
        axis[0] * up[1] - axis[1] * up[0],
    ];
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let got: Vec<[f32; 3]> = cone.pattern([0.6, 0.8, 0.0], [0.0, 0.0, 1.0]).collect();
    assert_eq!(got.len(), n);
    for (k, g) in got.iter().enumerate() {
        let theta = if k == 0 {
            0.0
        } else {
            half * (k as f64 / (n - 1) as f64).sqrt()
        };
        let phi = golden * k as f64;
        let want: [f64; 3] = std::array::from_fn(|i| {
            axis[i] * theta.cos() + (up[i] * phi.cos() + e2[i] * phi.sin()) * theta.sin()
        });
        let d: f64 = (0..3).map(|i| (g[i] as f64 - want[i]).abs()).sum();
        assert!(d < 1e-5, "ray {k}: {g:?} vs {want:?}");
    }
    // The last ray is on the rim, and ray 1 lies one golden angle (137.5°) from `up` (+z):
    // below the axis, its vertical part sin(half·√(1/8)) cos 137.5° = -0.05682.
    let rim = (got[8][0] as f64 * axis[0] + got[8][1] as f64 * axis[1]).acos();
    assert!((rim - half).abs() < 1e-5, "{rim}");
    assert!((got[1][2] + 0.05682).abs() < 1e-4, "{:?}", got[1]);
}

#[test]
fn exact_cone_rays_locate_the_person_better_than_the_wedge() {
    // Single-frame likelihood peaks over env-like ring frames: the exact rays know which
    // directions of the cone were sampled, the wedge only its outline. Same model-error terms
    // (the exact cone's) for both, so only the cone differs.
    let tight = RayPfConfig::exact_cone().model;
    let exact = RayModel::new(tight, &layout(1)).unwrap();
    let wedge = RayModel::new(
        RayModelConfig {
            cone: ConeModel::Wedge,
            ..tight
        },
        &layout(1),
    )
    .unwrap();
    let (mut e_exact, mut e_wedge, mut n) = (0.0f32, 0.0f32, 0);
    for k in 0..12 {
        let a = 0.5 * k as f32;
        let r = 0.9 + 0.08 * k as f32;
        let truth = [r * a.cos(), r * a.sin()];
        let frame = ring_readings([0.0, 0.0], 1.0, truth[0], truth[1]);
        if !frame.sees() {
            continue;
        }
        for (m, e) in [(&exact, &mut e_exact), (&wedge, &mut e_wedge)] {
            let p = argmax(m, &frame, truth);
            *e += (p[0] - truth[0]).powi(2) + (p[1] - truth[1]).powi(2);
        }
        n += 1;
    }
    assert!(n >= 10, "{n} frames with a return");
    let (exact, wedge) = ((e_exact / n as f32).sqrt(), (e_wedge / n as f32).sqrt());
    assert!(exact < 0.75 * wedge, "exact {exact} m vs wedge {wedge} m");
    assert!(exact < 0.075, "exact {exact} m, wedge {wedge} m");
}

#[test]
fn bad_layouts_and_configs_name_the_field() {
    let mut l = layout(1);
    l.sensors[3].cone.half_angle = 2.0;
    assert_eq!(
        RayModel::new(RayModelConfig::default(), &l)
            .unwrap_err()
            .field(),
        Some("layout.sensors[3].cone.half_angle")
    );
    // The open interval's ends: a cone with no width, and one as wide as the sensor's plane.
    for half in [0.0, std::f32::consts::FRAC_PI_2] {
        l.sensors[3].cone.half_angle = half;
        assert_eq!(
            RayModel::new(RayModelConfig::default(), &l)
                .unwrap_err()
                .field(),
            Some("layout.sensors[3].cone.half_angle"),
            "half angle {half}"
        );
    }
    let mut cfg = RayModelConfig::default();
    cfg.body.radius_min = 0.3;
    assert_eq!(
        RayModel::new(cfg, &layout(1)).unwrap_err().field(),
        Some("model.body.radius_max")
    );
    cfg.body.radius_min = 0.0;
    assert_eq!(
        RayModel::new(cfg, &layout(1)).unwrap_err().field(),
        Some("model.body.radius_min")
    );
    let cfg = RayModelConfig {
        hit_prob: 1.0,
        ..RayModelConfig::default()
    };
    assert_eq!(
        RayModel::new(cfg, &layout(1)).unwrap_err().field(),
        Some("model.hit_prob")
    );
}

/// A frame of `cfg`'s env with at least three human returns, and the person's floor point.
/// The frame's classes are the truth labels: the tests that take it check the model's
/// arithmetic on given classes, not an association.
fn frame_seeing_the_person(cfg: insideout_env::EnvConfig) -> (Frame, SensorLayout, [f32; 2]) {
    use insideout_env::{Action, Env};
    let mut env = Env::new(cfg).unwrap();
    env.reset(Some(2));
    for _ in 0..2000 {
        let s = env.step(&Action::Auto).unwrap();
        if s.info.human_returns() >= 3 {
            let h = s.info.human;
            let frame = Frame {
                readings: s.observation.readings,
                labels: s.info.labels,
            };
            return (frame, env.sensor_layout().clone(), [h.x, h.y]);
        }
    }
    panic!("the person was never seen");
}

#[test]
fn zone_budget_caps_the_evidence_of_zones_and_leaves_single_zone_readings_alone() {
    use insideout_env::{EnvConfig, SensorKind};
    let ll = |frame: &Frame, layout: &SensorLayout, budget: f32, p: [f32; 2]| {
        let cfg = RayModelConfig {
            zone_budget: budget,
            ..RayModelConfig::default()
        };
        let m = RayModel::new(cfg, layout).unwrap();
        m.log_likelihood(&frame.readings, &frame.labels, p[0], p[1], 0.2)
            .unwrap()
    };
    // 8×8 zones: with n zones seeing the person and a budget b < n, the log-likelihood ratio
    // of the person's point against one 36 cm away is b / n times the unweighted one (every
    // term of the frame is a zone's); a budget of n or more leaves it whole.
    let mut cfg = EnvConfig::default();
    cfg.sensors.kind = SensorKind::Multizone;
    cfg.sensors.sensors_per_ring = 4;
    cfg.physics.sensor_period = 0.068;
    let (readings, layout, at) = frame_seeing_the_person(cfg);
    let n = readings.humans() as f32;
    let away = [at[0] + 0.3, at[1] - 0.2];
    let ratio = |b| ll(&readings, &layout, b, at) - ll(&readings, &layout, b, away);
    let full = ratio(n);
    assert!(
        full > 5.0,
        "the frame barely tells the points apart: {full}"
    );
    assert_eq!(ratio(10.0 * n), full);
    for b in [0.25 * n, 0.5 * n] {
        let r = ratio(b);
        let want = b / n * full;
        assert!(
            (r - want).abs() < 1e-3 * full,
            "budget {b} of {n} zones: ratio {r}, want {want}"
        );
    }
    // Single-zone readings weigh 1 whatever the budget.
    let (readings, layout, at) = frame_seeing_the_person(EnvConfig::default());
    assert_eq!(
        ll(&readings, &layout, 0.5, at),
        ll(&readings, &layout, 100.0, at)
    );
    let bad = RayModelConfig {
        zone_budget: 0.0,
        ..RayModelConfig::default()
    };
    assert_eq!(
        RayModel::new(bad, &layout).unwrap_err().field(),
        Some("model.zone_budget")
    );
}

#[test]
fn a_particles_likelihood_does_not_depend_on_the_rest_of_the_cloud() {
    // The model skips a beam for a chunk of particles whose bounding box its cone, grown by
    // the largest body radius and three lateral sigmas, cannot reach: the terms it drops are
    // below 1 %. So a particle weighed alone (its chunk's box is the particle, most beams
    // skipped) gets the weight it gets in a chunk spanning the room (no beam skipped), up to
    // those dropped terms. Particles on a 5 cm grid over the room, radii across the prior.
    // Measured: at most 0.0011 (wedge) and 0.0003 (exact) apart; 3.5 and 12.8 (wedge) with
    // the reach `radius_max - 3σ` or `radius_max · 3σ`.
    let readings = ring_readings([0.0, 0.0], 1.0, 1.0, 0.3);
    let (mut x, mut y, mut rad) = (vec![], vec![], vec![]);
    for i in 0..=80 {
        for j in 0..=80 {
            x.push(-2.0 + 0.05 * i as f32);
            y.push(-2.0 + 0.05 * j as f32);
            rad.push(0.15 + 0.1 * ((i * 7 + j * 3) % 11) as f32 / 10.0);
        }
    }
    for cone in [ConeModel::Wedge, ConeModel::Exact] {
        let m = model(cone);
        let zeros = vec![0.0; x.len()];
        let view = ParticleView {
            x: &x,
            y: &y,
            vx: &zeros,
            vy: &zeros,
            radius: &rad,
        };
        let mut together = vec![0.0; x.len()];
        m.likelihood(&readings.readings, &readings.labels, None)
            .unwrap()
            .add(view, &mut together);
        let worst = (0..x.len())
            .map(|k| {
                let alone = m
                    .log_likelihood(&readings.readings, &readings.labels, x[k], y[k], rad[k])
                    .unwrap();
                (alone - together[k]).abs()
            })
            .fold(0.0f32, f32::max);
        assert!(
            worst < 0.01,
            "{cone:?}: a particle alone differs by {worst}"
        );
    }
}

#[test]
fn a_readings_own_sigma_is_used_and_a_missing_or_unusable_one_falls_back_to_the_layout() {
    // Sensors whose noise model says 3 cm + 2 % of the range; hand-built readings carry no
    // sigma (0), so the layout's noise model scores them — the same as that sigma reported
    // with each reading. A reported sigma three times wider must change the scores; a NaN,
    // infinite or negative one is unusable and falls back to the layout's.
    let mut l = layout(1);
    for s in &mut l.sensors {
        s.cone.noise_abs = 0.03;
        s.cone.noise_rel = 0.02;
    }
    let m = RayModel::new(
        RayModelConfig {
            cone: ConeModel::Exact,
            range_sigma: 0.01,
            ..RayModelConfig::default()
        },
        &l,
    )
    .unwrap();
    let bare = ring_readings([0.0, 0.0], 1.0, 1.0, 0.3);
    let with = |sigma: &dyn Fn(&Reading) -> f32| -> Vec<Reading> {
        bare.readings
            .iter()
            .map(|r| Reading {
                sigma: sigma(r),
                ..*r
            })
            .collect()
    };
    let cone = l.sensors[0].cone;
    let points = [[1.0, 0.3], [1.05, 0.28], [0.93, 0.35]];
    let scores = |readings: &[Reading]| -> Vec<f32> {
        points
            .iter()
            .map(|p| {
                m.log_likelihood(readings, &bare.labels, p[0], p[1], 0.2)
                    .unwrap()
            })
            .collect()
    };
    let layout_noise = scores(&bare.readings);
    let close = |a: &[f32], b: &[f32]| a.iter().zip(b).all(|(a, b)| (a - b).abs() < 1e-4);
    assert!(close(
        &layout_noise,
        &scores(&with(&|r| cone.noise_sigma(r.distance)))
    ));
    let wide = scores(&with(&|r| 3.0 * cone.noise_sigma(r.distance)));
    // The off-centre points lose less against the centre under the wider sigma.
    let loss = |s: &[f32]| s[0] - s[1].max(s[2]);
    assert!(
        loss(&wide) < 0.5 * loss(&layout_noise),
        "wide {wide:?} against {layout_noise:?}"
    );
    for bad in [f32::NAN, f32::INFINITY, -0.5] {
        let got = scores(&with(&|_| bad));
        assert!(
            close(&layout_noise, &got),
            "sigma {bad}: {got:?} against {layout_noise:?}"
        );
    }
}

#[test]
fn the_human_centre_pushes_each_return_one_mid_prior_radius_along_its_floor_ray() {
    // One return 1 m along +x from (0, 0) and one 1 m down a ray tilted 37° below +y from
    // (1, -1), 0.8 m across the floor: with a prior of radii 0.1–0.3 m each floor point moves
    // 0.2 m further, to (1.2, 0) and (1, 0), averaged to (1.1, 0). Without a human return
    // there is no centre.
    let cfg = RayModelConfig {
        body: BodyPrior {
            radius_min: 0.1,
            radius_max: 0.3,
            ..BodyPrior::default()
        },
        ..RayModelConfig::default()
    };
    let m = RayModel::new(cfg, &layout(1)).unwrap();
    assert_eq!(m.config(), &cfg);
    let Frame {
        mut readings,
        mut labels,
    } = ring_readings([-5.0, -5.0], 1.0, 9.0, 9.0);
    assert!(labels.iter().all(|l| *l == Label::NoReturn));
    let ret = |origin: [f32; 3], direction: [f32; 3], distance: f32| Reading {
        distance,
        origin,
        direction,
        up: [0.0, 0.0, 1.0],
        point: [
            origin[0] + distance * direction[0],
            origin[1] + distance * direction[1],
            origin[2] + distance * direction[2],
        ],
        ..Reading::default()
    };
    readings[0] = ret([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], 1.0);
    labels[0] = Label::Human;
    let l = m.likelihood(&readings[..], &labels, None).unwrap();
    assert_eq!((l.humans(), l.human_centre()), (1, Some([1.2, 0.0])));
    // The same reading classed otherwise is no person return.
    labels[0] = Label::NoReturn;
    let l = m.likelihood(&readings, &labels, None).unwrap();
    assert_eq!((l.humans(), l.human_centre()), (0, None));
    readings[1] = ret([1.0, -1.0, 1.5], [0.0, 0.8, -0.6], 1.0);
    (labels[0], labels[1]) = (Label::Human, Label::Human);
    let l = m.likelihood(&readings, &labels, None).unwrap();
    assert_eq!(l.humans(), 2);
    let c = l.human_centre().unwrap();
    assert!(
        (c[0] - 1.1).abs() < 1e-5 && c[1].abs() < 1e-5,
        "centre {c:?}"
    );
}

#[test]
fn one_beams_log_likelihood_is_the_documented_mixture() {
    // One sensor at (0, 0, 1) looking along +x, 1 cm + 1 % range noise. Its beam scores a body
    // the model's cone would meet at range t with lateral margin m (both from
    // `expected_range`) by
    //   a `Human` return at d: ln((1 - ε) N(d; t, σ) e^(-max(m, 0)² / 2σl²) + ε / range),
    //   anything else at d:    ln(1 - hit · edge(m) · ramp(t)), edge(m) = 1 / (1 + e^(1.7 m / σm)),
    //                          ramp rising from 0 at t = d - σ to 1 at t = d - 3σ,
    // σ² = range_sigma² + the sensor's noise at d. Differences between particles must match
    // these formulas (the model's log-likelihood is defined up to a constant), for both cones.
    let mut cone = synthetic::cone();
    cone.noise_abs = 0.01;
    cone.noise_rel = 0.01;
    let l = SensorLayout {
        sensors: vec![SensorSpec {
            link: 2,
            ring: 0,
            cone,
        }],
    };
    let reading = |distance: f32, label: Label| (aimed([0.0, 0.0, 1.0], 0.0, distance), label);
    let mut particles = vec![];
    for i in 0..=24 {
        for j in -12..=12 {
            for r in [0.15, 0.25] {
                particles.push((0.4 + 0.075 * i as f32, 0.05 * j as f32, r));
            }
        }
    }
    for cone_model in [ConeModel::Wedge, ConeModel::Exact] {
        let cfg = RayModelConfig {
            cone: cone_model,
            ..RayModelConfig::default()
        };
        let m = RayModel::new(cfg, &l).unwrap();
        for (r, label) in [reading(1.2, Label::Human), reading(2.0, Label::NoReturn)] {
            let human = label == Label::Human;
            let sigma = cfg.range_sigma.hypot(cone.noise_sigma(r.distance));
            let formula = |x: f32, y: f32, rad: f32| -> f64 {
                let (t, miss) = m.expected_range(0, &r, x, y, rad).unwrap();
                let (t, miss, d, s) = (t as f64, miss as f64, r.distance as f64, sigma as f64);
                if human {
                    let eps = cfg.outlier_prob as f64;
                    let zr = (d - t) / s;
                    let zl = miss.max(0.0) / cfg.lateral_sigma as f64;
                    let gauss = (1.0 - eps) / (s * std::f64::consts::TAU.sqrt())
                        * (-0.5 * (zr * zr + zl * zl)).exp();
                    (gauss + eps / cone.max_range as f64).ln()
                } else {
                    let edge = 1.0 / (1.0 + (1.7 * miss / cfg.miss_sigma as f64).exp());
                    let ramp = ((d - s - t) / (2.0 * s)).clamp(0.0, 1.0);
                    (1.0 - cfg.hit_prob as f64 * edge * ramp).ln()
                }
            };
            let (x0, y0, r0) = (1.5, 0.0, 0.2);
            let base = m.log_likelihood(&[r], &[label], x0, y0, r0).unwrap() as f64;
            let base_formula = formula(x0, y0, r0);
            let (mut worst, mut lo, mut hi) = (0.0f64, 0.0f64, 0.0f64);
            for &(x, y, rad) in &particles {
                let got = m.log_likelihood(&[r], &[label], x, y, rad).unwrap() as f64 - base;
                let want = formula(x, y, rad) - base_formula;
                worst = worst.max((got - want).abs());
                (lo, hi) = (lo.min(want), hi.max(want));
            }
            // Measured: within 1.6e-6 over a spread of several nats (f32 and fast_math).
            assert!(hi - lo > 0.5, "{cone_model:?}, {label:?}: flat");
            assert!(worst < 1e-4, "{cone_model:?}, {label:?}: off by {worst}");
            // The gate statistic of a particle: its `Human` beams' Gaussian exponent
            // -(zr² + zl²)/2, 0 without a human return.
            let (x, y, rad) = (1.6, 0.1, 0.2);
            let (t, miss) = m.expected_range(0, &r, x, y, rad).unwrap();
            let want = if human {
                let zr = (r.distance - t) / sigma;
                let zl = miss.max(0.0) / cfg.lateral_sigma;
                -0.5 * (zr * zr + zl * zl)
            } else {
                0.0
            };
            let view = ParticleView {
                x: &[x],
                y: &[y],
                vx: &[0.0],
                vy: &[0.0],
                radius: &[rad],
            };
            let gate = m
                .likelihood(&[r], &[label], None)
                .unwrap()
                .add(view, &mut [0.0]);
            assert!(
                (gate - want).abs() <= 1e-4 * want.abs().max(1.0) && (want == 0.0) != human,
                "{cone_model:?}, {label:?}: gate {gate} against {want}"
            );
        }
    }
}

#[test]
fn exact_cone_ranges_match_the_capsule_cast_ray_by_ray() {
    // Sensors tilted down at the feet from 0.5 m and up at the head from 1.5 m, and one level
    // at the waist, 2,325 bodies each (radii 0.15-0.25 m) on a grid in front: the exact
    // model's range must be the nearest of its cone's nine rays cast at the capsule (height
    // 1.75 m, rounded below r and above 1.75 - r), and a body no ray meets must get a margin
    // of at least 0 and read the range at which the ray passing nearest it comes closest.
    // Measured: worst range errors 72 µm (feet), 8.2 µm (head), 6.8 µm (level), all f32
    // rounding. (Until 2026-12-20 the model took a rounded ray's radius where it entered the
    // full-radius cylinder: errors up to 96 mm at the feet and 77 mm at the head, and bodies
    // no ray met with margins down to -0.143 m.)
    let m = model(ConeModel::Exact);
    let cone = synthetic::cone();
    let cases = [(0.5f32, -25f32), (1.5, 20.0), (1.0, 0.0)];
    let mut errs: [Vec<f32>; 3] = Default::default();
    let mut deepest = [0.0f32; 3];
    let (mut approach, mut passed) = (0.0f32, 0);
    for (k, (z, elev)) in cases.into_iter().enumerate() {
        let reading = aimed([0.0, 0.0, z], elev, 2.0);
        let (dir, up) = (reading.direction, reading.up);
        for i in 0..=30 {
            for j in -12..=12 {
                for rad in [0.15f32, 0.2, 0.25] {
                    let (x, y) = (0.3 + 0.05 * i as f32, 0.04 * j as f32);
                    let (t, miss) = m.expected_range(0, &reading, x, y, rad).unwrap();
                    let truth = cone
                        .pattern(dir, up)
                        .filter_map(|d| {
                            let o = Vec3::from(reading.origin);
                            ray_vertical_capsule(o, Vec3::from(d), x, y, rad, 1.75 - rad, rad)
                        })
                        .fold(f32::INFINITY, f32::min);
                    if truth < f32::INFINITY {
                        errs[k].push((t - truth).abs());
                    } else {
                        deepest[k] = deepest[k].min(miss);
                        // No ray meets it: the range is where the ray passing nearest it in
                        // the floor plane comes closest (the ray's own parameter).
                        let (gap, along) = cone
                            .pattern(dir, up)
                            .map(|d| {
                                let a = d[0] * d[0] + d[1] * d[1];
                                let proj = d[0] * x + d[1] * y;
                                let perp = (x * x + y * y - proj * proj / a).max(0.0).sqrt();
                                (if proj > 0.0 { perp } else { x.hypot(y) }, proj / a)
                            })
                            .fold((f32::INFINITY, 0.0), |b, g| if g.0 < b.0 { g } else { b });
                        if k == 2 && gap < 1.0 {
                            approach = approach.max((t - along.max(0.0)).abs());
                            passed += 1;
                        }
                    }
                }
            }
        }
    }
    let q = |e: &mut Vec<f32>, p: f32| {
        e.sort_by(f32::total_cmp);
        e[((e.len() - 1) as f32 * p) as usize]
    };
    let [feet, head, level] = &mut errs;
    assert!(feet.len() > 1000 && head.len() > 500 && level.len() > 1500);
    for (name, e) in [("feet", feet), ("head", head), ("level", level)] {
        assert!(q(e, 1.0) < 3e-4, "{name}: worst {}", q(e, 1.0));
    }
    assert!(
        deepest.iter().all(|d| *d >= 0.0),
        "a body no ray meets at margins {deepest:?}"
    );
    // Measured: within 1.2e-7 m over the level sensor's bodies no ray meets.
    assert!(passed > 100, "{passed} bodies passed by every ray");
    assert!(
        approach < 1e-4,
        "level: closest approach off by {approach} m"
    );
    // A body behind the sensor, and one 3.5 m out under a cone tilted up 20° from 1.5 m,
    // whose lowest ray is above the 1.75 m head there: no ray can see either, so neither
    // range nor margin says anything.
    let look = |z: f32, elev: f32, x: f32| {
        let r = aimed([0.0, 0.0, z], elev, 2.0);
        m.expected_range(0, &r, x, 0.0, 0.2).unwrap()
    };
    assert_eq!(look(1.0, 0.0, -0.6), (f32::INFINITY, f32::INFINITY));
    assert_eq!(look(1.5, 20.0, 3.5), (f32::INFINITY, f32::INFINITY));
    assert!(
        look(1.5, 20.0, 1.0).1 < 0.0,
        "the same cone sees the body 1 m out"
    );
}

#[test]
fn the_wedge_is_the_nearest_of_the_floor_rays_within_its_half_angle() {
    // A level sensor at the waist looking along +x: the wedge model's range must be the
    // nearest hit, over every floor-plane direction within the cone's half angle, on the
    // body's circle (2,001 directions, f64), and a body no direction meets must get the
    // smallest floor distance from those rays to its circle as its margin. Tilted by 10°,
    // a body centred on the axis reads its floor range over cos 10°.
    let m = model(ConeModel::Wedge);
    let half = synthetic::cone().half_angle as f64;
    let reading = |elev: f32| aimed([0.0, 0.0, 1.0], elev, 2.0);
    let level = reading(0.0);
    let (mut worst_t, mut worst_m, mut hits, mut misses) = (0.0f64, 0.0f64, 0, 0);
    for i in 0..=36 {
        for j in -20..=20 {
            for rad in [0.15f32, 0.25] {
                let (x, y) = (0.2 + 0.05 * i as f64, 0.05 * j as f64);
                let (t, miss) = m
                    .expected_range(0, &level, x as f32, y as f32, rad)
                    .unwrap();
                let r = rad as f64;
                let (mut near, mut gap) = (f64::INFINITY, f64::INFINITY);
                for k in 0..=2000 {
                    let a = -half + 2.0 * half * k as f64 / 2000.0;
                    let (dx, dy) = (a.cos(), a.sin());
                    let along = x * dx + y * dy;
                    let perp2 = x * x + y * y - along * along;
                    if along > 0.0 && perp2 <= r * r {
                        near = near.min(along - (r * r - perp2).sqrt());
                    }
                    let dist = if along > 0.0 {
                        perp2.max(0.0).sqrt()
                    } else {
                        x.hypot(y)
                    };
                    gap = gap.min(dist - r);
                }
                if near < f64::INFINITY {
                    hits += 1;
                    worst_t = worst_t.max((t as f64 - near.max(0.0)).abs());
                } else {
                    misses += 1;
                    worst_m = worst_m.max((miss as f64 - gap).abs());
                }
            }
        }
    }
    // Measured: 1,326 bodies hit, 1,708 missed; the range within 2.4e-7 m of the rays', the
    // margin within 9.1e-8 m.
    assert!(hits > 1000 && misses > 1000, "{hits} hits, {misses} misses");
    assert!(worst_t < 1e-5, "range off by {worst_t} m");
    assert!(worst_m < 1e-5, "margin off by {worst_m} m");
    let tilted = reading(10.0);
    let (t, miss) = m.expected_range(0, &tilted, 1.2, 0.0, 0.2).unwrap();
    let want = 1.0 / 10f32.to_radians().cos();
    assert!(
        (t - want).abs() < 1e-4 && miss < 0.0,
        "tilted: {t} against {want}"
    );
}

#[test]
fn a_tilted_wedge_sees_the_capsule_at_the_band_its_cone_spans() {
    // A sensor at 1.2 m tilted up 25°, a body centred on its axis x m out: the cone spans the
    // heights zc ± along·sin(half) about its axis' height zc = 1.2 + x tan 25° (along = x /
    // cos 25°), and the wedge reads the capsule's radius at the height of that band nearest
    // its straight part [r, 1.75 - r]: full radius while the band reaches the straight part,
    // the head's profile above, nothing once the band clears the head. Range (x - radius) /
    // cos 25°.
    let m = model(ConeModel::Wedge);
    let (e, half) = (25f64.to_radians(), synthetic::cone().half_angle as f64);
    let reading = aimed([0.0, 0.0, 1.2], 25.0, 2.0);
    let (mut full, mut rounded, mut unseen) = (0, 0, 0);
    for i in 0..=60 {
        for rad in [0.15f64, 0.2, 0.25] {
            let x = 0.3 + 0.05 * i as f64;
            let along = x / e.cos();
            let (zc, slack) = (1.2 + x * e.tan(), along * half.sin());
            let z = zc.clamp(rad, 1.75 - rad).clamp(zc - slack, zc + slack);
            let dz = (z - (1.75 - rad)).max(rad - z).max(0.0);
            let r = if dz < rad {
                (rad * rad - dz * dz).sqrt()
            } else {
                0.0
            };
            let (t, _) = m
                .expected_range(0, &reading, x as f32, 0.0, rad as f32)
                .unwrap();
            if r > 0.0 {
                let want = (x - r) / e.cos();
                assert!(
                    (t as f64 - want).abs() < 1e-4,
                    "x {x} r {rad}: {t} against {want}"
                );
                if r < rad { rounded += 1 } else { full += 1 }
            } else {
                assert_eq!(t, f32::INFINITY, "x {x} r {rad}: the band clears the head");
                unseen += 1;
            }
        }
    }
    assert!(
        full > 5 && rounded > 5 && unseen > 5,
        "{full} {rounded} {unseen}"
    );
}
