//! The position filters on synthetic tracks (no physics): a random-turn walker seen through
//! Gaussian measurement noise in 3 frames of 4.

mod synthetic;

use insideout_track::prelude::*;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use synthetic::{DT, noisy, rmse, walk};

/// Per-axis detector noise: 2-D RMS 5 cm.
const SIGMA: f32 = 0.035;

/// Runs PF and KF over a walk; returns (raw, pf, kf) RMSE on frames with input.
fn run_walk(seed: u64, scheme: Resampling) -> (f32, f32, f32) {
    let path = walk(seed, 3000, 1.0, 1.0);
    let mut rng = StdRng::seed_from_u64(seed + 100);
    // Filters tuned to this world's known, independent 3.5 cm noise (the defaults are wider,
    // for the env detector's larger and frame-to-frame correlated errors).
    let cfg = PfConfig {
        resampling: scheme,
        meas_sigma: 0.05,
        accel_sigma: 0.7,
        ..PfConfig::default()
    };
    let mut pf = ParticleFilter::new(cfg, &mut rng).unwrap();
    let mut kf = KalmanFilter::new(KfConfig {
        meas_sigma: 0.05,
        accel_sigma: 0.7,
        ..KfConfig::default()
    })
    .unwrap();
    let (mut raw, mut pe, mut ke) = (vec![], vec![], vec![]);
    for (k, p) in path.iter().enumerate() {
        let seen = rng.random::<f32>() < 0.75;
        let z = seen.then(|| noisy(*p, SIGMA, &mut rng));
        pf.step(DT, z, &mut rng).unwrap();
        kf.step(DT, z).unwrap();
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
    // Configured for this test's 3.5 cm noise and q = 0.5 m²/s³, as the tolerances below
    // assume (the defaults are wider, for the env detector).
    let pf_cfg = PfConfig {
        meas_sigma: 0.05,
        accel_sigma: 0.7,
        ..PfConfig::default()
    };
    let mut pf = ParticleFilter::new(pf_cfg, &mut rng).unwrap();
    let mut kf = KalmanFilter::new(KfConfig {
        meas_sigma: 0.05,
        accel_sigma: 0.7,
        ..KfConfig::default()
    })
    .unwrap();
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
        pf.step(DT, Some(z), &mut rng).unwrap();
        kf.step(DT, Some(z)).unwrap();
    }
    let start = pf.estimate().position();
    for _ in 67..87 {
        pf.step(DT, None, &mut rng).unwrap();
        kf.step(DT, None).unwrap();
    }
    let t = truth(86);
    // Tuned for a turning walker (q = 0.5 m²/s³), the filters' velocity after 2 s of 5 cm
    // measurements is uncertain by ~0.25 m/s, i.e. ~0.15 m after 0.6 s, and damping
    // (tau = 2 s) coasts ~0.07 m short on a straight line: hence 0.25 m.
    for (name, e, tol, vmin) in [
        ("pf", pf.estimate(), 0.25, 0.35),
        ("kf", kf.estimate(), 0.25, 0.35),
    ] {
        let err = (e.mean[0] - t[0]).hypot(e.mean[1] - t[1]);
        assert!(err < tol, "{name}: {err} m after the gap, {e:?}");
        let vel = e.velocity();
        assert!(vel[0] > vmin && vel[1] > 0.05, "{name}: velocity {vel:?}");
    }
    let moved = pf.estimate().position()[0] - start[0];
    assert!(moved > 0.25, "the PF coasted only {moved} m in x");
}

#[test]
fn measurement_at_infinity_or_far_outside_is_rejected() {
    let mut rng = StdRng::seed_from_u64(5);
    let mut pf = ParticleFilter::new(PfConfig::default(), &mut rng).unwrap();
    let mut kf = KalmanFilter::new(KfConfig::default()).unwrap();
    pf.step(DT, Some([1.0, 1.0]), &mut rng).unwrap();
    kf.step(DT, Some([1.0, 1.0])).unwrap();
    for z in [[f32::INFINITY, 0.0], [f32::NAN, 1.0], [40.0, 0.0]] {
        assert_eq!(pf.step(DT, Some(z), &mut rng).unwrap(), Update::Rejected);
        assert_eq!(kf.step(DT, Some(z)).unwrap(), Update::Rejected);
    }
    assert_eq!(pf.stats().rejected, 3);
    assert_eq!(kf.stats().rejected, 3);
    let e = pf.estimate();
    assert!(e.is_finite() && (e.mean[0] - 1.0).abs() < 0.1, "{e:?}");
    assert!(pf.step(f32::NAN, None, &mut rng).is_err());
}

#[test]
fn long_run_without_input_stays_finite_inside_with_growing_uncertainty() {
    let mut rng = StdRng::seed_from_u64(6);
    let mut pf = ParticleFilter::new(PfConfig::default(), &mut rng).unwrap();
    let mut kf = KalmanFilter::new(KfConfig::default()).unwrap();
    for k in 0..30 {
        let z = [1.5 + 0.03 * k as f32, 1.5];
        pf.step(DT, Some(z), &mut rng).unwrap();
        kf.step(DT, Some(z)).unwrap();
    }
    let trace = |e: &Estimate| e.cov[0][0] + e.cov[1][1];
    let mut traces = vec![];
    for k in 0..3000 {
        pf.step(DT, None, &mut rng).unwrap();
        kf.step(DT, None).unwrap();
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
    // After 90 s the cloud fills the room: about the variance of a uniform 4 m square (2.67 m²
    // for x and y together, less the disc).
    assert!(traces[2].0 > 1.5, "{traces:?}");
    assert!(pf.particles().x.iter().all(|x| x.abs() <= 2.0));
}

#[test]
fn random_turn_tracks_and_covers_the_gaps() {
    // The synthetic walker is the random-turn walk at 1 m/s and 1 rad/√s; seen 1 s, then
    // blind 1 s, repeatedly. The random-turn PF must track as well as constant velocity and
    // its 95% region must hold the truth in the gaps about as often as it claims.
    let (mut cv_e, mut rt_e, mut covered, mut n) = (vec![], vec![], 0, 0);
    for seed in 20..24 {
        let path = walk(seed, 2000, 1.0, 1.0);
        let mut rng = StdRng::seed_from_u64(seed);
        let base = PfConfig {
            meas_sigma: 0.05,
            accel_sigma: 0.7,
            ..PfConfig::default()
        };
        let rt_cfg = PfConfig {
            random_turn: Some(RandomTurn::default()),
            ..base.clone()
        };
        let mut cv = ParticleFilter::new(base, &mut rng).unwrap();
        let mut rt = ParticleFilter::new(rt_cfg, &mut rng).unwrap();
        for (k, p) in path.iter().enumerate() {
            let seen = (k / 33) % 2 == 0;
            let z = seen.then(|| noisy(*p, SIGMA, &mut rng));
            cv.step(DT, z, &mut rng).unwrap();
            rt.step(DT, z, &mut rng).unwrap();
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
        (0.85..=0.995).contains(&cover),
        "random-turn cover95 in gaps {cover}"
    );
}
