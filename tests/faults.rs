//! Faults in the sensing chain, end to end, with the robot's sensor monitor, its twin (the
//! association) and the default detector (the residual network, trained once on a small clean dataset) feeding the paper's
//! trackers, as in the pipeline: every sensor dropping
//! out for 4 s, all 48 seeing nothing, a stuck sensor, and ten times the range noise. Every
//! tracker keeps a finite estimate inside the room; where a fault removes information its
//! reported uncertainty grows; where it corrupts information the error stays within a stated
//! factor of the clean run's (measured: a stuck sensor costs 1–6 % with the monitor, 300 %
//! without it; ten times the noise 1–39 % given the truth labels, 2.3–2.9× through the twin,
//! whose foreground margin grows with the noise).

use std::sync::OnceLock;

use insideout::data::Dataset;
use insideout::env::prelude::*;
use insideout::env::{Association, Room, SensorMonitor, Status};
use insideout::learn::{
    CircleFitConfig, Classed, Detector, DetectorKind, SplitConfig, TrainConfig,
};
use insideout::paper::association::oracle_label;
use insideout::track::{
    FrameInput, KalmanFilter, KfConfig, ParticleFilter, PfConfig, RayParticleFilter, RayPfConfig,
    Tracker,
};

const NAMES: [&str; 3] = ["pf", "kf", "ray_pf"];

/// The default detector, trained once for every test of this file.
fn detector() -> &'static Detector {
    static DET: OnceLock<Detector> = OnceLock::new();
    DET.get_or_init(|| {
        let mut cfg = EnvConfig::default();
        cfg.episode.max_steps = 300;
        let data = Dataset::generate(&cfg, 20, 500, 2, |_, _| {}).unwrap();
        let s = data.split(&SplitConfig::default()).unwrap();
        let tc = TrainConfig {
            epochs: 30,
            batch_size: 64,
            ..TrainConfig::default()
        };
        let fit = CircleFitConfig::default();
        let twin = twin(&cfg);
        let (lt, lv) = (
            s.train.associate(&twin).unwrap(),
            s.val.associate(&twin).unwrap(),
        );
        let train = Classed::new(&s.train, &lt).unwrap();
        let val = Classed::new(&s.val, &lv).unwrap();
        Detector::train(DetectorKind::BEST, &fit, train, val, &tc, 1).unwrap()
    })
}

/// The robot's own association for `cfg`'s arm and sensors.
fn twin(cfg: &EnvConfig) -> Twin {
    Twin::of_env(cfg, &TwinConfig::default()).unwrap()
}

/// What one tracker reports on one frame.
#[derive(Clone, Copy, Debug)]
struct Out {
    pos: [f32; 2],
    /// Trace of the position covariance (m²).
    var: f32,
}

/// Runs one episode of `steps` frames, applying `fault` to the observation of frames in
/// `window`. Returns per-frame outputs and truths.
fn run(
    cfg: &EnvConfig,
    steps: usize,
    window: std::ops::Range<usize>,
    fault: &dyn Fn(&mut Observation),
) -> (Vec<[Out; 3]>, Vec<[f32; 2]>) {
    run_with(cfg, steps, window, fault, false)
}

/// [`run`], the readings classed by the simulator's truth labels instead of the twin when
/// `oracle_labels` (a reading the monitor turned into a dropout stays one).
fn run_with(
    cfg: &EnvConfig,
    steps: usize,
    window: std::ops::Range<usize>,
    fault: &dyn Fn(&mut Observation),
    oracle_labels: bool,
) -> (Vec<[Out; 3]>, Vec<[f32; 2]>) {
    let mut env = Env::new(cfg.clone()).unwrap();
    env.reset(Some(21));
    let room = cfg.room;
    let layout = env.sensor_layout().clone();
    let mut trackers: Vec<Box<dyn Tracker>> = vec![
        Box::new(ParticleFilter::new(PfConfig::default(), room, 9).unwrap()),
        Box::new(KalmanFilter::new(KfConfig::default(), room).unwrap()),
        Box::new(
            RayParticleFilter::new(RayPfConfig::continuous_cone(), room, &layout, 10).unwrap(),
        ),
    ];
    let mut monitor = SensorMonitor::new(&layout);
    let twin = twin(cfg);
    let mut assoc = Association::default();
    let dt = cfg.physics.sensor_period;
    let (mut outs, mut truths) = (Vec::new(), Vec::new());
    let mut step = Step::default();
    for i in 0..steps {
        env.step_into(&Action::Auto, &mut step).unwrap();
        let mut obs = step.observation.clone();
        if window.contains(&i) {
            fault(&mut obs);
        }
        monitor.check(&mut obs);
        twin.associate(&obs, &mut assoc).unwrap();
        if oracle_labels {
            for ((l, t), r) in assoc
                .labels
                .iter_mut()
                .zip(&step.info.labels)
                .zip(&obs.readings)
            {
                *l = oracle_label(*t, r.status);
            }
        }
        let input = FrameInput {
            dt,
            detection: detector().predict(&obs, &assoc.labels),
            readings: &obs.readings,
            labels: &assoc.labels,
        };
        let o: [Out; 3] = std::array::from_fn(|k| {
            trackers[k].step(&input).unwrap();
            let e = trackers[k].estimate();
            let c = e.position_cov();
            Out {
                pos: e.position(),
                var: c[0][0] + c[1][1],
            }
        });
        assert_sane(&o, &room, &format!("frame {i}"));
        outs.push(o);
        truths.push([step.info.human.x, step.info.human.y]);
    }
    (outs, truths)
}

fn assert_sane(o: &[Out; 3], room: &Room, what: &str) {
    for (t, name) in o.iter().zip(NAMES) {
        assert!(
            t.pos.iter().all(|v| v.is_finite()) && t.var.is_finite(),
            "{what}: {name} not finite: {t:?}"
        );
        let m = room.half + 1e-3;
        assert!(
            t.pos[0].abs() <= m && t.pos[1].abs() <= m,
            "{what}: {name} left the room: {t:?}"
        );
    }
}

fn mean_var(outs: &[[Out; 3]], k: usize) -> f32 {
    outs.iter().map(|o| o[k].var).sum::<f32>() / outs.len() as f32
}

/// RMSE of tracker `k` over the frames from `from` on (m).
fn rmse((outs, truths): &(Vec<[Out; 3]>, Vec<[f32; 2]>), k: usize, from: usize) -> f32 {
    let sq: f32 = outs[from..]
        .iter()
        .zip(&truths[from..])
        .map(|(o, t)| (o[k].pos[0] - t[0]).powi(2) + (o[k].pos[1] - t[1]).powi(2))
        .sum();
    (sq / (outs.len() - from) as f32).sqrt()
}

#[test]
fn dropout_for_seconds_grows_uncertainty() {
    let cfg = EnvConfig::default();
    // 4 s of every sensor reporting a dropout (no evidence at all), starting at 6 s.
    let (outs, _) = run(&cfg, 400, 200..333, &|o| {
        for r in &mut o.readings {
            r.status = Status::Dropout;
            r.distance = 2.0;
        }
    });
    for (k, name) in NAMES.iter().enumerate() {
        let before = mean_var(&outs[150..200], k);
        let late = mean_var(&outs[300..333], k);
        assert!(
            late > 4.0 * before,
            "{name}: variance {before} before vs {late} late in the dropout"
        );
    }
}

#[test]
fn all_sensors_seeing_nothing_keeps_trackers_in_the_room() {
    let cfg = EnvConfig::default();
    let (outs, _) = run(&cfg, 400, 200..333, &|o| {
        for r in &mut o.readings {
            r.status = Status::NoTarget;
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
            "{name}: variance {before} before vs {late} late"
        );
    }
}

#[test]
fn a_stuck_sensor_costs_at_most_a_quarter_more_than_the_clean_error() {
    let cfg = EnvConfig::default();
    let clean = run(&cfg, 600, 0..0, &|_| {});
    // Sensor 5 reports a constant, valid 0.8 m return for the whole episode (in front of any
    // background: the twin alone would class it as the person).
    let stuck = run(&cfg, 600, 0..600, &|o| {
        let r = &mut o.readings[5];
        r.distance = 0.8;
        r.status = Status::Valid;
        for k in 0..3 {
            r.point[k] = r.origin[k] + 0.8 * r.direction[k];
        }
    });
    for (k, name) in NAMES.iter().enumerate() {
        let (c, s) = (rmse(&clean, k, 30), rmse(&stuck, k, 30));
        assert!(
            s.is_finite() && s < 1.25 * c,
            "{name}: RMSE {s} m with a stuck sensor, clean {c} m"
        );
    }
}

#[test]
fn ten_times_the_noise_costs_at_most_twice_the_clean_error_given_the_labels() {
    // The estimators alone: the readings classed by the truth, so that only the range noise
    // reaches them.
    let cfg = EnvConfig::default();
    let clean = run_with(&cfg, 600, 0..0, &|_| {}, true);
    let mut noisy_cfg = cfg.clone();
    noisy_cfg.sensors.noise_abs *= 10.0;
    noisy_cfg.sensors.noise_rel *= 10.0;
    let noisy = run_with(&noisy_cfg, 600, 0..0, &|_| {}, true);
    for (k, name) in NAMES.iter().enumerate() {
        let (c, n) = (rmse(&clean, k, 30), rmse(&noisy, k, 30));
        assert!(
            n.is_finite() && n < 2.0 * c,
            "{name}: RMSE {n} m at 10x noise, clean {c} m"
        );
    }
}

#[test]
fn ten_times_the_noise_blinds_the_twin_near_the_floor_but_the_trackers_stay_bounded() {
    // With the twin, ten times the noise widens its foreground margin tenfold (3 sigma at
    // 1.5 m is 0.8 m): returns near the background become indistinguishable from it, and the
    // detector-fed filters lose most of their input. Measured (seed 21, 600 frames): pf 0.254
    // -> 0.579 m (2.3x), kf 0.237 -> 0.578 (2.4x), ray_pf 0.213 -> 0.623 (2.9x). Bounded,
    // finite, in the room; the bound leaves room for the trained detector's CPU dependence.
    let cfg = EnvConfig::default();
    let clean = run(&cfg, 600, 0..0, &|_| {});
    let mut noisy_cfg = cfg.clone();
    noisy_cfg.sensors.noise_abs *= 10.0;
    noisy_cfg.sensors.noise_rel *= 10.0;
    let noisy = run(&noisy_cfg, 600, 0..0, &|_| {});
    for (k, name) in NAMES.iter().enumerate() {
        let (c, n) = (rmse(&clean, k, 30), rmse(&noisy, k, 30));
        println!("{name}: clean {c} m, 10x noise {n} m");
        assert!(
            n.is_finite() && n < 3.5 * c,
            "{name}: RMSE {n} m at 10x noise, clean {c} m"
        );
    }
}
