//! Runs the four trackers on the env and prints their errors and 95% coverage: the particle
//! and Kalman filters fed a simulated detector (only on frames with at least one human
//! return, by the truth labels), the ray filters (exact cone, continuous cone) fed the raw
//! readings classed by the robot's own [`Twin`] (default cell map; `ORACLE_LABELS=1` hands
//! them the simulator's truth labels instead). The trackers
//! run on their own defaults — a person in a fenced cell — whatever person the env simulates,
//! unless `MATCHED=1` grants them the simulator's person.
//!
//! ```sh
//! cargo run --release -p insideout-track --example track_env -- [episodes] [steps] [detector]
//! ```
//!
//! `detector`: a number is white Gaussian noise of that standard deviation per axis (m);
//! `paper` (the default) imitates the paper run's learned detector: per-axis error by the
//! number of human returns (0.120, 0.078, 0.064, 0.054, 0.050, 0.042 m for 1, 2, …, ≥ 6: the
//! README's RMSE by returns over √2), correlated from frame to frame (AR(1) with correlation
//! time `DET_TAU`, default 0.1 s: on the default scene it reproduces the paper run's ratio of
//! the particle filter's error to the detector's, 0.88 against 0.86, and its coverage, 96%
//! against 95.5%; 0.03 s gave 0.66 and 99%, 0.3 s 1.0 and 93%), and a radial bias toward the
//! robot of `radius − 0.2` m (a detector that assumes the paper's 0.2 m body places a bigger
//! person too near).
//!
//! Episodes reset with seeds `SEED0 + e` (default 1000: validation seeds, disjoint from the
//! paper's held-out episodes, reset seeds 86..100). The simulated person:
//! `HUMAN_BODY_RADIUS`, `HUMAN_WALK_SPEED_MEAN`, `HUMAN_WALK_SPEED_STD`,
//! `HUMAN_WALK_SPEED_MIN`, `HUMAN_WALK_SPEED_MAX`, `HUMAN_WALK_TURN_SIGMA`, `HUMAN_BODY_HEIGHT`. What-ifs without
//! recompiling: `CV_ACCEL`, `CV_TAU` (PF and KF), `MEAS_SIGMA`, `RT_TURN`, `RT_SPEED_MEAN`,
//! `RT_SPEED_STD`, `RT_SPEED_MIN`, `RT_SPEED_MAX`, `RT_POS` / `RT_POS_EXACT` (ray filters'
//! walk), `RAY_JITTER`, `RAY_SPREAD`, `RAY_RMIN`, `RAY_RMAX`, `RAY_HEIGHT` (both ray filters), `RAY_MISS`, `RAY_MISS_EXACT`, `RAY_SIGMA`, `RAY_LAT`, `RAY_HIT`, `RAY_N` (continuous cone model),
//! `RAY_SIGMA_EXACT`, `RAY_LAT_EXACT` (exact cone model), `TRACKERS=pf,kf` (run only those),
//! `VERBOSE=1` (per-episode outcome counts). Multizone rangers: `MZ_PER_RING=n` puts `n` 8×8
//! VL53L5CX-like parts on each of the three rings (the env stepping at their 68 ms frame);
//! `RAY_ZONE_BUDGET`, `RAY_ZONE_BUDGET_EXACT` set the ray models' zone budget.

use std::time::Instant;

use insideout_env::{Action, Association, Env, EnvConfig, Twin, TwinConfig};
use insideout_track::prelude::*;
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};

#[derive(Default)]
struct Tally {
    input: (f64, usize),
    gap: (f64, usize),
    all: (f64, usize),
    cover: usize,
    seconds: f64,
}

impl Tally {
    fn add(&mut self, e: &Estimate, truth: [f32; 2], has_input: bool, since: f32) {
        let d2 = ((e.mean[0] - truth[0]).powi(2) + (e.mean[1] - truth[1]).powi(2)) as f64;
        if has_input {
            self.input.0 += d2;
            self.input.1 += 1;
        } else if since <= 1.0 {
            self.gap.0 += d2;
            self.gap.1 += 1;
        }
        self.all.0 += d2;
        self.all.1 += 1;
        self.cover += e.contains95(truth) as usize;
    }

    fn line(&self, name: &str, extra: &str) {
        let r = |(s, n): (f64, usize)| (s / n.max(1) as f64).sqrt();
        println!(
            "{name:>10}: input {:.4}  gap<=1s {:.4}  all {:.4}  cover95 {:.3}  {:.1} us/step{extra}",
            r(self.input),
            r(self.gap),
            r(self.all),
            self.cover as f64 / self.all.1.max(1) as f64,
            1e6 * self.seconds / self.all.1.max(1) as f64,
        );
    }
}

/// The imitation of the paper run's detector (see the module doc).
struct PaperDetector {
    u: [f32; 2],
    rho: f32,
    bias: f32,
}

impl PaperDetector {
    fn sample(&mut self, truth: [f32; 2], returns: usize, rng: &mut StdRng) -> [f32; 2] {
        const SIGMA: [f32; 6] = [0.120, 0.078, 0.064, 0.054, 0.050, 0.042];
        let s = SIGMA[returns.clamp(1, 6) - 1];
        let k = (1.0 - self.rho * self.rho).sqrt();
        for u in &mut self.u {
            let n: f32 = StandardNormal.sample(rng);
            *u = self.rho * *u + k * n;
        }
        let r = truth[0].hypot(truth[1]).max(1e-6);
        [
            truth[0] + s * self.u[0] - self.bias * truth[0] / r,
            truth[1] + s * self.u[1] - self.bias * truth[1] / r,
        ]
    }
}

fn var(k: &str) -> Option<f32> {
    std::env::var(k).ok().and_then(|v| v.parse::<f32>().ok())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let episodes: u64 = args.get(1).map_or(Ok(4), |s| s.parse())?;
    let steps: usize = args.get(2).map_or(Ok(2000), |s| s.parse())?;
    let detector = args.get(3).map_or("paper", |s| s.as_str());
    let white: Option<f32> = if detector == "paper" {
        None
    } else {
        Some(detector.parse()?)
    };
    let seed0 = var("SEED0").map_or(1000, |v| v as u64);
    let mut cfg = EnvConfig::default();
    if let Some(n) = var("MZ_PER_RING") {
        cfg.sensors.kind = insideout_env::SensorKind::Multizone;
        cfg.sensors.sensors_per_ring = n as usize;
        cfg.physics.sensor_period = 0.068;
    }
    let h = &mut cfg.human;
    if let Some(v) = var("HUMAN_BODY_RADIUS") {
        h.body.radius = v;
    }
    if let Some(v) = var("HUMAN_BODY_HEIGHT") {
        h.body.height = v;
    }
    if let Some(v) = var("HUMAN_WALK_SPEED_MEAN") {
        h.walk.speed_mean = v;
    }
    if let Some(v) = var("HUMAN_WALK_SPEED_STD") {
        h.walk.speed_std = v;
    }
    if let Some(v) = var("HUMAN_WALK_SPEED_MIN") {
        h.walk.speed_min = v;
    }
    if let Some(v) = var("HUMAN_WALK_SPEED_MAX") {
        h.walk.speed_max = v;
    }
    if let Some(v) = var("HUMAN_WALK_TURN_SIGMA") {
        h.walk.turn_sigma = v;
    }
    let matched = std::env::var("MATCHED").is_ok();
    let oracle_labels = std::env::var("ORACLE_LABELS").is_ok();
    let twin = Twin::of_env(&cfg, &TwinConfig::default())?;
    let mut assoc = Association::default();
    let dt = cfg.physics.sensor_period;
    let mut env = Env::new(cfg.clone())?;
    println!(
        "person: radius {} m, speed {} ± {} in [{}, {}] m/s, turn {} rad/√s; detector {detector}; \
         seeds {seed0}..{}; {}; {}",
        cfg.human.body.radius,
        cfg.human.walk.speed_mean,
        cfg.human.walk.speed_std,
        cfg.human.walk.speed_min,
        cfg.human.walk.speed_max,
        cfg.human.walk.turn_sigma,
        seed0 + episodes,
        if matched {
            "matched priors"
        } else {
            "default priors"
        },
        if oracle_labels {
            "truth labels"
        } else {
            "twin classes"
        }
    );

    // The trackers' configs: their defaults (or matched), then the what-ifs.
    let mut pf_cfg = PfConfig::default();
    let mut kf_cfg = KfConfig::default();
    let mut exact_cfg = RayPfConfig::exact_cone();
    let mut wedge_cfg = RayPfConfig::continuous_cone();
    if matched {
        pf_cfg = pf_cfg.matched(&cfg.human);
        kf_cfg = kf_cfg.matched(&cfg.human);
        exact_cfg = exact_cfg.matched(&cfg.human);
        wedge_cfg = wedge_cfg.matched(&cfg.human);
    }
    if let Some(v) = var("MEAS_SIGMA") {
        pf_cfg.meas_sigma = v;
        kf_cfg.meas_sigma = v;
    }
    if let MotionModel::ConstantVelocity(m) = &mut pf_cfg.motion {
        if let Some(v) = var("CV_ACCEL") {
            m.accel_sigma = v;
            kf_cfg.motion.accel_sigma = v;
        }
        if let Some(v) = var("CV_TAU") {
            m.damping_tau = (v > 0.0).then_some(v);
            kf_cfg.motion.damping_tau = (v > 0.0).then_some(v);
        }
    }
    for (c, pos) in [(&mut exact_cfg, "RT_POS_EXACT"), (&mut wedge_cfg, "RT_POS")] {
        if let MotionModel::RandomTurn(t) = &mut c.motion {
            let w = &mut t.walk;
            for (k, f) in [
                ("RT_TURN", &mut w.turn_sigma),
                ("RT_SPEED_MEAN", &mut w.speed_mean),
                ("RT_SPEED_STD", &mut w.speed_std),
                ("RT_SPEED_MIN", &mut w.speed_min),
                ("RT_SPEED_MAX", &mut w.speed_max),
                (pos, &mut t.pos_sigma),
            ] {
                if let Some(v) = var(k) {
                    *f = v;
                }
            }
        }
        if let Some(v) = var("RAY_JITTER") {
            c.model.body.radius_jitter = v;
        }
        if let Some(v) = var("RAY_SPREAD") {
            c.model.body.radius_spread_min = v;
        }
        if let Some(v) = var(if pos == "RT_POS" {
            "RAY_MISS"
        } else {
            "RAY_MISS_EXACT"
        }) {
            c.model.miss_sigma = v;
        }
        if let Some(v) = var("RAY_HEIGHT") {
            c.model.body.height = v;
        }
        if let Some(v) = var("RAY_RMIN") {
            c.model.body.radius_min = v;
        }
        if let Some(v) = var("RAY_RMAX") {
            c.model.body.radius_max = v;
        }
    }
    if let Some(v) = var("RAY_ZONE_BUDGET") {
        wedge_cfg.model.zone_budget = v;
    }
    if let Some(v) = var("RAY_ZONE_BUDGET_EXACT") {
        exact_cfg.model.zone_budget = v;
    }
    if let Some(v) = var("RAY_SIGMA_EXACT") {
        exact_cfg.model.range_sigma = v;
    }
    if let Some(v) = var("RAY_LAT_EXACT") {
        exact_cfg.model.lateral_sigma = v;
    }
    if let Some(v) = var("RAY_SIGMA") {
        wedge_cfg.model.range_sigma = v;
    }
    if let Some(v) = var("RAY_LAT") {
        wedge_cfg.model.lateral_sigma = v;
    }
    if let Some(v) = var("RAY_HIT") {
        wedge_cfg.model.hit_prob = v;
    }
    if let Some(v) = var("RAY_N") {
        wedge_cfg.cloud.num_particles = v as usize;
    }

    let names = ["pf", "kf", "ray_exact", "ray_wedge"];
    let only = std::env::var("TRACKERS").unwrap_or_default();
    let mut tallies: Vec<Tally> = names.iter().map(|_| Tally::default()).collect();
    let mut det_t = Tally::default();
    let (mut frames, mut seen) = (0usize, 0usize);
    let mut radius = [(0.0f64, 0usize); 2];
    for ep in 0..episodes {
        let seed = seed0 + ep;
        env.reset(Some(seed));
        let room = cfg.room;
        let layout = env.sensor_layout().clone();
        let mut exact = RayParticleFilter::new(exact_cfg.clone(), room, &layout, seed)?;
        let mut wedge = RayParticleFilter::new(wedge_cfg.clone(), room, &layout, seed + 1)?;
        let mut pf = ParticleFilter::new(pf_cfg.clone(), room, seed + 2)?;
        let mut kf = KalmanFilter::new(kf_cfg.clone(), room)?;
        let mut rng = StdRng::seed_from_u64(seed);
        let mut det = PaperDetector {
            u: [0.0; 2],
            rho: (-dt / var("DET_TAU").unwrap_or(0.1)).exp(),
            bias: cfg.human.body.radius - 0.2,
        };
        let mut since = f32::INFINITY;
        let mut started = false;
        for _ in 0..steps {
            let step = env.step(&Action::Auto)?;
            let hp = step.info.human;
            let truth = [hp.x, hp.y];
            let returns = step.info.human_returns();
            let has = returns > 0;
            let z = has.then(|| match white {
                Some(s) => {
                    let (a, b): (f32, f32) = (
                        StandardNormal.sample(&mut rng),
                        StandardNormal.sample(&mut rng),
                    );
                    [hp.x + s * a, hp.y + s * b]
                }
                None => det.sample(truth, returns, &mut rng),
            });
            let labels = if oracle_labels {
                &step.info.labels
            } else {
                twin.associate(&step.observation, &mut assoc)?;
                &assoc.labels
            };
            let frame = FrameInput {
                dt,
                detection: z,
                readings: &step.observation.readings,
                labels,
            };
            // One loop over the trait: every tracker gets the same frame.
            let trackers: [&mut dyn Tracker; 4] = [&mut pf, &mut kf, &mut exact, &mut wedge];
            since = if has { 0.0 } else { since + dt };
            started |= has;
            for ((t, tally), name) in trackers.into_iter().zip(&mut tallies).zip(names) {
                if !only.is_empty() && !only.split(',').any(|o| o == name) {
                    continue;
                }
                let t0 = Instant::now();
                t.step(&frame)?;
                tally.seconds += t0.elapsed().as_secs_f64();
                if started {
                    tally.add(&t.estimate(), truth, has, since);
                }
            }
            if started {
                frames += 1;
                seen += has as usize;
                if let Some(z) = z {
                    let e = Estimate {
                        mean: [z[0], z[1], 0.0, 0.0],
                        cov: [[0.0; 4]; 4],
                    };
                    det_t.add(&e, truth, true, 0.0);
                }
                if has {
                    for (acc, f) in radius.iter_mut().zip([&exact, &wedge]) {
                        acc.0 += f.body_radius() as f64;
                        acc.1 += 1;
                    }
                }
            }
            if step.terminated || step.truncated {
                break;
            }
        }
        if std::env::var("VERBOSE").is_ok() {
            println!(
                "ep {ep}: pf {:?}\n  kf {:?}\n  exact {:?} radius {:.3}\n  wedge {:?} radius {:.3}",
                pf.stats(),
                kf.stats(),
                exact.stats(),
                exact.body_radius(),
                wedge.stats(),
                wedge.body_radius()
            );
        }
    }
    println!(
        "frames {frames}, with input {:.3}",
        seen as f64 / frames.max(1) as f64
    );
    det_t.line("detector", "");
    for (k, (name, t)) in names.iter().zip(&tallies).enumerate() {
        let extra = if k >= 2 {
            let (s, n) = radius[k - 2];
            format!("  radius {:.3}", s / n.max(1) as f64)
        } else {
            String::new()
        };
        t.line(name, &extra);
    }
    Ok(())
}
