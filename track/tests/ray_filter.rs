//! The ray particle filter tracking a synthetic person from hand-built ring readings, and on
//! the real env.

mod synthetic;

use insideout_env::{Action, Env, EnvConfig, Room};
use insideout_track::prelude::*;
use synthetic::{DT, layout, ring_readings, rmse, walk};

#[test]
fn ray_pf_tracks_a_synthetic_person() {
    // A ring at the origin sees everything within ~2 m; the person walks the room.
    let path = walk(8, 1000, 1.0, 1.0);
    let mut f =
        RayParticleFilter::new(RayPfConfig::exact_cone(), Room::default(), &layout(1), 8).unwrap();
    let (mut errs, mut covered, mut n) = (vec![], 0, 0);
    for (k, p) in path.iter().enumerate() {
        let readings = ring_readings([0.0, 0.0], 1.0, p[0], p[1]);
        f.step(&FrameInput::readings(DT, &readings)).unwrap();
        let seen = readings.iter().any(|r| r.is_human());
        if k > 33 && seen {
            errs.push((f.estimate().position(), [p[0], p[1]]));
            covered += f.contains95([p[0], p[1]]) as usize;
            n += 1;
        }
    }
    let e = rmse(&errs);
    let cover = covered as f32 / n as f32;
    // Measured: 0.050 m, the 95% region holding the truth on every frame.
    assert!(n > 900, "{n} frames with a human return");
    assert!(e < 0.065, "ray PF RMSE {e} m over {n} frames");
    assert!(cover > 0.95, "cover95 {cover}");
}

#[test]
fn ray_pf_on_the_env_is_finite_and_locks() {
    let cfg = EnvConfig::default();
    // Four stretches of 600 frames (reset seeds 21-24), pooled: one stretch alone ranges
    // 0.029-0.066 m (exact cone) over seeds 21-28, too wide to guard anything. Measured pooled:
    // exact cone 0.046 m with the truth in the 95% region 97.6% of the time, continuous cone
    // 0.080 m and 99.8% (each over 2,096 frames locked with a return).
    for (name, rcfg, bound, cover_bound) in [
        ("exact", RayPfConfig::exact_cone(), 0.06, 0.95),
        ("continuous", RayPfConfig::continuous_cone(), 0.105, 0.97),
    ] {
        let (mut errs, mut covered) = (vec![], 0);
        for seed in 21..25 {
            let mut env = Env::new(cfg.clone()).unwrap();
            env.reset(Some(seed));
            let mut f =
                RayParticleFilter::new(rcfg.clone(), cfg.room, env.sensor_layout(), seed).unwrap();
            for _ in 0..600 {
                let s = env.step(&Action::Auto).unwrap();
                f.step(&FrameInput::readings(
                    cfg.physics.sensor_period,
                    &s.observation.readings,
                ))
                .unwrap();
                let e = f.estimate();
                assert!(
                    e.is_finite() && e.mean[0].abs() <= 2.0 && e.mean[1].abs() <= 2.0,
                    "{name}, seed {seed}: {e:?}"
                );
                if f.is_locked() && s.observation.human_returns() > 0 {
                    let t = [s.info.human.x, s.info.human.y];
                    errs.push((e.position(), t));
                    covered += f.contains95(t) as usize;
                }
            }
            assert!(f.is_locked(), "{name}, seed {seed}");
        }
        let e = rmse(&errs);
        let cover = covered as f32 / errs.len() as f32;
        println!("{name}: rmse {e}, cover {cover} over {} frames", errs.len());
        assert!(cover > cover_bound, "{name}: cover95 {cover}");
        assert!(
            e < bound,
            "{name}: ray PF RMSE on env frames with returns {e} m"
        );
    }
}

#[test]
fn same_seed_same_ray_run() {
    let run = |seed| {
        let path = walk(9, 100, 1.0, 1.0);
        let mut f =
            RayParticleFilter::new(RayPfConfig::default(), Room::default(), &layout(1), seed)
                .unwrap();
        for p in &path {
            let r = ring_readings([0.0, 0.0], 1.0, p[0], p[1]);
            f.step(&FrameInput::readings(DT, &r)).unwrap();
        }
        (f.estimate(), f.body_radius())
    };
    assert_eq!(run(9), run(9));
    assert_ne!(run(9), run(10));
}

#[test]
fn a_refined_restart_resamples_below_the_ess_threshold_only() {
    // The first human return re-initialises the ray filter around the coarse anchor, then
    // weighs the new cloud by the same frame. An ESS threshold of 1 resamples whenever the
    // weights are uneven (equal weights after), 0 never (the frame's uneven weights stay).
    let readings = ring_readings([0.0, 0.0], 1.0, 1.0, 0.5);
    assert!(readings.iter().any(|r| r.is_human()));
    for (threshold, equal) in [(1.0, true), (0.0, false)] {
        let mut cfg = RayPfConfig::exact_cone();
        cfg.cloud.ess_threshold = threshold;
        let mut f = RayParticleFilter::new(cfg, Room::default(), &layout(1), 8).unwrap();
        assert_eq!(
            f.step(&FrameInput::readings(DT, &readings)).unwrap(),
            Update::Reinitialised
        );
        let w = f.weights();
        let lo = w.iter().fold(f32::INFINITY, |a, &b| a.min(b));
        let hi = w.iter().fold(0.0f32, |a, &b| a.max(b));
        assert_eq!(
            lo == hi,
            equal,
            "threshold {threshold}: weights in [{lo}, {hi}]"
        );
    }
}
