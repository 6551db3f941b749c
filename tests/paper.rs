//! The paper pipeline end to end on a small deterministic run: the JSON has every documented
//! key, both figures are written, the chosen detector beats the circle fit it corrects, and
//! every headline number stays within 15 % of the value recorded below (a regression in the
//! simulator, the detector or a tracker shows here). And the estimators never read the truth:
//! scrambling every truth column leaves their output bit-identical.

use insideout::data::Dataset;
use insideout::env::EnvConfig;
use insideout::env::{Twin, TwinConfig};
use insideout::learn::{
    CircleFitConfig, Classed, Detector, DetectorKind, SplitConfig, TrainConfig,
};
use insideout::paper::{self, PaperConfig};

/// The detector `kind` trained on `s`'s training and validation splits, its readings classed
/// by the robot's twin for `env`.
fn trained(
    kind: DetectorKind,
    env: &EnvConfig,
    s: &insideout::data::Splits,
    tc: &TrainConfig,
) -> Detector {
    let twin = Twin::of_env(env, &TwinConfig::default()).unwrap();
    let (lt, lv) = (
        s.train.associate(&twin).unwrap(),
        s.val.associate(&twin).unwrap(),
    );
    let train = Classed::new(&s.train, &lt).unwrap();
    let val = Classed::new(&s.val, &lv).unwrap();
    Detector::train(kind, &CircleFitConfig::default(), train, val, tc, 1).unwrap()
}

/// 40 episodes of 30 s (6 held out), the default detector and trackers; the paper's own
/// networks are left out to keep the run short. (At 20 episodes the residual network is no
/// better than the circle fit it corrects; at 40 it is 2–3 % better, at the paper's 100, 11 %.)
fn small() -> PaperConfig {
    sized(40, 1000, 20)
}

/// The paper's setup without its own networks: `episodes` of `max_steps` frames, `epochs` of
/// training.
fn sized(episodes: usize, max_steps: u32, epochs: usize) -> PaperConfig {
    let mut cfg = PaperConfig {
        episodes,
        paper_network: false,
        ..PaperConfig::default()
    };
    cfg.env.episode.max_steps = max_steps;
    cfg.train.epochs = epochs;
    cfg
}

/// `f` run in a rayon pool of `threads` threads.
fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

#[test]
fn small_paper_run_matches_its_recorded_numbers() {
    let cfg = small();
    let dir = std::env::temp_dir().join(format!("insideout-paper-{}", std::process::id()));
    let mut stages = Vec::new();
    let mut progress = |s: &str, _d: usize, _t: usize| {
        if stages.last().map(String::as_str) != Some(s) {
            stages.push(s.to_string());
        }
    };
    let r = paper::run(&cfg, 3, Some(&dir), &mut progress).unwrap();
    assert_eq!(stages, ["simulate", "train", "track"]);
    let j = r.to_json();
    println!("{j}");
    let by_returns: Vec<f32> = r.best.by_returns.iter().map(|b| b.rmse).collect();
    println!("by returns {by_returns:?}");
    for key in [
        "nn_rmse",
        "pf_rmse",
        "kf_rmse",
        "ray_pf_rmse",
        "ray_pf_exact_rmse",
        "pf_rmse_gap1s",
        "kf_rmse_gap1s",
        "ray_pf_rmse_gap1s",
        "pf_rmse_all",
        "kf_rmse_all",
        "ray_pf_rmse_all",
        "pf_cover95",
        "kf_cover95",
        "ray_pf_cover95",
        "coverage",
        "frames",
        "seconds",
        "seconds_simulate",
        "seconds_train",
        "seconds_track",
        "detector_circle_fit_rmse",
        "assoc_person_precision",
        "assoc_person_recall",
    ] {
        assert!(j.get(key).is_some(), "missing {key} in {j}");
    }
    assert_eq!(
        j["frames"].as_u64().unwrap() as usize,
        r.test_episodes * 1001
    );
    // Keys are identifiers a script can type, never display labels: lower-case snake_case.
    for key in j.as_object().unwrap().keys() {
        assert!(
            !key.is_empty()
                && key
                    .chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_'),
            "key {key:?} is not snake_case"
        );
    }
    assert_eq!(j["detector_chosen"], "residual");
    // The chosen detector's frames: with an output plus without one are the frames with input.
    assert_eq!(
        j["nn_frames_with_output"].as_u64().unwrap() + j["nn_missed"].as_u64().unwrap(),
        j["frames_with_input"].as_u64().unwrap()
    );
    assert_eq!(
        j["nn_rmse_returns_6_plus"].as_f64().map(|x| x as f32),
        Some(r.best.by_returns[5].rmse)
    );
    // Recorded on 2026-12-25 with `cargo test --release --test paper -- --nocapture` (this
    // run, seed 3, on the paper's default kinematic arm, every estimator on the robot twin's
    // classes, with the floor ray and the support rule; the JSON is printed above the
    // assertions). Every figure of the README's tables: each tracker on the three frame sets,
    // every detector row, the association.
    for (key, recorded) in [
        ("nn_rmse", 0.1156),
        ("pf_rmse", 0.1131),
        ("kf_rmse", 0.1112),
        ("ray_pf_rmse", 0.0849),
        ("ray_pf_exact_rmse", 0.0430),
        ("pf_rmse_gap1s", 0.5879),
        ("kf_rmse_gap1s", 0.5320),
        ("ray_pf_rmse_gap1s", 0.2996),
        ("ray_pf_exact_rmse_gap1s", 0.2347),
        ("pf_rmse_all", 0.2570),
        ("kf_rmse_all", 0.2355),
        ("ray_pf_rmse_all", 0.1365),
        ("ray_pf_exact_rmse_all", 0.1016),
        ("detector_circle_fit_rmse", 0.1192),
        ("detector_pushed_out_rmse", 0.1188),
        ("detector_oracle_circle_fit_rmse", 0.0352),
        ("coverage", 0.8856),
    ] {
        let v = j[key].as_f64().unwrap_or(f64::NAN);
        assert!(
            (v - recorded).abs() <= 0.15 * recorded,
            "{key} = {v}, recorded {recorded} (±15 %)"
        );
    }
    // The chosen detector by number of returns classed as the person (1, 2, ..., ≥ 6).
    for (k, recorded) in [0.1648f32, 0.1226, 0.1178, 0.0963, 0.0826, 0.0781]
        .into_iter()
        .enumerate()
    {
        let v = by_returns[k];
        assert!(
            (v - recorded).abs() <= 0.15 * recorded,
            "{} returns: {v}, recorded {recorded} (±15 %)",
            k + 1
        );
    }
    // The twin's association of the held-out readings: precision 0.9985, recall 0.9787.
    for (key, recorded) in [
        ("assoc_person_precision", 0.9985),
        ("assoc_person_recall", 0.9787),
        ("assoc_arm_recall", 1.0000),
        ("assoc_background_recall", 0.9963),
    ] {
        let v = j[key].as_f64().unwrap_or(f64::NAN);
        assert!(
            (v - recorded).abs() <= 0.005,
            "{key} = {v}, recorded {recorded} (±0.005)"
        );
    }
    // Calibration: how often each tracker's 95 % region held the truth, within 3 points.
    for (key, recorded) in [
        ("pf_cover95", 0.954),
        ("kf_cover95", 0.955),
        ("ray_pf_cover95", 0.983),
        ("ray_pf_exact_cover95", 0.981),
    ] {
        let v = j[key].as_f64().unwrap_or(f64::NAN);
        assert!(
            (v - recorded).abs() <= 0.03,
            "{key} = {v}, recorded {recorded} (±0.03)"
        );
    }
    // The residual network must earn its place over the plain circle fit it corrects.
    let (nn, fit) = (
        j["nn_rmse"].as_f64().unwrap(),
        j["detector_circle_fit_rmse"].as_f64().unwrap(),
    );
    assert!(
        nn < 0.99 * fit,
        "chosen detector {nn} m vs circle fit {fit} m"
    );
    for ext in ["png", "svg"] {
        let p = dir.join(format!("trajectory.{ext}"));
        let len = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
        assert!(len > 1000, "{} missing or empty", p.display());
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn estimates_do_not_depend_on_any_truth_column() {
    let cfg = PaperConfig {
        episodes: 4,
        ..PaperConfig::default()
    };
    let mut env = EnvConfig::default();
    env.episode.max_steps = 300;
    let data = Dataset::generate(&env, 4, 9, 2, |_, _| {}).unwrap();
    let s = data.split(&SplitConfig::default()).unwrap();
    let tc = TrainConfig {
        epochs: 3,
        ..TrainConfig::default()
    };
    let det = trained(DetectorKind::BEST, &env, &s, &tc);
    let layout = env.sensors.layout();
    let cfg = PaperConfig { env, ..cfg };
    let clean = paper::estimate(&cfg, &s.test, &det, &layout, 5, &mut |_, _| {}).unwrap();
    let mut scrambled = s.test.clone();
    scrambled.scramble_truth(11);
    assert_ne!(scrambled.poses, s.test.poses);
    // The truth labels too: a different label on most readings, and a different person count.
    let changed = (scrambled.labels.iter())
        .zip(&s.test.labels)
        .filter(|(a, b)| a != b)
        .count();
    assert!(
        changed > s.test.labels.len() / 2,
        "{changed} labels changed"
    );
    assert_ne!(scrambled.human_returns, s.test.human_returns);
    let again = paper::estimate(&cfg, &scrambled, &det, &layout, 5, &mut |_, _| {}).unwrap();
    assert_eq!(clean, again, "an estimator read a truth column");
    assert!(clean[0].frames.iter().any(|f| f.detection.is_some()));
    // The same detector trained on the scrambled training split: bit for bit the same model,
    // its readings classed by the twin alone.
    let mut s2 = s.clone();
    s2.train.scramble_truth(12);
    s2.val.scramble_truth(13);
    // (The targets are truth: training on scrambled poses must give another model, so only the
    // labels are scrambled here.)
    s2.train.poses.clone_from(&s.train.poses);
    s2.val.poses.clone_from(&s.val.poses);
    s2.train.true_hits.clone_from(&s.train.true_hits);
    s2.val.true_hits.clone_from(&s.val.true_hits);
    let det2 = trained(DetectorKind::BEST, &cfg.env, &s2, &tc);
    let again = paper::estimate(&cfg, &s.test, &det2, &layout, 5, &mut |_, _| {}).unwrap();
    assert_eq!(clean, again, "training read the truth labels");
}

/// The held-out episodes are tracked in parallel; each tracker is reset per episode with its
/// own seed, so one thread and two give the same estimates, in episode order.
#[test]
fn estimates_are_the_same_on_one_thread_or_two() {
    let mut env = PaperConfig::default().env;
    env.episode.max_steps = 200;
    let data = Dataset::generate(&env, 5, 21, 2, |_, _| {}).unwrap();
    let s = data.split(&SplitConfig::default()).unwrap();
    let det = trained(DetectorKind::CircleFit, &env, &s, &TrainConfig::default());
    let layout = env.sensors.layout();
    let cfg = PaperConfig {
        env,
        ..PaperConfig::default()
    };
    let run = |threads: usize| {
        on_threads(threads, || {
            let mut done = Vec::new();
            let e =
                paper::estimate(&cfg, &data, &det, &layout, 5, &mut |d, _| done.push(d)).unwrap();
            (e, done)
        })
    };
    let ((one, done1), (two, done2)) = (run(1), run(2));
    assert_eq!(one.len(), 5);
    assert_eq!(one, two);
    // Progress counts up to the episode count on any thread count.
    for done in [done1, done2] {
        assert_eq!(done.first(), Some(&0));
        assert_eq!(done.last(), Some(&5));
        assert!(done.windows(2).all(|w| w[0] <= w[1]), "{done:?}");
    }
}

/// The detectors train in parallel, each from the same seed on the shared, read-only splits
/// and collected in kind order, so one thread and two give the same detector table and the
/// same chosen detector.
#[test]
fn detectors_are_the_same_trained_on_one_thread_or_two() {
    let cfg = sized(6, 300, 3);
    let run = |threads: usize| {
        on_threads(threads, || {
            let mut done = Vec::new();
            let t = paper::simulate_and_train(&cfg, 1, &mut |stage, d, _| {
                if stage == "train" {
                    done.push(d)
                }
            })
            .unwrap();
            (t.detectors, t.best_val_rmse, done)
        })
    };
    let ((rows1, best1, done1), (rows2, best2, done2)) = (run(1), run(2));
    assert_eq!(rows1.len(), 4, "{rows1:?}");
    assert_eq!(rows1, rows2);
    assert_eq!(best1, best2);
    assert!(
        rows1.iter().all(|r| r.rmse.is_finite() && r.rmse > 0.0),
        "{rows1:?}"
    );
    for done in [done1, done2] {
        assert_eq!(done, [0, 1, 2, 3, 4]);
    }
}
