//! The ray particle filter tracking a synthetic person from hand-built ring readings, and on
//! the real env.

mod synthetic;

use insideout_env::{Action, Env, EnvConfig};
use insideout_track::prelude::*;
use rand::SeedableRng;
use rand::rngs::StdRng;
use synthetic::{DT, ring_readings, rmse, walk};

#[test]
fn ray_pf_tracks_a_synthetic_person() {
    // A ring at the origin sees everything within ~2 m; the person walks the room.
    let path = walk(8, 1000, 1.0, 1.0);
    let mut rng = StdRng::seed_from_u64(8);
    let mut f = RayParticleFilter::new(RayPfConfig::default(), &mut rng).unwrap();
    let (mut errs, mut covered, mut n) = (vec![], 0, 0);
    for (k, p) in path.iter().enumerate() {
        let readings = ring_readings([0.0, 0.0], 1.0, p[0], p[1]);
        f.step(DT, &readings, &mut rng).unwrap();
        let seen = readings.iter().any(|r| r.is_human());
        if k > 33 && seen {
            errs.push((f.estimate().position(), [p[0], p[1]]));
            covered += f.contains95([p[0], p[1]]) as usize;
            n += 1;
        }
    }
    let e = rmse(&errs);
    assert!(n > 300, "{n} frames with a human return");
    assert!(e < 0.1, "ray PF RMSE {e} m over {n} frames");
    assert!(
        covered as f32 / n as f32 > 0.6,
        "cover95 {}",
        covered as f32 / n as f32
    );
}

#[test]
fn ray_pf_on_the_env_is_finite_and_locks() {
    let cfg = EnvConfig::default();
    let exact = RayPfConfig::for_env(&cfg.human, &cfg.sensors);
    let wedge = RayPfConfig::continuous_cone_for_env(&cfg.human, &cfg.sensors);
    assert_eq!(wedge.model.rays_per_sensor, 0);
    // Bounds: measured 0.04-0.05 m (exact rays) and 0.07-0.09 m (continuous cone) over
    // whole episodes; a 600-frame stretch is noisier.
    for (name, rcfg, bound) in [("exact", exact, 0.12), ("continuous", wedge, 0.2)] {
        let mut env = Env::new(cfg.clone()).unwrap();
        env.reset(Some(21));
        let mut rng = StdRng::seed_from_u64(21);
        let mut f = RayParticleFilter::new(rcfg, &mut rng).unwrap();
        let mut errs = vec![];
        for _ in 0..600 {
            let s = env.step(&Action::Auto).unwrap();
            f.step(cfg.physics.sensor_period, &s.observation.readings, &mut rng)
                .unwrap();
            let e = f.estimate();
            assert!(
                e.is_finite() && e.mean[0].abs() <= 2.0 && e.mean[1].abs() <= 2.0,
                "{name}: {e:?}"
            );
            if f.is_locked() && s.observation.human_returns() > 0 {
                errs.push((e.position(), [s.info.human.x, s.info.human.y]));
            }
        }
        assert!(f.is_locked(), "{name}");
        let e = rmse(&errs);
        assert!(
            e < bound,
            "{name}: ray PF RMSE on env frames with returns {e} m"
        );
    }
}

#[test]
fn same_seed_same_ray_run() {
    let run = || {
        let path = walk(9, 100, 1.0, 1.0);
        let mut rng = StdRng::seed_from_u64(9);
        let mut f = RayParticleFilter::new(RayPfConfig::default(), &mut rng).unwrap();
        for p in &path {
            f.step(DT, &ring_readings([0.0, 0.0], 1.0, p[0], p[1]), &mut rng)
                .unwrap();
        }
        f.estimate()
    };
    assert_eq!(run(), run());
}
