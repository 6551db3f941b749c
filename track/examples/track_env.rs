//! Runs the three filters on the env's default scenario and prints their errors: the particle
//! and Kalman filters fed a simulated detector (truth plus Gaussian noise, only on frames with
//! at least one human return), the ray filter fed the raw readings.
//!
//! `cargo run --release -p insideout-track --example track_env -- [episodes] [steps] [det_sigma]`

use std::time::Instant;

use insideout_env::{Action, Env, EnvConfig};
use insideout_track::prelude::*;
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal};

#[derive(Default)]
struct Tally {
    input: (f64, usize),
    gap: (f64, usize),
    all: (f64, usize),
    cover: usize,
}

impl Tally {
    fn add(&mut self, e: &Estimate, truth: [f32; 2], has_input: bool, since: f32) {
        let d2 = ((e.mean[0] - truth[0]).powi(2) + (e.mean[1] - truth[1]).powi(2)) as f64;
        let bucket = if has_input {
            &mut self.input
        } else {
            &mut self.gap
        };
        if has_input || since <= 1.0 {
            bucket.0 += d2;
            bucket.1 += 1;
        }
        self.all.0 += d2;
        self.all.1 += 1;
        self.cover += e.contains95(truth) as usize;
    }

    fn line(&self, name: &str) {
        let r = |(s, n): (f64, usize)| (s / n.max(1) as f64).sqrt();
        println!(
            "{name:>8}: input {:.4}  gap<=1s {:.4}  all {:.4}  cover95 {:.3}",
            r(self.input),
            r(self.gap),
            r(self.all),
            self.cover as f64 / self.all.1.max(1) as f64
        );
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let episodes: u64 = args.get(1).map_or(Ok(4), |s| s.parse())?;
    let steps: usize = args.get(2).map_or(Ok(2000), |s| s.parse())?;
    let det_sigma: f32 = args.get(3).map_or(Ok(0.035), |s| s.parse())?;
    let cfg = EnvConfig::default();
    let dt = cfg.physics.sensor_period;
    let mut env = Env::new(cfg.clone())?;
    let noise = Normal::new(0.0, det_sigma)?;
    let (mut pf_t, mut kf_t, mut ray_t, mut det_t) = (
        Tally::default(),
        Tally::default(),
        Tally::default(),
        Tally::default(),
    );
    let (mut t_pf, mut t_kf, mut t_ray) = (0.0, 0.0, 0.0);
    let mut frames = 0usize;
    let mut seen = 0usize;
    for ep in 0..episodes {
        env.reset(Some(1000 + ep));
        let mut rng = StdRng::seed_from_u64(ep);
        let mut pf = ParticleFilter::new(PfConfig::for_human(&cfg.human), &mut rng)?;
        let mut kf = KalmanFilter::new(KfConfig::for_human(&cfg.human))?;
        let mut rcfg = RayPfConfig::for_env(&cfg.human, &cfg.sensors);
        // Quick what-ifs without recompiling: RAY_SIGMA, RAY_LAT, RAY_HIT, RAY_ACCEL, RAY_CV
        // (constant velocity instead of the random turn), RAY_POS (its position noise), RAY_WEDGE
        // (the floor-plane wedge instead of the exact cone rays), RAY_N (particles).
        let var = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f32>().ok());
        if let Some(v) = var("RAY_SIGMA") {
            rcfg.model.range_sigma_abs = v;
        }
        if let Some(v) = var("RAY_LAT") {
            rcfg.model.lateral_sigma = v;
        }
        if let Some(v) = var("RAY_HIT") {
            rcfg.model.hit_prob = v;
        }
        if let Some(v) = var("RAY_ACCEL") {
            rcfg.accel_sigma = v;
        }
        if let Some(v) = var("RAY_N") {
            rcfg.num_particles = v as usize;
        }
        if std::env::var("RAY_WEDGE").is_ok() {
            rcfg.model.rays_per_sensor = 0;
        }
        if std::env::var("RAY_CV").is_ok() {
            rcfg.random_turn = None;
        }
        if let (Some(v), Some(t)) = (var("RAY_POS"), rcfg.random_turn.as_mut()) {
            t.pos_sigma = v;
        }
        let mut ray = RayParticleFilter::new(rcfg, &mut rng)?;
        let mut since = f32::INFINITY;
        let mut started = false;
        for _ in 0..steps {
            let step = env.step(&Action::Auto)?;
            let h = step.info.human;
            let truth = [h.x, h.y];
            let has = step.observation.human_returns() > 0;
            let z = has.then(|| [h.x + noise.sample(&mut rng), h.y + noise.sample(&mut rng)]);
            let t0 = Instant::now();
            pf.step(dt, z, &mut rng)?;
            let t1 = Instant::now();
            kf.step(dt, z)?;
            let t2 = Instant::now();
            ray.step(dt, &step.observation.readings, &mut rng)?;
            let t3 = Instant::now();
            t_pf += (t1 - t0).as_secs_f64();
            t_kf += (t2 - t1).as_secs_f64();
            t_ray += (t3 - t2).as_secs_f64();
            since = if has { 0.0 } else { since + dt };
            started |= has;
            if started {
                frames += 1;
                seen += has as usize;
                pf_t.add(&pf.estimate(), truth, has, since);
                kf_t.add(&kf.estimate(), truth, has, since);
                ray_t.add(&ray.estimate(), truth, has, since);
                if let Some(z) = z {
                    let e = Estimate {
                        mean: [z[0], z[1], 0.0, 0.0],
                        cov: [[0.0; 4]; 4],
                    };
                    det_t.add(&e, truth, true, 0.0);
                }
            }
            if step.terminated || step.truncated {
                break;
            }
        }
        if std::env::var("VERBOSE").is_ok() {
            println!(
                "ep {ep}: pf {:?}\n  kf {:?}\n  ray {:?}",
                pf.stats(),
                kf.stats(),
                ray.stats()
            );
        }
    }
    println!(
        "frames {frames}, with input {:.3}",
        seen as f64 / frames.max(1) as f64
    );
    det_t.line("detector");
    pf_t.line("pf");
    kf_t.line("kf");
    ray_t.line("ray_pf");
    let per = |t: f64| 1e6 * t / frames.max(1) as f64;
    println!(
        "mean step: pf {:.1} us, kf {:.2} us, ray_pf {:.1} us",
        per(t_pf),
        per(t_kf),
        per(t_ray)
    );
    Ok(())
}
