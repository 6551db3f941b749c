//! The position filters on synthetic tracks (no physics): a random-turn walker seen through
//! Gaussian measurement noise in 3 frames of 4.

mod synthetic;

use insideout_env::{Room, WalkStats};
use insideout_track::prelude::*;
use insideout_track::{ConstantVelocity, RandomTurn};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use synthetic::{DT, noisy, rmse, walk};

/// Per-axis detector noise: 2-D RMS 5 cm.
const SIGMA: f32 = 0.035;

/// Filters tuned to this world's known, independent 3.5 cm noise and the 1 m/s, 1 rad/√s
/// walker (the defaults are wider: for the env detector's larger, frame-to-frame correlated
/// errors and for any adult's gait).
fn pf_cfg(scheme: Resampling) -> PfConfig {
    let mut c = PfConfig {
        meas_sigma: 0.05,
        motion: MotionModel::ConstantVelocity(ConstantVelocity {
            accel_sigma: 0.7,
            damping_tau: Some(2.0),
        }),
        ..PfConfig::default()
    };
    c.cloud.resampling = scheme;
    c.init.pos_sigma = 0.1;
    c
}

fn kf_cfg() -> KfConfig {
    let mut c = KfConfig {
        meas_sigma: 0.05,
        motion: ConstantVelocity {
            accel_sigma: 0.7,
            damping_tau: Some(2.0),
        },
        ..KfConfig::default()
    };
    c.init.pos_sigma = 0.1;
    c
}

fn det(z: Option<[f32; 2]>) -> FrameInput<'static> {
    FrameInput::detection(DT, z)
}

/// Runs PF and KF over a walk; returns (raw, pf, kf) RMSE on frames with input.
fn run_walk(seed: u64, scheme: Resampling) -> (f32, f32, f32) {
    let path = walk(seed, 3000, 1.0, 1.0);
    let mut rng = StdRng::seed_from_u64(seed + 100);
    let mut pf = ParticleFilter::new(pf_cfg(scheme), Room::default(), seed).unwrap();
    let mut kf = KalmanFilter::new(kf_cfg(), Room::default()).unwrap();
    let (mut raw, mut pe, mut ke) = (vec![], vec![], vec![]);
    for (k, p) in path.iter().enumerate() {
        let seen = rng.random::<f32>() < 0.75;
        let z = seen.then(|| noisy(*p, SIGMA, &mut rng));
        pf.step(&det(z)).unwrap();
        kf.step(&det(z)).unwrap();
        // Skip the first second while the filters lock on.
        if let (Some(z), true) = (z, k > 33) {
            let t = [p[0], p[1]];
            raw.push((z, t));
            pe.push((pf.estimate().position(), t));
            ke.push((kf.estimate().position(), t));
        }
    }
    (rmse(&raw), rmse(&pe), rmse(&ke))
}

#[test]
fn pf_and_kf_rmse_well_below_measurement_noise() {
    for seed in [1, 2] {
        let (raw, pf, kf) = run_walk(seed, Resampling::Systematic);
        assert!((raw - 0.05).abs() < 0.005, "raw noise {raw}");
        assert!(pf < 0.7 * raw, "seed {seed}: pf {pf} vs raw {raw}");
        assert!(kf < 0.8 * raw, "seed {seed}: kf {kf} vs raw {raw}");
    }
}

#[test]
fn every_resampling_scheme_tracks() {
    for scheme in [
        Resampling::Stratified,
        Resampling::Residual,
        Resampling::Multinomial,
    ] {
        let (raw, pf, _) = run_walk(3, scheme);
        assert!(pf < 0.75 * raw, "{scheme:?}: pf {pf} vs raw {raw}");
    }
}

#[test]
fn gap_keeps_predicting_along_the_velocity() {
    // Straight line at (0.8, 0.3) m/s from (-1.5, 0.6) for 2 s (clear of the keep-out disc),
    // then a 0.6 s gap.
    let v = [0.8f32, 0.3];
    let mut rng = StdRng::seed_from_u64(4);
    let mut pf = ParticleFilter::new(pf_cfg(Resampling::Systematic), Room::default(), 4).unwrap();
    let mut kf = KalmanFilter::new(kf_cfg(), Room::default()).unwrap();
    let truth = |k: usize| {
        [
            -1.5 + v[0] * DT * k as f32,
            0.6 + v[1] * DT * k as f32,
            v[0],
            v[1],
        ]
    };
    for k in 0..67 {
        let z = noisy(truth(k), SIGMA, &mut rng);
        pf.step(&det(Some(z))).unwrap();
        kf.step(&det(Some(z))).unwrap();
    }
    let start = pf.estimate().position();
    for _ in 67..87 {
        pf.step(&det(None)).unwrap();
        kf.step(&det(None)).unwrap();
    }
    let t = truth(86);
    // Tuned for a turning walker (q = 0.5 m²/s³), the filters' velocity after 2 s of 5 cm
    // measurements is uncertain by ~0.25 m/s, i.e. ~0.15 m after 0.6 s, and damping
    // (tau = 2 s) coasts ~0.07 m short on a straight line: hence 0.25 m.
    for (name, e) in [("pf", pf.estimate()), ("kf", kf.estimate())] {
        let err = (e.mean[0] - t[0]).hypot(e.mean[1] - t[1]);
        assert!(err < 0.25, "{name}: {err} m after the gap, {e:?}");
        let vel = e.velocity();
        assert!(vel[0] > 0.35 && vel[1] > 0.05, "{name}: velocity {vel:?}");
    }
    let moved = pf.estimate().position()[0] - start[0];
    assert!(moved > 0.25, "the PF coasted only {moved} m in x");
}

#[test]
fn measurement_at_infinity_or_far_outside_is_rejected() {
    let mut pf = ParticleFilter::new(PfConfig::default(), Room::default(), 5).unwrap();
    let mut kf = KalmanFilter::new(KfConfig::default(), Room::default()).unwrap();
    pf.step(&det(Some([1.0, 1.0]))).unwrap();
    kf.step(&det(Some([1.0, 1.0]))).unwrap();
    for z in [
        [f32::INFINITY, 0.0],
        [f32::NAN, 1.0],
        [40.0, 0.0],
        [2.6, 0.0],
    ] {
        assert_eq!(pf.step(&det(Some(z))).unwrap(), Update::Rejected, "{z:?}");
        assert_eq!(kf.step(&det(Some(z))).unwrap(), Update::Rejected, "{z:?}");
    }
    // 0.4 m outside the square is within the 0.5 m margin: accepted (a detector may err),
    // once a second detection confirms the jump from the track at (1, 1) (the first one is
    // set aside by the gate's confirmation, `gate.confirm_radius`).
    assert_eq!(pf.step(&det(Some([2.4, 0.0]))).unwrap(), Update::Rejected);
    assert_eq!(
        pf.step(&det(Some([2.4, 0.0]))).unwrap(),
        Update::Reinitialised
    );
    assert_eq!(pf.stats().rejected, 5);
    assert_eq!(kf.stats().rejected, 4);
    let e = kf.estimate();
    assert!(e.is_finite() && (e.mean[0] - 1.0).abs() < 0.1, "{e:?}");
    assert!(pf.step(&det(None).clone()).is_ok());
    assert!(
        pf.step(&FrameInput::detection(f32::NAN, None)).is_err(),
        "a NaN time step is an error"
    );
}

#[test]
fn long_run_without_input_stays_finite_inside_with_growing_uncertainty() {
    let mut pf = ParticleFilter::new(PfConfig::default(), Room::default(), 6).unwrap();
    let mut kf = KalmanFilter::new(KfConfig::default(), Room::default()).unwrap();
    for k in 0..30 {
        let z = [1.5 + 0.03 * k as f32, 1.5];
        pf.step(&det(Some(z))).unwrap();
        kf.step(&det(Some(z))).unwrap();
    }
    let trace = |e: &Estimate| e.cov[0][0] + e.cov[1][1];
    let mut traces = vec![];
    for k in 0..3000 {
        pf.step(&det(None)).unwrap();
        kf.step(&det(None)).unwrap();
        if k == 33 || k == 333 || k == 2999 {
            traces.push((trace(&pf.estimate()), trace(&kf.estimate())));
        }
        for e in [pf.estimate(), kf.estimate()] {
            assert!(e.is_finite(), "step {k}: {e:?}");
            assert!(
                e.mean[0].abs() <= 2.0 && e.mean[1].abs() <= 2.0,
                "step {k}: {e:?}"
            );
        }
    }
    assert!(
        traces[0].0 < traces[1].0 && traces[0].1 < traces[1].1,
        "{traces:?}"
    );
    // After 90 s the cloud fills the room: the variance of a uniform 4 m square is 2.67 m²
    // for x and y together; the disc removes a little from the middle (+0.01).
    assert!((2.4..2.9).contains(&traces[2].0), "{traces:?}");
    assert!(pf.particles().x.iter().all(|x| x.abs() <= 2.0));
}

#[test]
fn random_turn_tracks_and_covers_the_gaps() {
    // The synthetic walker is the random-turn walk at 1 m/s and 1 rad/√s; seen 1 s, then
    // blind 1 s, repeatedly. The random-turn PF, told this walker's law (the env's default
    // walk statistics, position noise 0.1 m/√s), must track as well as constant velocity and
    // its 95% region must hold the truth in the gaps about as often as it claims.
    let (mut cv_e, mut rt_e, mut covered, mut n) = (vec![], vec![], 0, 0);
    for seed in 20..24 {
        let path = walk(seed, 2000, 1.0, 1.0);
        let mut rng = StdRng::seed_from_u64(seed);
        let base = pf_cfg(Resampling::Systematic);
        let rt_cfg = PfConfig {
            motion: MotionModel::RandomTurn(RandomTurn {
                walk: WalkStats::default(),
                pos_sigma: 0.1,
            }),
            ..base.clone()
        };
        let mut cv = ParticleFilter::new(base, Room::default(), seed).unwrap();
        let mut rt = ParticleFilter::new(rt_cfg, Room::default(), seed + 50).unwrap();
        for (k, p) in path.iter().enumerate() {
            let seen = (k / 33) % 2 == 0;
            let z = seen.then(|| noisy(*p, SIGMA, &mut rng));
            cv.step(&det(z)).unwrap();
            rt.step(&det(z)).unwrap();
            if !seen && k > 66 {
                let t = [p[0], p[1]];
                cv_e.push((cv.estimate().position(), t));
                rt_e.push((rt.estimate().position(), t));
                covered += rt.contains95(t) as usize;
                n += 1;
            }
        }
    }
    let (cv, rt) = (rmse(&cv_e), rmse(&rt_e));
    let cover = covered as f32 / n as f32;
    assert!(
        rt < 1.05 * cv,
        "gap RMSE: random turn {rt} m, constant velocity {cv} m"
    );
    assert!(
        (0.9..=0.995).contains(&cover),
        "random-turn cover95 in gaps {cover}"
    );
}

#[test]
fn stats_count_every_outcome_the_steps_return() {
    // Always resample (threshold 1) or never (0): the counts must follow the returned
    // outcomes one for one, resampling included.
    for (threshold, resamples) in [(1.0f32, true), (0.0, false)] {
        let mut cfg = PfConfig::default();
        cfg.cloud.ess_threshold = threshold;
        let mut pf = ParticleFilter::new(cfg, Room::default(), 3).unwrap();
        let mut want = FilterStats::default();
        let inputs = (0..30).map(|k| match k % 6 {
            5 => det(None),
            4 if k > 10 => det(Some([f32::NAN, 0.0])),
            _ => det(Some([1.0 + 0.01 * k as f32, 0.5])),
        });
        for input in inputs {
            match pf.step(&input).unwrap() {
                Update::Predicted => want.predicted += 1,
                Update::Rejected => want.rejected += 1,
                Update::Reinitialised => want.reinitialised += 1,
                Update::Corrected { resampled } => {
                    want.corrected += 1;
                    want.resampled += resampled as u64;
                }
            }
        }
        assert_eq!(pf.stats(), want);
        assert!(want.corrected >= 15 && want.predicted == 5 && want.rejected == 3);
        assert_eq!(want.resampled == want.corrected, resamples, "{want:?}");
        assert_eq!(want.resampled == 0, !resamples, "{want:?}");
    }
}

#[test]
fn a_filter_given_the_cells_fixtures_keeps_every_particle_out_of_them() {
    use insideout_env::{Body, CellMap, CellShape, Footprints};
    let cell = CellMap {
        shapes: vec![
            CellShape::FLOOR,
            CellShape::Plane {
                normal: [-1.0, 0.0, 0.0],
                offset: -1.2,
            },
            CellShape::Box {
                center: [0.0, -1.3, 0.375],
                half_extents: [0.6, 0.3, 0.375],
                yaw: 0.0,
            },
        ],
    };
    let fixtures = Footprints::new(&cell, &Body::default());
    let inside = |f: &ParticleFilter| {
        let p = f.particles();
        (0..p.x.len())
            .filter(|&i| !fixtures.contains([p.x[i], p.y[i]]))
            .count()
    };
    let free = ParticleFilter::new(pf_cfg(Resampling::Systematic), Room::default(), 3).unwrap();
    // Without them, the uniform prior puts about a fifth of the cloud behind the wall or in
    // the table; with them, none, before and after a walk of detections and gaps beside both.
    assert!(inside(&free) > free.particles().x.len() / 10);
    let mut f = free.with_fixtures(fixtures.clone());
    assert_eq!(inside(&f), 0);
    for k in 0..300 {
        let z = (k % 50 < 30).then_some([0.9, -0.7 + 0.002 * k as f32]);
        f.step(&det(z)).unwrap();
        assert_eq!(inside(&f), 0, "step {k}");
    }
}
