//! Faults in the sensing chain, end to end: sensors that drop out for seconds, all 48 sensors
//! seeing nothing, a stuck sensor, and ten times the range noise. Every tracker keeps a finite
//! estimate inside the workspace; where the faults remove information, its reported
//! uncertainty grows.

use insideout::env::prelude::*;
use insideout::env::{HumanConfig, Label};
use insideout::learn::CircleFitConfig;
use insideout::learn::circle_fit::pushed_out_mean;
use insideout::track::prelude::*;
use rand::SeedableRng;
use rand::rngs::StdRng;

/// What one tracker reports on one frame.
#[derive(Clone, Copy, Debug)]
struct Out {
    pos: [f32; 2],
    /// Trace of the position covariance (m²).
    var: f32,
}

struct Trackers {
    pf: ParticleFilter,
    kf: KalmanFilter,
    ray: RayParticleFilter,
    rng: StdRng,
}

impl Trackers {
    fn new(cfg: &EnvConfig) -> Trackers {
        let mut rng = StdRng::seed_from_u64(9);
        Trackers {
            pf: ParticleFilter::new(PfConfig::for_human(&cfg.human), &mut rng).unwrap(),
            kf: KalmanFilter::new(KfConfig::for_human(&cfg.human)).unwrap(),
            ray: RayParticleFilter::new(RayPfConfig::for_env(&cfg.human, &cfg.sensors), &mut rng)
                .unwrap(),
            rng,
        }
    }

    fn step(&mut self, dt: f32, obs: &Observation, fit: &CircleFitConfig) -> [Out; 3] {
        let z = pushed_out_mean(obs, fit);
        self.pf.step(dt, z, &mut self.rng).unwrap();
        self.kf.step(dt, z).unwrap();
        self.ray.step(dt, &obs.readings, &mut self.rng).unwrap();
        let out = |e: Estimate| {
            let c = e.position_cov();
            Out {
                pos: e.position(),
                var: c[0][0] + c[1][1],
            }
        };
        [
            out(self.pf.estimate()),
            out(self.kf.estimate()),
            out(self.ray.estimate()),
        ]
    }
}

const NAMES: [&str; 3] = ["pf", "kf", "ray_pf"];

fn assert_sane(o: &[Out; 3], h: &HumanConfig, what: &str) {
    for (t, name) in o.iter().zip(NAMES) {
        assert!(
            t.pos.iter().all(|v| v.is_finite()) && t.var.is_finite(),
            "{what}: {} not finite: {t:?}",
            name
        );
        let m = h.workspace_half + 1e-3;
        assert!(
            t.pos[0].abs() <= m && t.pos[1].abs() <= m,
            "{what}: {} left the workspace: {t:?}",
            name
        );
    }
}

/// Runs one episode, applying `fault` to the observation of frames in `window` (steps).
/// Returns per-frame outputs and truths.
fn run(
    cfg: &EnvConfig,
    steps: usize,
    window: std::ops::Range<usize>,
    fault: &dyn Fn(&mut Observation),
) -> (Vec<[Out; 3]>, Vec<[f32; 2]>) {
    let mut env = Env::new(cfg.clone()).unwrap();
    env.reset(Some(21));
    let fit = CircleFitConfig::for_human(&cfg.human);
    let mut tr = Trackers::new(cfg);
    let dt = cfg.physics.sensor_period;
    let (mut outs, mut truths) = (Vec::new(), Vec::new());
    let mut step = Step::default();
    for i in 0..steps {
        env.step_into(&Action::Auto, &mut step).unwrap();
        let mut obs = step.observation.clone();
        if window.contains(&i) {
            fault(&mut obs);
        }
        let o = tr.step(dt, &obs, &fit);
        assert_sane(&o, &cfg.human, &format!("frame {i}"));
        outs.push(o);
        truths.push([step.info.human.x, step.info.human.y]);
    }
    (outs, truths)
}

fn mean_var(outs: &[[Out; 3]], k: usize) -> f32 {
    outs.iter().map(|o| o[k].var).sum::<f32>() / outs.len() as f32
}

#[test]
fn dropout_for_seconds_grows_uncertainty() {
    let cfg = EnvConfig::default();
    // 4 s of every sensor reporting a dropout (no evidence at all), starting at 6 s.
    let (outs, _) = run(&cfg, 400, 200..333, &|o| {
        for r in &mut o.readings {
            r.label = Label::Dropout;
            r.distance = 2.0;
        }
    });
    for (k, name) in NAMES.iter().enumerate() {
        let before = mean_var(&outs[150..200], k);
        let late = mean_var(&outs[300..333], k);
        assert!(
            late > 4.0 * before,
            "{}: variance {before} before vs {late} late in the dropout",
            name
        );
    }
}

#[test]
fn all_sensors_seeing_nothing_keeps_trackers_in_the_room() {
    let cfg = EnvConfig::default();
    let (outs, _) = run(&cfg, 400, 200..333, &|o| {
        for r in &mut o.readings {
            r.label = Label::NoReturn;
            r.distance = 2.0;
        }
    });
    // The detector-fed filters have no input: their uncertainty grows. The ray filter learns the
    // person is beyond every sensor's reach, which still leaves far more room than one detection.
    for (k, name) in NAMES.iter().enumerate() {
        let before = mean_var(&outs[150..200], k);
        let late = mean_var(&outs[300..333], k);
        assert!(
            late > 2.0 * before,
            "{}: variance {before} before vs {late} late",
            name
        );
    }
}

#[test]
fn a_stuck_sensor_does_not_derail_the_trackers() {
    let cfg = EnvConfig::default();
    let clean = run(&cfg, 300, 0..0, &|_| {});
    // Sensor 5 reports a constant 0.8 m "human" return for the whole episode.
    let stuck = run(&cfg, 300, 0..300, &|o| {
        let r = &mut o.readings[5];
        r.distance = 0.8;
        r.label = Label::Human;
        for k in 0..3 {
            r.point[k] = r.origin[k] + 0.8 * r.direction[k];
        }
    });
    let rmse = |(outs, truths): &(Vec<[Out; 3]>, Vec<[f32; 2]>), k: usize| {
        let n = outs.len() as f32;
        (outs
            .iter()
            .zip(truths)
            .map(|(o, t)| (o[k].pos[0] - t[0]).powi(2) + (o[k].pos[1] - t[1]).powi(2))
            .sum::<f32>()
            / n)
            .sqrt()
    };
    for (k, name) in NAMES.iter().enumerate() {
        let (c, s) = (rmse(&clean, k), rmse(&stuck, k));
        assert!(
            s.is_finite() && s < 1.5,
            "{}: RMSE {s} with a stuck sensor (clean {c})",
            name
        );
    }
}

#[test]
fn ten_times_the_noise_stays_finite_and_bounded() {
    let mut cfg = EnvConfig::default();
    cfg.sensors.noise_abs *= 10.0;
    cfg.sensors.noise_rel *= 10.0;
    let (outs, truths) = run(&cfg, 300, 0..0, &|_| {});
    for (k, name) in NAMES.iter().enumerate() {
        let n = outs.len() as f32;
        let rmse = (outs
            .iter()
            .zip(&truths)
            .map(|(o, t)| (o[k].pos[0] - t[0]).powi(2) + (o[k].pos[1] - t[1]).powi(2))
            .sum::<f32>()
            / n)
            .sqrt();
        assert!(rmse < 1.0, "{}: RMSE {rmse} m at 10x noise", name);
    }
}
