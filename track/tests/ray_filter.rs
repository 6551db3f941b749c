//! The ray particle filter tracking a synthetic person from hand-built ring readings (classed
//! by the synthetic truth), and on the real env (classed by the robot's own [`Twin`], as the
//! pipeline runs it).

mod synthetic;

use insideout_env::{Action, Association, Env, EnvConfig, Room, Twin, TwinConfig};
use insideout_track::prelude::*;
use synthetic::{DT, layout, ring_at, ring_readings, rmse, walk};

/// The default twin of `cfg`'s robot.
fn twin(cfg: &EnvConfig) -> Twin {
    Twin::of_env(cfg, &TwinConfig::default()).unwrap()
}

#[test]
fn ray_pf_tracks_a_synthetic_person() {
    // A ring at the origin sees everything within ~2 m; the person walks the room.
    let path = walk(8, 1000, 1.0, 1.0);
    let mut f =
        RayParticleFilter::new(RayPfConfig::exact_cone(), Room::default(), &layout(1), 8).unwrap();
    let (mut errs, mut covered, mut n) = (vec![], 0, 0);
    for (k, p) in path.iter().enumerate() {
        let readings = ring_readings([0.0, 0.0], 1.0, p[0], p[1]);
        f.step(&readings.input(DT)).unwrap();
        let seen = readings.sees();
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
    // 0.029-0.066 m (exact cone) over seeds 21-28, too wide to guard anything. The readings
    // classed by the twin, as the pipeline runs it; scored on the frames where the person truly
    // gave a return. Measured pooled: exact cone 0.045 m with the truth in the 95% region
    // 99.1% of the time, continuous cone 0.083 m and 99.6% (each over 2,097 frames locked
    // with a return); fed the truth labels instead, 0.039 m and 99.0%, 0.080 m and 99.7%.
    for (name, rcfg, bound, cover_bound) in [
        ("exact", RayPfConfig::exact_cone(), 0.06, 0.95),
        ("continuous", RayPfConfig::continuous_cone(), 0.105, 0.97),
    ] {
        let (mut errs, mut covered) = (vec![], 0);
        let (twin, mut a) = (twin(&cfg), Association::default());
        for seed in 21..25 {
            let mut env = Env::new(cfg.clone()).unwrap();
            env.reset(Some(seed));
            let mut f =
                RayParticleFilter::new(rcfg.clone(), cfg.room, env.sensor_layout(), seed).unwrap();
            for _ in 0..600 {
                let s = env.step(&Action::Auto).unwrap();
                twin.associate(&s.observation, &mut a).unwrap();
                f.step(&FrameInput::readings(
                    cfg.physics.sensor_period,
                    &s.observation.readings,
                    &a.labels,
                ))
                .unwrap();
                let e = f.estimate();
                assert!(
                    e.is_finite() && e.mean[0].abs() <= 2.0 && e.mean[1].abs() <= 2.0,
                    "{name}, seed {seed}: {e:?}"
                );
                if f.is_locked() && s.info.human_returns() > 0 {
                    let t = [s.info.human.x, s.info.human.y];
                    errs.push((e.position(), t));
                    covered += f.contains95(t) as usize;
                }
            }
            assert!(f.is_locked(), "{name}, seed {seed}");
            // The env's person is 0.2 m in radius: the exact cone finds it (measured
            // 0.193-0.200 m on seeds 21-24 on the twin's classes, 0.191-0.204 on the truth's),
            // the continuous cone, which spreads each return over its cone, a smaller one
            // (0.158-0.169; 0.160-0.169).
            let (lo, hi) = if name == "exact" {
                (0.18, 0.22)
            } else {
                (0.14, 0.19)
            };
            let r = f.body_radius();
            assert!(r > lo && r < hi, "{name}, seed {seed}: body radius {r} m");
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
            f.step(&r.input(DT)).unwrap();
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
    assert!(readings.sees());
    for (threshold, equal) in [(1.0, true), (0.0, false)] {
        let mut cfg = RayPfConfig::exact_cone();
        cfg.cloud.ess_threshold = threshold;
        let mut f = RayParticleFilter::new(cfg, Room::default(), &layout(1), 8).unwrap();
        assert_eq!(f.step(&readings.input(DT)).unwrap(), Update::Reinitialised);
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

/// A ray filter on the synthetic ring, locked on a person standing at (1, 0.3) for 60 frames.
fn locked_at_rest(cfg: RayPfConfig) -> RayParticleFilter {
    let mut f = RayParticleFilter::new(cfg, Room::default(), &layout(1), 4).unwrap();
    let readings = ring_readings([0.0, 0.0], 1.0, 1.0, 0.3);
    for _ in 0..60 {
        f.step(&readings.input(DT)).unwrap();
    }
    assert!(f.is_locked());
    f
}

#[test]
fn the_ray_filters_motion_and_init_configs_reach_it() {
    // The config's motion model predicts the cloud through a dropout: after 20 frames with
    // no reading, a random turn with 4x the position noise spreads it wider (measured: trace
    // of the position covariance 1.69 against 0.287 m²), and the paper's constant-velocity
    // model differently again (0.567).
    let spread = |cfg: RayPfConfig| {
        let mut f = locked_at_rest(cfg);
        for _ in 0..20 {
            f.step(&FrameInput::readings(DT, &[], &[])).unwrap();
        }
        let c = f.estimate().position_cov();
        c[0][0] + c[1][1]
    };
    let base = spread(RayPfConfig::default());
    let mut noisy = RayPfConfig::default();
    if let MotionModel::RandomTurn(t) = &mut noisy.motion {
        t.pos_sigma *= 4.0;
    }
    let cv = RayPfConfig {
        motion: MotionModel::default(),
        ..RayPfConfig::default()
    };
    let (wide, straight) = (spread(noisy), spread(cv));
    assert!(wide > 3.0 * base, "{wide} against {base}");
    assert!(
        (straight - base).abs() > 0.1 * base,
        "{straight} against {base}"
    );
    // The config's init spread shapes the cloud the first human return re-initialises
    // (measured: 0.0046 m² from a spread of 0.05 m, 0.025 from 0.4).
    let first = |pos_sigma: f32| {
        let mut cfg = RayPfConfig::default();
        cfg.init.pos_sigma = pos_sigma;
        cfg.cloud.ess_threshold = 0.0;
        let mut f = RayParticleFilter::new(cfg, Room::default(), &layout(1), 4).unwrap();
        f.step(&ring_readings([0.0, 0.0], 1.0, 1.0, 0.3).input(DT))
            .unwrap();
        let c = f.estimate().position_cov();
        c[0][0] + c[1][1]
    };
    let (tight, loose) = (first(0.05), first(0.4));
    assert!(loose > 3.0 * tight, "{loose} against {tight}");
}

#[test]
fn a_jump_the_cloud_cannot_explain_re_initialises_the_ray_filter() {
    // Locked at (1, 0.3), the person is next seen at (-1.2, -0.8), 2.5 m away: the gate
    // (`gate.reinit_sigmas`, scaled by the frame's human returns) finds no particle that
    // explains the returns, sets the first frame aside and restarts the cloud around them
    // when the second confirms it (`gate.confirm_radius`), so the estimate after it is
    // already near the new place (measured 0.011 m). Without the gate the cloud would have
    // to crawl there: with `reinit_sigmas` unset it is still 2.48 m off after two frames.
    let run = |gated: bool| {
        let mut cfg = RayPfConfig::default();
        if !gated {
            cfg.gate.reinit_sigmas = None;
        }
        let mut f = locked_at_rest(cfg);
        let readings = ring_readings([0.0, 0.0], 1.0, -1.2, -0.8);
        let first = f.step(&readings.input(DT)).unwrap();
        let second = f.step(&readings.input(DT)).unwrap();
        let p = f.estimate().position();
        ([first, second], (p[0] + 1.2).hypot(p[1] + 0.8))
    };
    let (updates, gated) = run(true);
    let (_, ungated) = run(false);
    assert_eq!(updates, [Update::Rejected, Update::Reinitialised]);
    assert!(gated < 0.15, "gated: {gated} m off after the jump");
    assert!(ungated > 0.5, "ungated: {ungated} m off after the jump");
}

#[test]
fn the_gate_lets_a_walking_person_through() {
    // The gate restarts the cloud only on returns that no particle explains: over 600 env
    // frames of a person walking past the arm (reset seed 22), the readings classed by the
    // twin, it never fires once locked (measured: 0 restarts, as on the truth labels).
    let cfg = EnvConfig::default();
    let mut env = Env::new(cfg.clone()).unwrap();
    env.reset(Some(22));
    let mut f =
        RayParticleFilter::new(RayPfConfig::default(), cfg.room, env.sensor_layout(), 22).unwrap();
    let mut restarts = 0;
    let (twin, mut a) = (twin(&cfg), Association::default());
    for _ in 0..600 {
        let s = env.step(&Action::Auto).unwrap();
        let locked = f.is_locked();
        twin.associate(&s.observation, &mut a).unwrap();
        let u = f
            .step(&FrameInput::readings(
                cfg.physics.sensor_period,
                &s.observation.readings,
                &a.labels,
            ))
            .unwrap();
        restarts += (locked && u == Update::Reinitialised) as usize;
    }
    assert!(restarts <= 3, "{restarts} restarts while locked");
}

#[test]
fn the_gate_fires_where_the_returns_sit_past_reinit_sigmas_on_average() {
    // Two rings face a person of the prior's largest radius from either side, so no position
    // or radius explains every return coming `k` range sigmas short: the best particle's
    // returns sit about `k` sigmas off. The gate (`gate.reinit_sigmas` = 5, on the mean
    // squared deviation of the frame's human returns) must let k = 3 through and restart the
    // cloud at k = 7, whatever the number of returns. Counted: the frames that fail the gate
    // (set aside, or restarting the cloud once a second confirms them). Measured with 6
    // human returns: 0 in 20 frames at k = 3, 20 at k = 7.
    let radius = 0.25;
    let person = [1.0, 0.3];
    let frame = |short: f32| {
        let mut r = ring_at([0.0, 0.3], 1.0, 0.0, person[0], person[1], radius);
        r.extend(ring_at([2.0, 0.3], 1.0, 0.0, person[0], person[1], radius));
        for x in r.humans_mut() {
            x.distance -= short;
            for a in 0..3 {
                x.point[a] = x.origin[a] + x.distance * x.direction[a];
            }
        }
        r
    };
    let restarts = |k: f32| {
        let cfg = RayPfConfig::exact_cone();
        let sigma = cfg.model.range_sigma;
        let mut f = RayParticleFilter::new(cfg, Room::default(), &layout(2), 5).unwrap();
        for _ in 0..30 {
            f.step(&frame(0.0).input(DT)).unwrap();
        }
        let off = frame(k * sigma);
        let humans = off.humans();
        let n = (0..20)
            .filter(|_| {
                let u = f.step(&off.input(DT)).unwrap();
                matches!(u, Update::Reinitialised | Update::Rejected)
            })
            .count();
        (humans, n)
    };
    let (humans, through) = restarts(3.0);
    let (_, fired) = restarts(7.0);
    assert!(humans >= 3, "{humans} human returns");
    assert_eq!(through, 0, "k = 3 restarted {through} times in 20 frames");
    assert!(
        fired >= 15,
        "k = 7 restarted only {fired} times in 20 frames"
    );
}
